"""Output paths: the one place that decides whether a file or a folder can be written at a path.

Every command that writes asks here before its work starts, so a search is never spent on a trace
that then cannot be written. Asking creates nothing: a missing parent folder is fine when a folder
above it can be written (the writers create the missing folders when they write).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from alpha_trace.errors import OutputPathError

__all__ = ["writable_file", "writable_folder", "FORMAT_SUFFIXES"]

# Suffixes that name a file format: an output whose suffix is one of these, but not the format the command
# writes (`-o results.csv` for a sweep's Parquet, `--save tree.png` for an .rrd), is refused, not written.
FORMAT_SUFFIXES = frozenset({".mcap", ".rrd", ".parquet", ".csv", ".tsv", ".json", ".jsonl", ".png", ".jpg",
                             ".jpeg", ".gif", ".webp", ".svg", ".html", ".pdf", ".zip", ".gz", ".xlsx"})


def writable_file(path: str | os.PathLike[str], *, option: str = "", suffix: str = "",
                  inputs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """``path`` as a file this process can create or overwrite.

    Args:
        path: the output file.
        option: the command-line option that named it (``-o``, ``--save``), for the message.
        suffix: the suffix of the format written (``.mcap``): a path whose suffix names another format
            (``FORMAT_SUFFIXES``) is refused; it is also the example the message gives.
        inputs: files the command reads, which the output must not overwrite.

    Raises:
        OutputPathError (exit code 2): a folder is there, a folder above it is a file, nothing can be
            written there, it is one of ``inputs``, or its suffix names another format than ``suffix``.
    """
    out = Path(path)
    if out.is_dir():
        raise OutputPathError(str(out), f"is a folder; give a file path, e.g. {out / ('output' + suffix)}",
                              option=option)
    for source in inputs:
        if _same_file(out, Path(source)):
            raise OutputPathError(str(out), "would overwrite the file this command reads; give another path",
                                  option=option)
    named = out.suffix.lower()
    if suffix and named != suffix.lower() and named in FORMAT_SUFFIXES:
        raise OutputPathError(str(out), f"names a {named} file, but this writes {suffix}; give a path ending in "
                                        f"{suffix}", option=option)
    if out.exists():
        try:
            open(out, "ab").close()  # opens for writing without changing a byte
        except OSError as exc:
            raise OutputPathError(str(out), f"cannot be written ({exc.strerror}); choose another path",
                                  option=option) from None
    else:
        _can_create_in(out.parent, out, option)
    return out


def writable_folder(path: str | os.PathLike[str], *, option: str = "") -> Path:
    """``path`` as a folder this process can write files in (it may not exist yet).

    Raises:
        OutputPathError (exit code 2): a file is there or in a folder above it, or nothing can be
            written there.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputPathError(str(out), "is a file; give a folder (it is created if missing)", option=option)
    _can_create_in(out, out, option)
    return out


def _can_create_in(folder: Path, out: Path, option: str) -> None:
    """Raise unless a file can be created in ``folder`` or, where it is missing, in the nearest folder above."""
    existing = folder
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise OutputPathError(str(out), f"{existing} is a file, not a folder; choose a path in a folder",
                              option=option)
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".alpha-trace-probe-")
    except OSError as exc:
        raise OutputPathError(str(out), f"cannot write in {existing} ({exc.strerror}); choose a folder you can "
                              f"write to", option=option) from None
    os.close(fd)
    os.unlink(probe)


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist
        return False
