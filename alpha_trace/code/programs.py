"""What running a program is, for every environment that can: its surface, its result, the limits, and
how a program that ran stands in an action prefix.

A code surface is the fixed way an environment runs programs (the simulator's small shell over its own
state, OSWorld's controller). A program that ran becomes one entry of the action prefix,
``run_program('<language>', '<program>')``: restoring a prefix runs it again (the simulator is exact; a
VM as exact as its programs), and a recorded environment serves what it gave by that prefix. The entry
is not an action of the language (``parse_action`` refuses it), so no planner can propose it.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, runtime_checkable

from alpha_trace.env import Observation

__all__ = ["CodeSurface", "CodeRun", "CodeEnvironment", "surface_of", "program_entry", "program_of", "cut",
           "MAX_OUTPUT_CHARS", "MAX_PROGRAM_CHARS", "MAX_CODE_ERRORS", "PROGRAM_ENTRY"]

MAX_OUTPUT_CHARS = 16_384  # each of stdout and stderr, per program; the rest is dropped and the cut recorded
MAX_PROGRAM_CHARS = 8_000  # a longer program is not run (exit status 2)
MAX_CODE_ERRORS = 3  # programs that fail (non-zero exit, or an answer without one) before a run gives up
PROGRAM_ENTRY = "run_program"


@dataclass(frozen=True, slots=True, kw_only=True)
class CodeSurface:
    """How an environment runs programs, as the planner and the code agent are told it.

    ``languages``: the code-block tags it runs (the first is the default); ``summary``: one line for the
    planner; ``manual``: what the code agent reads (commands, paths, limits).
    """

    name: str
    languages: tuple[str, ...]
    summary: str
    manual: str

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "languages": list(self.languages), "summary": self.summary, "manual": self.manual}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> "CodeSurface | None":
        """The surface a trace recorded (None for ``{}``, and for traces from before the code agent)."""
        if not data:
            return None
        return cls(name=str(data["name"]), languages=tuple(data.get("languages", ())),
                   summary=str(data.get("summary", "")), manual=str(data.get("manual", "")))


@dataclass(frozen=True, slots=True, kw_only=True)
class CodeRun:
    """What one program gave: its output, exit status, what cut it short, and the screen afterwards."""

    observation: Observation
    stdout: str = ""
    stderr: str = ""
    exit_status: int = 0
    stdout_cut: bool = False
    stderr_cut: bool = False
    limit: str = ""  # "" or the limit that stopped the program ("commands", "time", "size")
    changed: bool | None = None  # whether the program changed the environment's state (None: cannot tell)
    extras: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class CodeEnvironment(Protocol):
    """An environment with a code surface (after ``reset``; None: it has none for this task)."""

    @property
    def code_surface(self) -> CodeSurface | None: ...

    def run_code(self, program: str, language: str) -> CodeRun: ...


def surface_of(env: object) -> CodeSurface | None:
    """The environment's code surface, or None (environments without one need not know the attribute)."""
    surface = getattr(env, "code_surface", None)
    return surface if isinstance(surface, CodeSurface) and callable(getattr(env, "run_code", None)) else None


def program_entry(language: str, program: str) -> str:
    """The action-prefix entry of a program that ran."""
    return f"{PROGRAM_ENTRY}({language!r}, {program!r})"


def program_of(entry: str) -> tuple[str, str] | None:
    """(language, program) of a prefix entry made by ``program_entry``, else None (an ordinary action)."""
    if not entry.startswith(PROGRAM_ENTRY + "("):
        return None
    try:
        call = ast.parse(entry, mode="eval").body
    except SyntaxError:
        return None
    if not isinstance(call, ast.Call) or len(call.args) != 2 or call.keywords:
        return None
    values = [a.value if isinstance(a, ast.Constant) else None for a in call.args]
    if not all(isinstance(v, str) for v in values):
        return None
    return str(values[0]), str(values[1])


def cut(text: str, limit: int = MAX_OUTPUT_CHARS) -> tuple[str, bool]:
    """``text`` within ``limit`` characters, and whether anything was dropped (a note says how much)."""
    if len(text) <= limit:
        return text, False
    return text[:limit] + f"\n[... {len(text) - limit} more characters cut at the {limit}-character limit]", True
