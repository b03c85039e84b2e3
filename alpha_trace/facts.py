"""The fields of the facts every producer records: an LLM call, an observation, the run's totals.

``alpha_trace.recording`` (through which the built-in search and any agent of one's own record)
describes a call with ``called_fields``, counts it with ``CallTotals.add`` and describes what was
seen with ``observation_fields``, so a fact reads back the same whichever loop recorded it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from alpha_trace.env import Observation, sha256_hex
from alpha_trace.llm.keys import call_key
from alpha_trace.llm.types import LLMRequest, LLMResponse

__all__ = ["called_fields", "observation_fields", "CallTotals"]


def called_fields(request: LLMRequest, response: LLMResponse) -> dict[str, Any]:
    """The fields of the LLMCalled event (all but seq and iteration) of ``request`` answered by ``response``."""
    return {"key": call_key(request), "purpose": request.purpose, "source": response.source, "model": request.model,
            "node": request.node, "sample": request.sample, "chunk_step": request.chunk_step,
            "attempt": request.attempt, "messages": request.messages, "params": dict(request.params),
            "response": response.text, "usage": {k: int(v) for k, v in dict(response.usage).items()},
            "latency_s": float(response.latency_s), "finish_reason": response.finish_reason, "error": response.error}


def observation_fields(node: str, prefix: tuple[str, ...], digest: str, obs: Observation) -> dict[str, Any]:
    """The fields of the ObservationCaptured (all but seq and iteration) of ``obs`` at ``node``, its
    screenshot stored as ``digest``."""
    return {"node": node, "prefix": prefix, "screenshot": digest, "size": len(obs.screenshot), "width": obs.width,
            "height": obs.height, "a11y_digest": sha256_hex(obs.a11y_tree.encode("utf-8")), "a11y_text": obs.a11y_tree}


@dataclass(slots=True)
class CallTotals:
    """Calls, tokens, latency and answers by source, counted as calls are recorded (not thread-safe: lock outside)."""

    calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    by_source: dict[str, int] = field(default_factory=dict)

    def add(self, fields: dict[str, Any]) -> None:
        """Count one call, given its ``called_fields``."""
        usage = fields["usage"]
        self.calls += 1
        self.prompt_tokens += usage.get("prompt_tokens", 0)
        self.completion_tokens += usage.get("completion_tokens", 0)
        self.latency_s += fields["latency_s"]
        self.by_source[fields["source"]] = self.by_source.get(fields["source"], 0) + 1

    def run_totals(self, *, nodes: int, iterations: int, abandoned: int, wall_s: float) -> dict[str, Any]:
        """RunFinished's ``totals``: these counts and the run's."""
        return {"llm_calls": self.calls, "prompt_tokens": self.prompt_tokens,
                "completion_tokens": self.completion_tokens, "nodes": nodes, "iterations": iterations,
                "abandoned": abandoned, "by_source": dict(self.by_source), "wall_s": wall_s,
                "llm_latency_s": self.latency_s}
