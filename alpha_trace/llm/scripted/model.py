"""The scripted model: a deterministic, task-agnostic LLM stand-in for demos, tests and sample runs."""

from __future__ import annotations

import hashlib
import random
import time
from dataclasses import dataclass, field

from alpha_trace.llm.keys import call_key
from alpha_trace.llm.scripted import coder, critic, planner
from alpha_trace.llm.scripted.reading import user_text
from alpha_trace.llm.scripted.skill import NOISE_MODEL_VERSION, Skill
from alpha_trace.llm.types import LLMRequest, LLMResponse, request_text

__all__ = ["ScriptedModel"]


@dataclass
class ScriptedModel:
    """Answers every purpose in the real protocol from the prompt text alone.

    ``latency_s`` sleeps per call (for measuring parallelism); it never changes an answer.
    """

    model: str = f"scripted-v{NOISE_MODEL_VERSION}"  # in every call key: a new noise model, new keys
    skill: Skill = field(default_factory=Skill)
    latency_s: float = 0.0

    def complete(self, request: LLMRequest) -> LLMResponse:
        t0 = time.perf_counter()
        rng = random.Random(int.from_bytes(hashlib.sha256(call_key(request).encode()).digest()[:8], "big"))
        text = user_text(request)
        if request.purpose == "plan":
            answer = planner.plan(text, rng, self.skill)
        elif request.purpose == "ground":
            answer = planner.ground(text, rng, self.skill)
        elif request.purpose == "narrate":
            answer = critic.narrate(text, rng, self.skill)
        elif request.purpose == "judge":  # comparative or independent: the same reader and noise
            answer = critic.judge(text, rng, self.skill)
        elif request.purpose == "reflect":
            answer = critic.reflect(text, rng, self.skill)
        elif request.purpose == "code":
            answer = coder.code(text, rng, self.skill)
        else:
            return LLMResponse(text="", error=f"unknown purpose {request.purpose!r}", finish_reason="error")
        if self.latency_s:
            time.sleep(self.latency_s)
        prompt_tokens = len(request_text(request)) // 4 + 765 * sum(
            1 for m in request.messages for p in m["content"] if p.get("type") == "image")
        return LLMResponse(text=answer, usage={"prompt_tokens": prompt_tokens, "completion_tokens": len(answer) // 4},
                           latency_s=time.perf_counter() - t0, finish_reason="stop")
