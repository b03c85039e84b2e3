"""What can be recorded inside one parallel branch (an observation, a call, an executed action), and the
slot that buffers a branch's events until the run merges them in slot order; the recording's errors."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from alpha_trace.actions import try_parse_action
from alpha_trace.derived import stored_images
from alpha_trace.env import Observation, sha256_hex
from alpha_trace.errors import AlphaTraceError, UsageError
from alpha_trace.events import ActionExecuted, Event, LLMCalled, ObservationCaptured
from alpha_trace.facts import called_fields, observation_fields
from alpha_trace.llm.types import LLMRequest, LLMResponse

__all__ = ["Writes", "Slot", "UnknownNodeError", "RecordingFinishedError"]

_SHOWN_IDS = 12


class UnknownNodeError(UsageError, KeyError):
    """A node id the recording has not made (yet)."""

    def __init__(self, node: str, known: list[str]) -> None:
        self.node, self.known = node, tuple(known)
        shown = ", ".join(known[:_SHOWN_IDS]) + (f" and {len(known) - _SHOWN_IDS} more" if len(known) > _SHOWN_IDS else "")
        super().__init__(f"unknown node {node!r}: the recording has made {shown} so far "
                         f"(a node id is what observe() or act() returned)")


class RecordingFinishedError(AlphaTraceError, RuntimeError):
    """A call after ``finish``."""

    def __init__(self, what: str) -> None:
        super().__init__(f"{what} after finish(): the run is recorded whole already")


class Writes:
    """The facts that can happen inside one branch of a parallel step, one event each, every field given.

    Subclasses say where an event goes (``emit``), where image bytes go (``image``) and where a call
    is counted (``_count``): the run itself, or a ``Slot`` of it.
    """

    def emit(self, kind: type[Event], **fields: Any) -> Any:
        """Record one event of any kind (all its fields but seq and iteration): the way in for a new kind."""
        raise NotImplementedError

    def image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        """Store image bytes under their sha256 (once per run, before the first event naming them)."""
        raise NotImplementedError

    def _count(self, called: dict[str, Any]) -> None:
        raise NotImplementedError

    def observed(self, node: str, prefix: tuple[str, ...], obs: Observation, *, digest: str = "",
                 media_type: str = "image/png") -> str:
        """``ObservationCaptured``: what the agent saw at ``node``, reached by the actions ``prefix`` from the
        reset; the screenshot is stored once. ``digest``: its sha256 if known. Returns the digest."""
        digest = digest or sha256_hex(obs.screenshot)
        self.image(digest, obs.screenshot, media_type)
        self.emit(ObservationCaptured, **observation_fields(node, prefix, digest, obs))
        return digest

    def called(self, request: LLMRequest, response: LLMResponse) -> dict[str, Any]:
        """``LLMCalled``: one model call and its answer, failures included; counted in the run's totals and
        its prompt's images stored (a derived image as its recipe only). Returns the event's fields."""
        for digest, data in stored_images(request.images).items():
            self.image(digest, data)
        fields = called_fields(request, response)
        self._count(fields)
        self.emit(LLMCalled, **fields)
        return fields

    def executed(self, node: str, step: int, action: str, *, obs_before: str, obs_after: str,
                 valid: bool | None = None, reward: float = 0.0, done: bool = False,
                 info: Mapping[str, Any] | None = None, duration_s: float = 0.0) -> None:
        """``ActionExecuted``: step ``step`` of the actions that made ``node`` (a chunk has several), between
        the screenshots ``obs_before`` and ``obs_after`` (digests). ``valid``: whether the action parses
        (worked out when not given)."""
        if valid is None:
            valid = try_parse_action(action) is not None
        self.emit(ActionExecuted, node=node, step=step, action=action, valid=valid, obs_before=obs_before,
                  obs_after=obs_after, reward=reward, done=done, info=dict(info or {}), duration_s=duration_s)


class Slot(Writes):
    """One branch of a parallel step (``with rec.slots(n) as slots:``): its events and images are kept
    here, from whichever thread, and merged into the run in slot order when the block ends, so the
    order in which threads finish never shows in the trace. Its calls count in the run's totals at once."""

    def __init__(self, run: Writes) -> None:
        self._run = run
        self.items: list[tuple[Any, Any, Any]] = []  # (event kind, fields, None) or (None, digest, (data, media type))

    def emit(self, kind: type[Event], **fields: Any) -> None:
        self.items.append((kind, fields, None))

    def image(self, digest: str, data: bytes, media_type: str = "image/png") -> None:
        self.items.append((None, digest, (data, media_type)))

    def _count(self, called: dict[str, Any]) -> None:
        self._run._count(called)
