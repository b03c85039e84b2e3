"""The simulator's code surface: a tiny shell with a fixed command set over the desktop's own state.

It never runs Python: each line is split like a shell line and must name one of the commands below;
anything else is refused with a message that says what is known. A program stops at the first command
that fails (exit status 1; 2 for a line that is no command at all). Its changes are ordinary model
values, so the next screenshot and the task's evaluator see them. Paths start at the home folder
(``~/Documents/notes.txt``, or ``Documents/notes.txt``); anything that leaves it is refused.
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass, field
from typing import Callable

from alpha_trace.code.programs import MAX_OUTPUT_CHARS, MAX_PROGRAM_CHARS, CodeSurface, cut
from alpha_trace.envs.sim import shell_apps
from alpha_trace.envs.sim.shell_files import FILE_COMMANDS
from alpha_trace.envs.sim.shell_types import ShellError, Usage
from alpha_trace.envs.sim.state import SimState

__all__ = ["SHELL", "MAX_COMMANDS", "ShellResult", "run_program", "surface_for"]

MAX_COMMANDS = 100  # commands per program; the rest is not run and the cut is recorded
LANGUAGE = "sim-shell"

_COMMANDS: dict[str, tuple[Callable[[SimState, list[str]], str], str]] = {
    **FILE_COMMANDS, **shell_apps.COMMANDS}


def _manual() -> str:
    lines = [f"  {usage}" for _fn, usage in _COMMANDS.values()]
    return ("A program is one command per line (quote arguments that hold spaces: rename "
            "'~/Documents/old name.txt' 'new name.txt'); lines starting with # are comments. Commands:\n"
            + "\n".join(lines) + "\n  help                         this list\n"
            f"Paths start at the home folder ~ (~/Documents, ~/Downloads, ~/Trash). A program stops at the first "
            f"failing command; at most {MAX_COMMANDS} commands and {MAX_PROGRAM_CHARS} characters run, and each "
            f"output keeps its first {MAX_OUTPUT_CHARS} characters.")


SHELL = CodeSurface(name="sim-shell", languages=(LANGUAGE, "sh", "shell", "bash"),
                    summary="a small shell over this desktop's files, app settings and mail folders",
                    manual=_manual())


def surface_for(app: str) -> CodeSurface | None:
    """The shell for a task opened in ``app``; browser tasks get none (the paper's code agent is not
    offered for Chrome tasks)."""
    return None if app == "browser" else SHELL


@dataclass(slots=True)
class ShellResult:
    stdout: str = ""
    stderr: str = ""
    exit_status: int = 0
    limit: str = ""
    out: list[str] = field(default_factory=list)


def run_program(state: SimState, program: str) -> ShellResult:
    """Run a program against ``state`` (changed in place); never raises for bad input."""
    result = ShellResult()
    if len(program) > MAX_PROGRAM_CHARS:
        result.stderr = f"the program has {len(program)} characters; at most {MAX_PROGRAM_CHARS} run"
        result.exit_status, result.limit = 2, "size"
        return result
    lines = [ln.strip() for ln in program.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    errors: list[str] = []
    for index, line in enumerate(lines):
        if index == MAX_COMMANDS:
            errors.append(f"stopped after {MAX_COMMANDS} commands (the shell's limit); "
                          f"{len(lines) - MAX_COMMANDS} were not run")
            result.exit_status, result.limit = 1, "commands"
            break
        status, text = _one(state, line)
        if status == 0:
            if text:
                result.out.append(text)
            continue
        errors.append(text)
        result.exit_status = status
        break
    result.stdout, result.stderr = "\n".join(result.out), "\n".join(errors)
    return result


def _one(state: SimState, line: str) -> tuple[int, str]:
    try:
        words = shlex.split(line)
    except ValueError as err:
        return 2, f"cannot read the line {line!r}: {err}"
    name, args = words[0], words[1:]
    if name == "help":
        return 0, SHELL.manual
    entry = _COMMANDS.get(name)
    if entry is None:
        return 2, f"{name}: unknown command; known: {', '.join(list(_COMMANDS) + ['help'])}"
    fn, usage = entry
    try:
        return 0, fn(state, args)
    except Usage as err:
        return 2, f"{name}: {err}; usage: {usage.split('  ')[0]}"
    except ShellError as err:
        return 1, f"{name}: {err}"


def output(text: str) -> tuple[str, bool]:
    """A stream as the surface returns it: cut at the stated limit."""
    return cut(text, MAX_OUTPUT_CHARS)
