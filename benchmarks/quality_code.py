"""The quality report's code-agent rows: full and greedy with and without the code agent, on the sim suite.

    PYTHONPATH=. .venv/bin/python -m benchmarks.quality_code [--seeds 3] [--workers 2] [--out runs/quality-code]

Runs only those four cells of the report's grid (resumable ``--live`` sweeps, like benchmarks.quality) and
writes their section into docs/quality.md between the ``code-agent`` markers (benchmarks.quality's full
run writes the same section from its own rows). ``code_agent=false`` keeps every prompt as it is and
refuses the call (``invalid_action``), so the two cells ask the same questions until the first proposal.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import pandas as pd

__all__ = ["CODE_VARIANTS", "CODE_CELLS", "code_agent_lines", "insert_section", "main"]

CODE_VARIANTS = {"without code agent": {"code_agent": False},
                 "greedy without code agent": {"expansion": 1, "code_agent": False}}
CODE_CELLS = ("full", "without code agent", "greedy", "greedy without code agent")
BEGIN, END = "<!-- code-agent: begin -->", "<!-- code-agent: end -->"


def code_agent_lines(sim: pd.DataFrame, *, note: str = "") -> list[str]:
    """The section (between its markers); empty when the frame has no code-agent cell."""
    if sim is None or not len(sim) or not set(CODE_VARIANTS) & set(sim["cell"]):
        return []
    rows = []
    for cell in CODE_CELLS:
        part = sim[sim["cell"] == cell]
        if len(part):
            rows.append(f"| {cell} | {len(part)} | {int(part['success'].sum())} | "
                        f"{100.0 * part['success'].mean():.1f} | {part['depth'].mean():.1f} | {part['calls'].mean():.0f} |")
    return [BEGIN, "## Without the code agent", "",
            "`code_agent=false` keeps the prompts (the planner is still offered the code agent, so the two cells ask "
            "the same questions) and refuses `call_code_agent` as an invalid action. The scripted model proposes it "
            "only after the deep-search alert (depth > 8), on a request or screen that shows a file, settings or "
            "mail job.", ""] + ([note, ""] if note else []) + [
            "| cell | runs | successes | success % | mean depth | mean calls |", "|---|---|---|---|---|---|",
            *rows, END, ""]


def insert_section(text: str, section: list[str]) -> str:
    """``text`` with its code-agent section replaced (or, the first time, put before "## Success per cell")."""
    block = "\n".join(section)
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        return head + block.rstrip("\n") + rest.split(END, 1)[1]
    anchor = "## Success per cell"
    if anchor in text:
        head, rest = text.split(anchor, 1)
        return head + block + "\n" + anchor + rest
    return text.rstrip("\n") + "\n\n" + block


def main(argv: list[str] | None = None) -> int:
    from benchmarks.quality import PAPER, _sweep
    from replay.sweep import live_jobs

    ap = argparse.ArgumentParser(prog="python -m benchmarks.quality_code", description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tasks", default="sim/")
    ap.add_argument("--out", type=Path, default=Path("runs/quality-code"))
    ap.add_argument("--docs", type=Path, default=Path("docs"))
    args = ap.parse_args(argv)
    cells = [c for c in PAPER.cells() if c.name in CODE_CELLS]
    jobs = sorted(live_jobs([args.tasks], tuple(range(args.seeds)), cells),
                  key=lambda j: CODE_CELLS.index(j.cell.name))
    t0 = time.perf_counter()
    sim = _sweep(jobs, args.out / "sim.parquet", executor="local", workers=args.workers, address=None,
                 progress=True, run=True)
    wall = time.perf_counter() - t0
    from alpha_trace.llm.scripted.skill import NOISE_MODEL_VERSION

    note = (f"Measured by `PYTHONPATH=. .venv/bin/python -m benchmarks.quality_code --seeds {args.seeds} --workers "
            f"{args.workers}`: {len(sim)} runs (the {len(cells)} cells x the sim suite x seeds 0-{args.seeds - 1}; "
            f"full = iterations 20, K=5; noise model v{NOISE_MODEL_VERSION}), {wall:.0f} s on this machine (rows "
            "already made are reused). Where the rest of this page was made by an earlier noise model, it is "
            "that model's until the full report is run again.")
    section = code_agent_lines(sim, note=note)
    path = args.docs / "quality.md"
    path.write_text(insert_section(path.read_text(encoding="utf-8"), section), encoding="utf-8")
    print("\n".join(section))
    return 0


if __name__ == "__main__":
    sys.exit(main())
