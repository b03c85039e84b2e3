"""Pausing the cyclic garbage collector around work that builds many long-lived, acyclic objects."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["collector_paused"]


@contextmanager
def collector_paused() -> Iterator[None]:
    """Pause the cyclic collector for the block, and restore its state after, whatever happens.

    Decoding a trace builds a few hundred thousand containers (every prompt's dicts and lists) that
    stay alive and form no cycles, so each collection the allocations trigger walks all of them for
    nothing: 15-25% of decoding a 6,300-event trace. Memory is still freed by reference counting.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
