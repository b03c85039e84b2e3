"""Errors and warnings of the recorder, one tree under ``AlphaTraceError``.

Exception tree::

    AlphaTraceError
    └── TraceError                                a trace cannot be written or read as asked
        ├── TraceNotFoundError (FileNotFoundError) no file at that path
        ├── NotATraceError (ValueError)            an MCAP file, but not an alpha-trace trace
        │   └── NotMcapError                       not an MCAP file at all
        ├── UnsupportedSchemaError (ValueError)    a schema version this reader does not know
        ├── TruncatedTraceError                    the file ends early (strict reading)
        ├── CorruptTraceError (ValueError)         bytes that fail a check
        │   ├── CorruptChunkError                  a chunk fails its CRC or does not decompress
        │   └── CorruptImageError                  an image fails its CRC or its content hash
        ├── UnknownScreenshotError (KeyError)      no image is stored under that hash
        ├── ImageDigestError (ValueError)          put_image bytes whose sha256 is not the digest
        └── RecorderClosedError (ValueError)       an event or image after close()

    TraceWarning (UserWarning)
    └── TruncatedTraceWarning                      a damaged file was read up to the damage

Every error has a one-line message with a hint and exit code 1. No exception of the mcap or
zstandard libraries (struct.error, ZstdError, CRCValidationError, EndOfFile) leaves the package.
"""

from __future__ import annotations

import shlex
from pathlib import Path

from alpha_trace.errors import AlphaTraceError

__all__ = [
    "TraceError",
    "TraceNotFoundError",
    "NotATraceError",
    "NotMcapError",
    "NoReadableTracesError",
    "UnsupportedSchemaError",
    "TruncatedTraceError",
    "CorruptTraceError",
    "CorruptChunkError",
    "CorruptImageError",
    "UnknownScreenshotError",
    "ImageDigestError",
    "RecorderClosedError",
    "TraceWarning",
    "TruncatedTraceWarning",
]

def recover_command(path: str) -> str:
    """The command line that rewrites the damaged trace at ``path`` (beside it, as X.fixed.mcap)."""
    fixed = shlex.quote(str(Path(path).with_suffix(".fixed.mcap")))
    return f"alpha-trace recover {shlex.quote(str(path))} -o {fixed}"


def _recover_hint(path: str) -> str:
    return f"run `{recover_command(path)}` to rewrite what survived as a whole file"


class TraceError(AlphaTraceError):
    """A trace file cannot be written or read as asked."""

    exit_code = 1

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        if hint:
            self.hint = hint

    def __str__(self) -> str:
        # Exception.__str__, not super(): a KeyError base would quote the message.
        msg = Exception.__str__(self)
        return f"{msg} ({self.hint})" if self.hint and self.hint not in msg else msg


class TraceNotFoundError(TraceError, FileNotFoundError):
    """No file at the given path."""

    def __init__(self, path: str) -> None:
        self.path = path
        super().__init__(f"no trace at {path}", hint="check the path; traces end in .mcap")


class NotATraceError(TraceError, ValueError):
    """A valid MCAP file written by something other than alpha-trace."""

    def __init__(self, path: str, profile: str) -> None:
        self.path, self.profile = path, profile
        super().__init__(f"{path} is an MCAP file but not an alpha-trace trace (profile {profile!r})",
                         hint="open it with the mcap CLI or Foxglove instead")


class NotMcapError(NotATraceError):
    """The file does not start with the MCAP magic."""

    def __init__(self, path: str, reason: str = "it does not start with the MCAP magic") -> None:
        self.path, self.profile, self.reason = path, "", reason
        TraceError.__init__(self, f"{path} is not an MCAP file: {reason}",
                            hint="alpha-trace traces are the .mcap files written by `alpha-trace run`")


class NoReadableTracesError(TraceError):
    """None of the files given to read as traces is one (each was left out as unreadable)."""

    def __init__(self, files: int, first: str) -> None:
        self.files = files
        super().__init__(f"the file given is not a readable trace: {first}" if files == 1 else
                         f"none of the {files} files is a readable trace; the first: {first}")


class UnsupportedSchemaError(TraceError, ValueError):
    """The trace's schema version is not one this reader understands."""

    def __init__(self, path: str, found: str, supported: tuple[str, ...]) -> None:
        self.path, self.found, self.supported = path, found, tuple(supported)
        older = found.isdigit() and all(v.isdigit() and int(found) < int(v) for v in self.supported)
        hint = ("it was written by an older alpha-trace: re-record it with this one (or read it with the "
                "release that wrote it)" if older else "install the alpha-trace release that wrote it")
        super().__init__(f"{path} has trace schema version {found!r}; this alpha-trace reads "
                         f"version{'s' if len(self.supported) > 1 else ''} {', '.join(self.supported)}", hint=hint)


class TruncatedTraceError(TraceError):
    """The file ends before its summary: recoverable with `alpha-trace recover`."""

    def __init__(self, path: str, detail: str, *, events: int = 0, lost_bytes: int = 0,
                 hint: str | None = None) -> None:
        self.path, self.detail, self.events, self.lost_bytes = path, detail, events, lost_bytes
        super().__init__(f"trace {path} is truncated: {detail}", hint=_recover_hint(path) if hint is None else hint)


class CorruptTraceError(TraceError, ValueError):
    """Bytes in the file fail a check (CRC, content hash, record framing)."""

    def __init__(self, path: str, offset: int, detail: str, *, hint: str | None = None) -> None:
        self.path, self.offset, self.detail = path, offset, detail
        super().__init__(f"trace {path} is damaged at byte {offset}: {detail}",
                         hint=_recover_hint(path) if hint is None else hint)


class CorruptChunkError(CorruptTraceError):
    """A chunk of events fails its CRC or cannot be decompressed or decoded."""


class CorruptImageError(CorruptTraceError):
    """A stored image fails its CRC or no longer hashes to its name."""


class UnknownScreenshotError(TraceError, KeyError):
    """No image with that sha256 is stored in the trace."""

    def __init__(self, path: str, digest: str) -> None:
        self.path, self.digest = path, digest
        super().__init__(f"no screenshot {digest} in {path}",
                         hint="screenshots are named by the sha256 hex of their PNG bytes")


class ImageDigestError(TraceError, ValueError):
    """put_image was given bytes whose sha256 is not the digest they were filed under."""

    def __init__(self, digest: str, actual: str) -> None:
        self.digest, self.actual = digest, actual
        super().__init__(f"image filed as {digest} hashes to {actual}",
                         hint="pass sha256(data).hexdigest() as the digest")


class RecorderClosedError(TraceError, ValueError):
    """An event or image arrived after the recorder was closed."""

    def __init__(self, path: str) -> None:
        self.path = path
        super().__init__(f"recorder for {path} is closed", hint="emit every event before close()")


class TraceWarning(UserWarning):
    """Something in a trace was not as written, and reading went on."""


class TruncatedTraceWarning(TraceWarning):
    """A damaged or truncated trace was read up to the damage; what was lost is in the message."""
