"""The errors the viz package raises, under alpha-trace's one root.

Exception tree::

    AlphaTraceError
    └── VizError                        the recording or the viewer could not be made
        ├── OutputError (OSError)       an .rrd cannot be written where asked
        └── ViewerError (RuntimeError)  the viewer could not be spawned or served
"""

from __future__ import annotations

from alpha_trace.errors import AlphaTraceError

__all__ = ["VizError", "OutputError", "ViewerError"]


class VizError(AlphaTraceError):
    """Root of the viz package's errors."""


class OutputError(VizError, OSError):
    """An .rrd file cannot be written at the given path."""

    def __init__(self, path: str, reason: str) -> None:
        self.path, self.reason = path, reason
        super().__init__(f"cannot write {path}: {reason}")


class ViewerError(VizError, RuntimeError):
    """The Rerun viewer could not be started."""
