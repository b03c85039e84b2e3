"""Traces with known faults for the explainer: a hand-made event list, and a tiny agent run.

Both contain an ineffective click (node 1.2 of the hand-made trace, 1.1 of the agent run) and a
judge that scores the final node high while the evaluator fails the run.
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

from PIL import Image, ImageDraw

from alpha_trace.a11y import A11yNode, format_tree
from alpha_trace.actions import try_parse_action
from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.env import Observation, StepResult, TaskSpec
from alpha_trace.events import (ActionExecuted, Backpropagated, Candidate, CandidateStat, Event, IterationFinished,
                                LLMCalled, NodeEvaluated, NodeExpanded, NodeSelected, NodeUpdate, ObservationCaptured,
                                ReflectionMade, RunFinished, RunStarted, SelectionStep)
from alpha_trace.llm.types import LLMRequest, LLMResponse
from alpha_trace.runner import run_search
from recorder import McapRecorder


def png(colour: tuple[int, int, int], size: tuple[int, int] = (64, 40)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, colour).save(buf, format="PNG")
    return buf.getvalue()


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# ---- a hand-made event list ---------------------------------------------------------------
SCREENS = {name: png(c) for name, c in {"home": (200, 200, 200), "menu": (30, 120, 200),
                                         "dialog": (220, 60, 60)}.items()}
H = {name: sha(data) for name, data in SCREENS.items()}


def planted_events(*, options: dict | None = None, source: str = "live", abandon: bool = False,
                   outcome: str = "failure", final_score: float = 0.8) -> list[Event]:
    """Root 1 (home) → 1.1 click(10, 10) opens the menu; 1.2 click(50, 30) changes nothing (ineffective);
    slot 2 duplicates slot 0. Then 1.1 → 1.1.1 done(), which the judge scores 0.8; the evaluator fails it.
    With ``abandon``, a later expansion of 1.2 is abandoned."""
    out: list[Event] = []

    def add(cls: type[Event], iteration: int, **kw: object) -> None:
        out.append(cls(seq=len(out), iteration=iteration, **kw))

    def obs(node: str, prefix: tuple[str, ...], screen: str, it: int) -> None:
        add(ObservationCaptured, it, node=node, prefix=prefix, screenshot=H[screen], size=len(SCREENS[screen]),
            width=64, height=40, a11y_digest=sha(screen.encode()), a11y_text=f"window {screen}")

    def call(node: str, purpose: str, sample: int, response: str, it: int, src: str = source) -> None:
        add(LLMCalled, it, key=sha(f"{node}{purpose}{sample}".encode()), purpose=purpose, source=src,
            model="planted", node=node, sample=sample, chunk_step=0, attempt=0,
            messages=({"role": "user", "content": [{"type": "text", "text": f"## Task\nplanted {purpose}"},
                                                    {"type": "image", "sha256": H["home"]}]},),
            params={"temperature": 0.0}, response=response, usage={"prompt_tokens": 10, "completion_tokens": 2},
            latency_s=0.0, finish_reason="stop", error=None)

    add(RunStarted, 0, run_id="planted", task={"id": "planted/menu", "instruction": "Open the menu and finish.",
                                               "environment": "planted", "domain": "test", "expected_steps": 2},
        config={"iterations": 1, "expansion": 3, "dedup_px": 10, "accept": 0.9}, options=options or {}, seed=0,
        versions={})
    obs("1", (), "home", 0)
    add(NodeSelected, 1, path=("1",), steps=(), leaf="1")
    for s, a in enumerate(("click(10, 10)", "click(50, 30)", "click(11, 10)")):
        call("1", "plan", s, "click it", 1)
        call("1", "ground", s, a, 1)
    add(NodeExpanded, 1, node="1", candidates=(
        Candidate(slot=0, action="click(10, 10)", key="click(10, 10)", plan="p", duplicate_of=None, child="1.1"),
        Candidate(slot=1, action="click(50, 30)", key="click(50, 30)", plan="p", duplicate_of=None, child="1.2"),
        Candidate(slot=2, action="click(11, 10)", key="click(11, 10)", plan="p", duplicate_of=0, child=None)))
    obs("1.1", ("click(10, 10)",), "menu", 1)
    add(ActionExecuted, 1, node="1.1", step=0, action="click(10, 10)", valid=True, obs_before=H["home"],
        obs_after=H["menu"], reward=0.0, done=False, info={}, duration_s=0.0)
    obs("1.2", ("click(50, 30)",), "home", 1)
    add(ActionExecuted, 1, node="1.2", step=0, action="click(50, 30)", valid=True, obs_before=H["home"],
        obs_after=H["home"], reward=0.0, done=False, info={}, duration_s=0.0)
    call("1", "judge", 0, "[0.4, -0.2]", 1)
    add(NodeEvaluated, 1, node="1", judge="comparative", children=("1.1", "1.2"), scores=(0.4, -0.2),
        reasons=("the menu opened", "no visible change"), errors=(False, False))
    add(Backpropagated, 1, node="1", value=0.4, updates=(NodeUpdate(node="1", q_before=-1.0, n_before=0, q_after=0.4,
                                                                   n_after=1),))
    call("1.1", "reflect", 0, "CASE: on_track", 1)
    add(ReflectionMade, 1, node="1.1", case="on_track", text="fine", alerts=())
    call("1.1", "plan", 0, "done", 1)
    call("1.1", "ground", 0, "done()", 1)
    add(NodeExpanded, 1, node="1.1", candidates=(
        Candidate(slot=0, action="done()", key="done()", plan="p", duplicate_of=None, child="1.1.1"),))
    obs("1.1.1", ("click(10, 10)", "done()"), "menu", 1)
    add(ActionExecuted, 1, node="1.1.1", step=0, action="done()", valid=True, obs_before=H["menu"],
        obs_after=H["menu"], reward=0.0, done=True, info={}, duration_s=0.0)
    call("1.1", "judge", 0, f"[{final_score}]", 1)
    add(NodeEvaluated, 1, node="1.1", judge="comparative", children=("1.1.1",), scores=(final_score,),
        reasons=("the task looks complete",), errors=(False,))
    add(Backpropagated, 1, node="1.1", value=0.8, updates=(
        NodeUpdate(node="1", q_before=0.4, n_before=1, q_after=0.8, n_after=2),
        NodeUpdate(node="1.1", q_before=0.4, n_before=1, q_after=0.8, n_after=2)))
    add(IterationFinished, 1, tree_size=4, best_value=0.8, best_path=("1", "1.1", "1.1.1"))
    if abandon:
        add(NodeSelected, 2, path=("1", "1.2"), steps=(SelectionStep(node="1", candidates=(
            CandidateStat(node="1.1", q=0.8, n=2, q_max=0.8, uct=None, selectable=False),
            CandidateStat(node="1.2", q=-0.2, n=1, q_max=-0.2, uct=0.1, selectable=True)), winner="1.2"),),
            leaf="1.2")
        call("1.2", "plan", 0, "", 2, src="skipped")
        add(NodeExpanded, 2, node="1.2", candidates=(), abandoned=True, reason="plan call skipped (key 0123)")
        add(IterationFinished, 2, tree_size=4, best_value=0.8, best_path=("1", "1.1", "1.1.1"))
    last = out[-1].iteration
    add(RunFinished, last, outcome=outcome, stop_reason="budget", score=1.0 if outcome == "success" else 0.0,
        final_path=("1", "1.1", "1.1.1"),
        final_actions=("click(10, 10)", "done()"), totals={"llm_calls": 9}, error=None)
    return out


def chain_events(steps: list[tuple[str, str]], *, expected_steps: int = 2, alerts: dict[str, tuple[str, ...]] | None = None,
                 outcome: str = "failure") -> list[Event]:
    """A single path 1 → 1.1 → 1.1.1 …, one (action, screen) per step, each judged 0.3; ``alerts`` maps a
    node to the alerts its reflection raised."""
    out: list[Event] = []

    def add(cls: type[Event], iteration: int, **kw: object) -> None:
        out.append(cls(seq=len(out), iteration=iteration, **kw))

    add(RunStarted, 0, run_id="chain", task={"id": "planted/chain", "instruction": "walk", "expected_steps": expected_steps},
        config={"dedup_px": 10}, options={}, seed=0, versions={})
    add(ObservationCaptured, 0, node="1", prefix=(), screenshot=H["home"], size=1, width=64, height=40,
        a11y_digest="", a11y_text="")
    node, screen, prefix = "1", "home", ()
    for action, after in steps:
        child = f"{node}.1"
        add(NodeExpanded, 1, node=node, candidates=(
            Candidate(slot=0, action=action, key=action, plan="p", duplicate_of=None, child=child),))
        prefix = (*prefix, action)
        add(ObservationCaptured, 1, node=child, prefix=prefix, screenshot=H[after], size=1, width=64, height=40,
            a11y_digest="", a11y_text="")
        add(ActionExecuted, 1, node=child, step=0, action=action, valid=True, obs_before=H[screen],
            obs_after=H[after], reward=0.0, done=False, info={}, duration_s=0.0)
        add(NodeEvaluated, 1, node=node, judge="comparative", children=(child,), scores=(0.3,), reasons=("",),
            errors=(False,))
        if child in (alerts or {}):
            add(ReflectionMade, 1, node=child, case="off_track", text="deep", alerts=alerts[child])
        node, screen = child, after
    path = tuple(node.split(".")[:1]) + tuple(".".join(node.split(".")[:i]) for i in range(2, node.count(".") + 2))
    add(RunFinished, 1, outcome=outcome, stop_reason="budget", score=0.0, final_path=path,
        final_actions=prefix, totals={}, error=None)
    return out


def write_planted(path: Path, events: list[Event] | None = None) -> Path:
    events = planted_events() if events is None else events
    with McapRecorder(path) as rec:
        for data in SCREENS.values():
            rec.put_image(sha(data), data)
        for e in events:
            rec.emit(e)
    return path


# ---- a tiny agent run ------------------------------------------------------------------------
LAMP_TASK = TaskSpec(id="toy/lamp/switch-and-confirm", instruction="Switch the lamp on and confirm it.",
                     environment="toy", domain="lamp", difficulty="easy", expected_steps=2)


class LampEnvironment:
    """'Switch' toggles the lamp (the screen changes); 'Help' does nothing. The task also needs a
    confirmation this screen cannot give, so the evaluator always fails it."""

    native_snapshot = False
    deterministic = True

    def __init__(self) -> None:
        self.on = False

    def _elements(self) -> list[A11yNode]:
        return [A11yNode(role="window", name="Lamp", x=0, y=0, w=200, h=120),
                A11yNode(role="push-button", name="Switch", x=20, y=40, w=60, h=30),
                A11yNode(role="push-button", name="Help", x=120, y=40, w=60, h=30),
                A11yNode(role="label", name=f"Lamp: {'on' if self.on else 'off'}", x=20, y=90, w=100, h=20)]

    def _obs(self) -> Observation:
        img = Image.new("RGB", (200, 120), (250, 240, 120) if self.on else (60, 60, 70))
        draw = ImageDraw.Draw(img)
        for n in self._elements()[1:]:
            draw.rectangle([n.x, n.y, n.x + n.w, n.y + n.h], outline=(0, 0, 0))
            draw.text((n.x + 4, n.y + 4), n.name, fill=(0, 0, 0))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        return Observation(screenshot=buf.getvalue(), a11y_tree=format_tree(self._elements()),
                           instruction=LAMP_TASK.instruction, width=200, height=120)

    def reset(self, task: TaskSpec, seed: int) -> Observation:
        self.on = False
        return self._obs()

    def step(self, action: str) -> StepResult:
        a = try_parse_action(action)
        if a is not None and a.name == "click" and 20 <= a.args[0] < 80 and 40 <= a.args[1] < 70:
            self.on = not self.on
        return StepResult(observation=self._obs(), done=bool(a and a.terminal))

    def evaluate(self) -> float:
        return 0.0

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        obs = self.reset(LAMP_TASK, 0)
        for action in prefix:
            obs = self.step(action).observation
        return obs

    def close(self) -> None:
        pass


class OverconfidentModel:
    """From the root: sample 0 clicks Help (ineffective), sample 1 clicks Switch. After that it declares
    done(), and its judge scores done() 0.95, so the search accepts a terminal the evaluator fails."""

    model = "overconfident"

    def complete(self, request: LLMRequest) -> LLMResponse:
        root = request.node == "1"
        if request.purpose == "plan":
            step = ("Click the push-button 'Help'." if request.sample == 0 else "Click the push-button 'Switch'.")
            return LLMResponse(text=f"(Next step) {step if root else 'The task is complete: declare it done.'}")
        if request.purpose == "ground":
            action = ("click(150, 55)" if request.sample == 0 else "click(50, 55)") if root else "done()"
            return LLMResponse(text=f"```python\n{action}\n```")
        if request.purpose == "judge":
            n = request.messages[1]["content"][0]["text"].count("### Candidate")
            return LLMResponse(text=json.dumps([0.1, 0.6][:n] if root else [0.95] * n))
        if request.purpose == "narrate":
            return LLMResponse(text="(answer)\n- something changed")
        return LLMResponse(text="CASE: on_track\nfine")


def record_lamp(path: Path) -> Path:
    with McapRecorder(path) as rec:
        run_search(LAMP_TASK, SearchConfig(iterations=2, expansion=2), OverconfidentModel(), rec,
                   options=RunOptions(output=str(path)), env_factory=LampEnvironment)
    return path
