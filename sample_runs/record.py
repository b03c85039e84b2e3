"""Re-record every sample run (the sim suite, scripted model), rewrite README.md's table, then check them.

    .venv/bin/python sample_runs/record.py            # all of them
    .venv/bin/python sample_runs/record.py NAME...    # only these

Run it again whenever the scripted model, the prompts or the search change what a run records:
`alpha-trace check sample_runs/` (and the test suite) fails until the sample runs are re-recorded.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MAX_BYTES = 5 * 1024 * 1024

# name -> the arguments of `alpha-trace run` (every flag the run depends on is spelled out)
RUNS: dict[str, str] = {
    "chrome-bing-comparative-max": "sim/chrome/bing-default-search --seed 1 --iterations 20 --expansion 3 --chunk 1 "
                                   "--judge comparative --backup max --set max_depth=10",
    "files-rename-independent-mean": "sim/files/rename-report --seed 0 --iterations 15 --expansion 3 --chunk 1 "
                                     "--judge independent --backup mean --set max_depth=6",
    "thunderbird-move-comparative-mean": "sim/thunderbird/move-to-receipts --seed 1 --iterations 15 --expansion 3 "
                                         "--chunk 1 --judge comparative --backup mean --set max_depth=6",
    "writer-save-as-independent-max": "sim/writer/save-as-new-name --seed 0 --iterations 15 --expansion 3 --chunk 1 "
                                      "--judge independent --backup max --set max_depth=6",
    "vlc-trim-video-infeasible": "sim/vlc/trim-video --seed 0 --iterations 15 --expansion 3 --chunk 1 "
                                 "--judge comparative --backup max --set max_depth=6",
    "files-open-missing-infeasible-independent": "sim/files/open-missing-budget --seed 0 --iterations 10 --expansion 3 "
                                                 "--chunk 1 --judge independent --backup mean --set max_depth=5",
    "os-never-blank-chunk5": "sim/os/never-blank-screen --seed 0 --iterations 6 --expansion 2 --chunk 5 "
                             "--judge comparative --backup max --set max_depth=3",
    "calc-summary-chunk5-independent-mean": "sim/calc/summary-cell-text --seed 0 --iterations 4 --expansion 2 --chunk 5 "
                                            "--judge independent --backup mean --set max_depth=3",
    "writer-landscape-dive": "sim/writer/landscape-page --seed 0 --iterations 4 --expansion 3 --chunk 1 "
                             "--judge comparative --backup max --set max_depth=8 --set dive=true --set dive_floor=-0.3",
    # solved through the code agent: the deep-search alert (from depth 3) advises it, its programs rename the file
    "files-rename-code-agent": "sim/files/rename-report --seed 0 --iterations 10 --expansion 3 --chunk 1 "
                               "--judge comparative --backup max --set max_depth=6 --set deep_alert_depth=2 "
                               "--set code_agent=true --set max_code_steps=5",
}


def command(name: str) -> str:
    """The exact command that records one sample run, as README.md shows it (from the repository root)."""
    return f"alpha-trace run {RUNS[name]} -o sample_runs/{name}.mcap"


def _alpha_trace() -> list[str]:
    exe = os.environ.get("ALPHA_TRACE")
    if exe:
        return shlex.split(exe)
    return [sys.executable, "-c", "import sys; from alpha_trace.cli import app; sys.exit(app(prog_name='alpha-trace'))"]


def record(name: str) -> dict:
    argv = _alpha_trace() + shlex.split(command(name))[1:] + ["--json"]
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{name}: {command(name)} failed:\n{proc.stderr}")
    data = json.loads(proc.stdout)
    size = (ROOT / "sample_runs" / f"{name}.mcap").stat().st_size
    row = {"name": name, "task": RUNS[name].split()[0], "outcome": data["outcome"], "stop_reason": data["stop_reason"],
           "iterations": data["iterations"], "nodes": data["nodes"], "llm_calls": data["llm_calls"], "bytes": size}
    print(f"{name:42s} {row['outcome']:8s} {row['stop_reason']:12s} {row['nodes']:4d} nodes "
          f"{row['llm_calls']:5d} calls {size / 1e6:6.2f} MB", flush=True)
    if size >= MAX_BYTES:
        raise SystemExit(f"{name}: {size} bytes, over the 5 MB limit: use fewer iterations or a smaller K")
    return row


def readme(rows: list[dict]) -> str:
    lines = [
        "# Sample runs",
        "",
        "Traces recorded from the built-in sim suite with the scripted model. They are the golden traces of",
        "`alpha-trace check sample_runs/` (run by the test suite): each must replay event for event under the",
        "current code. When a change to the scripted model, the prompts or the search changes what a run",
        "records, re-record them all with one command, from the repository root:",
        "",
        "    .venv/bin/python sample_runs/record.py",
        "",
        "It runs the commands below, rewrites this file's table and checks the new traces.",
        "",
        "| trace | task | outcome | stop | nodes | LLM calls | size |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| `{r['name']}.mcap` | {r['task']} | {r['outcome']} | {r['stop_reason']} | {r['nodes']} | "
                     f"{r['llm_calls']} | {r['bytes'] / 1e6:.2f} MB |")
    lines += ["", "## Commands", "", "Each trace, from the repository root:", ""]
    for r in rows:
        lines += [f"    {command(r['name'])}"]
    lines += ["", "Replay one, an ablation of one (written outside this folder: every trace here is golden),",
              "and the regression check:", "",
              "    alpha-trace replay sample_runs/chrome-bing-comparative-max.mcap --verify -o runs/bing.replay.mcap",
              "    alpha-trace replay sample_runs/chrome-bing-comparative-max.mcap --set backup=mean --on-miss skip "
              "-o runs/bing-mean.mcap",
              "    alpha-trace check sample_runs/", ""]
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    names = argv or list(RUNS)
    unknown = [n for n in names if n not in RUNS]
    if unknown:
        raise SystemExit(f"unknown sample run {', '.join(unknown)}; known: {', '.join(RUNS)}")
    rows = {n: record(n) for n in names}
    if argv:  # a partial re-record keeps the other rows as they are on disk
        for name in RUNS:
            if name not in rows and (HERE / f"{name}.mcap").exists():
                rows[name] = _row_from_trace(name)
    (HERE / "README.md").write_text(readme([rows[n] for n in RUNS if n in rows]), encoding="utf-8")
    check = subprocess.run(_alpha_trace() + ["check", "sample_runs"], cwd=ROOT, check=False)
    raise SystemExit(check.returncode)


def _row_from_trace(name: str) -> dict:
    sys.path.insert(0, str(ROOT))
    from recorder import TraceReader

    reader = TraceReader(HERE / f"{name}.mcap")
    info = reader.info
    return {"name": name, "task": RUNS[name].split()[0], "outcome": info.outcome, "stop_reason": info.stop_reason,
            "iterations": info.counts["iterations"], "nodes": info.counts["nodes"],
            "llm_calls": info.counts["llm_calls"], "bytes": (HERE / f"{name}.mcap").stat().st_size}


if __name__ == "__main__":
    main(sys.argv[1:])
