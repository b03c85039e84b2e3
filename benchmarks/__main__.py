"""Run every benchmark figure: ``python -m benchmarks [--quick] [--json PATH] [--no-scaling]``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from benchmarks.runner import FIGURES, figure_line, run_benchmarks


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="3-iteration K=3 runs, fewer repeats (under 2 minutes)")
    ap.add_argument("--tiny", action="store_true", help=argparse.SUPPRESS)  # the smoke test's sizes
    ap.add_argument("--json", dest="json_path", default=None, help="write every figure's details here")
    ap.add_argument("--no-scaling", action="store_true", help="skip the scaling measurement")
    args = ap.parse_args(argv)
    mode = "tiny" if args.tiny else "quick" if args.quick else "full"
    out = run_benchmarks(mode, scaling=not args.no_scaling)
    meta = out["meta"]
    print(f"mode {mode}: iterations={meta['iterations']} K={meta['K']} repeats={meta['repeats']}, {meta['wall_s']} s")
    for name in FIGURES:
        print(figure_line(name, out[name]))
    if "scaling" in out:
        s = out["scaling"]
        grid = ", ".join(f"{r['iterations']}x{r['K']}->{r['nodes']}" for r in s["rows"])
        print(f"scaling (exponent against nodes, limit {s['limit']}; iterations x K -> nodes: {grid}):")
        for metric, e in s["exponents"].items():
            verdict = {True: "holds", False: "MISSES", None: "n/a"}[s["holds"][metric]]
            print(f"  {metric:12s} {'—' if e is None else f'{e:.3f}'}: {verdict}")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(out, indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
