"""Replayed environments: recorded observations served by action prefix, or live ones checked against them."""

from __future__ import annotations

import math
from typing import Callable

from alpha_trace.code.programs import CodeRun, CodeSurface, program_entry
from alpha_trace.env import Environment, Observation, StepResult, TaskSpec
from alpha_trace.search.calls import CallSkipped
from replay.code_steps import served
from replay.coverage import Coverage
from replay.errors import EnvironmentMiss
from replay.modes import OnMiss
from replay.observations import ObservationStore, Prefix, prefix_digest

__all__ = ["RecordedEnvironment", "CheckedEnvironment"]


class RecordedEnvironment:
    """An Environment that needs no live desktop: observations by action prefix from a trace.

    ``evaluate()`` gives the recorded score when the current prefix is the recorded final path and
    NaN otherwise (the run's outcome is then ``unknown``). An unseen prefix follows ``on_miss``:
    ``error`` raises EnvironmentMiss; ``skip`` raises CallSkipped("environment", prefix digest), which
    abandons the expansion; ``live`` runs it on ``fallback()`` (an EnvironmentMiss without one).
    """

    native_snapshot = True
    deterministic = True

    def __init__(self, store: ObservationStore, *, on_miss: OnMiss | str = OnMiss.ERROR,
                 coverage: Coverage | None = None, fallback: Callable[[], Environment] | None = None,
                 task: TaskSpec | None = None) -> None:
        self.store, self.on_miss = store, OnMiss.parse(on_miss)
        self.coverage = coverage or Coverage()
        self._fallback_factory = fallback
        self._fallback: Environment | None = None
        self._task: TaskSpec | None = task  # the recorded task, for reset() without one
        self._seed = 0
        self.prefix: Prefix = ()
        self._live = False  # the current state exists only in the fallback

    def reset(self, task: TaskSpec | None = None, seed: int = 0) -> Observation:
        self._task, self._seed = task or self._task, seed
        return self._goto(())

    def step(self, action: str) -> StepResult:
        prefix = self.prefix + (str(action),)
        if prefix in self.store and not self._live:
            obs = self._goto(prefix)
            rec = self.store.step(prefix)
            return StepResult(observation=obs, reward=rec.reward, done=rec.done, info=dict(rec.info))
        result = self._live_env(prefix).step(action)
        self.prefix, self._live = prefix, True
        self.coverage.environment("live")
        return result

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        return self._goto(tuple(str(a) for a in prefix))

    @property
    def code_surface(self) -> CodeSurface | None:
        """The code surface the recording's environment had (None for traces from before the code agent)."""
        return self.store.code_surface

    def run_code(self, program: str, language: str) -> CodeRun:
        """A program's recorded result, by the prefix it ends; an unseen one follows ``on_miss``."""
        prefix = self.prefix + (program_entry(language, program),)
        rec = self.store.code.get(prefix)
        if rec is not None and prefix in self.store and not self._live:
            return served(rec, self._goto(prefix))
        result = self._live_env(prefix).run_code(program, language)  # type: ignore[attr-defined]
        self.prefix, self._live = prefix, True
        self.coverage.environment("live")
        return result

    def evaluate(self) -> float:
        if self._live and self._fallback is not None:
            return float(self._fallback.evaluate())
        score = self.store.evaluate(self.prefix)
        if math.isnan(score) and self._fallback_factory is not None and self.on_miss is OnMiss.LIVE:
            env = self._live_env(self.prefix, will_restore=True)
            env.restore(self.prefix)  # a path the recording never evaluated: score it live
            return float(env.evaluate())
        return score

    def close(self) -> None:
        if self._fallback is not None:
            self._fallback.close()
            self._fallback = None

    def _goto(self, prefix: Prefix) -> Observation:
        obs = self.store.observation(prefix)
        if obs is None:
            env = self._live_env(prefix, will_restore=True)
            self.prefix, self._live = prefix, True
            self.coverage.environment("live")
            return env.restore(prefix)
        self.prefix, self._live = prefix, False
        self.coverage.environment("recorded")
        return obs

    def _live_env(self, prefix: Prefix, will_restore: bool = False) -> Environment:
        """The fallback environment for an unseen ``prefix``, standing at the current prefix (ready to step
        to it) unless the caller restores it; or, with no fallback, the miss."""
        if self.on_miss is OnMiss.LIVE and self._fallback_factory is not None:
            if self._fallback is None:
                assert self._task is not None
                self._fallback = self._fallback_factory()
                self._fallback.reset(self._task, self._seed)
            if not will_restore and not self._live:
                self._fallback.restore(self.prefix)  # from a recorded state: put the live one there first
            return self._fallback
        digest = prefix_digest(prefix)
        if self.on_miss is OnMiss.SKIP:
            self.coverage.environment("skipped")
            raise CallSkipped("environment", digest)
        hint = ("this replay has no live environment for unseen actions: replay with --env live"
                if self.on_miss is OnMiss.LIVE else "")
        miss = EnvironmentMiss(prefix=prefix, digest=digest, trace=self.store.trace, known=len(self.store), hint=hint)
        self.coverage.failed(miss)
        raise miss


class CheckedEnvironment:
    """A live deterministic environment whose every observation is checked against the recording for
    the same prefix; prefixes the recording never saw are served live and not counted as mismatches."""

    def __init__(self, env: Environment, store: ObservationStore, *, coverage: Coverage | None = None) -> None:
        self.env, self.store = env, store
        self.coverage = coverage or Coverage()
        self.native_snapshot = getattr(env, "native_snapshot", False)
        self.deterministic = getattr(env, "deterministic", True)
        self.prefix: Prefix = ()

    def reset(self, task: TaskSpec, seed: int) -> Observation:
        return self._check((), self.env.reset(task, seed))

    def step(self, action: str) -> StepResult:
        result = self.env.step(action)
        self._check(self.prefix + (str(action),), result.observation)
        return result

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        return self._check(tuple(str(a) for a in prefix), self.env.restore(prefix))

    @property
    def code_surface(self) -> CodeSurface | None:
        return getattr(self.env, "code_surface", None)

    def run_code(self, program: str, language: str) -> CodeRun:
        result: CodeRun = self.env.run_code(program, language)  # type: ignore[attr-defined]
        self._check(self.prefix + (program_entry(language, program),), result.observation)
        return result

    def evaluate(self) -> float:
        return float(self.env.evaluate())

    def close(self) -> None:
        self.env.close()

    def _check(self, prefix: Prefix, obs: Observation) -> Observation:
        self.prefix = prefix
        self.coverage.environment("live")
        same = self.store.matches(prefix, obs)
        if same is not None:
            self.coverage.checked(prefix, same)
        return obs
