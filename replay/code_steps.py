"""The code agent in replay: each recorded program's result by its action prefix, served as the
environment's ``run_code`` would give it (so an OSWorld trace replays its code agent without the VM)."""

from __future__ import annotations

from dataclasses import dataclass

from alpha_trace.code.programs import CodeRun
from alpha_trace.env import Observation
from alpha_trace.events import CodeExecuted

__all__ = ["RecordedCode", "recorded_code", "served"]


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordedCode:
    """What one program printed and how it ended, as the trace recorded it."""

    stdout: str
    stderr: str
    exit_status: int
    stdout_cut: bool
    stderr_cut: bool
    limit: str
    changed: bool | None = None


def recorded_code(event: CodeExecuted) -> RecordedCode | None:
    """The result of a step that ran a program (None for a step whose answer only said DONE)."""
    if not event.program or event.exit_status is None:
        return None
    return RecordedCode(stdout=event.stdout, stderr=event.stderr, exit_status=int(event.exit_status),
                        stdout_cut=event.stdout_cut, stderr_cut=event.stderr_cut, limit=event.limit, changed=event.changed)


def served(rec: RecordedCode, observation: Observation) -> CodeRun:
    return CodeRun(observation=observation, stdout=rec.stdout, stderr=rec.stderr, exit_status=rec.exit_status,
                   stdout_cut=rec.stdout_cut, stderr_cut=rec.stderr_cut, limit=rec.limit, changed=rec.changed)
