"""canonical_json and recipe_digest: the standard encoder's bytes (sort_keys, no spaces, UTF-8), whoever writes them.

Every recorded trace names its derived images by ``recipe_digest``, so the digest of a recipe must never change.
"""

from __future__ import annotations

import hashlib
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from alpha_trace.canonical import canonical_json
from alpha_trace.derived import mark_recipe, recipe_digest, zoom_recipe


def reference(value: object) -> tuple[str, object]:
    try:
        return "bytes", json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
    except (TypeError, ValueError) as exc:  # UnicodeEncodeError is a ValueError
        return "error", type(exc)


def ours(value: object) -> tuple[str, object]:
    try:
        return "bytes", canonical_json(value)
    except (TypeError, ValueError) as exc:
        return "error", type(exc)


texts = (st.text(st.characters(codec="utf-8"), max_size=30)
         | st.sampled_from(["", '"\\', "\x00\x1f\x7f", "é😀\u2028"]))
scalars = (texts | st.booleans() | st.none() | st.integers() | st.integers(2**63 - 2, 2**64 + 1)
           | st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from([-0.0, 1e16, 1e-5, 1e-7, 0.7]))
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3) | st.tuples(inner, inner)
                      | st.dictionaries(texts, inner, max_size=3)
                      | st.dictionaries(st.integers(-2, 2), inner, max_size=2), max_leaves=10)


@settings(max_examples=400, deadline=None)
@given(values)
def test_canonical_json_is_the_standard_encoders_bytes_or_its_error(value):
    assert ours(value) == reference(value)


@pytest.mark.parametrize("value", [{"x": "\ud800"}, {"x": 2**64}, {1: 2, "a": 3}, {"x": float("nan")},
                                   [1e-05, -0.0, float("-inf")], {"x": object()}, {"b": 1, "a": [True, None]}])
def test_values_orjson_writes_otherwise_or_refuses(value):
    assert ours(value) == reference(value)


@settings(max_examples=200, deadline=None)
@given(source=st.text("0123456789abcdef", min_size=64, max_size=64), x=st.integers(-5000, 5000),
       y=st.integers(-5000, 5000), verb=st.sampled_from(["click", "double_click", "right_click", "drag"]))
def test_a_recipes_digest_is_the_sha256_of_its_standard_json(source, x, y, verb):
    for recipe in (zoom_recipe(source, (x, y)), mark_recipe(source, (f"{verb}({x}, {y})",)), {"op": "mark", "v": 1.5}):
        if recipe is None:
            continue
        _, blob = reference(recipe)
        assert recipe_digest(recipe) == hashlib.sha256(blob).hexdigest()


def test_a_known_recipe_keeps_its_digest():
    recipe = {"op": "zoom", "from": "ab" * 32, "at": [10, 20], "radius": 80, "scale": 3, "v": 1}
    blob = b'{"at":[10,20],"from":"' + b"ab" * 32 + b'","op":"zoom","radius":80,"scale":3,"v":1}'
    assert recipe_digest(recipe) == hashlib.sha256(blob).hexdigest()
