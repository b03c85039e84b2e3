"""A dead or flaky live model: the run ends clearly, and `alpha-trace resume` continues it from its trace.

Every run asks a real HTTP server on 127.0.0.1 (tests/chat_server.py) that answers as the scripted model
would: a deterministic fake model, so a resumed run can be compared with an uninterrupted one.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from alpha_trace.cli import app
from alpha_trace.errors import MissingDependencyError
from alpha_trace.events import LLMCalled, RunFinished, comparable
from recorder import TraceReader
from tests.chat_server import ChatServer, scripted_responder
from tests.recorder.osworld_results import make_osworld_tree

runner = CliRunner()
TASK = "sim/chrome/bing-default-search"
MAX_FAILURES = 3
SEARCH = ["--iterations", "5", "--expansion", "2", "--set", "max_depth=4", "--workers", "1"]


@pytest.fixture
def server() -> Iterator[ChatServer]:
    with ChatServer(scripted_responder) as s:
        yield s


def run_args(server: ChatServer, out: Path, *extra: str) -> list[str]:
    return ["run", TASK, "--llm", "openai:test-model", "--base-url", server.base_url, *SEARCH,
            "--max-call-failures", str(MAX_FAILURES), "-o", str(out), "-q", *extra]


def events(path: Path) -> list[dict]:
    """The decoded events without the fields comparisons leave out (wall clock, run id, options, source)."""
    return [comparable(e) for e in TraceReader(path).events()]


def failures_at_the_end(path: Path) -> int:
    calls = [e for e in TraceReader(path).events() if isinstance(e, LLMCalled)]
    count = 0
    for call in reversed(calls):
        if call.error is None:
            break
        count += 1
    return count


@pytest.fixture
def uninterrupted(server: ChatServer, tmp_path: Path) -> Path:
    out = tmp_path / "whole.mcap"
    res = runner.invoke(app, run_args(server, out))
    assert res.exit_code == 0, res.output
    return out


def die_then_run(server: ChatServer, out: Path, after: int = 12):
    server.die_after(after)
    return runner.invoke(app, run_args(server, out))


@pytest.fixture(scope="module")
def dead(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, object]:
    """One run whose server died after 12 answers (and stays dead): the trace, the URL, the CLI's result."""
    out = tmp_path_factory.mktemp("dead") / "dead.mcap"
    with ChatServer(scripted_responder) as gone:
        res = die_then_run(gone, out)
    return out, gone.base_url, res


def test_a_dead_endpoint_ends_the_run_with_exit_1_and_one_line_naming_it(dead, tmp_path: Path) -> None:
    out, url, res = dead

    assert res.exit_code == 1, res.output
    [line] = res.stderr.strip().splitlines()
    assert line.startswith(f"error: the model at {url}: ")
    assert "Connection refused" in line and line.endswith(f"continue with: alpha-trace resume {out}")
    finished = TraceReader(out).run_finished
    assert finished is not None and (finished.outcome, finished.stop_reason) == ("error", "error")
    assert 1 <= failures_at_the_end(out) <= MAX_FAILURES
    calls = [e for e in TraceReader(out).events() if isinstance(e, LLMCalled)]
    assert sum(c.error is None for c in calls) == 12  # every answer the server gave is in the trace
    for command in (["info", str(out)], ["explain", str(out)], ["view", str(out), "--save", str(tmp_path / "d.rrd")]):
        shown = runner.invoke(app, command)
        assert shown.exit_code == 0, (command, shown.output)


def test_failed_calls_are_never_turned_into_nodes(dead) -> None:
    reader = TraceReader(dead[0])
    failed = {(c.node, c.purpose) for c in reader.events() if isinstance(c, LLMCalled) and c.error is not None}
    assert failed
    nodes = {n for n, _p in failed}
    last = {e.node: e for e in reader.events() if type(e).__name__ == "NodeExpanded" and e.node in nodes}
    assert all(e.abandoned and not e.candidates and "call failed" in e.reason for e in last.values())
    backed_up = [e for e in reader.events() if type(e).__name__ == "Backpropagated" and e.node in nodes
                 and e.seq > last[e.node].seq]
    assert backed_up == []  # what a failed expansion produced never reached the tree


def test_resume_once_the_server_is_back_equals_the_uninterrupted_run(server: ChatServer, tmp_path: Path,
                                                                      uninterrupted: Path) -> None:
    dead = tmp_path / "dead.mcap"
    assert die_then_run(server, dead).exit_code == 1
    server.restart()  # the same port: the recorded base URL is the default
    res = runner.invoke(app, ["resume", str(dead), "-q"])

    assert res.exit_code == 0, res.output
    resumed = tmp_path / "dead.resumed.mcap"
    assert f"trace: {resumed}" in res.stdout
    assert "12 cached" in res.stdout  # every answer the dead run paid for
    assert events(resumed) == events(uninterrupted)
    verified = runner.invoke(app, ["replay", str(resumed), "--verify", "-q", "-o", str(tmp_path / "v.mcap")])
    assert verified.exit_code == 0 and "verified: identical" in verified.stdout, verified.output


def test_replay_verify_of_a_dead_trace_plays_its_failures_back(dead, tmp_path: Path) -> None:
    res = runner.invoke(app, ["replay", str(dead[0]), "--verify", "-q", "-o", str(tmp_path / "v.mcap")])
    assert res.exit_code == 0 and "verified: identical" in res.stdout, res.output
    assert "failed calls" in res.stdout


def test_replay_on_miss_live_asks_the_recorded_failures_again(dead, server: ChatServer, tmp_path: Path,
                                                              uninterrupted: Path) -> None:
    out = tmp_path / "live.mcap"
    res = runner.invoke(app, ["replay", str(dead[0]), "--on-miss", "live", "--llm", "openai:test-model",
                              "--base-url", server.base_url, "--env", "live", "-q", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "12 cached" in res.stdout
    assert events(out) == events(uninterrupted)


def test_resume_with_another_base_url_asks_that_server(dead, server: ChatServer, tmp_path: Path,
                                                       uninterrupted: Path) -> None:
    out = tmp_path / "elsewhere.mcap"
    res = runner.invoke(app, ["resume", str(dead[0]), "--base-url", server.base_url, "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output
    assert f"the rest from openai:test-model at {server.base_url}" in res.stdout
    assert events(out) == events(uninterrupted)


def test_resume_while_the_server_is_still_dead_ends_in_error_again(dead, tmp_path: Path) -> None:
    res = runner.invoke(app, ["resume", str(dead[0]), "-q", "-o", str(tmp_path / "again.mcap")])
    assert res.exit_code == 1
    assert "alpha-trace resume" in res.stderr.strip().splitlines()[-1]


# a killed process, and Ctrl-C: the run in a child process

def spawn_run(server: ChatServer, out: Path) -> subprocess.Popen:
    args = [sys.executable, "-m", "alpha_trace.cli", *run_args(server, out)]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_requests(server: ChatServer, count: int, child: subprocess.Popen, timeout_s: float = 60) -> None:
    deadline = time.monotonic() + timeout_s
    while len(server.requests) < count:
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the run never got that far"
        time.sleep(0.02)


@pytest.fixture
def slow_server() -> Iterator[ChatServer]:
    """The same fake model, a little slow, so a child process can be stopped part way through."""
    def slow(body: dict) -> str:
        time.sleep(0.15)
        return scripted_responder(body)

    with ChatServer(slow) as s:
        yield s


def test_kill_9_then_recover_then_resume_equals_the_uninterrupted_run(slow_server: ChatServer, tmp_path: Path) -> None:
    whole = tmp_path / "whole.mcap"
    assert runner.invoke(app, run_args(slow_server, whole)).exit_code == 0
    seen = len(slow_server.requests)
    killed = tmp_path / "killed.mcap"
    child = spawn_run(slow_server, killed)
    wait_for_requests(slow_server, seen + seen * 2 // 3, child)  # two thirds of the way: iterations are on disk
    os.kill(child.pid, signal.SIGKILL)
    child.communicate(timeout=30)

    recovered = tmp_path / "recovered.mcap"
    fixed = runner.invoke(app, ["recover", str(killed), "-o", str(recovered)])
    assert fixed.exit_code == 0, fixed.output
    assert TraceReader(recovered).run_finished is None
    res = runner.invoke(app, ["resume", str(recovered), "-q"])

    assert res.exit_code == 0, res.output
    assert "has no RunFinished" in res.stdout
    assert "recorded outcome none (the recording never finished)" in res.stdout and "None" not in res.stdout
    assert " 0 cached" not in res.stdout  # the calls on disk were served, not paid for again
    assert events(tmp_path / "recovered.resumed.mcap") == events(whole)


def test_ctrl_c_closes_the_trace_as_interrupted_prints_the_resume_command_and_exits_130(
        slow_server: ChatServer, tmp_path: Path) -> None:
    out = tmp_path / "stopped.mcap"
    child = spawn_run(slow_server, out)
    wait_for_requests(slow_server, 8, child)
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)

    assert child.returncode == 130, (stdout, stderr)
    [line] = stderr.strip().splitlines()
    assert line.endswith(f"continue the run with: alpha-trace resume {out}")
    finished = TraceReader(out).run_finished
    assert finished is not None and (finished.outcome, finished.stop_reason) == ("error", "interrupted")
    info = runner.invoke(app, ["info", str(out)])
    assert info.exit_code == 0 and "interrupted" in info.stdout

    whole = tmp_path / "whole.mcap"
    assert runner.invoke(app, run_args(slow_server, whole)).exit_code == 0
    res = runner.invoke(app, ["resume", str(out), "-q"])
    assert res.exit_code == 0, res.output
    assert events(tmp_path / "stopped.resumed.mcap") == events(whole)


# bad input

def test_resume_of_a_run_that_finished_normally_has_nothing_to_do(uninterrupted: Path, tmp_path: Path) -> None:
    res = runner.invoke(app, ["resume", str(uninterrupted)])
    assert res.exit_code == 0
    assert res.stdout.strip() == f"nothing to resume: {uninterrupted} finished normally, " + _outcome(uninterrupted)
    assert not (tmp_path / "whole.resumed.mcap").exists()


def _outcome(path: Path) -> str:
    finished = TraceReader(path).run_finished
    assert isinstance(finished, RunFinished)
    return f"{finished.outcome} ({finished.stop_reason})"


def test_resume_of_an_imported_osworld_trace_says_why_not(tmp_path: Path) -> None:
    make_osworld_tree(tmp_path)
    out = tmp_path / "out"
    assert runner.invoke(app, ["import", "osworld", str(tmp_path / "results"), "-o", str(out), "-q"]).exit_code == 0
    trace = sorted(out.rglob("*.mcap"))[0]
    res = runner.invoke(app, ["resume", str(trace)])
    assert res.exit_code == 2
    [line] = res.stderr.strip().splitlines()
    assert line.startswith(f"error: cannot resume {trace}: it was imported from osworld results")


@pytest.mark.parametrize("command", ["run", "replay"])
@pytest.mark.parametrize("url", ["localhost:8000/v1", "not a url", "ftp://127.0.0.1/v1"])
def test_a_base_url_that_is_not_a_url_gets_one_line_and_exit_2(command: str, url: str, uninterrupted: Path) -> None:
    args = {"run": ["run", TASK, "--llm", "openai:m", "--base-url", url, "-o", str(uninterrupted.with_name("x.mcap"))],
            "replay": ["replay", str(uninterrupted), "--on-miss", "live", "--llm", "openai:m", "--base-url", url]}[command]
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    [line] = res.stderr.strip().splitlines()
    assert line.startswith("error: ") and "--base-url" in line and "http://" in line


def test_resume_with_a_bad_base_url_gets_one_line_and_exit_2(dead, tmp_path: Path) -> None:
    out = tmp_path / "never.mcap"
    res = runner.invoke(app, ["resume", str(dead[0]), "--base-url", "not a url", "-o", str(out)])
    assert res.exit_code == 2
    [line] = res.stderr.strip().splitlines()
    assert "--base-url" in line and not out.exists()


@pytest.mark.parametrize(("args", "says"), [
    (["--workers", "0"], "'workers'"),
    (["--llm", "bogus"], "invalid --llm 'bogus'"),
    (["--llm", "scripted", "--base-url", "http://127.0.0.1:9/v1"], "--llm scripted asks no server"),
])
def test_resume_with_bad_options_says_so_before_it_starts(dead, tmp_path: Path, args: list[str], says: str) -> None:
    out = tmp_path / "never.mcap"
    res = runner.invoke(app, ["resume", str(dead[0]), *args, "-o", str(out)])
    assert res.exit_code == 2 and res.stdout == ""
    [line] = res.stderr.strip().splitlines()
    assert line.startswith("error: ") and says in line and not out.exists()


def test_a_run_that_lost_one_call_finishes_warns_and_can_be_resumed(server: ChatServer, tmp_path: Path) -> None:
    server.fail_next("500", times=4, headers={"retry-after-ms": "1"})  # every try of the first call
    out = tmp_path / "lossy.mcap"
    res = runner.invoke(app, run_args(server, out))

    assert res.exit_code == 0, res.output
    [line] = res.stderr.strip().splitlines()
    assert line == (f"warning: 1 LLM call failed after its retries and its expansion was abandoned; "
                    f"alpha-trace resume {out} asks them again")
    resumed = runner.invoke(app, ["resume", str(out), "-q"])
    assert resumed.exit_code == 0, resumed.output
    assert "with 1 failed call" in resumed.stdout and resumed.stderr == ""
    calls = [e for e in TraceReader(tmp_path / "lossy.resumed.mcap").events() if isinstance(e, LLMCalled)]
    assert all(c.error is None for c in calls)


@pytest.mark.browser
def test_resume_of_a_miniwob_run_drives_headless_chromium_for_the_unseen_prefixes(server: ChatServer,
                                                                                  tmp_path: Path) -> None:
    from alpha_trace.envs.miniwob import require_browser

    try:
        require_browser()
    except MissingDependencyError as exc:
        pytest.skip(f"no MiniWoB++ browser here: {exc}")
    args = ["run", "miniwob/click-button", "--llm", "openai:test-model", "--base-url", server.base_url,
            "--iterations", "4", "--expansion", "2", "-q"]
    whole, dead = tmp_path / "whole.mcap", tmp_path / "dead.mcap"
    assert runner.invoke(app, [*args, "-o", str(whole)]).exit_code == 0
    server.die_after(len(server.requests) // 2)
    assert runner.invoke(app, [*args, "-o", str(dead)]).exit_code == 1
    server.restart()
    res = runner.invoke(app, ["resume", str(dead), "-q"])

    assert res.exit_code == 0, res.output
    served = re.search(r"environment: (\d+) recorded, (\d+) live", res.stdout)
    assert served is not None and int(served[1]) > 0 and int(served[2]) > 0  # from the trace, and from Chromium
    assert events(tmp_path / "dead.resumed.mcap") == events(whole)


def test_ctrl_c_with_parallel_workers_does_not_wait_for_hung_calls(server: ChatServer, tmp_path: Path) -> None:
    out = tmp_path / "hung.mcap"
    args = [sys.executable, "-m", "alpha_trace.cli", "run", TASK, "--llm", "openai:test-model", "--base-url",
            server.base_url, "--iterations", "4", "--expansion", "3", "--workers", "3", "-o", str(out), "-q"]
    child = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_requests(server, 10, child)
    server.fail_next("hang", times=100)  # every call from now on waits for the client's 60 s timeout
    seen = len(server.requests)
    while len(server.requests) < seen + 2:  # parallel calls are stuck in the server
        assert child.poll() is None
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    _stdout, stderr = child.communicate(timeout=30)  # well inside one timeout: nobody waited for the hung calls

    assert child.returncode == 130, stderr
    assert stderr.strip().endswith(f"continue the run with: alpha-trace resume {out}")
    finished = TraceReader(out).run_finished
    assert finished is not None and finished.stop_reason == "interrupted"
