"""`alpha-trace check -j 2` through the real process: the same JSON and exit code as one by one, a progress
line per trace as it ends, a bad value refused with exit 2."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "alpha_trace.cli"]
SAMPLES = Path(__file__).resolve().parents[2] / "sample_runs"


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def golden(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Four sample runs and a file that is no trace."""
    folder = tmp_path_factory.mktemp("check-jobs") / "golden"
    folder.mkdir()
    for trace in sorted(SAMPLES.glob("*.mcap"))[:4]:
        shutil.copy(trace, folder / trace.name)
    (folder / "zz-junk.mcap").write_text("no trace\n")
    return folder


def test_check_in_two_processes_prints_what_one_by_one_prints(golden: Path) -> None:
    serial = _cli(["check", str(golden), "--json", "-q"], golden)
    parallel = _cli(["check", str(golden), "--json", "-j", "2"], golden)
    assert serial.returncode == parallel.returncode == 1  # the junk file fails
    assert json.loads(parallel.stdout) == json.loads(serial.stdout)
    verdicts = [t["identical"] for t in json.loads(serial.stdout)["traces"]]
    assert verdicts == [True, True, True, True, False]
    ended = [line for line in parallel.stderr.splitlines() if line.startswith("check ")]
    assert [line.split(" done: ")[0] for line in ended] == [f"check {k}/5" for k in range(1, 6)]
    assert sorted(line.split(" done: ")[1] for line in ended) == sorted(str(p) for p in golden.glob("*.mcap"))
    assert "Traceback" not in parallel.stderr


def test_a_bad_jobs_value_is_refused_in_one_line(golden: Path) -> None:
    res = _cli(["check", str(golden), "-j", "0"], golden)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.strip() == "error: invalid value 0 for '--jobs': an integer >= 1"
