"""What a replay does on a cache miss (``OnMiss``) and where observations come from (``EnvMode``)."""

from __future__ import annotations

from enum import Enum

from alpha_trace.errors import ConfigError

__all__ = ["OnMiss", "EnvMode"]

_OPTIONS = {"OnMiss": "--on-miss", "EnvMode": "--env"}


class _Mode(str, Enum):
    @classmethod
    def parse(cls, value: "str | _Mode", option: str = "") -> "_Mode":
        """The member named ``value``; a ConfigError (exit 2) naming the valid values otherwise."""
        if isinstance(value, cls):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            valid = ", ".join(m.value for m in cls)
            raise ConfigError(option or _OPTIONS[cls.__name__], value, f"valid values: {valid}") from None

    def __str__(self) -> str:
        return self.value


class OnMiss(_Mode):
    """What answers a call that no recording answers.

    * ``error``: stop with a CacheMiss naming the nearest recordings and how they differ.
    * ``live``: the live model answers; the call is recorded with source ``live``.
    * ``skip``: the call is unavailable; the expansion that needed it is abandoned and counted.
    """

    ERROR = "error"
    LIVE = "live"
    SKIP = "skip"


class EnvMode(_Mode):
    """Where a replay's observations come from.

    * ``recorded``: the trace's observations, served by action prefix (no live environment at all).
    * ``live``: the task's live deterministic environment, each observation checked against the
      recorded one for the same prefix.
    """

    RECORDED = "recorded"
    LIVE = "live"
