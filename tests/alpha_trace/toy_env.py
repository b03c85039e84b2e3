"""A small environment defined only inside the tests, unknown to the scripted model."""

from __future__ import annotations

import io

from PIL import Image, ImageDraw

from alpha_trace.a11y import A11yNode, format_tree
from alpha_trace.actions import try_parse_action
from alpha_trace.env import Observation, StepResult, TaskSpec

TOY_TASK = TaskSpec(id="toy/garden/enable-sprinkler", instruction="Turn on the Sprinkler schedule for the garden.",
                    environment="toy", domain="garden", difficulty="easy", expected_steps=3)


class ToyEnvironment:
    """Main screen with a 'Preferences' button; the preferences panel holds check boxes; 'Apply' commits."""

    native_snapshot = False
    deterministic = True

    def __init__(self) -> None:
        self.evaluations = 0
        self.steps = 0
        self._task = TOY_TASK
        self._seed = 0
        self._state: dict = {}

    def _elements(self) -> list[A11yNode]:
        s = self._state
        nodes = [A11yNode(role="window", name="Garden Manager", x=0, y=0, w=640, h=400),
                 A11yNode(role="push-button", name="Preferences", x=20, y=40, w=120, h=30),
                 A11yNode(role="push-button", name="Help", x=160, y=40, w=80, h=30),
                 A11yNode(role="push-button", name="Water now", x=260, y=40, w=100, h=30),
                 A11yNode(role="label", name=f"Sprinkler: {'on' if s['applied'] else 'off'}", x=20, y=360, w=200, h=20)]
        if s["panel"]:
            nodes += [A11yNode(role="dialog", name="Preferences", x=100, y=100, w=400, h=220),
                      A11yNode(role="check-box", name="Sprinkler schedule", states=("checked",) if s["box"] else (),
                               x=120, y=140, w=200, h=24),
                      A11yNode(role="check-box", name="Garden lights", states=("checked",) if s["lights"] else (),
                               x=120, y=180, w=200, h=24),
                      A11yNode(role="push-button", name="Apply", x=300, y=270, w=80, h=30),
                      A11yNode(role="push-button", name="Cancel", x=400, y=270, w=80, h=30)]
        return nodes

    def _obs(self) -> Observation:
        img = Image.new("RGB", (640, 400), (235, 235, 240))
        draw = ImageDraw.Draw(img)
        for n in self._elements():
            draw.rectangle([n.x, n.y, n.x + n.w, n.y + n.h], outline=(40, 40, 40))
            draw.text((n.x + 4, n.y + 4), n.name + (" [x]" if "checked" in n.states else ""), fill=(0, 0, 0))
        buf = io.BytesIO()
        img.save(buf, format="PNG", compress_level=1)
        return Observation(screenshot=buf.getvalue(), a11y_tree=format_tree(self._elements()),
                           instruction=self._task.instruction, width=640, height=400)

    def reset(self, task: TaskSpec, seed: int) -> Observation:
        self._task, self._seed = task, seed
        self._state = {"panel": False, "box": False, "lights": False, "applied": False, "last": ""}
        return self._obs()

    def step(self, action: str) -> StepResult:
        self.steps += 1
        s = self._state
        a = try_parse_action(action)
        s["last"] = a.name if a else ""
        if a is not None and a.name == "click":
            hit = next((n for n in reversed(self._elements()) if n.x <= a.args[0] < n.x + n.w and n.y <= a.args[1] < n.y + n.h), None)
            name = hit.name if hit else ""
            if s["panel"]:
                if name == "Sprinkler schedule":
                    s["box"] = not s["box"]
                elif name == "Garden lights":
                    s["lights"] = not s["lights"]
                elif name == "Apply":
                    s["applied"], s["panel"] = s["box"], False
                elif name == "Cancel":
                    s["panel"], s["box"] = False, s["applied"]
            elif name == "Preferences":
                s["panel"] = True
        return StepResult(observation=self._obs(), done=bool(a and a.terminal))

    def evaluate(self) -> float:
        self.evaluations += 1
        return 1.0 if self._state["applied"] and not self._state["lights"] else 0.0

    def restore(self, prefix: tuple[str, ...]) -> Observation:
        obs = self.reset(self._task, self._seed)
        for action in prefix:
            obs = self.step(action).observation
        return obs

    def close(self) -> None:
        pass
