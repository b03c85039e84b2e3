"""Parsing judge answers: a JSON array of scores in [-1, 1]."""

from __future__ import annotations

import json
import re

__all__ = ["parse_scores"]

_ARRAY = re.compile(r"\[[^\[\]]*\]")


def parse_scores(text: str, count: int) -> list[float] | None:
    """The scores in the answer, clamped to [-1, 1]; None when unparseable or of the wrong length."""
    for match in _ARRAY.finditer(text or ""):
        try:
            values = json.loads(match.group(0))
        except ValueError:
            continue
        if not isinstance(values, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in values
        ):
            continue
        if len(values) != count:
            return None
        out = []
        for v in values:
            f = float(v)
            if f != f:  # NaN
                return None
            out.append(max(-1.0, min(1.0, f)))
        return out
    return None
