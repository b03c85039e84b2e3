"""`alpha-trace stats` over a folder holding a stray file, through the real process: the traces are counted,
each stray is named on stderr in one line, exit 1, no traceback."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "alpha_trace.cli"]


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two recorded sim runs and, beside them, an empty .mcap (a run killed before its header)."""
    root = tmp_path_factory.mktemp("stats-cli")
    for i, task in enumerate(("sim/chrome/bing-default-search", "sim/vlc/hide-media-title")):
        res = _cli(["run", task, "--iterations", "2", "--expansion", "2", "-o", f"corpus/run{i}.mcap", "--quiet"], root)
        assert res.returncode == 0, res.stderr
    (root / "corpus" / "killed.mcap").write_bytes(b"")
    return root / "corpus"


def test_stats_counts_the_traces_and_names_the_stray(corpus: Path) -> None:
    res = _cli(["stats", str(corpus), "--json"], corpus)
    assert res.returncode == 1
    data = json.loads(res.stdout)
    assert data["runs"] == 2 and [d["domain"] for d in data["domains"]] == ["chrome", "vlc", "all"]
    assert [Path(u["path"]).name for u in data["unreadable"]] == ["killed.mcap"]
    lines = [line for line in res.stderr.splitlines() if not line.startswith("stats ")]  # the progress lines
    assert lines == [f"skipped: {data['unreadable'][0]['error']}",
                     "error: 1 file left out of the counts, not a readable trace (remove it, or pass the traces alone)"]
    assert "Traceback" not in res.stderr
    assert [line for line in res.stderr.splitlines() if line.startswith("stats ")] == [
        f"stats {i}/3: {corpus / name}" for i, name in enumerate(("killed.mcap", "run0.mcap", "run1.mcap"), 1)]


def test_stats_of_the_traces_alone_succeeds_quietly(corpus: Path) -> None:
    res = _cli(["stats", str(corpus / "run0.mcap"), str(corpus / "run1.mcap"), "-q"], corpus)
    assert res.returncode == 0 and res.stderr == ""
    assert res.stdout.splitlines()[0].split() == ["domain", "tasks", "successes", "success_rate"]
    assert res.stdout.splitlines()[-1].split()[0] == "all"
    means = [line.split() for line in res.stdout.split("\n\n")[1].splitlines()]
    assert means[0] == ["domain", "nodes", "iterations", "calls", "tokens", "time_s"]
    cells = [cell for row in means[1:] for cell in row[1:]]
    assert cells and all(len(cell.partition(".")[2]) <= 2 for cell in cells), means  # shown to 2 decimals at most


def test_stats_of_no_trace_at_all_is_one_error(corpus: Path) -> None:
    res = _cli(["stats", str(corpus / "killed.mcap"), "-q"], corpus)
    assert res.returncode == 1 and res.stdout == ""
    assert res.stderr.splitlines()[-1].startswith("error: the file given is not a readable trace: ")
    assert "empty file" in res.stderr and "Traceback" not in res.stderr
