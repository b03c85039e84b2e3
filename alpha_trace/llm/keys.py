"""Call keys and per-call seeds: what makes a request the same request.

The key of a call is the sha256 of its canonical request. ``KEY_FIELDS`` lists what goes in,
``KEY_EXCLUDES`` what is left out on purpose, so a miss can be explained field by field.

The canonical request is written by ``alpha_trace.canonical.canonical_json``: ``json.dumps(sort_keys=True,
separators=(",", ":"), ensure_ascii=False)`` in UTF-8, by orjson where it gives the same bytes.
"""

from __future__ import annotations

import hashlib
from typing import Any, Mapping

from alpha_trace.canonical import canonical_json
from alpha_trace.llm.types import LLMRequest

__all__ = ["KEY_FIELDS", "KEY_EXCLUDES", "canonical_request", "key_params", "call_key", "derive_seed"]

KEY_FIELDS = ("model", "messages", "params", "purpose", "sample")
# Left out of the key: how a call is transported, never what is asked.
KEY_EXCLUDES = ("timeout", "retries", "max_retries", "base_url", "api_key", "request_id", "headers", "images")


def key_params(params: Mapping[str, Any]) -> dict[str, Any]:
    """The sampling parameters that are part of the key, sorted by name."""
    return {k: v for k, v in sorted(params.items()) if k not in KEY_EXCLUDES}


def canonical_request(request: LLMRequest) -> dict[str, Any]:
    """The key's components as a JSON-ready dict (images by content hash, derived images by recipe)."""
    params = key_params(request.params)
    return {
        "model": request.model,
        "messages": [dict(m) for m in request.messages],
        "params": params,
        "purpose": request.purpose,
        "sample": request.sample,
    }


def call_key(request: LLMRequest) -> str:
    """sha256 of the canonical request.

    Computed once per request object and kept on it (the search's Caller, the replay client and
    the scripted model all ask); a request is frozen and ``dataclasses.replace`` makes a new one.
    """
    key = request._key
    if key is None:
        key = hashlib.sha256(canonical_json(canonical_request(request))).hexdigest()
        object.__setattr__(request, "_key", key)
    return key


def derive_seed(run_seed: int, node: str, purpose: str, sample: int, chunk_step: int, attempt: int = 0) -> int:
    """A call's sampling seed from its content, never from a counter.

    ``attempt`` (a judge retry) is appended only when non-zero, so first attempts keep the
    five-part form of DESIGN.md.
    """
    parts = [str(run_seed), node, purpose, str(sample), str(chunk_step)]
    if attempt:
        parts.append(f"attempt{attempt}")
    digest = hashlib.sha256("\x1f".join(parts).encode("utf-8")).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF
