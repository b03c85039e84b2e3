"""Reading every event of a trace for an export, decoded with alpha_trace's compiled decoder."""

from __future__ import annotations

import json
from typing import Any

from alpha_trace.events import Event, from_dict


def read_events(reader: Any) -> tuple[Event, ...]:
    """Every event of a recorder.TraceReader, in seq order (the reader's own way if anything is odd)."""
    try:
        return tuple(from_dict(json.loads(raw.data)) for raw in reader.iter_raw())
    except (ValueError, KeyError, TypeError):
        return reader.events()  # the reader raises the proper CorruptTraceError, or decodes what is odd here
