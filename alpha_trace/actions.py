"""The action language shared by every environment: parsing, canonical text, and φ.

An action string is one Python-style call, for example ``click(300, 450)`` or
``hotkey('ctrl', 'l')``. ``pyautogui.`` and ``agent.`` prefixes are accepted and dropped.
φ (``normalise``/``same_function``) maps an action to its functional form so that siblings
that would do the same thing are proposed only once.
"""

from __future__ import annotations

import ast
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from alpha_trace.errors import ActionSyntaxError

T = TypeVar("T")

__all__ = [
    "Action",
    "ACTION_NAMES",
    "POINTER_ACTIONS",
    "TERMINAL_ACTIONS",
    "parse_action",
    "try_parse_action",
    "read_for_environment",
    "off_screen",
    "normalise",
    "same_function",
    "split_actions",
    "CODE_AGENT",
    "CODE_AGENT_ELSEWHERE",
]

# name -> the argument kinds it takes ("int" coordinates/amounts, "str" text)
_SIGNATURES: dict[str, tuple[str, ...] | None] = {
    "click": ("int", "int"),
    "double_click": ("int", "int"),
    "right_click": ("int", "int"),
    "moveTo": ("int", "int"),
    "dragTo": ("int", "int"),
    "write": ("str",),
    "press": ("str",),
    "hotkey": None,  # one or more str
    "scroll": ("int",),
    "wait": (),
    "done": (),
    "fail": (),
    "call_code_agent": ("str",),  # the planner's second agent (alpha_trace/code): runs programs, not GUI input
}
_ALIASES = {"doubleClick": "double_click", "rightClick": "right_click", "typewrite": "write",
            "type": "write", "move_to": "moveTo", "drag_to": "dragTo"}
ACTION_NAMES: tuple[str, ...] = tuple(_SIGNATURES)
POINTER_ACTIONS: frozenset[str] = frozenset({"click", "double_click", "right_click", "moveTo", "dragTo"})
TERMINAL_ACTIONS: frozenset[str] = frozenset({"done", "fail"})
CODE_AGENT = "call_code_agent"
# what an environment says when it is handed call_code_agent itself (the search runs the code agent,
# where the environment has a code surface; a desktop never executes the call as input)
CODE_AGENT_ELSEWHERE = ("call_code_agent is not offered here: this environment has no code surface "
                        "(browser tasks have none); use GUI actions")


@dataclass(frozen=True, slots=True, kw_only=True)
class Action:
    """One atomic action: a command name and its arguments."""

    name: str
    args: tuple[int | str, ...] = ()

    @property
    def point(self) -> tuple[int, int] | None:
        """The screen point a pointer action targets, else None."""
        if self.name in POINTER_ACTIONS:
            return int(self.args[0]), int(self.args[1])
        return None

    @property
    def terminal(self) -> bool:
        return self.name in TERMINAL_ACTIONS

    def text(self) -> str:
        """Canonical text: ints bare, strings single-quoted with repr escaping."""
        parts = [repr(a) if isinstance(a, str) else str(int(a)) for a in self.args]
        return f"{self.name}({', '.join(parts)})"

    def __str__(self) -> str:
        return self.text()


def _literal(node: ast.expr, text: str) -> int | str:
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str)) and not isinstance(node.value, bool):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Constant):
        value = node.operand.value
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return -value
    raise ActionSyntaxError(text, "arguments must be numbers or quoted strings")


@functools.lru_cache(maxsize=8192)
def parse_action(text: str) -> Action:
    """Parse one action string; raise ActionSyntaxError naming what is wrong (cached: the same few
    actions recur in every prompt and table; an Action is immutable)."""
    src = text.strip()
    if not src:
        raise ActionSyntaxError(text, "empty")
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError:
        raise ActionSyntaxError(text, "not a call such as click(300, 450)") from None
    call = tree.body
    if not isinstance(call, ast.Call) or call.keywords:
        raise ActionSyntaxError(text, "not a call with positional arguments")
    func = call.func
    if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name) and func.value.id in ("pyautogui", "agent"):
        name = func.attr
    elif isinstance(func, ast.Name):
        name = func.id
    else:
        raise ActionSyntaxError(text, "unknown command")
    name = _ALIASES.get(name, name)
    if name not in _SIGNATURES:
        raise ActionSyntaxError(text, f"unknown command {name!r}; known: {', '.join(ACTION_NAMES)}")
    values = [_literal(a, text) for a in call.args]
    sig = _SIGNATURES[name]
    if sig is None:
        if not values or not all(isinstance(v, str) for v in values):
            raise ActionSyntaxError(text, "hotkey takes one or more quoted key names")
        return Action(name=name, args=tuple(values))
    if len(values) != len(sig):
        raise ActionSyntaxError(text, f"{name} takes {len(sig)} argument(s), got {len(values)}")
    args: list[int | str] = []
    for kind, value in zip(sig, values):
        if kind == "int":
            if isinstance(value, str):
                raise ActionSyntaxError(text, f"{name} takes numbers")
            args.append(int(round(value)))
        else:
            if not isinstance(value, str):
                raise ActionSyntaxError(text, f"{name} takes a quoted string")
            args.append(value)
    return Action(name=name, args=tuple(args))


def try_parse_action(text: str) -> Action | None:
    """Parse, or None when the text is not an action."""
    try:
        return parse_action(text)
    except ActionSyntaxError:
        return None


def read_for_environment(text: str, read: Callable[[str], T] = parse_action) -> tuple[T | None, dict[str, Any]]:
    """An action as an environment reads it (``read``: ``parse_action``, or its own translation), or None
    and the ``invalid_action`` info every environment reports for text it cannot read. Anything ``read``
    raises is a bad action, never an environment failure (``click(1e999, 0)`` overflows ``int()``)."""
    try:
        parsed = try_parse_action(text)
        if parsed is not None and parsed.name == CODE_AGENT:
            return None, {"invalid_action": CODE_AGENT_ELSEWHERE}
        return read(text), {}
    except ActionSyntaxError as err:
        return None, {"invalid_action": err.reason}
    except Exception as err:  # noqa: BLE001 - still only a bad action
        return None, {"invalid_action": f"cannot be read ({type(err).__name__})"}


def off_screen(point: tuple[int, int] | None, width: int, height: int) -> bool:
    """True when a pointer action's point lies outside a width x height screen (environments then do nothing)."""
    return point is not None and not (0 <= point[0] < width and 0 <= point[1] < height)


def split_actions(code: str) -> tuple[str, ...]:
    """Split grounded code into atomic action strings, one per non-empty, non-comment line."""
    lines = []
    for raw in code.replace(";", "\n").splitlines():
        line = raw.strip()
        if line and not line.startswith("#") and not line.startswith("```"):
            lines.append(line)
    return tuple(lines)


@functools.lru_cache(maxsize=8192)
def normalise(text: str) -> str:
    """φ's key for an action string: canonical, whitespace- and quote-insensitive (cached, as parsing is).

    Coordinates stay exact here; ``same_function`` applies the pixel tolerance. An
    unparseable string normalises to its whitespace-collapsed text so that repeats still merge.
    """
    action = try_parse_action(text)
    if action is None:
        return "invalid:" + " ".join(text.split())
    if action.name == CODE_AGENT:  # one instruction, however it is spaced or capitalised
        return Action(name=CODE_AGENT, args=(" ".join(str(action.args[0]).split()).lower().rstrip(" ."),)).text()
    if action.name in ("write", "press"):
        value = " ".join(str(action.args[0]).split())
        if action.name == "press":
            value = value.lower()
        return Action(name=action.name, args=(value,)).text()
    if action.name == "hotkey":
        keys = sorted(" ".join(str(k).split()).lower() for k in action.args)
        return Action(name="hotkey", args=tuple(keys)).text()
    return action.text()


def same_function(a: str, b: str, dedup_px: int) -> bool:
    """True when two action strings do the same thing (φ(a) == φ(b) within dedup_px)."""
    pa, pb = try_parse_action(a), try_parse_action(b)
    if pa is None or pb is None:
        return normalise(a) == normalise(b)
    if pa.point is not None and pb.point is not None:
        if pa.name != pb.name:
            return False
        (ax, ay), (bx, by) = pa.point, pb.point
        return max(abs(ax - bx), abs(ay - by)) <= dedup_px
    return normalise(a) == normalise(b)
