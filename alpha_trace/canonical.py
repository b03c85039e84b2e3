"""Canonical JSON: the bytes a call key and a derived image's recipe digest are the sha256 of.

The canonical form is ``json.dumps(sort_keys=True, separators=(",", ":"), ensure_ascii=False)`` in
UTF-8. orjson writes the same bytes about five times faster for the values these hold (strings of
any code point, integers within 64 bits, booleans, None, dicts with string keys, lists and tuples)
but not for every float (``1e-05`` as ``0.00001``, NaN as null): a value is encoded by orjson only
when its every value is of those types and every float is one orjson writes as ``float.__repr__``
does; anything else, or anything orjson refuses, takes the standard encoder.
"""

from __future__ import annotations

import json
import math
from typing import Any

import orjson

__all__ = ["canonical_json"]

# json.dumps(sort_keys=True, separators=(",", ":"), ensure_ascii=False), without building an encoder per call
_CANONICAL = json.JSONEncoder(sort_keys=True, separators=(",", ":"), ensure_ascii=False)

_EXACT = (str, int, bool, type(None))


def _float_alike(value: float) -> bool:
    return math.isfinite(value) and orjson.dumps(value) == float.__repr__(value).encode("ascii")


def _orjson_alike(value: Any) -> bool:
    """Whether orjson writes ``value`` byte for byte as the standard encoder does (when it writes it at all)."""
    t = type(value)
    if t is dict:
        value = value.values()
    elif t is not list and t is not tuple:
        return t in _EXACT or (t is float and _float_alike(value))
    for v in value:
        tv = type(v)
        if tv is str or tv is int or tv is bool or v is None:
            continue
        if not _orjson_alike(v):
            return False
    return True


def canonical_json(value: Any) -> bytes:
    """``value``'s canonical JSON in UTF-8."""
    if _orjson_alike(value):
        try:
            return orjson.dumps(value, option=orjson.OPT_SORT_KEYS)
        except TypeError:  # a key that is not a string, an integer beyond 64 bits, a lone surrogate
            pass
    return _CANONICAL.encode(value).encode("utf-8")
