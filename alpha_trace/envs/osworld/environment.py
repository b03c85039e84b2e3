"""OSWorldEnvironment: OSWorld's DesktopEnv (pyautogui action space) behind the Environment protocol."""

from __future__ import annotations

import io
import os
import struct
import uuid
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from alpha_trace.actions import CODE_AGENT, CODE_AGENT_ELSEWHERE, try_parse_action
from alpha_trace.code.programs import CodeRun, CodeSurface, program_entry, program_of
from alpha_trace.env import Observation, StepResult, TaskSpec
from alpha_trace.envs.osworld.a11y import xml_to_a11y
from alpha_trace.envs.osworld.code import run_on_vm, surface_for
from alpha_trace.envs.osworld.commands import to_command
from alpha_trace.envs.osworld.install import import_desktop_env
from alpha_trace.envs.osworld.tasks import OSWorldTask, load_tasks
from alpha_trace.errors import AlphaTraceError, EnvironmentFailure, UnknownTaskError

__all__ = ["OSWorldEnvironment", "SNAPSHOT_PROVIDERS"]

SNAPSHOT_PROVIDERS = frozenset({"vmware", "virtualbox"})  # providers whose save_state/revert work on a running VM
Prefix = tuple[str, ...]
TaskSource = OSWorldTask | Mapping[str, OSWorldTask] | Iterable[OSWorldTask] | str | os.PathLike[str]


class OSWorldEnvironment:
    """One OSWorld VM driven through ``desktop_env.desktop_env.DesktopEnv``.

    Actions are translated to pyautogui commands (``commands.to_command``; done/fail/wait as DONE,
    FAIL, WAIT). Observations are the VM's screenshot and its accessibility XML as a11y text.

    ``restore(prefix)`` is exact up to the VM's own nondeterminism: when the VM already stands at
    ``prefix`` (or at a prefix of it) it only steps on; otherwise it resets the task (DesktopEnv's
    revert to its snapshot plus the task's setup) and replays the actions. On the vmware and
    virtualbox providers it also keeps native snapshots: one after the task's setup, and one for
    each further prefix it is asked to restore, up to ``max_snapshots``, and restores from the
    longest one that fits. The provider API cannot delete snapshots, so they stay in the VM
    (named ``alpha-trace-<token>-<n>``).

    ``evaluate()`` runs DesktopEnv's evaluator, whose postconfig (and getters) change the VM: the
    environment then counts as moved, and the next step or restore first restores the prefix it
    stood at.

    Args:
        tasks: the tasks it may reset to: an OSWorldTask, several, a mapping by id, or a task file
            or folder (``load_tasks``).
        provider_name, path_to_vm, region, snapshot_name, screen_size, headless, os_type, cache_dir,
            client_password, require_a11y_tree: passed to DesktopEnv.
        pause: seconds DesktopEnv waits after each action before observing (its ``step(pause=)``).
        native_snapshots: use provider snapshots for restore (default: on for vmware and virtualbox).
        max_snapshots: snapshots one instance may create.
        desktop_env_kwargs: any further DesktopEnv arguments (e.g. ``enable_proxy``).

    Raises:
        MissingDependencyError: desktop_env or a module it imports is not installed (the message
            gives the install line).
    """

    deterministic = False  # a real VM: timing, clocks and network differ between replays

    def __init__(self, tasks: TaskSource, *, provider_name: str = "vmware", path_to_vm: str | None = None,
                 region: str | None = None, snapshot_name: str = "init_state",
                 screen_size: tuple[int, int] = (1920, 1080), headless: bool = True, os_type: str = "Ubuntu",
                 cache_dir: str | os.PathLike[str] = "cache", client_password: str = "", require_a11y_tree: bool = True,
                 pause: float = 2.0, native_snapshots: bool | None = None, max_snapshots: int = 16,
                 desktop_env_kwargs: Mapping[str, Any] | None = None) -> None:
        self._module = import_desktop_env()  # fail here, with the install line, not at the first reset
        self.tasks = _task_map(tasks)
        self.provider_name = provider_name
        self.native_snapshot = provider_name in SNAPSHOT_PROVIDERS if native_snapshots is None else bool(native_snapshots)
        self.pause = float(pause)
        self.max_snapshots = int(max_snapshots)
        self.os_type = os_type
        self._kwargs = dict(provider_name=provider_name, path_to_vm=path_to_vm, region=region,
                            snapshot_name=snapshot_name, action_space="pyautogui", cache_dir=str(cache_dir),
                            screen_size=tuple(screen_size), headless=headless, require_a11y_tree=require_a11y_tree,
                            os_type=os_type, client_password=client_password, **dict(desktop_env_kwargs or {}))
        self._env: Any = None
        self._task: OSWorldTask | None = None
        self.prefix: Prefix = ()
        self._commands: list[str] = []  # what DesktopEnv was sent for the prefix (its action_history)
        self._moved = False  # the VM may not stand at self.prefix (evaluate() ran, or a step or reset failed)
        self._token = uuid.uuid4().hex[:8]
        self._snapshots: dict[Prefix, tuple[str, tuple[str, ...]]] = {}  # prefix -> (snapshot, commands)
        self._created = 0
        self.history: list[str] = []  # what restores did ("reset", "revert <name>", "save <name>", "step"), newest last

    # -- the protocol ------------------------------------------------------------------------
    def reset(self, task: TaskSpec, seed: int = 0) -> Observation:
        """Reset the VM to ``task`` (the seed is not used: OSWorld's tasks are not seeded)."""
        definition = self.tasks.get(task.id)
        if definition is None:
            raise UnknownTaskError(task.id)
        if self._task is None or self._task.spec.id != definition.spec.id:
            self._snapshots.clear()  # snapshots of another task's prefixes
        self._task = definition
        obs = self._reset()
        if self.native_snapshot and () not in self._snapshots:
            self._save(())
        return self._observation(obs)

    def step(self, action: str) -> StepResult:
        self._require()
        if self._moved:
            self.restore(self.prefix)
        return self._step(str(action))

    def evaluate(self) -> float:
        """DesktopEnv's evaluator on the current state (its postconfig runs first). The VM is restored
        to the current prefix before the next step or restore."""
        env = self._require()
        if self._moved:
            self.restore(self.prefix)
        score = self._call("evaluate", env.evaluate)
        self._moved = True
        return float(score)

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        """The state after reset(task) and ``prefix`` (see the class docstring for how)."""
        env = self._require()
        target = tuple(str(a) for a in prefix)
        if self._moved or target[:len(self.prefix)] != self.prefix:
            self._rewind(target)
        last: Observation | None = None
        for action in target[len(self.prefix):]:
            last = self._step(action).observation
        if self.native_snapshot and target not in self._snapshots:
            self._save(target)
        return last if last is not None else self._observation(self._call("observe", env._get_obs))

    # -- the code surface (alpha_trace/code): DesktopEnv's controller -------------------------
    @property
    def code_surface(self) -> CodeSurface | None:
        return surface_for(self._task.spec.domain) if self._task is not None else None

    def run_code(self, program: str, language: str = "bash") -> CodeRun:
        """Run a bash or Python program on the VM; the observation after it comes back with its output."""
        self._require()
        if self._moved:
            self.restore(self.prefix)
        return self._run_code(language, str(program))

    def close(self) -> None:
        if self._env is not None:
            env, self._env = self._env, None
            self._call("close", env.close)

    # -- helpers -----------------------------------------------------------------------------
    @property
    def desktop_env(self) -> Any:
        """The DesktopEnv (created, which boots the VM, on first use)."""
        if self._env is None:
            self._env = self._call("start", lambda: self._module.DesktopEnv(**self._kwargs))
        return self._env

    def _require(self) -> Any:
        if self._task is None:
            raise EnvironmentFailure("the OSWorld environment has no task: call reset(task, seed) first")
        return self.desktop_env

    def _reset(self) -> dict[str, Any]:
        assert self._task is not None
        task = self._task
        self._moved = True  # until the reset succeeds, the VM stands nowhere known
        obs = self._call("reset", lambda: self.desktop_env.reset(task_config=dict(task.config)))
        self.prefix, self._commands, self._moved = (), [], False
        self.history.append("reset")
        return obs

    def _run_code(self, language: str, program: str) -> CodeRun:
        env = self.desktop_env
        self._moved = True  # a program that fails half-way may have changed the VM: the next restore rewinds
        stdout, stderr, status, limit, out_cut, err_cut = self._call(
            "program", lambda: run_on_vm(env.controller, program, language))
        obs = self._call("observe", env._get_obs)
        self.prefix += (program_entry(language, program),)
        self._moved = False
        self.history.append("program")
        return CodeRun(observation=self._observation(obs), stdout=stdout, stderr=stderr, exit_status=status,
                       stdout_cut=out_cut, stderr_cut=err_cut, limit=limit)

    def _step(self, action: str) -> StepResult:
        env = self.desktop_env
        program = program_of(action)
        if program is not None:  # a prefix entry of the code agent (restore runs it again)
            return StepResult(observation=self._run_code(*program).observation)
        parsed = try_parse_action(action)
        if parsed is not None and parsed.name == CODE_AGENT:  # the search's to run, never a VM command
            obs = self._call("observe", env._get_obs)
            self.prefix += (action,)
            return StepResult(observation=self._observation(obs), info={"invalid_action": CODE_AGENT_ELSEWHERE})
        if parsed is None:  # nothing is sent: the VM never runs text outside the action language
            obs = self._call("observe", env._get_obs)
            self.prefix += (action,)
            return StepResult(observation=self._observation(obs),
                              info={"error": f"not an action: {action!r}; nothing was sent to the VM"})
        command = to_command(parsed)
        self._moved = True  # a step that fails may have run on the VM: the next restore rewinds
        obs, reward, done, info = self._call("step", lambda: env.step(command, self.pause))
        self.prefix += (action,)
        self._commands.append(command)
        self._moved = False
        self.history.append("step")
        return StepResult(observation=self._observation(obs), reward=float(reward or 0.0), done=bool(done),
                          info={**dict(info or {}), "command": command})

    def _rewind(self, target: Prefix) -> None:
        """Stand at the longest snapshotted prefix of ``target`` (native snapshots), else at the reset state."""
        self._moved = True
        if self.native_snapshot:
            fits = [p for p in self._snapshots if target[:len(p)] == p]
            if fits:
                base = max(fits, key=len)
                name, commands = self._snapshots[base]
                self._revert(name, commands)
                self.prefix, self._commands, self._moved = base, list(commands), False
                return
        self._reset()

    def _revert(self, name: str, commands: tuple[str, ...]) -> None:
        """What DesktopEnv.reset does to revert (provider revert, then restart and reconnect), to a snapshot
        of ours; its action history is set to what the snapshot had been sent, for its evaluator."""
        env = self.desktop_env

        def revert() -> None:
            path = env.provider.revert_to_snapshot(env.path_to_vm, name)
            if path and path != env.path_to_vm:
                env.path_to_vm = path
            env._start_emulator()
            env.action_history[:] = list(commands)
            env._step_no = len(commands)
            env.is_environment_used = True

        self._call("snapshot revert", revert)
        self.history.append(f"revert {name}")

    def _save(self, prefix: Prefix) -> None:
        if self._created >= self.max_snapshots:
            return
        name = f"alpha-trace-{self._token}-{self._created}"
        self._call("snapshot", lambda: self.desktop_env._save_state(name))
        self._created += 1
        self._snapshots[prefix] = (name, tuple(self._commands))
        self.history.append(f"save {name}")

    def _call(self, what: str, fn: Callable[[], Any]) -> Any:
        try:
            return fn()
        except AlphaTraceError:
            raise
        except Exception as exc:  # requests, provider and setup errors of desktop_env, in one line
            raise EnvironmentFailure(f"OSWorld {what} failed: {type(exc).__name__}: {exc}") from exc

    def _observation(self, obs: Mapping[str, Any]) -> Observation:
        assert self._task is not None
        shot = obs.get("screenshot") if isinstance(obs, Mapping) else None
        if not isinstance(shot, (bytes, bytearray)) or not shot:
            raise EnvironmentFailure("the OSWorld VM returned no screenshot (GET /screenshot failed)")
        width, height = _image_size(bytes(shot))
        extras: dict[str, Any] = {"task_id": self._task.spec.id}
        if obs.get("terminal") is not None:
            extras["terminal"] = obs["terminal"]
        return Observation(screenshot=bytes(shot), a11y_tree=xml_to_a11y(obs.get("accessibility_tree"), self.os_type),
                           instruction=self._task.spec.instruction, width=width, height=height, extras=extras)


def _task_map(tasks: TaskSource) -> dict[str, OSWorldTask]:
    if isinstance(tasks, (str, os.PathLike, Path)):
        return load_tasks(tasks)
    if isinstance(tasks, OSWorldTask):
        return {tasks.spec.id: tasks}
    if isinstance(tasks, Mapping):
        return {t.spec.id: t for t in tasks.values()}
    return {t.spec.id: t for t in tasks}


def _image_size(data: bytes) -> tuple[int, int]:
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24:
        w, h = struct.unpack(">II", data[16:24])
        return int(w), int(h)
    from PIL import Image  # JPEG and anything else the VM server sends

    with Image.open(io.BytesIO(data)) as img:
        return img.size
