"""MiniWoBEnvironment: MiniWoB++ tasks in headless Chromium behind the Environment protocol.

Restore is reset + replay of the action prefix (MiniWoB pages have no snapshots), verified: every
state is fingerprinted (a11y text + screenshot hash) the first time any instance in the process
reaches it, and a replay that reaches another state raises RestoreMismatch. A restore to the
current prefix, or to one that extends it, continues from the page as it is.

The episode's end (the page's verdict) freezes the page: MiniWoB's own step would return an empty
observation there; this one returns the final state, and ignores further actions ({"noop": ...}).
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from dataclasses import replace
from typing import Any, Callable

from alpha_trace.actions import off_screen, read_for_environment, try_parse_action
from alpha_trace.env import Environment, Observation, StepResult, TaskSpec, sha256_hex
from alpha_trace.envs.miniwob import page
from alpha_trace.envs.miniwob.browser import (BrowserPaths, browser_errors, find_browser, launch, require_extra,
                                              set_viewport)
from alpha_trace.envs.miniwob.describe import Capture, capture
from alpha_trace.envs.miniwob.errors import RestoreMismatch
from alpha_trace.envs.miniwob.registry import MiniWoBTask, miniwob_task_definition
from alpha_trace.envs.miniwob.translate import Gesture, perform, translate
from alpha_trace.errors import EnvironmentFailure

__all__ = ["MiniWoBEnvironment", "FingerprintBook", "score_of", "instruction_of", "instantiate", "require_browser"]


def require_browser() -> BrowserPaths:
    """The extra and the browser are there (else the error with the exact install line)."""
    require_extra()
    return find_browser()


def score_of(episode: page.Episode) -> float:
    """The project's score in [0, 1] for an episode: the raw reward r in [-1, 1] as (r + 1) / 2, so 1.0
    only for full success; 0.0 for an episode the page has not ended."""
    if not episode.done:
        return 0.0
    return max(0.0, min(1.0, (episode.raw_reward + 1.0) / 2.0))


def instruction_of(utterance: str) -> str:
    """The instruction as text: the utterance itself, or for the flight.* pages (a JSON object of
    fields) one line naming each field and its value."""
    try:
        fields = json.loads(utterance)
    except ValueError:
        return utterance
    if not isinstance(fields, dict):
        return utterance
    return "Search for the flight with " + ", ".join(f"{k}: '{v}'" for k, v in fields.items()) + "."


class FingerprintBook:
    """The fingerprint of each (task, seed, prefix) state first reached; shared by instances (thread-safe)."""

    def __init__(self, capacity: int = 20000) -> None:
        self._states: OrderedDict[tuple[str, int, tuple[str, ...]], tuple[str, str | None]] = OrderedDict()
        self._capacity = capacity
        self._lock = threading.Lock()

    def check(self, task_id: str, seed: int, prefix: tuple[str, ...], shot: Capture) -> str | None:
        """Remember the state, or compare with the remembered one: None when equal, else what differs.
        A capture without a screenshot (``png == b""``) is compared on its a11y text alone."""
        key = (task_id, seed, prefix)
        a11y, png = sha256_hex(shot.a11y.encode("utf-8")), sha256_hex(shot.png) if shot.png else None
        with self._lock:
            first = self._states.get(key)
            if first is None or (first[1] is None and png is not None and first[0] == a11y):
                self._states[key] = (a11y, png)
                if len(self._states) > self._capacity:
                    self._states.popitem(last=False)
                return None
            self._states.move_to_end(key)
        if first[0] != a11y:
            return "DOM (a11y text)"
        if png is not None and first[1] is not None and first[1] != png:
            return "screenshot"
        return None

    def clear(self) -> None:
        with self._lock:
            self._states.clear()


_BOOK = FingerprintBook()


class MiniWoBEnvironment:
    """One headless Chromium running MiniWoB++ tasks (started at the first reset)."""

    native_snapshot = False
    deterministic = True

    def __init__(self, *, book: FingerprintBook | None = None, paths: BrowserPaths | None = None) -> None:
        self._paths = paths or require_browser()  # fail here, with the install line, not at reset
        self._book = book if book is not None else _BOOK
        self._driver: Any = None
        self._viewport: tuple[int, int] | None = None
        self._task: MiniWoBTask | None = None
        self._seed = 0
        self._instruction = ""
        self._prefix: tuple[str, ...] = ()
        self._episode = page.Episode(done=False, raw_reward=0.0, reason="")
        self._declared: str | None = None  # done or fail, when the agent said so
        self._pointer = (0, 0)  # parked outside the task area at each reset
        self._stale = False  # set when the page was found to differ from its prefix's state

    # -- the protocol ------------------------------------------------------------------------
    def reset(self, task: TaskSpec, seed: int = 0) -> Observation:
        self._task, self._seed = miniwob_task_definition(task.id), int(seed)
        with browser_errors(f"resetting {task.id}"):
            self._begin()
            self._instruction = instruction_of(page.utterance(self._driver))
            return self._observe(self._look(()))

    def step(self, action: str) -> StepResult:
        self._require()
        action = str(action)
        with browser_errors(f"playing {action!r}"):
            info = self._apply(action)
            prefix = self._prefix + (action,)
            shot = self._look(prefix)
        self._prefix = prefix
        ended = self._episode.done
        reward = score_of(self._episode) if ended else 0.0
        if ended:
            info = {**info, "raw_reward": self._episode.raw_reward, "reason": self._episode.reason}
        return StepResult(observation=self._observe(shot), reward=reward,
                          done=ended or self._declared is not None, info=info)

    def evaluate(self) -> float:
        """The episode's raw reward mapped to [0, 1] (score_of); fail() on these feasible tasks scores 0."""
        self._require()
        if self._declared == "fail":
            return 0.0
        return score_of(self._episode)

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        """Exactly the state of reset(task, seed) followed by the given actions (checked by fingerprint)."""
        self._require()
        prefix = tuple(str(a) for a in prefix)
        with browser_errors(f"restoring a prefix of {len(prefix)} actions"):
            if self._stale or prefix[:len(self._prefix)] != self._prefix:
                self._begin()
            rest = prefix[len(self._prefix):]
            # Every state on the way is checked; those passed through on their a11y text alone (a
            # screenshot costs more than the rest of a step), the one restored to on its screenshot too.
            shot = self._look(self._prefix, screenshot=not rest)
            for i, action in enumerate(rest):
                self._apply(action)
                self._prefix += (action,)
                shot = self._look(self._prefix, screenshot=i == len(rest) - 1)
        return self._observe(shot)

    def close(self) -> None:
        if self._driver is not None:
            try:
                self._driver.quit()
            except Exception:  # a browser that already died has nothing left to close
                pass
        self._driver = None

    # -- helpers -----------------------------------------------------------------------------
    @property
    def task(self) -> TaskSpec | None:
        return self._task.spec if self._task is not None else None

    @property
    def instruction(self) -> str:
        """The page's instruction for the current episode (see instruction_of)."""
        return self._instruction

    @property
    def episode(self) -> page.Episode:
        return self._episode

    def _require(self) -> MiniWoBTask:
        if self._task is None or self._driver is None:
            raise EnvironmentFailure("the MiniWoB++ environment has no task: call reset(task, seed) first")
        return self._task

    def _begin(self) -> None:
        """A fresh episode of the current task and seed: reload, seed, start."""
        task = self._task
        assert task is not None
        geometry = page.geometry(task.subdomain)
        if self._driver is None:
            self._driver = launch(self._paths, *geometry.viewport)
        elif self._viewport != geometry.viewport:
            set_viewport(self._driver, *geometry.viewport)
        self._viewport = geometry.viewport
        # The browser keeps the pointer where the last episode left it, and the reloaded page would
        # draw hover styles there: every episode starts with it parked outside the task area.
        park = (geometry.viewport[0] - 1, geometry.viewport[1] - 1)
        perform(self._driver, Gesture(kind="move", name="moveTo", point=park), park)
        page.begin_episode(self._driver, page.task_url(task.subdomain), self._seed)
        self._prefix, self._declared, self._pointer, self._stale = (), None, park, False
        self._episode = page.episode_state(self._driver)

    def _apply(self, action: str) -> dict[str, Any]:
        """Play one action on the page; what did not reach it is said in the returned info."""
        task = self._require()
        gesture, refused = read_for_environment(action, translate)
        if gesture is None:
            return refused
        if gesture.name in ("done", "fail"):
            self._declared = gesture.name  # the agent's word, whatever the page says
            return {}
        if self._episode.done:
            return {"noop": "the episode has ended"}
        width, height = page.geometry(task.subdomain).task
        if off_screen(gesture.point, width, height):
            return {"noop": "off-screen"}
        perform(self._driver, gesture, self._pointer)
        if gesture.point is not None:
            self._pointer = gesture.point
        # Chrome recomputes hover styles after a page change on a timer of its own; a move to where the
        # pointer already is makes it do so now, so the screenshot never depends on that timer.
        perform(self._driver, Gesture(kind="move", name="moveTo", point=self._pointer), self._pointer)
        page.settle(self._driver)
        self._episode = page.episode_state(self._driver)
        return {}

    def _look(self, prefix: tuple[str, ...], *, screenshot: bool = True) -> Capture:
        """Capture the task area and check it against the state first reached by the same prefix."""
        task = self._require()
        width, height = page.geometry(task.subdomain).task
        shot = capture(self._driver, width, height, screenshot=screenshot)
        differs = self._book.check(task.spec.id, self._seed, prefix, shot)
        if differs is not None:
            self._stale = True  # the page is not the state its prefix names: the next restore starts afresh
            raise RestoreMismatch(task.spec.id, self._seed, prefix, len(prefix), differs)
        return shot

    def _observe(self, shot: Capture) -> Observation:
        task = self._require()
        extras = {"task_id": task.spec.id, "seed": self._seed, "step": len(self._prefix),
                  "episode_done": self._episode.done}
        return Observation(screenshot=shot.png, a11y_tree=shot.a11y, instruction=self._instruction,
                           width=shot.width, height=shot.height, extras=extras)


def instantiate(task: TaskSpec, seed: int) -> tuple[TaskSpec, Callable[[], Environment]]:
    """The task as a run with this seed sees it, and a factory of its environments.

    A MiniWoB++ page draws its problem from the seed, so the instruction is read from the page
    after ``reset(task, seed)``. The environment that read it is the factory's first product.
    """
    env = MiniWoBEnvironment()
    try:
        env.reset(task, seed)
    except BaseException:
        env.close()
        raise
    spec = replace(task, instruction=env.instruction or task.instruction)
    spare: list[MiniWoBEnvironment] = [env]
    lock = threading.Lock()

    def factory() -> Environment:
        with lock:
            if spare:
                return spare.pop()
        return MiniWoBEnvironment()

    return spec, factory
