"""A tiny scripted user for the simulator's tests: finds elements by name in the a11y tree."""

from __future__ import annotations

from alpha_trace.a11y import A11yNode, parse_tree
from alpha_trace.env import Observation, StepResult
from alpha_trace.envs.sim import SimEnvironment, get_sim_task

__all__ = ["Driver"]


class Driver:
    """Drives one SimEnvironment, recording every action string it sends."""

    def __init__(self, task_id: str, seed: int = 0, resolution: tuple[int, int] = (1280, 800)) -> None:
        self.env = SimEnvironment(resolution)
        self.task = get_sim_task(task_id)
        self.seed = seed
        self.obs: Observation = self.env.reset(self.task, seed)
        self.actions: list[str] = []
        self.results: list[StepResult] = []

    def nodes(self) -> list[A11yNode]:
        return parse_tree(self.obs.a11y_tree)

    def find(self, name: str, role: str | None = None, inside: str | None = None) -> A11yNode | None:
        """The last (topmost) matching element, optionally inside the dialog named ``inside``."""
        nodes = self.nodes()
        box = None
        if inside is not None:
            box = next((n for n in reversed(nodes) if n.role == "dialog" and n.name == inside), None)
            if box is None:
                return None
        hits = [n for n in nodes if n.name == name and (role is None or n.role == role)
                and (box is None or (box.x <= n.x < box.x + box.w and box.y <= n.y < box.y + box.h))]
        return hits[-1] if hits else None

    def need(self, name: str, role: str | None = None, inside: str | None = None) -> A11yNode:
        node = self.find(name, role, inside)
        if node is None:
            raise AssertionError(f"no {role or 'element'} named {name!r} on screen:\n{self.obs.a11y_tree}")
        return node

    def do(self, action: str) -> StepResult:
        result = self.env.step(action)
        self.actions.append(action)
        self.results.append(result)
        self.obs = result.observation
        return result

    def click(self, name: str, role: str | None = None, *, inside: str | None = None,
              kind: str = "click") -> StepResult:
        x, y = self.need(name, role, inside).center
        return self.do(f"{kind}({x}, {y})")

    def write(self, text: str) -> StepResult:
        return self.do(f"write({text!r})")

    def press(self, key: str) -> StepResult:
        return self.do(f"press({key!r})")

    def scroll_to(self, name: str, role: str, pane: str, *, pane_role: str = "list") -> None:
        """Scroll the named pane down until the element is on screen."""
        hovering = False
        for _ in range(12):
            if self.find(name, role) is not None:
                return
            if not hovering:
                x, y = self.need(pane, pane_role).center
                self.do(f"moveTo({x}, {y})")
                hovering = True
            self.do("scroll(-3)")
        raise AssertionError(f"{name!r} never scrolled into view")

    def near(self, name: str, role: str, anchor: str) -> A11yNode:
        """The element called ``name`` on the same row as the element called ``anchor``."""
        row = self.need(anchor)
        hits = [n for n in self.nodes() if n.name == name and n.role == role and abs(n.center[1] - row.center[1]) < 26]
        assert hits, f"no {name!r} beside {anchor!r}"
        return hits[0]

    def score(self) -> float:
        return self.env.evaluate()
