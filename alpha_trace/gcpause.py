"""An opt-in pause of the cyclic garbage collector, for a caller that decodes a large trace and keeps it.

The library never calls it: the collector is process-wide, and a notebook or a test runner that
calls ``TraceReader.events()`` or ``replay_trace`` must not find it switched. A program that owns
its process (a script, the caller of a batch job) can wrap its own work in it, as the CLI's
``check``, ``replay`` (from the trace alone) and ``view`` do.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["collector_paused"]

_lock = threading.Lock()
_holders = 0  # blocks inside collector_paused, over every thread
_was_enabled = True  # the collector's state when the first of them entered


@contextmanager
def collector_paused() -> Iterator[None]:
    """Pause the cyclic collector for the block; the state from before is restored when the last block
    still inside one (in any thread) leaves, whatever happens. Memory is still freed by reference counting.
    """
    global _holders, _was_enabled
    with _lock:
        if _holders == 0:
            _was_enabled = gc.isenabled()
            gc.disable()
        _holders += 1
    try:
        yield
    finally:
        with _lock:
            _holders -= 1
            if _holders == 0 and _was_enabled:
                gc.enable()
