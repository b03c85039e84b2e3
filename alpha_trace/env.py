"""The environment protocol: what the search needs from a desktop, shaped to fit OSWorld,
MiniWoB++ and the built-in simulator alike."""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Protocol, runtime_checkable

__all__ = [
    "Observation",
    "StepResult",
    "TaskSpec",
    "Environment",
    "EnvironmentFactory",
    "sha256_hex",
    "hashed_digest",
]

# The last big bytes objects sha256_hex hashed, by id, each kept alive with its digest so the id stays its own:
# a recorder handed one of them with that digest need not hash it again (hashed_digest).
_HASHED: OrderedDict[int, tuple[bytes, str]] = OrderedDict()
_HASHED_LOCK = threading.Lock()
_HASHED_MIN, _HASHED_KEEP, _HASHED_BYTES = 1 << 16, 64, 64 << 20  # a screenshot, not an a11y tree; at most 64 MiB


def sha256_hex(data: bytes) -> str:
    """Content hash used for every screenshot and image in a trace."""
    digest = hashlib.sha256(data).hexdigest()
    if type(data) is bytes and _HASHED_MIN <= len(data) <= _HASHED_BYTES:
        with _HASHED_LOCK:
            _HASHED[id(data)] = (data, digest)
            _HASHED.move_to_end(id(data))
            held = sum(len(b) for b, _d in _HASHED.values())
            while len(_HASHED) > _HASHED_KEEP or held > _HASHED_BYTES:
                _id, (gone, _d) = _HASHED.popitem(last=False)
                held -= len(gone)
    return digest


def hashed_digest(data: object) -> str | None:
    """The sha256 that ``sha256_hex`` computed of this very ``bytes`` object, if it is among the last it
    hashed (the big ones: 64 of at least 64 KiB), forgotten on return; None otherwise. Bytes never change,
    so the object still has that digest; any other object, even an equal one, gives None."""
    with _HASHED_LOCK:
        hit = _HASHED.get(id(data))
        if hit is None or hit[0] is not data:
            return None
        del _HASHED[id(data)]
    return hit[1]


@dataclass(frozen=True, slots=True, kw_only=True)
class Observation:
    """What the agent sees after a reset or a step."""

    # Encoded PNG. A replay whose model and environment never read it gets a recorder.StoredImage instead
    # (len() is the size; bytes() reads it from the trace), which only its recorder and memory receive.
    screenshot: bytes
    a11y_tree: str  # accessibility tree as text (see alpha_trace.a11y)
    instruction: str
    width: int = 0
    height: int = 0
    extras: Mapping[str, Any] = field(default_factory=dict)
    # The sha256 of ``screenshot`` when the environment already knows it (a recorded environment serves
    # bytes it read by that name); empty: the search hashes the bytes.
    screenshot_sha256: str = ""

    @property
    def screenshot_hash(self) -> str:
        return self.screenshot_sha256 or sha256_hex(self.screenshot)


@dataclass(frozen=True, slots=True, kw_only=True)
class StepResult:
    """The result of one step: the search records reward/done/info and never reads them."""

    observation: Observation
    reward: float = 0.0
    done: bool = False
    info: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True, kw_only=True)
class TaskSpec:
    """A task's identity and metadata."""

    id: str
    instruction: str
    environment: str  # "sim", "miniwob", "osworld", "recorded", ...
    domain: str
    difficulty: str = "medium"
    expected_steps: int = 0
    feasible: bool = True


@runtime_checkable
class Environment(Protocol):
    """A GUI environment the search drives. Adapters translate DESIGN.md's action language."""

    native_snapshot: bool
    deterministic: bool

    def reset(self, task: TaskSpec, seed: int) -> Observation: ...

    def step(self, action: str) -> StepResult: ...

    def evaluate(self) -> float: ...

    def restore(self, prefix: tuple[str, ...]) -> Observation: ...

    def close(self) -> None: ...


EnvironmentFactory = Callable[[], Environment]
