"""P6 against an earlier revision: the export ratio of a git revision's code and of this checkout, interleaved.

    .venv/bin/python -m benchmarks.p6_against [--rev 864f2b4] [--rounds 9] [--repeat 5] [--json PATH]

[viewer] asks that P6 "not get worse than 3.6". 3.6 is what P6 read when the issue was written: the
code before the viewer's node panels (864f2b4, whose README gives 3.62 from the full run of 5ac50f7),
on the machine of that day. The same code reads 3.8-4.8 on a machine whose cores are busier or slower
at the Rust side of the export, so an absolute 3.6 compares machines, not code. This script measures
both codes on this machine in the same run:

- the revision's code is checked out (``git worktree``) beside this one;
- each side records its own P6 trace with its own code (``alpha-trace run sim/writer/landscape-page
  --iterations 20 --expansion 8 --set dive=true``: the search changed between them, so one trace
  would not be the workload of both);
- each round runs each side's own ``benchmarks/viz_export.py`` on its trace, in a fresh process with
  that side's code first on the path, the side going first alternating by round;
- the figure is the median of the rounds' P6 for each side; it holds when this checkout's median is no
  larger than the revision's.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["measure_p6_against", "merge", "BEFORE_VIEWER", "P6_RUN"]

BEFORE_VIEWER = "864f2b4"  # the last commit before the [viewer] node panels (574f043)
P6_RUN = ("run", "sim/writer/landscape-page", "--iterations", "20", "--expansion", "8", "--set", "dive=true")
_RATIO = re.compile(r"^P6 ratio\s+([0-9.]+)", re.M)
_SECONDS = re.compile(r"^(export|images)\s+([0-9.]+) s", re.M)


def _python(root: Path, *args: str) -> str:
    """Run this interpreter with ``root``'s code first on the path (cwd ``root``); its stdout."""
    env = {**os.environ, "PYTHONPATH": str(root)}
    done = subprocess.run([sys.executable, *args], cwd=root, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["(no output)"]
        raise RuntimeError(f"{' '.join(args[:3])} in {root} exited {done.returncode}: {tail[0]}")
    return done.stdout


def _p6(root: Path, trace: Path, repeat: int) -> dict[str, float]:
    """One run of ``root``'s own viz_export.py: its P6 ratio and best export and images seconds."""
    out = _python(root, "benchmarks/viz_export.py", str(trace), "--repeat", str(repeat))
    ratio = _RATIO.search(out)
    if ratio is None:
        raise RuntimeError(f"no 'P6 ratio' line in {root}'s viz_export.py output")
    return {"ratio": float(ratio.group(1)), **{f"{k}_s": float(v) for k, v in _SECONDS.findall(out)}}


def _worktree(repo: Path, rev: str, where: Path) -> Path:
    subprocess.run(["git", "-C", str(repo), "worktree", "add", "--detach", str(where), rev], check=True,
                   capture_output=True)
    return where


def measure_p6_against(rev: str = BEFORE_VIEWER, *, rounds: int = 9, repeat: int = 5, repo: Path | None = None,
                       run_args: tuple[str, ...] = P6_RUN) -> dict[str, Any]:
    """Both sides' P6 per round and their medians (see the module's docstring); ``run_args`` is the
    ``alpha-trace`` command line that records each side's trace (``-o`` added)."""
    if rounds < 1 or repeat < 1:
        raise ValueError("rounds and repeat must be at least 1")
    repo = Path(repo or Path(__file__).resolve().parents[1])
    found = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "--verify", "--quiet", f"{rev}^{{commit}}"],
                           capture_output=True, text=True)
    if found.returncode != 0:
        raise ValueError(f"{rev!r} is not a commit of {repo} (give a commit, tag or branch its git history has)")
    commit = found.stdout.strip()
    with tempfile.TemporaryDirectory(prefix="p6-against-") as tmp:
        old_root = _worktree(repo, commit, Path(tmp) / "old")
        try:
            sides = {"before": old_root, "now": repo}
            traces = {}
            for name, root in sides.items():
                traces[name] = Path(tmp) / f"{name}.mcap"
                _python(root, "-m", "alpha_trace.cli", *run_args, "-o", str(traces[name]))
            runs: dict[str, list[dict[str, float]]] = {name: [] for name in sides}
            for k in range(rounds):
                for name in (("before", "now") if k % 2 == 0 else ("now", "before")):
                    runs[name].append(_p6(sides[name], traces[name], repeat))
                    print(f"round {k + 1}/{rounds} {name:6s} P6 {runs[name][-1]['ratio']:.2f}", file=sys.stderr)
        finally:
            subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(old_root)],
                           capture_output=True)
    medians = {name: statistics.median(r["ratio"] for r in rs) for name, rs in runs.items()}
    return {"figure": "P6 against an earlier revision", "rev": commit, "rounds": rounds, "repeat": repeat,
            "trace_command": "alpha-trace " + " ".join(run_args),
            "before": {"median": medians["before"], "runs": runs["before"]},
            "now": {"median": medians["now"], "runs": runs["now"]},
            "holds": medians["now"] <= medians["before"], "load": os.getloadavg()}


def merge(results: dict[str, Any], measured: dict[str, Any]) -> dict[str, Any]:
    """``results`` with ``sim.P6_against`` replaced by ``measured`` and the run listed in ``meta.runs``."""
    from benchmarks.suite import _commit

    results.setdefault("sim", {})["P6_against"] = measured
    results.setdefault("meta", {}).setdefault("runs", []).append(
        {"parts": ["sim"], "figures": ["P6_against"], "commit": _commit(),
         "command": f"python -m benchmarks.p6_against --rev {measured['rev']} --rounds {measured['rounds']} "
                    f"--repeat {measured['repeat']} --merge benchmarks/results.json",
         "load_average_1min": measured["load"][0]})
    return results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.p6_against", description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default=BEFORE_VIEWER, help=f"the earlier revision (default {BEFORE_VIEWER})")
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--repeat", type=int, default=5, help="viz_export.py's --repeat (best of N within a run)")
    ap.add_argument("--json", dest="json_path", default=None, help="write what was measured here")
    ap.add_argument("--merge", default=None, help="a results.json whose sim.P6_against entry to replace")
    args = ap.parse_args(argv)
    try:
        r = measure_p6_against(args.rev, rounds=args.rounds, repeat=args.repeat)
    except (ValueError, RuntimeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for name in ("before", "now"):
        ratios = sorted(x["ratio"] for x in r[name]["runs"])
        print(f"{name:6s} {r['rev'] if name == 'before' else 'checkout':9s} median P6 {r[name]['median']:.2f} "
              f"(runs {ratios[0]:.2f}-{ratios[-1]:.2f})")
    print(f"P6 now vs {r['rev']}: {'not worse' if r['holds'] else 'WORSE'} "
          f"({r['now']['median']:.2f} against {r['before']['median']:.2f}, {r['rounds']} interleaved rounds, "
          f"load {r['load'][0]:.2f})")
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(r, indent=1) + "\n")
    if args.merge:
        path = Path(args.merge)
        path.write_text(json.dumps(merge(json.loads(path.read_text()), r), indent=1, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
