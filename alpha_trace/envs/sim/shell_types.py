"""The sim shell's two ways a command fails: wrong arguments (exit 2) and a refused operation (exit 1)."""

from __future__ import annotations

__all__ = ["ShellError", "Usage", "arity"]


class ShellError(Exception):
    """The command was understood but cannot be done (no such file, a name already taken, ...)."""


class Usage(ShellError):
    """The command's arguments are wrong (count or form)."""


def arity(args: list[str], low: int, high: int | None = None) -> None:
    high = low if high is None else high
    if not low <= len(args) <= high:
        want = str(low) if low == high else f"{low} to {high}"
        raise Usage(f"takes {want} argument{'s' * (want != '1')}, got {len(args)}")
