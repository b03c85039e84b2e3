"""SimEnvironment: the built-in deterministic desktop behind the Environment protocol."""

from __future__ import annotations

import random
from collections import OrderedDict
from typing import Any

from alpha_trace.a11y import format_tree
from alpha_trace.code.programs import CodeRun, CodeSurface, program_entry, program_of
from alpha_trace.env import Observation, StepResult, TaskSpec
from alpha_trace.envs.sim.desktop import build_frame, place_window
from alpha_trace.envs.sim.dispatch import apply_action
from alpha_trace.envs.sim.render import Renderer
from alpha_trace.envs.sim.shell import output, run_program, surface_for
from alpha_trace.envs.sim.state import SimState, clone
from alpha_trace.envs.sim.tasks import sim_task_definition
from alpha_trace.envs.sim.tasks.base import SimTask
from alpha_trace.envs.sim.widgets import Frame
from alpha_trace.errors import ConfigError, EnvironmentFailure

__all__ = ["SimEnvironment", "RESOLUTIONS"]

RESOLUTIONS = ((1280, 800), (1920, 1080))


class SimEnvironment:
    """A Pillow-rendered desktop with browser, editor, spreadsheet, mail, files, settings and player.

    The same task, seed and actions always give the same PNG bytes. ``restore`` is reset plus
    replay of the atomic actions, served from a cache of native snapshots when it can be.
    """

    native_snapshot = True
    deterministic = True

    def __init__(self, resolution: tuple[int, int] = (1280, 800), *, restore_cache: int = 512) -> None:
        resolution = (int(resolution[0]), int(resolution[1]))
        if resolution not in RESOLUTIONS:
            raise ConfigError("resolution", resolution, "one of " + ", ".join(f"{w}x{h}" for w, h in RESOLUTIONS))
        self.width, self.height = resolution
        self._renderer = Renderer(self.width, self.height)
        self._task: SimTask | None = None
        self._seed = 0
        self._state: SimState | None = None
        self._frame: Frame | None = None
        self._cache: OrderedDict[tuple[str, ...], SimState] = OrderedDict()
        self._cache_size = restore_cache

    # -- the protocol ------------------------------------------------------------------------
    def reset(self, task: TaskSpec, seed: int = 0) -> Observation:
        definition = sim_task_definition(task.id)
        if self._task is None or self._task.spec.id != definition.spec.id or self._seed != seed:
            self._cache.clear()
        self._task, self._seed = definition, int(seed)
        self._set(self._initial())
        return self._observe()

    def step(self, action: str) -> StepResult:
        state, frame = self._require()
        info = apply_action(state, str(action), frame, build_frame)
        self._set(state)
        terminal = state.last_action in ("done", "fail") and not info
        reward = self.evaluate() if terminal else 0.0
        return StepResult(observation=self._observe(), reward=reward, done=terminal, info=info)

    def evaluate(self) -> float:
        """The task's checker on the current state: 1.0 or 0.0."""
        state, _ = self._require()
        assert self._task is not None
        failed = state.last_action == "fail"
        if not self._task.spec.feasible:
            return 1.0 if failed else 0.0
        if failed:
            return 0.0
        return 1.0 if self._task.check(state) else 0.0

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        """Exactly the state of reset(task, seed) followed by the given actions."""
        self._require()
        prefix = tuple(str(a) for a in prefix)
        start = len(prefix)
        while start > 0 and prefix[:start] not in self._cache:
            start -= 1
        state = clone(self._cache[prefix[:start]]) if start else self._initial()
        for action in prefix[start:]:
            _replay(state, action)
        self._remember(prefix, state)
        self._set(state)
        return self._observe()

    def close(self) -> None:
        self._cache.clear()
        self._state = self._frame = None

    # -- the code surface (alpha_trace/code): the sim shell ---------------------------------------
    @property
    def code_surface(self) -> CodeSurface | None:
        return surface_for(self._task.app) if self._task is not None else None

    def run_code(self, program: str, language: str = "sim-shell") -> CodeRun:
        """Run a sim-shell program on the current state; its changes show in the returned observation."""
        state, _ = self._require()
        values = clone(state).v  # to tell whether the program changed anything at all
        result = run_program(state, str(program))
        self._set(state)
        stdout, out_cut = output(result.stdout)
        stderr, err_cut = output(result.stderr)
        return CodeRun(observation=self._observe(), stdout=stdout, stderr=stderr, exit_status=result.exit_status,
                       stdout_cut=out_cut, stderr_cut=err_cut, limit=result.limit,
                       changed=state.v != values, extras={"entry": program_entry(language, program)})

    # -- native snapshots -------------------------------------------------------------------
    def snapshot(self) -> SimState:
        """A deep copy of the whole state."""
        state, _ = self._require()
        return clone(state)

    def load_snapshot(self, snapshot: object) -> Observation:
        if not isinstance(snapshot, SimState):
            raise EnvironmentFailure(f"not a simulator snapshot: {type(snapshot).__name__}")
        if (snapshot.width, snapshot.height) != (self.width, self.height):
            raise EnvironmentFailure("snapshot taken at another resolution")
        definition = sim_task_definition(snapshot.task_id)
        if self._task is None or self._task.spec.id != definition.spec.id or self._seed != snapshot.seed:
            self._cache.clear()  # cached prefixes belong to the previous task and seed
        self._task, self._seed = definition, snapshot.seed
        self._set(clone(snapshot))
        return self._observe()

    # -- helpers -----------------------------------------------------------------------------
    @property
    def task(self) -> TaskSpec | None:
        return self._task.spec if self._task is not None else None

    def _initial(self) -> SimState:
        assert self._task is not None
        rng = random.Random(f"{self._task.spec.id}|{self._seed}")
        state = SimState(task_id=self._task.spec.id, seed=self._seed, width=self.width, height=self.height,
                         app=self._task.app, pointer=(self.width // 2, self.height - 140))
        place_window(state, rng.randint(0, 6), rng.randint(0, 4))
        self._task.setup(state, rng)
        return state

    def _remember(self, prefix: tuple[str, ...], state: SimState) -> None:
        if not prefix:
            return
        self._cache[prefix] = clone(state)
        self._cache.move_to_end(prefix)
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)

    def _set(self, state: SimState) -> None:
        self._state = state
        self._frame = build_frame(state)

    def _require(self) -> tuple[SimState, Frame]:
        if self._state is None or self._frame is None:
            raise EnvironmentFailure("the simulator has no task: call reset(task, seed) first")
        return self._state, self._frame

    def _observe(self) -> Observation:
        state, frame = self._require()
        assert self._task is not None
        extras: dict[str, Any] = {"task_id": self._task.spec.id, "step": state.step}
        return Observation(screenshot=self._renderer.png(frame, state.pointer),
                           a11y_tree=format_tree(frame.a11y_nodes()), instruction=self._task.spec.instruction,
                           width=self.width, height=self.height, extras=extras)


def _replay(state: SimState, entry: str) -> None:
    """One entry of a prefix: an action, or a program the code agent ran (run again: the shell is exact)."""
    program = program_of(entry)
    if program is not None:
        run_program(state, program[1])
    else:
        apply_action(state, entry, build_frame(state), build_frame)
