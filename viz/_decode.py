"""Reading every event of a trace for an export, decoded with alpha_trace's compiled decoder.

Most of an export's reading is JSON: a 1,000-node trace holds about 35 MB of prompts. orjson parses
them about three times faster than the standard library (measured on the P6 trace: 0.11 s against
0.31 s), so it is used where installed. What it refuses (NaN) the standard library decodes. What it
reads differently, an integer beyond 64 bits (which orjson turns into a float, silently), can only
stand in the free-form fields (a call's params, usage and image parts, a run's config, an action's
info, the totals): a float that large there has that message decoded again by the standard library.
Anything odd beyond that goes to the reader's own decoding, which gives the same events.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from typing import Any

from alpha_trace.events import Event, from_dict

__all__ = ["iter_events", "read_events", "json_decoder"]

try:
    import orjson

    _loads: Callable[[bytes], Any] = orjson.loads
    json_decoder = "orjson"
except ImportError:  # optional: the standard library gives the same values, slower
    _loads = json.loads
    json_decoder = "json"


# the fields of each kind that hold arbitrary JSON (the others are ints, floats and strings of the schema)
_FREE_FORM = {"RunStarted": ("task", "config", "options", "versions"), "ActionExecuted": ("info",),
              "RunFinished": ("totals",)}  # and a call's params, usage and prompt parts other than text
_BIG = float(1 << 63)  # orjson reads integers up to 2**64 - 1 exactly; beyond, it gives floats


def _rounded(value: Any) -> bool:
    """Whether a decoded dict or list holds a float as large as an integer orjson may have rounded."""
    for v in value.values() if type(value) is dict else value:
        t = type(v)
        if t is float:
            if not -_BIG < v < _BIG:
                return True
        elif (t is dict or t is list) and _rounded(v):
            return True
    return False


def _exact(data: dict[str, Any]) -> bool:
    """Whether orjson's reading of a message is certainly the standard library's."""
    kind = data.get("kind")
    if kind == "LLMCalled":  # most messages: their params and usage, and a prompt's parts other than text
        for name in ("params", "usage"):
            for v in (data.get(name) or {}).values():
                if type(v) is not int and type(v) is not str and _rounded([v]):
                    return False
        for m in data.get("messages") or ():
            content = m.get("content")
            if type(content) is list:
                for part in content:
                    if part.get("type") != "text" and _rounded(part):
                        return False
        return True
    for name in _FREE_FORM.get(kind, ()):  # type: ignore[arg-type]
        value = data.get(name)
        if (type(value) is dict or type(value) is list) and _rounded(value):
            return False
    return True


def iter_events(reader: Any) -> Iterator[Event]:
    """Every event of a recorder.TraceReader, in seq order, decoded as they are read (so an export logs
    while it decodes). A message this fast path cannot take is decoded by the reader's own way,
    which gives the same events or raises the reader's CorruptTraceError."""
    for i, raw in enumerate(reader.iter_raw()):
        try:
            try:
                data = _loads(raw.data)
                if _loads is not json.loads and not _exact(data):
                    data = json.loads(raw.data)
            except ValueError:  # orjson refuses what the standard library accepts (NaN)
                data = json.loads(raw.data)
            event = from_dict(data)
        except (ValueError, KeyError, TypeError, AttributeError):  # not the shape of an event
            yield from reader.events()[i:]
            return
        yield event


def read_events(reader: Any) -> tuple[Event, ...]:
    """``iter_events`` as a tuple."""
    return tuple(iter_events(reader))
