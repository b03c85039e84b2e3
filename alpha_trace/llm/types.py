"""LLM request and response values and the LLMClient protocol: the one seam between the
search and any model (live, scripted, or replayed from a trace)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, runtime_checkable

__all__ = [
    "PURPOSES",
    "SOURCES",
    "LLMRequest",
    "LLMResponse",
    "LLMClient",
    "text_part",
    "image_part",
    "message",
    "request_text",
]

PURPOSES = ("plan", "ground", "narrate", "judge", "reflect", "code")
SOURCES = ("live", "cache", "skipped")


def text_part(text: str) -> dict[str, Any]:
    return {"type": "text", "text": text}


def image_part(digest: str, media_type: str = "image/png") -> dict[str, Any]:
    """An image referenced by the sha256 of its bytes; the bytes travel in LLMRequest.images.

    A derived image (a marked screenshot, a zoom crop) is referenced by its recipe instead
    (``alpha_trace.derived.derived_part``) and drawn only when its bytes are asked for.
    """
    return {"type": "image", "sha256": digest, "media_type": media_type}


def message(role: str, *parts: dict[str, Any] | str) -> dict[str, Any]:
    return {"role": role, "content": [text_part(p) if isinstance(p, str) else p for p in parts]}


@dataclass(frozen=True, slots=True, kw_only=True)
class LLMRequest:
    """One model call.

    ``purpose``, ``sample``, ``node``, ``chunk_step`` and ``attempt`` describe the call's place in the
    search and are never sent to an API; ``purpose`` and ``sample`` are part of the cache key (the
    others enter it through the derived seed in ``params``). ``images`` maps each image part's id
    (``alpha_trace.derived.image_id``) to its bytes; an ``ImageTable`` draws derived images only when
    asked. ``_key`` is ``call_key``'s memo, so the caller and the client hash a request once.
    """

    model: str
    messages: tuple[dict[str, Any], ...]
    params: Mapping[str, Any]  # temperature, max_tokens, seed (derived), ...
    purpose: str
    sample: int = 0
    node: str = ""
    chunk_step: int = 0
    attempt: int = 0
    images: Mapping[str, bytes] = field(default_factory=dict, compare=False, repr=False)
    _key: str | None = field(default=None, init=False, compare=False, repr=False)


@dataclass(frozen=True, slots=True, kw_only=True)
class LLMResponse:
    """A model's answer, or the error that replaced it."""

    text: str
    usage: Mapping[str, int] = field(default_factory=dict)  # prompt_tokens, completion_tokens
    latency_s: float = 0.0
    finish_reason: str = "stop"
    error: str | None = None
    source: str = "live"  # live, cache or skipped


@runtime_checkable
class LLMClient(Protocol):
    """Anything that answers LLMRequests: the live client, the scripted model, the replay client."""

    model: str

    def complete(self, request: LLMRequest) -> LLMResponse: ...


def request_text(request: LLMRequest) -> str:
    """All text parts of a request joined, in order (what a text-only reader sees)."""
    chunks = []
    for m in request.messages:
        for part in m["content"]:
            if part.get("type") == "text":
                chunks.append(part["text"])
    return "\n".join(chunks)
