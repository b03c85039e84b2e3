"""The simulator's code surface: each command of the shell, bad arguments, paths outside the file tree,
the stated limits, and changes that reach the screen, the evaluator and a restore."""

from __future__ import annotations

import pytest

from alpha_trace.code.programs import MAX_OUTPUT_CHARS, program_entry
from alpha_trace.envs.sim.environment import SimEnvironment
from alpha_trace.envs.sim.shell import MAX_COMMANDS
from alpha_trace.tasks import resolve_task


def _env(task_id: str) -> SimEnvironment:
    env = SimEnvironment()
    env.reset(resolve_task(task_id), 0)
    return env


@pytest.fixture
def files() -> SimEnvironment:
    return _env("sim/files/rename-report")


def test_ls_find_and_cat_read_the_file_tree(files: SimEnvironment) -> None:
    home = files.run_code("ls")
    assert home.exit_status == 0 and "Documents/" in home.stdout.splitlines()
    taxes = files.run_code("ls ~/Documents/Taxes")
    assert taxes.stdout.startswith("tax-return-2022.pdf  220 kB")
    found = files.run_code("find REPORT-draft")
    assert found.stdout == "~/Documents/report-draft.txt"
    meta = files.run_code("cat Documents/report-draft.txt")
    assert "14 kB" in meta.stdout and "not text" in meta.stdout


def test_write_then_cat_and_the_file_shows_in_the_listing(files: SimEnvironment) -> None:
    wrote = files.run_code("write ~/Documents/todo-today.txt 'buy milk'\ncat ~/Documents/todo-today.txt")
    assert wrote.exit_status == 0 and wrote.stdout.splitlines()[-1] == "buy milk"
    assert "todo-today.txt" in files.run_code("ls ~/Documents").stdout


def test_rename_changes_what_the_evaluator_and_a_restore_see(files: SimEnvironment) -> None:
    program = "rename ~/Documents/report-draft.txt report-final.txt"
    assert files.evaluate() == 0.0
    ran = files.run_code(program)
    assert ran.stdout == "renamed ~/Documents/report-draft.txt to report-final.txt"
    assert files.evaluate() == 1.0
    restored = SimEnvironment()
    restored.reset(resolve_task("sim/files/rename-report"), 0)
    obs = restored.restore((program_entry("sim-shell", program),))
    assert restored.evaluate() == 1.0 and obs.screenshot == ran.observation.screenshot


def test_mv_moves_into_a_folder_and_the_screen_changes(files: SimEnvironment) -> None:
    before = files.run_code("ls ~/Documents").observation
    moved = files.run_code("mv ~/Documents/notes.txt ~/Documents/Archive")
    assert moved.stdout == "moved ~/Documents/notes.txt to ~/Documents/Archive/notes.txt"
    assert "notes.txt" in files.run_code("ls ~/Documents/Archive").stdout
    assert moved.observation.screenshot != before.screenshot  # the open folder lost a file
    assert files.run_code("mv ~/Documents/Archive ~/Documents/Archive/inner").stderr == \
        "mv: ~/Documents/Archive: cannot move a folder into itself"


@pytest.mark.parametrize("program,status,message", [
    ("rename ~/Documents/report-draft.txt", 2, "rename: takes 2 arguments, got 1; usage: rename PATH NEW_NAME"),
    ("rename ~/Documents/report-draft.txt a/b", 2, "a file name cannot contain '/'"),
    ("rename ~/Documents/report-draft.txt notes.txt", 1, "~/Documents/notes.txt: already exists"),
    ("cat ~/Documents/nothing-here.txt", 1, "cat: ~/Documents/nothing-here.txt: no such file or folder"),
    ("ls ~/Nowhere", 1, "no such file or folder"),
    ("rm -rf ~", 2, "rm: unknown command; known: ls, find, cat, write, mv, rename, settings, get, set, mail, help"),
    ("python -c 'import os'", 2, "python: unknown command"),
    ("cat 'unclosed", 2, "cannot read the line"),
])
def test_bad_arguments_are_refused_with_a_clear_message(files: SimEnvironment, program: str, status: int,
                                                         message: str) -> None:
    ran = files.run_code(program)
    assert ran.exit_status == status and message in ran.stderr and ran.stdout == ""


@pytest.mark.parametrize("path", ["/etc/passwd", "../secrets", "~/../../root", "~root/x", "Documents/../../x"])
def test_a_path_outside_the_file_tree_is_refused(files: SimEnvironment, path: str) -> None:
    for program in (f"cat {path}", f"write {path} x", f"mv ~/Documents/notes.txt {path}"):
        ran = files.run_code(program)
        assert ran.exit_status == 2
        assert "is outside the desktop's file tree: paths start at the home folder" in ran.stderr


def test_a_program_stops_at_its_first_failing_command(files: SimEnvironment) -> None:
    ran = files.run_code("find report\ncat ~/missing.txt\nrename ~/Documents/report-draft.txt report-final.txt")
    assert ran.exit_status == 1 and ran.stdout == "~/Documents/report-draft.txt"
    assert files.evaluate() == 0.0  # the rename after the failure never ran


def test_settings_get_and_set_with_typed_values() -> None:
    env = _env("sim/os/timezone-tokyo")
    listing = env.run_code("settings os").stdout
    assert "os.tz = Europe/London  [Settings: Time Zone]" in listing and "Asia/Tokyo" in listing
    ran = env.run_code("set os.auto_tz false\nset os.tz Asia/Tokyo\nget os.tz")
    assert ran.stdout.splitlines() == ["os.auto_tz = false (was true)", "os.tz = Asia/Tokyo (was Europe/London)",
                                       "os.tz = Asia/Tokyo"]
    assert env.evaluate() == 1.0
    assert "is true or false, got 'maybe'" in env.run_code("set os.dnd maybe").stderr
    assert "did you mean Asia/Tokyo" in env.run_code("set os.tz tokyo").stderr
    assert "unknown setting 'os.page'" in env.run_code("get os.page").stderr  # navigation is not a setting
    assert "takes 0 to 200, got 900" in env.run_code("set os.volume 900").stderr


def test_mail_folders_find_and_move() -> None:
    env = _env("sim/thunderbird/move-to-receipts")
    assert "Receipts  (0 messages)" in env.run_code("mail folders").stdout
    hit = env.run_code("mail find 'travel receipts'").stdout
    assert hit == "m-receipts  [Inbox]  Dana Whitfield  Conference travel receipts"
    assert env.run_code("mail move m-receipts receipts").stdout == "moved m-receipts from Inbox to Receipts"
    assert env.evaluate() == 1.0
    assert "no mail folder 'Spam'" in env.run_code("mail move m-receipts Spam").stderr
    assert "no such message id" in env.run_code("mail move m-nothing Inbox").stderr


def test_an_app_without_the_state_says_so() -> None:
    env = _env("sim/os/never-blank-screen")
    assert env.run_code("ls").stderr == "ls: this desktop keeps no files (the task's application has no file tree)"
    assert env.run_code("mail folders").stderr == "mail: this desktop has no mail client"


def test_the_stated_limits_cut_a_long_program_and_a_loud_one(files: SimEnvironment) -> None:
    many = files.run_code("ls\n" * (MAX_COMMANDS + 50))
    assert (many.exit_status, many.limit) == (1, "commands")
    assert f"stopped after {MAX_COMMANDS} commands" in many.stderr and "50 were not run" in many.stderr
    loud = files.run_code("help\n" * 40)  # about 50 kB of output
    assert loud.stdout_cut and loud.exit_status == 0
    assert len(loud.stdout) < MAX_OUTPUT_CHARS + 200 and loud.stdout.endswith("character limit]")
    huge = files.run_code("ls " + "x" * 9000)
    assert (huge.exit_status, huge.limit) == (2, "size") and "at most 8000 run" in huge.stderr


def test_browser_tasks_offer_no_shell_and_refuse_the_call() -> None:
    env = _env("sim/chrome/bing-default-search")
    assert env.code_surface is None
    result = env.step("call_code_agent('change the search engine')")
    assert "call_code_agent is not offered here" in result.info["invalid_action"]
