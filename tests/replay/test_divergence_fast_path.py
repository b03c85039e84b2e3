"""first_divergence compares events field by field before building their dicts: the answer is the one
the dicts alone give, for every event of a run changed in any one field, volatile or not."""

from __future__ import annotations

import dataclasses
import math

import pytest

import replay.diff as diff
from alpha_trace.events import VOLATILE_FIELDS, comparable
from replay import first_divergence
from tests.recorder.trace_factory import synthetic_run

EVENTS = synthetic_run(iterations=3, expansion=2).events


def _changed(value):
    """Another value of the same kind (a tuple, a list or a dict get one more element)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, (int, float)):
        return value + 1 if math.isfinite(value) else 0.0
    if isinstance(value, str):
        return value + "x"
    if isinstance(value, tuple):
        return value + (value[0],) if value else ("x",)
    if isinstance(value, list):
        return [*value, "x"]
    if isinstance(value, dict):
        return {**value, "x": 1}
    return "x"  # None


def _dicts_only(monkeypatch):
    monkeypatch.setattr(diff, "_same_fields", lambda a, b: False)


CASES = [(i, f.name) for i, e in enumerate(EVENTS) for f in dataclasses.fields(e)]


@pytest.mark.parametrize(("index", "name"), CASES)
def test_one_changed_field_gives_the_divergence_the_dicts_give(index, name, monkeypatch):
    changed = list(EVENTS)
    changed[index] = dataclasses.replace(EVENTS[index], **{name: _changed(getattr(EVENTS[index], name))})
    found = first_divergence(EVENTS, changed)
    _dicts_only(monkeypatch)
    assert found == first_divergence(EVENTS, changed)
    assert (found is None) == (comparable(EVENTS[index]) == comparable(changed[index]))
    if name in VOLATILE_FIELDS.get(type(EVENTS[index]).__name__, ()):
        assert found is None
    if found is not None:
        assert found.index == index


def test_equal_values_of_another_type_are_compared_as_dicts():
    """A list where the recording has a tuple is no divergence (the dicts hold lists on both sides)."""
    e = next(e for e in EVENTS if type(e).__name__ == "NodeSelected" and e.path)
    assert first_divergence([e], [dataclasses.replace(e, path=list(e.path))]) is None
