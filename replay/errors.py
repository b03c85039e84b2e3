"""Errors of the replay package, one tree under ``AlphaTraceError``.

Exception tree::

    AlphaTraceError
    ├── ReplayError                               a replay could not do what was asked (exit 1)
    │   ├── CacheMiss (KeyError)                  a call no recording answers, in ``error`` mode
    │   ├── EnvironmentMiss (KeyError)            an action prefix no recording observed
    │   └── NotReplayableError (ValueError)       a trace without the facts a replay needs
    └── UsageError (ValueError)                   exit 2
        ├── ReplayOptionError                     options that do not go together
        ├── MissingOptionError                    an option a mode needs was not given
        └── NotResumableError                     a trace that records no search to continue (imported)

Every message is built from the structured attributes kept on the error.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from alpha_trace.errors import AlphaTraceError, UsageError

if TYPE_CHECKING:
    from replay.cache import Nearest

__all__ = ["ReplayError", "CacheMiss", "EnvironmentMiss", "NotReplayableError", "ReplayOptionError",
           "MissingOptionError", "NotResumableError"]


class ReplayError(AlphaTraceError):
    """A replay could not do what was asked."""

    exit_code = 1

    def __str__(self) -> str:  # never KeyError's quoting
        msg = Exception.__str__(self)
        return f"{msg} ({self.hint})" if self.hint and self.hint not in msg else msg


class CacheMiss(ReplayError, KeyError):
    """No recorded answer for a call (``--on-miss error``): the call, its key, the nearest recordings
    and the fields in which each differs."""

    hint = "replay with --on-miss skip, or --on-miss live --llm SPEC, to go past it"

    def __init__(self, *, purpose: str, node: str, sample: int, chunk_step: int, attempt: int, key: str,
                 nearest: Sequence["Nearest"] = (), recorded_skipped: bool = False, played_out: bool = False,
                 recorded_failed: bool = False) -> None:
        self.purpose, self.node, self.sample, self.chunk_step, self.attempt = purpose, node, sample, chunk_step, attempt
        self.key, self.nearest = key, tuple(nearest)
        self.recorded_skipped, self.played_out, self.recorded_failed = recorded_skipped, played_out, recorded_failed
        where = f"node {node} sample {sample}" + (f" chunk step {chunk_step}" if chunk_step else "") + (
            f" attempt {attempt}" if attempt else "")
        why = ""
        if recorded_failed:
            why = "; the recording has only a failed call for it, which is not an answer (alpha-trace resume asks it live)"
        elif recorded_skipped:
            why = "; the recording skipped this call, so it has no answer"
        elif played_out:
            why = "; every recording of this key was already played"
        if self.nearest:
            near = "; ".join(f"#{i} {n.describe(excerpts=i == 1)}" for i, n in enumerate(self.nearest, start=1))
            why += f"; nearest recorded (recorded != requested): {near}"
        elif not (recorded_skipped or played_out or recorded_failed):
            why += "; the cache holds no recorded calls"
        self._summary = f"cache miss: {purpose} call for {where}, key {key[:16]}"
        super().__init__(self._summary + why)

    @property
    def summary(self) -> str:
        """The call that missed; what the cache held near it, and why it has no answer, is the detail."""
        return self._summary


class EnvironmentMiss(ReplayError, KeyError):
    """No recorded observation after an action prefix, and no live environment to produce one."""

    def __init__(self, *, prefix: Sequence[str], digest: str, trace: str, known: int, hint: str = "") -> None:
        self.prefix, self.digest, self.trace, self.known = tuple(prefix), digest, trace, known
        self.hint = hint or "replay with --env live to run unseen actions, or --on-miss skip to abandon them"
        shown = " ; ".join(self.prefix[-3:]) or "(the reset state)"
        more = f"... {len(self.prefix) - 3} earlier actions ; " if len(self.prefix) > 3 else ""
        after = f"{len(self.prefix)} actions [{more}{shown}] (prefix {digest[:16]}"
        self._summary = f"environment miss: no observation after {after})"
        super().__init__(f"environment miss: {trace} has no observation after {after}; it records {known} prefixes)")

    @property
    def summary(self) -> str:
        """The action prefix that missed; which trace was looked in, and how much it holds, is the detail."""
        return self._summary


class NotReplayableError(ReplayError, ValueError):
    """A trace that lacks what a replay needs (its RunStarted, its calls)."""

    def __init__(self, path: str, missing: str) -> None:
        self.path, self.missing = path, missing
        super().__init__(f"cannot replay {path}: {missing}")


class ReplayOptionError(UsageError):
    """Options that do not go together."""

    def __init__(self, option: str, conflict: str) -> None:
        self.option, self.conflict = option, conflict
        super().__init__(f"{option} cannot be used {conflict}")


class MissingOptionError(UsageError):
    """A mode needs an option that was not given."""

    def __init__(self, mode: str, missing: str, example: str) -> None:
        self.mode, self.missing, self.example = mode, missing, example
        super().__init__(f"{mode} needs {missing} (for example {example})")


class NotResumableError(UsageError):
    """A trace that records no search alpha-trace can continue (an imported run)."""

    def __init__(self, path: str, why: str) -> None:
        self.path, self.why = path, why
        super().__init__(f"cannot resume {path}: {why}")
