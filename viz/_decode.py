"""Fast event decoding for exports: alpha_trace.events.from_dict with each class's field converters
worked out once from its type hints, instead of walking the hints for every value.

It must return exactly what ``from_dict`` returns (tests/viz/test_decode.py holds this on real traces);
``read_events`` falls back to the reader's own decoding on anything unexpected.
"""

from __future__ import annotations

import dataclasses
import json
import types
import typing
from collections.abc import Callable
from typing import Any

from alpha_trace.events import EVENT_TYPES, Event

Converter = Callable[[Any], Any]


def _nullable(conv: Converter) -> Converter:
    return lambda v: None if v is None else conv(v)


def _converter(tp: Any) -> Converter | None:
    """A function mapping a JSON value to the field's Python value (None: the value as it is)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return _converter(args[0]) if len(args) == 1 else None
    if origin is tuple:
        inner = _converter(typing.get_args(tp)[0])
        if inner is None:
            return _nullable(tuple)
        item = _nullable(inner)
        return _nullable(lambda v: tuple(item(x) for x in v))
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return _nullable(_dataclass(tp))
    if tp is float:
        return _nullable(lambda v: float(v) if isinstance(v, int) else v)
    return None


def _dataclass(cls: type) -> Converter:
    hints = typing.get_type_hints(cls)
    plan = [(f.name, _converter(hints[f.name])) for f in dataclasses.fields(cls)]

    def build(value: dict[str, Any]) -> Any:
        return cls(**{name: (v if conv is None else conv(v)) for name, conv in plan
                      if (v := value.get(name, _MISSING)) is not _MISSING})
    return build


_MISSING = object()
_DECODERS: dict[str, Converter] = {}


def decode(data: dict[str, Any]) -> Event:
    """``from_dict`` with compiled converters; KeyError for an unknown kind."""
    kind = data["kind"]
    dec = _DECODERS.get(kind)
    if dec is None:
        dec = _DECODERS[kind] = _dataclass(EVENT_TYPES[kind])
    return dec(data)


def read_events(reader: Any) -> tuple[Event, ...]:
    """Every event of a recorder.TraceReader, in seq order, decoded fast (the reader's own way if that fails)."""
    try:
        return tuple(decode(json.loads(raw.data)) for raw in reader.iter_raw())
    except (ValueError, KeyError, TypeError):
        return reader.events()  # the reader raises the proper CorruptTraceError, or decodes what is odd here
