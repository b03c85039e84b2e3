"""The written-out event decoder (alpha_trace.events._dataclass_decoder) builds what ``__init__`` builds."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import pytest

from alpha_trace.events import (EVENT_TYPES, Candidate, Event, NodeExpanded, NodeSelected, SelectionStep,
                                _dataclass_decoder, _keyword_decoder, from_dict, to_dict)
from recorder import TraceReader

SAMPLES = sorted((Path(__file__).resolve().parents[2] / "sample_runs").glob("*.mcap"))


def _by_keywords(data: dict) -> Event:
    cls = EVENT_TYPES[data["kind"]]
    return _keyword_decoder(cls, typing.get_type_hints(cls))(data)


@pytest.mark.parametrize("trace", SAMPLES, ids=lambda p: p.stem)
def test_every_recorded_event_decodes_as_through_init(trace):
    events = TraceReader(trace).events()
    assert len(events) > 20
    for event in events:
        data = to_dict(event)
        fast, slow = from_dict(data), _by_keywords(data)
        assert fast == slow and type(fast) is type(slow)
        assert to_dict(fast) == data  # nested records (candidates, steps, updates) included


def test_missing_fields_take_their_defaults_and_unknown_keys_are_ignored():
    data = {"kind": "NodeExpanded", "seq": 4, "iteration": 1, "node": "1",
            "candidates": [{"slot": 0, "action": "click(1, 2)", "key": "click:1,2", "plan": "p", "child": "1.1",
                            "duplicate_of": None}],
            "a_field_from_a_newer_version": 1}
    event = from_dict(data)
    assert event == NodeExpanded(seq=4, iteration=1, node="1", abandoned=False, reason="",
                                 candidates=(Candidate(slot=0, action="click(1, 2)", key="click:1,2", plan="p", child="1.1",
                                                       duplicate_of=None),))
    assert isinstance(event.candidates, tuple) and isinstance(event.candidates[0], Candidate)


def test_a_missing_required_field_raises_key_error_and_the_event_stays_frozen():
    with pytest.raises(KeyError, match="leaf"):
        from_dict({"kind": "NodeSelected", "seq": 0, "iteration": 1, "path": ["1"], "steps": []})
    event = from_dict({"kind": "NodeSelected", "seq": 0, "iteration": 1, "path": ["1"], "steps": [], "leaf": "1"})
    assert event == NodeSelected(seq=0, iteration=1, path=("1",), steps=(), leaf="1")
    with pytest.raises(dataclasses.FrozenInstanceError):
        event.leaf = "2"  # type: ignore[misc]
    assert hash(event) == hash(NodeSelected(seq=0, iteration=1, path=("1",), steps=(), leaf="1"))


def test_integers_given_for_floats_become_floats_and_nulls_stay_null():
    step = {"node": "1", "winner": "1.1", "candidates": [
        {"node": "1.1", "q": 1, "n": 2, "q_max": 0, "uct": None, "selectable": True}]}
    event = from_dict({"kind": "NodeSelected", "seq": 0, "iteration": 1, "path": ["1"], "steps": [step], "leaf": "1"})
    stat = event.steps[0].candidates[0]
    assert type(stat.q) is float and type(stat.q_max) is float and stat.uct is None
    assert isinstance(event.steps[0], SelectionStep)


def test_a_class_with_post_init_goes_through_init():
    @dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
    class Checked:
        x: int
        y: float = 0.0

        def __post_init__(self) -> None:
            if self.x < 0:
                raise ValueError("x < 0")

    build = _dataclass_decoder(Checked)
    assert build({"x": 1}) == Checked(x=1, y=0.0)
    with pytest.raises(ValueError, match="x < 0"):
        build({"x": -1})
