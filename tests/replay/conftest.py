"""Fixtures for the replay tests: small sim traces recorded with the scripted model, and trace surgery."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import pytest

from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.events import Event
from alpha_trace.llm.keys import call_key
from alpha_trace.llm.scripted import ScriptedModel
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.runner import run_search
from recorder import McapRecorder, Redactor, TraceReader

TASK = "sim/chrome/bing-default-search"


class BushyModel:
    """A test model whose trees branch whatever the scripted model's skill: clicks anywhere, never done(),
    judge scores drawn from the call key and falling with depth (so each dive stops after a few steps).

    The replay tests that need a tree to change under an ablation use it, so a retuned scripted model
    cannot make them vacuous."""

    model = "bushy-test"

    def complete(self, request: LLMRequest) -> LLMResponse:
        noise = [b / 255.0 - 0.5 for b in hashlib.sha256(call_key(request).encode()).digest()]
        if request.purpose == "plan":
            return LLMResponse(text=f"(Next step) Click somewhere new, try {request.sample}.")
        if request.purpose == "ground":
            return LLMResponse(text=f"```python\nclick({60 + int((noise[0] + 0.5) * 1100)}, "
                                    f"{60 + int((noise[1] + 0.5) * 650)})\n```")
        if request.purpose == "judge":
            count = sum(p.get("type") == "image" for m in request.messages for p in m["content"]) - 1
            depth = request.node.count(".")
            scores = [round(max(-1.0, min(0.85, 0.55 - 0.45 * depth + noise[i])), 3) for i in range(count)]
            return LLMResponse(text=json.dumps(scores))
        if request.purpose == "narrate":
            return LLMResponse(text="(answer)\n- the screen changed")
        return LLMResponse(text="CASE: on_track\nkeep exploring")


def record(path: Path, task: str = TASK, *, workers: int = 1, client: object = None, **config: object) -> Path:
    """Run the search live on the simulator (the scripted model unless ``client``) and record it."""
    settings = {"iterations": 3, "expansion": 3, "max_depth": 5, **config}  # small: the tests replay it often
    with McapRecorder(path, redact=Redactor()) as recorder:
        run_search(task, SearchConfig(**settings), client or ScriptedModel(), recorder,
                   options=RunOptions(workers=workers))
    return path


def rewrite(source: Path, target: Path, change: Callable[[Event], Event | None]) -> Path:
    """A copy of a trace whose events pass through ``change`` (None drops one); images copied as they are."""
    reader = TraceReader(source)
    with McapRecorder(target, redact=Redactor()) as recorder:
        for digest in reader.screenshots:
            recorder.put_image(digest, reader.screenshot(digest))
        for event in reader.events():
            changed = change(event)
            if changed is not None:
                recorder.emit(changed)
    return target


@pytest.fixture(scope="session")
def sim_trace(tmp_path_factory) -> Path:
    """A fresh 3-iteration, K=3 trace of a sim task (depth at most 5)."""
    return record(tmp_path_factory.mktemp("replay") / "bing.mcap")


@pytest.fixture(scope="session")
def wide_trace(tmp_path_factory) -> Path:
    """A branching tree (BushyModel), for ablations that move the selection."""
    return record(tmp_path_factory.mktemp("replay") / "wide.mcap", client=BushyModel(), iterations=5, expansion=3)


@pytest.fixture
def trace_copy(sim_trace, tmp_path) -> Path:
    """A private copy of ``sim_trace`` (a test may write beside it)."""
    target = tmp_path / "copy.mcap"
    target.write_bytes(sim_trace.read_bytes())
    return target
