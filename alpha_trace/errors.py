"""The one error root of alpha-trace and the errors the agent layer raises.

Exception tree::

    AlphaTraceError
    ├── UsageError (ValueError)            bad input from a user: exit code 2
    │   ├── ConfigError                    an invalid config key or value
    │   ├── UnknownTaskError (KeyError)    a task id no registry knows
    │   └── OutputPathError                an output file or folder that cannot be written there
    ├── ActionSyntaxError (ValueError)     an action string outside the action language
    ├── EnvironmentFailure (RuntimeError)  an environment could not do what was asked
    ├── LLMError (RuntimeError)            a model call failed beyond its retries
    ├── DerivedImageError (ValueError)     a derived image's recipe cannot be drawn by this version
    └── MissingDependencyError (ImportError) an optional extra is not installed

Other packages (recorder, replay, viz) derive their own errors from ``AlphaTraceError``;
the CLI catches the root, prints one line and exits with ``exit_code``.
"""

from __future__ import annotations

__all__ = [
    "AlphaTraceError",
    "UsageError",
    "ConfigError",
    "UnknownTaskError",
    "OutputPathError",
    "ActionSyntaxError",
    "EnvironmentFailure",
    "LLMError",
    "DerivedImageError",
    "MissingDependencyError",
    "failure_texts",
]


class AlphaTraceError(Exception):
    """Root of every error alpha-trace raises on purpose."""

    exit_code: int = 1
    hint: str = ""

    def __str__(self) -> str:  # one line, with the hint when there is one
        msg = Exception.__str__(self)  # never KeyError's quoting
        return f"{msg} ({self.hint})" if self.hint and self.hint not in msg else msg

    @property
    def summary(self) -> str:
        """What failed, without what was looked up to explain it. An error whose message also reports what
        it searched (a replay's miss names the nearest recordings) keeps only the failure here, the part a
        replay of the same run reproduces whichever trace its cache was read from. By default the message."""
        return str(self)


def failure_texts(exc: BaseException) -> tuple[str, str | None]:
    """What a run that ``exc`` ended records: its error (``Kind: summary``) and, when the full message says
    more than the summary, that message as the error's detail (None otherwise)."""
    kind = type(exc).__name__
    full = f"{kind}: {exc}"
    summary = f"{kind}: {exc.summary}" if isinstance(exc, AlphaTraceError) else full
    return summary, (full if full != summary else None)


class UsageError(AlphaTraceError, ValueError):
    """A bad option or value given by the user (exit code 2)."""

    exit_code = 2


class ConfigError(UsageError):
    """An invalid config key or value; the message names the valid ones."""

    def __init__(self, key: str, value: object, valid: str) -> None:
        self.key, self.value, self.valid = key, value, valid
        super().__init__(f"invalid value {value!r} for {key!r}: {valid}")


class UnknownTaskError(UsageError, KeyError):
    """A task id that no task registry knows."""

    def __init__(self, task_id: str) -> None:
        self.task_id = task_id
        UsageError.__init__(self, f"unknown task {task_id!r}; run `alpha-trace tasks` to list the known ones")


class OutputPathError(UsageError):
    """An output path that cannot be written: a folder where a file is wanted, a file where a folder is, a
    parent that is a file, a place the process cannot write, or the command's own input."""

    def __init__(self, path: str, reason: str, *, option: str = "") -> None:
        self.path, self.reason, self.option = path, reason, option
        super().__init__(f"{option} {path}: {reason}" if option else f"cannot write {path}: {reason}")


class ActionSyntaxError(AlphaTraceError, ValueError):
    """An action string that is not in DESIGN.md's action language."""

    def __init__(self, text: str, reason: str) -> None:
        self.text, self.reason = text, reason
        super().__init__(f"not an action: {text!r} ({reason})")


class EnvironmentFailure(AlphaTraceError, RuntimeError):
    """An environment could not reset, step, restore or evaluate."""


class LLMError(AlphaTraceError, RuntimeError):
    """A model call failed after its retries."""


class DerivedImageError(AlphaTraceError, ValueError):
    """A derived image's recipe (alpha_trace.derived) is malformed or was drawn by another marks version."""

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        if hint:
            self.hint = hint


class MissingDependencyError(AlphaTraceError, ImportError):
    """An optional dependency is not installed; the message gives the install line."""

    def __init__(self, feature: str, install: str) -> None:
        self.feature, self.install = feature, install
        super().__init__(f"{feature} needs an optional dependency: run `{install}`")
