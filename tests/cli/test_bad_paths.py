"""Bad output paths, through the real `alpha-trace` process: one `error:` line saying what to do, exit 2,
no traceback, and nothing left behind or changed. Also the smaller first-hour fixes (tasks, recover, help)."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import typer.main
from typer.testing import CliRunner

from alpha_trace.cli import app
from alpha_trace.config import SearchConfig
from tests.recorder.osworld_results import make_osworld_tree

CLI = [sys.executable, "-m", "alpha_trace.cli"]
TASK = "sim/chrome/bing-default-search"
UNWRITABLE = "/proc/alpha-trace-test"  # root writes anywhere chmod allows; nothing can be created in /proc


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    env.pop("DISPLAY", None)
    env.pop("WAYLAND_DISPLAY", None)
    return subprocess.run([*CLI, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def originals(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recorded trace and an OSWorld results tree, made once."""
    root = tmp_path_factory.mktemp("bad-paths")
    res = _cli(["run", TASK, "--iterations", "3", "--expansion", "2", "-o", "trace.mcap", "--quiet"], root)
    assert res.returncode == 0, res.stderr
    make_osworld_tree(root / "results")
    return root


@pytest.fixture
def work(originals: Path, tmp_path: Path) -> Path:
    """A working folder: trace.mcap, results/, an empty folder/ and a file notes.txt."""
    shutil.copy(originals / "trace.mcap", tmp_path / "trace.mcap")
    shutil.copytree(originals / "results", tmp_path / "results")
    (tmp_path / "folder").mkdir()
    (tmp_path / "notes.txt").write_text("a file, not a folder\n")
    return tmp_path


def _snapshot(root: Path) -> dict[str, str]:
    """Every path under root with its content hash: what a failed command must leave as it was."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "folder"
            for p in sorted(root.rglob("*"))}


# command -> (arguments with {out}, the option naming the output, the output's suffix, reads trace.mcap)
FILE_OUTPUTS = {
    "run": (["run", TASK, "--iterations", "1", "--expansion", "2", "-o", "{out}"], "-o", ".mcap", False),
    "replay": (["replay", "trace.mcap", "-o", "{out}"], "-o", ".mcap", True),
    "table": (["table", "trace.mcap", "nodes", "-o", "{out}"], "-o", ".csv", True),
    "table-parquet": (["table", "trace.mcap", "calls", "--format", "parquet", "-o", "{out}"], "-o", ".parquet", True),
    "recover": (["recover", "trace.mcap", "-o", "{out}"], "-o", ".mcap", True),
    "export": (["export", "foxglove", "trace.mcap", "-o", "{out}"], "-o", ".mcap", True),
    "sweep": (["sweep", "trace.mcap", "--grid", "c=0.5,1.0", "--no-progress", "-o", "{out}"], "-o", ".parquet", False),
    "view": (["view", "trace.mcap", "--save", "{out}"], "--save", ".rrd", True),
}
FOLDER_OUTPUTS = {
    "import": (["import", "osworld", "results", "-o", "{out}"], "-o"),
    "demo": (["demo", "-o", "{out}"], "-o"),
    "sweep-traces": (["sweep", "trace.mcap", "--grid", "c=0.5", "--no-progress", "--traces", "{out}",
                      "-o", "results.parquet"], "--traces"),
}
# kind -> (the bad path, given the suffix; what the message says about it)
BAD_FILES = {
    "a folder": (lambda suffix: "folder", "is a folder"),
    "under a file": (lambda suffix: f"notes.txt/x{suffix}", "notes.txt is a file, not a folder"),
    "unwritable": (lambda suffix: f"{UNWRITABLE}{suffix}", "cannot write in /proc"),
    "its own input": (lambda suffix: "trace.mcap", "would overwrite the file this command reads"),
    "another format": (lambda suffix: "out.png", "names a .png file, but this writes "),
}
BAD_FOLDERS = {
    "a file": ("notes.txt", "is a file"),
    "under a file": ("notes.txt/traces", "notes.txt is a file, not a folder"),
    "unwritable": (UNWRITABLE, "cannot write in /proc"),
}


def _assert_one_line_exit_2(res: subprocess.CompletedProcess[str], option: str, out: str, reason: str) -> None:
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert "Traceback" not in res.stderr and res.stdout == ""
    lines = res.stderr.splitlines()
    assert len(lines) == 1, res.stderr
    line = lines[0]
    assert line.startswith(f"error: {option} {out}: "), line
    assert reason in line, line
    assert re.search(r"\b(give|choose)\b", line), f"the message does not say what to do: {line}"


FILE_CASES = [(cmd, kind) for cmd, (_, _, _, reads) in FILE_OUTPUTS.items() for kind in BAD_FILES
              if kind != "its own input" or reads]


@pytest.mark.parametrize("command,kind", FILE_CASES, ids=[f"{c}-{k.replace(' ', '-')}" for c, k in FILE_CASES])
def test_a_bad_output_file_is_one_line_exit_2_and_leaves_everything_as_it_was(work, command, kind):
    args, option, suffix, _ = FILE_OUTPUTS[command]
    make_path, reason = BAD_FILES[kind]
    out = make_path(suffix)
    before = _snapshot(work)
    res = _cli([a.replace("{out}", out) for a in args], work)
    _assert_one_line_exit_2(res, option, out, reason)
    assert _snapshot(work) == before  # no partial file, no .partial, no journal, the trace untouched


FOLDER_CASES = [(cmd, kind) for cmd in FOLDER_OUTPUTS for kind in BAD_FOLDERS]


@pytest.mark.parametrize("command,kind", FOLDER_CASES, ids=[f"{c}-{k.replace(' ', '-')}" for c, k in FOLDER_CASES])
def test_a_bad_output_folder_is_one_line_exit_2_and_leaves_everything_as_it_was(work, command, kind):
    args, option = FOLDER_OUTPUTS[command]
    out, reason = BAD_FOLDERS[kind]
    before = _snapshot(work)
    res = _cli([a.replace("{out}", out) for a in args], work)
    _assert_one_line_exit_2(res, option, out, reason)
    assert _snapshot(work) == before


def test_run_checks_its_default_output_before_the_search(work):
    (work / "runs").write_text("a file where run's default folder goes\n")
    before = _snapshot(work)
    res = _cli(["run", TASK, "--iterations", "1", "--expansion", "2"], work)
    out = f"runs/{TASK.replace('/', '_')}-s0.mcap"
    _assert_one_line_exit_2(res, "-o", out, "runs is a file, not a folder")
    assert _snapshot(work) == before


MADE = ["replay", "table", "table-parquet", "recover", "export", "view", "run"]


@pytest.mark.parametrize("command", MADE)
def test_a_missing_parent_folder_is_made(work, command):
    args, _, suffix, _ = FILE_OUTPUTS[command]
    out = work / "new" / "deeper" / f"x{suffix}"
    res = _cli([a.replace("{out}", str(out)) for a in args], work)
    assert res.returncode == 0, res.stderr
    assert out.is_file() and out.stat().st_size > 0
    assert [p.name for p in out.parent.iterdir()] == [out.name]  # and nothing beside it (no .partial)


def test_tasks_with_no_match_exits_2_and_names_the_known_prefixes_on_stderr(work):
    res = _cli(["tasks", "nosuch/"], work)
    assert res.returncode == 2 and res.stdout == ""
    (line,) = res.stderr.splitlines()
    assert line.startswith("error: no task id starts with 'nosuch/'")
    assert "sim/chrome/" in line and "sim/calc/" in line
    assert _cli(["tasks", "sim/calc/"], work).returncode == 0


def test_table_parquet_without_an_output_names_the_real_option(work):
    res = _cli(["table", "trace.mcap", "nodes", "--format", "parquet"], work)
    assert res.returncode == 2 and "-o FILE" in res.stderr and "--out" not in res.stderr


def _truncated(work: Path) -> Path:
    data = (work / "trace.mcap").read_bytes()
    broken = work / "broken.mcap"
    broken.write_bytes(data[: len(data) * 85 // 100])  # past the first iteration's chunk, before the summary
    return broken


def test_recover_says_in_a_line_what_was_kept_and_lost_and_gives_json_with_json(work):
    _truncated(work)
    res = _cli(["recover", "broken.mcap", "-o", "fixed.mcap"], work)
    assert res.returncode == 0, res.stderr
    (line,) = res.stdout.splitlines()
    assert line.startswith("wrote fixed.mcap: ") and "events" in line and "bytes from the damage on were lost" in line
    res = _cli(["recover", "broken.mcap", "-o", "again.mcap", "--json"], work)
    data = json.loads(res.stdout)
    assert data["target"] == "again.mcap" and data["events"] > 0 and data["complete"] is False


@pytest.mark.parametrize("strict", [True, False], ids=["error", "warning"])
def test_the_recover_hint_of_a_damaged_trace_is_a_command_that_works(work, strict):
    from recorder import TraceReader
    from recorder.errors import TruncatedTraceError, TruncatedTraceWarning

    broken = _truncated(work)
    with pytest.raises(TruncatedTraceError) if strict else pytest.warns(TruncatedTraceWarning) as info:
        TraceReader(broken, strict=strict)
    message = str(info.value) if strict else str(info[0].message)
    (command,) = re.findall(r"`([^`]+)`", message)
    words = shlex.split(command)
    assert words[:2] == ["alpha-trace", "recover"]
    res = _cli(words[1:], work)
    assert res.returncode == 0, res.stderr
    fixed = Path(words[words.index("-o") + 1])
    assert TraceReader(fixed).events()


def _commands(group=None, prefix=()):
    group = group or typer.main.get_command(app)
    for name, command in sorted(group.commands.items()):
        if hasattr(command, "commands"):
            yield from _commands(command, (*prefix, name))
        else:
            yield (*prefix, name)


# a flag's row in the help table, and the word after it (and after its short form): its help, never a type
FLAG_ROW = re.compile(r"(--(?:help|json|verify|quiet|view|serve|spawn|live|no-progress))\s+(?:-\w\s+)?(\S+)")


@pytest.mark.parametrize("command", list(_commands()), ids=" ".join)
def test_help_shows_flags_as_flags(command):
    res = CliRunner().invoke(app, [*command, "--help"], env={"COLUMNS": "200", "NO_COLOR": "1"})
    assert res.exit_code == 0, res.output
    assert "<bool>" not in res.output
    shown = {m.group(1): m.group(2) for m in FLAG_ROW.finditer(res.output)}
    assert "--help" in shown
    assert not [flag for flag, after in shown.items() if after.startswith("<")], shown


def test_run_help_shows_the_search_config_defaults():
    res = CliRunner().invoke(app, ["run", "--help"], env={"COLUMNS": "200", "NO_COLOR": "1"})
    default = SearchConfig()
    for option, value in (("--c", default.c), ("--backup", default.backup), ("--judge", default.judge),
                          ("--iterations", default.iterations)):
        (line,) = [ln for ln in res.output.splitlines() if re.search(rf"{option}\s", ln)]
        assert f"(default {value})" in line, line


def test_demo_takes_its_folder_as_o_output():
    res = CliRunner().invoke(app, ["demo", "--help"], env={"COLUMNS": "200", "NO_COLOR": "1"})
    (line,) = [ln for ln in res.output.splitlines() if "--output" in ln]
    assert re.search(r"--output\s+-o\s", line), line


def test_version_prints_alpha_traces_and_pythons_and_exits_0():
    import platform

    import alpha_trace

    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0, res.output
    assert res.output == f"alpha-trace {alpha_trace.__version__} (Python {platform.python_version()})\n"
    help_text = CliRunner().invoke(app, ["--help"], env={"COLUMNS": "200", "NO_COLOR": "1"}).output
    assert "--version" in help_text and "Print the version and exit." in help_text
