"""Derived images by recipe: keys without pixels, bytes drawn only when a live model is sent them."""

from __future__ import annotations

import base64
import io

import pytest
from PIL import Image

from alpha_trace.derived import (DerivedImage, ImageTable, derive, derived_part, image_id, mark_recipe, recipe_digest,
                                 resolve, stored_images, zoom_recipe)
from alpha_trace.env import sha256_hex
from alpha_trace.errors import DerivedImageError
from alpha_trace.events import LLMCalled
from alpha_trace.llm import keys
from alpha_trace.llm.openai_client import OpenAIClient, to_chat_messages
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest
from alpha_trace.marks import MARKS_VERSION, mark_actions, zoom_crop
from alpha_trace.recording import Recording
from alpha_trace.search.calls import Caller
from alpha_trace.search.messages import narrate_prompt
from alpha_trace.sink import ListSink
from tests.chat_server import ChatServer

ACTIONS = ("click(40, 30)", "write('hello')", "dragTo(90, 70)")


def _png(colour: tuple[int, int, int], size: tuple[int, int] = (320, 260)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, colour).save(buf, format="PNG")
    return buf.getvalue()


BEFORE, AFTER = _png((250, 250, 250)), _png((200, 220, 240))
BEFORE_SHA, AFTER_SHA = sha256_hex(BEFORE), sha256_hex(AFTER)


def _narration() -> tuple[tuple, ImageTable]:
    marked = DerivedImage(mark_recipe(BEFORE_SHA, ACTIONS), BEFORE)
    zoom = DerivedImage(zoom_recipe(AFTER_SHA, (90, 70)), AFTER)
    return narrate_prompt(ACTIONS, "before", "after", marked, (AFTER_SHA, AFTER), zoom)


def _parts(messages: tuple) -> list[dict]:
    return [p for m in messages for p in m["content"] if p.get("type") == "image"]


def test_recipes_name_source_operation_geometry_and_version():
    mark = mark_recipe(BEFORE_SHA, ACTIONS)
    assert mark == {"op": "mark", "from": BEFORE_SHA, "marks": [["click", 40, 30], ["dragTo", 90, 70]],
                    "v": MARKS_VERSION}
    assert mark_recipe(BEFORE_SHA, ("write('x')", "press('enter')")) is None  # nothing to draw: the source itself
    zoom = zoom_recipe(AFTER_SHA, (90, 70))
    assert zoom == {"op": "zoom", "from": AFTER_SHA, "at": [90, 70], "radius": 120, "scale": 2, "v": MARKS_VERSION}
    part = derived_part(zoom)
    assert part["recipe"] == recipe_digest(dict(reversed(list(zoom.items())))) == image_id(part)
    assert recipe_digest(zoom) != recipe_digest({**zoom, "at": [91, 70]}) != recipe_digest({**zoom, "v": 99})


def test_a_narration_prompt_names_derived_images_by_recipe_and_draws_nothing():
    messages, table = _narration()
    marked, after, zoom = _parts(messages)
    assert "sha256" not in marked and marked["derived"]["op"] == "mark" and marked["derived"]["from"] == BEFORE_SHA
    assert after == {"type": "image", "sha256": AFTER_SHA, "media_type": "image/png"}
    assert zoom["derived"]["op"] == "zoom" and zoom["derived"]["from"] == AFTER_SHA
    assert dict(stored_images(table)) == {BEFORE_SHA: BEFORE, AFTER_SHA: AFTER}  # what a trace stores
    assert table._drawn == {}
    # drawn on first access, exactly as the narrator's marks always were, then kept
    assert table[marked["recipe"]] == mark_actions(BEFORE, ACTIONS)
    assert table[zoom["recipe"]] == zoom_crop(AFTER, (90, 70))
    assert table[marked["recipe"]] is table[marked["recipe"]]


def test_the_caller_keys_a_request_once_without_drawing_and_stores_only_sources(monkeypatch):
    built = []
    original = keys.canonical_request
    monkeypatch.setattr(keys, "canonical_request", lambda r: built.append(r.purpose) or original(r))
    messages, table = _narration()
    sink = ListSink()
    caller = Caller(ScriptedModel(), run_seed=3)  # the scripted model seeds itself from the call key too
    with Recording(sink, task="t").slots(1) as [out]:
        caller.call(out, purpose="narrate", node="1", sample=0, chunk_step=0, messages=messages, images=table)
    assert built == ["narrate"]
    assert table._drawn == {}
    [called] = sink.of(LLMCalled)
    assert sink.images == {BEFORE_SHA: BEFORE, AFTER_SHA: AFTER}
    assert called.key == keys.call_key(LLMRequest(model=ScriptedModel().model, messages=messages,
                                                     params=called.params, purpose="narrate"))


def test_the_live_client_sends_the_drawn_pixels(monkeypatch):
    messages, table = _narration()
    request = LLMRequest(model="test-model", messages=messages, params={"seed": 1}, purpose="narrate", images=table)
    sent = [p for m in to_chat_messages(request) if isinstance(m["content"], list) for p in m["content"]
            if p["type"] == "image_url"]
    data = [base64.b64decode(p["image_url"]["url"].split(",", 1)[1]) for p in sent]
    assert data == [mark_actions(BEFORE, ACTIONS), AFTER, zoom_crop(AFTER, (90, 70))]
    # over a real HTTP server as well
    monkeypatch.setenv("ALPHA_TEST_API_KEY", "not-a-real-key-000000")
    with ChatServer() as server, OpenAIClient("test-model", base_url=server.base_url,
                                              api_key_env="ALPHA_TEST_API_KEY", timeout_s=5.0) as client:
        assert client.complete(request).error is None
        body = server.requests[0].body
    urls = [p["image_url"]["url"] for m in body["messages"] if isinstance(m["content"], list) for p in m["content"]
            if p["type"] == "image_url"]
    assert [base64.b64decode(u.split(",", 1)[1]) for u in urls] == data


def test_a_plain_image_mapping_with_the_source_also_resolves_a_recipe():
    part = derived_part(zoom_recipe(AFTER_SHA, (10, 10)))
    assert resolve(part, {AFTER_SHA: AFTER}) == zoom_crop(AFTER, (10, 10))
    assert resolve(part, {}) is None


def test_recipes_of_another_marks_version_or_shape_are_refused():
    source = {BEFORE_SHA: BEFORE}.__getitem__
    with pytest.raises(DerivedImageError, match="marks version 99"):
        derive({**mark_recipe(BEFORE_SHA, ACTIONS), "v": 99}, source)
    with pytest.raises(DerivedImageError, match="unknown derived-image operation 'blur'"):
        derive({"op": "blur", "from": BEFORE_SHA, "v": MARKS_VERSION}, source)
    with pytest.raises(DerivedImageError, match="malformed zoom recipe"):
        derive({"op": "zoom", "from": BEFORE_SHA, "v": MARKS_VERSION}, source)
