"""What every phase of one run shares: the tree, the caller, environments, images and the recording."""

from __future__ import annotations

import queue
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator, TypeVar

from alpha_trace.code.programs import CodeSurface
from alpha_trace.config import SearchConfig
from alpha_trace.env import Environment, Observation, TaskSpec, sha256_hex
from alpha_trace.search.calls import Caller
from alpha_trace.search.outcome import Scoreboard
from alpha_trace.recording import Recording, Slot
from alpha_trace.tree import Tree

__all__ = ["RunContext", "EnvPool"]

T = TypeVar("T")


class EnvPool:
    """One environment instance per worker; any instance can serve any slot (restore is exact)."""

    def __init__(self, factory: Callable[[], Environment], count: int, task: TaskSpec, seed: int) -> None:
        self._free: queue.Queue[Environment] = queue.Queue()
        self.all: list[Environment] = []
        self.first_observation: Observation | None = None
        for _ in range(count):
            env = factory()
            obs = env.reset(task, seed)
            if self.first_observation is None:
                self.first_observation = obs
            self.all.append(env)
            self._free.put(env)

    @contextmanager
    def lease(self) -> Iterator[Environment]:
        env = self._free.get()
        try:
            yield env
        finally:
            self._free.put(env)

    def close(self) -> None:
        for env in self.all:
            env.close()


@dataclass
class RunContext:
    task: TaskSpec
    config: SearchConfig
    caller: Caller
    envs: EnvPool
    rec: Recording
    workers: int
    tree: Tree = field(default_factory=Tree)
    scores: Scoreboard = field(default_factory=Scoreboard)  # final_leaf and best_value, kept up as nodes are scored
    code_surface: CodeSurface | None = None  # the environment's (alpha_trace/code); None: it has none
    images: dict[str, bytes] = field(default_factory=dict)
    _pool: ThreadPoolExecutor | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _digests: dict[int, str] = field(default_factory=dict)  # id of a remembered bytes object -> its sha256

    def remember(self, digest: str, data: bytes) -> None:
        with self._lock:
            if self.images.setdefault(digest, data) is data:
                self._digests[id(data)] = digest

    def digest_of(self, data: bytes, known: str = "") -> str:
        """The sha256 of screenshot bytes: ``known`` when the environment gave it (``Observation.
        screenshot_sha256``), looked up when they are the very bytes remembered (a recorded environment
        serves the same object again), else hashed. The images table keeps every remembered object
        alive, so an id cannot be reused for another while it is in ``_digests``."""
        if known:
            return known
        digest = self._digests.get(id(data))
        if digest is not None and self.images.get(digest) is data:
            return digest
        return sha256_hex(data)

    def shot(self, digest: str) -> tuple[str, bytes]:
        """A remembered screenshot as (sha256, bytes), as the prompts take it."""
        return digest, self.images[digest]

    def parallel(self, fn: Callable[[int, Slot], T], slots: list[int]) -> list[T | BaseException]:
        """Run fn for each slot (in the pool when workers > 1), each recording into its own ``Slot``,
        recorded in slot order once all are done; results in slot order. An exception is returned in
        place of the result so every slot's events are still recorded."""
        with self.rec.slots(len(slots)) as buffers:
            def guarded(i: int) -> T | BaseException:
                try:
                    return fn(slots[i], buffers[i])
                except Exception as exc:  # returned, then re-raised or handled by the phase
                    return exc

            if self.workers <= 1 or len(slots) <= 1:
                return [guarded(i) for i in range(len(slots))]
            if self._pool is None:
                self._pool = ThreadPoolExecutor(max_workers=self.workers, thread_name_prefix="alpha-slot")
            return list(self._pool.map(guarded, range(len(slots))))

    def close(self, *, wait: bool = True) -> None:
        """End the pool and the environments; ``wait=False`` (Ctrl-C) leaves calls under way to finish alone."""
        if self._pool is not None:
            self._pool.shutdown(wait=wait, cancel_futures=not wait)
        self.envs.close()
