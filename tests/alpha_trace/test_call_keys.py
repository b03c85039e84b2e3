"""call_key: the sha256 of ``json.dumps(canonical_request(r), sort_keys=True, separators=(",", ":"),
ensure_ascii=False)``, byte for byte (every recorded trace is keyed by it): a faster encoder is held to it here."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from alpha_trace.llm.keys import call_key, canonical_request
from alpha_trace.llm.types import LLMRequest, image_part, message


def reference_key(request: LLMRequest) -> str:
    blob = json.dumps(canonical_request(request), sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def fresh(request: LLMRequest) -> LLMRequest:
    """The same request without its memoised key."""
    return dataclasses.replace(request)


def outcome(key: Callable[[LLMRequest], str], request: LLMRequest) -> tuple[str, object]:
    """The key, or the kind of error computing it raised (a request the standard encoder refuses)."""
    try:
        return "key", key(fresh(request))
    except (TypeError, ValueError) as exc:  # UnicodeEncodeError is a ValueError
        return "error", type(exc)


texts = st.text(st.characters(codec="utf-8"), max_size=60) | st.sampled_from(["", "\n\n", '"\\', "\x00\x1f\x7f", "é😀\u2028"])
numbers = (st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from([-0.0, 0.0, 1e16, 1e-5, 1e-7, 1.5, 0.7])
           | st.integers() | st.integers(2**63 - 2, 2**64 + 1))
scalars = texts | numbers | st.booleans() | st.none()
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3) | st.tuples(inner, inner)
                      | st.dictionaries(texts, inner, max_size=3) | st.dictionaries(st.integers(-2, 2), inner, max_size=2),
                      max_leaves=8)
parts = (texts.map(lambda t: {"type": "text", "text": t})
         | st.text("0123456789abcdef", min_size=64, max_size=64).map(image_part)
         | st.dictionaries(texts, values, max_size=3).map(lambda recipe: {"type": "image", "derived": recipe,
                                                                         "recipe": "r", "media_type": "image/png"})
         | st.dictionaries(texts, values, max_size=4))
messages = st.lists(st.tuples(st.sampled_from(["system", "user", "assistant"]), st.lists(parts, max_size=4)),
                    max_size=3).map(lambda ms: tuple(message(role, *ps) for role, ps in ms))
params = st.dictionaries(texts | st.sampled_from(["seed", "temperature", "timeout", "api_key"]), values, max_size=4)


@settings(max_examples=300, deadline=None)
@given(messages=messages, params=params, model=texts, purpose=texts, samples=st.lists(st.integers(0, 9), min_size=1,
                                                                                        max_size=4))
def test_keys_equal_the_canonical_json_hash_for_requests_sharing_their_messages(messages, params, model, purpose,
                                                                                  samples):
    requests = [LLMRequest(model=model, messages=messages, params={**params, "n": s}, purpose=purpose, sample=s)
                for s in samples]
    outcomes = [outcome(call_key, r) for r in requests]
    assert outcomes == [outcome(reference_key, r) for r in requests]
    if outcomes[0][0] == "key":
        assert len(set(outcomes)) == len(set(samples))  # sample and the params are in the key


@pytest.mark.parametrize("params", [{"x": "\ud800"}, {"x": 2**64}, {1: 2, 3: 4}, {1: 2, "a": 3}, {"x": float("nan")},
                                    {"x": [1e-05, -0.0, float("-inf")]}, {"x": object()}])
def test_values_orjson_writes_otherwise_or_refuses_give_the_standard_key_or_error(params):
    request = LLMRequest(model="m", messages=(message("user", "hi"),), params=params, purpose="plan")
    assert outcome(call_key, request) == outcome(reference_key, request)


@settings(max_examples=100, deadline=None)
@given(messages=messages.filter(lambda ms: any(m["content"] for m in ms)), text=texts)
def test_a_message_changed_in_place_changes_the_key_as_it_changes_the_json(messages, text):
    first = LLMRequest(model="m", messages=messages, params={}, purpose="plan")
    before = call_key(first)
    part = next(m["content"][0] for m in messages if m["content"])
    part["text"] = text if part.get("text") != text else text + "x"
    second = LLMRequest(model="m", messages=messages, params={}, purpose="plan")
    assert call_key(second) == reference_key(fresh(second)) != before


def test_the_key_of_a_request_is_the_one_the_previous_encoder_gave():
    """The key the encoder of commit 4b82686 gave this request."""
    request = LLMRequest(model="scripted", messages=(message("system", "Be brief."),
                                                     message("user", 'é\n"x"', image_part("ab" * 32))),
                         params={"temperature": 0.7, "seed": 12, "timeout": 30, "z": -0.0, "big": 1e16},
                         purpose="plan", sample=2)
    expected = "3a9a83d260a0cd244cba1c36c58cbee1cfa97b483b348bda8c019c125954437e"
    assert call_key(request) == expected
    assert call_key(fresh(request)) == expected
