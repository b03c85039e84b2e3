"""Events: the past-tense facts a search emits, and their JSON codec.

The event stream is the contract between the search and everything downstream (recorder,
replay, viz, analysis). Each event carries a deterministic ``seq`` and its ``iteration``.
``to_dict``/``from_dict`` are exact inverses on every event kind; ``comparable`` drops the
fields the determinism rules leave out of comparisons.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass
from typing import Any, Callable

__all__ = [
    "Event",
    "CandidateStat",
    "SelectionStep",
    "Candidate",
    "NodeUpdate",
    "RunStarted",
    "ObservationCaptured",
    "NodeSelected",
    "LLMCalled",
    "NodeExpanded",
    "ActionExecuted",
    "CodeExecuted",
    "NodeEvaluated",
    "ReflectionMade",
    "Backpropagated",
    "IterationFinished",
    "RunFinished",
    "EVENT_TYPES",
    "VOLATILE_FIELDS",
    "kind_of",
    "to_dict",
    "from_dict",
    "comparable",
]

_F = dict(frozen=True, slots=True, kw_only=True)


@dataclass(**_F)
class Event:
    """Base of every event."""

    seq: int
    iteration: int


# ---- nested records -------------------------------------------------------------------
@dataclass(**_F)
class CandidateStat:
    """One child's statistics at a selection step."""

    node: str
    q: float
    n: int
    q_max: float
    uct: float | None  # None when the child cannot be selected
    selectable: bool


@dataclass(**_F)
class SelectionStep:
    """One level of the selection descent: every child considered, and the winner."""

    node: str
    candidates: tuple[CandidateStat, ...]
    winner: str | None


@dataclass(**_F)
class Candidate:
    """One of the K proposals of an expansion."""

    slot: int
    action: str  # first atomic action, as grounded
    key: str  # φ's normalised key of that action
    plan: str
    duplicate_of: int | None  # slot of the admitted sibling it duplicates
    child: str | None  # node id given to an admitted candidate


@dataclass(**_F)
class NodeUpdate:
    """One node's statistics before and after a backup."""

    node: str
    q_before: float
    n_before: int
    q_after: float
    n_after: int


# ---- events --------------------------------------------------------------------------
@dataclass(**_F)
class RunStarted(Event):
    run_id: str
    task: dict[str, Any]
    config: dict[str, Any]
    options: dict[str, Any]
    seed: int
    versions: dict[str, str]
    # the environment's code surface as the planner was told it ({} : none; traces before it: none)
    code_surface: dict[str, Any] = dataclasses.field(default_factory=dict)


@dataclass(**_F)
class ObservationCaptured(Event):
    node: str
    prefix: tuple[str, ...]  # every atomic action from the root's reset to this state
    screenshot: str  # sha256 of the PNG bytes
    size: int
    width: int
    height: int
    a11y_digest: str
    a11y_text: str


@dataclass(**_F)
class NodeSelected(Event):
    path: tuple[str, ...]
    steps: tuple[SelectionStep, ...]
    leaf: str


@dataclass(**_F)
class LLMCalled(Event):
    key: str
    purpose: str
    source: str
    model: str
    node: str
    sample: int
    chunk_step: int
    attempt: int
    messages: tuple[dict[str, Any], ...]
    params: dict[str, Any]
    response: str
    usage: dict[str, int]
    latency_s: float
    finish_reason: str
    error: str | None


@dataclass(**_F)
class NodeExpanded(Event):
    node: str
    candidates: tuple[Candidate, ...]
    abandoned: bool = False
    reason: str = ""


@dataclass(**_F)
class ActionExecuted(Event):
    node: str
    step: int
    action: str
    valid: bool
    obs_before: str
    obs_after: str
    reward: float
    done: bool
    info: dict[str, Any]
    duration_s: float


@dataclass(**_F)
class CodeExecuted(Event):
    """One step of a code-agent run (alpha_trace/code): the program a ``code`` call returned and what
    running it in the environment gave. A step whose answer only declared the job done has no program
    (``program`` empty, ``exit_status`` None). ``stop`` is set on a run's last step: ``done``,
    ``errors`` (the error budget), ``max_code_steps``."""

    node: str  # the call_code_agent node
    step: int
    program: str
    language: str  # "sim-shell", "python", "bash"
    stdout: str
    stderr: str
    exit_status: int | None
    duration_s: float
    stdout_cut: bool = False  # output past the stated limit was dropped
    stderr_cut: bool = False
    limit: str = ""  # what stopped the program early: "" or the limit that did ("commands", "time")
    changed: bool | None = None  # whether the program changed the environment's state (None: cannot tell)
    obs_before: str = ""
    obs_after: str = ""
    stop: str = ""
    summary: str = ""  # the agent's own account, on the step that said done


@dataclass(**_F)
class NodeEvaluated(Event):
    node: str  # the parent whose children were judged
    judge: str
    children: tuple[str, ...]
    scores: tuple[float, ...]
    reasons: tuple[str, ...]
    errors: tuple[bool, ...]


@dataclass(**_F)
class ReflectionMade(Event):
    node: str
    case: str  # "off_track", "on_track" or "done"
    text: str
    alerts: tuple[str, ...]


@dataclass(**_F)
class Backpropagated(Event):
    node: str  # the expanded node
    value: float  # V_new
    updates: tuple[NodeUpdate, ...]


@dataclass(**_F)
class IterationFinished(Event):
    tree_size: int
    best_value: float
    best_path: tuple[str, ...]


@dataclass(**_F)
class RunFinished(Event):
    outcome: str  # success, failure, error, unknown (no evaluator could score the final path)
    stop_reason: str  # accepted, exhausted, depth_limit, budget, error, interrupted
    score: float | None
    final_path: tuple[str, ...]
    final_actions: tuple[str, ...]
    totals: dict[str, Any]
    error: str | None = None  # what ended the run (``Kind: summary``)
    # the error's whole message when it says more (a miss's nearest recordings): it depends on what the
    # replay's cache held, so comparisons leave it out
    error_detail: str | None = None


EVENT_TYPES: dict[str, type[Event]] = {
    cls.__name__: cls
    for cls in (RunStarted, ObservationCaptured, NodeSelected, LLMCalled, NodeExpanded, ActionExecuted,
                CodeExecuted, NodeEvaluated, ReflectionMade, Backpropagated, IterationFinished, RunFinished)
}

# Fields left out of every comparison (determinism rules): wall clock, run id, versions, options,
# and where an answer came from (a replay serves from cache what the recording got live; coverage
# reports the sources instead).
VOLATILE_FIELDS: dict[str, frozenset[str]] = {
    "RunStarted": frozenset({"run_id", "versions", "options"}),
    "LLMCalled": frozenset({"latency_s", "source"}),
    "ActionExecuted": frozenset({"duration_s"}),
    "CodeExecuted": frozenset({"duration_s"}),
    "RunFinished": frozenset({"error_detail"}),
}
_VOLATILE_TOTALS = frozenset({"wall_s", "llm_latency_s", "by_source"})


def kind_of(event: Event) -> str:
    return type(event).__name__


_ATOMS = frozenset({str, int, float, bool, type(None)})
_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def _encode(value: Any) -> Any:
    # The exact built-in types first, by identity (an event is mostly strings, lists and dicts:
    # prompts), then the general rules for dataclasses and subclasses.
    t = type(value)
    if t in _ATOMS:
        return value
    if t is dict:
        return {k if type(k) is str else str(k): _encode(v) for k, v in value.items()}
    if t is list or t is tuple:
        return [_encode(v) for v in value]
    names = _FIELD_NAMES.get(t)
    if names is None and dataclasses.is_dataclass(value) and not isinstance(value, type):
        names = _FIELD_NAMES.setdefault(t, tuple(f.name for f in dataclasses.fields(value)))
    if names is not None:
        return {name: _encode(getattr(value, name)) for name in names}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    return value


def to_dict(event: Event) -> dict[str, Any]:
    """JSON-ready dict with a ``kind`` field."""
    out = _encode(event)
    out["kind"] = kind_of(event)
    return out


# Decoding: each class's field converters are worked out once from its type hints (walking the
# hints for every value made decoding the slowest part of reading a trace).
_Converter = Callable[[Any], Any]
_MISSING = object()


def _nullable(conv: _Converter) -> _Converter:
    return lambda v: None if v is None else conv(v)


def _converter(tp: Any) -> _Converter | None:
    """A function mapping a JSON value to the field's Python value (None: the value as it is)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return _converter(args[0]) if len(args) == 1 else None
    if origin is tuple:
        inner = _converter(typing.get_args(tp)[0])
        if inner is None:
            return _nullable(tuple)
        item = _nullable(inner)
        return _nullable(lambda v: tuple(item(x) for x in v))
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return _nullable(_dataclass_decoder(tp))
    if tp is float:
        return _nullable(lambda v: float(v) if isinstance(v, int) else v)
    return None


def _dataclass_decoder(cls: type) -> _Converter:
    """A function building ``cls`` from its JSON dict, written out once for the class: each field read
    by name (a missing one takes its default, or raises KeyError when it has none; unknown keys are
    ignored), converted, and stored through its slot, as the frozen dataclass's ``__init__`` would
    store it. Building the keyword dict and going through ``__init__`` was most of decoding an event."""
    hints = typing.get_type_hints(cls)
    fields = dataclasses.fields(cls)
    if hasattr(cls, "__post_init__") or not all(f.init for f in fields) or "__slots__" not in cls.__dict__:
        return _keyword_decoder(cls, hints)
    ns: dict[str, Any] = {"_new": object.__new__, "_cls": cls, "_M": _MISSING}
    body = ["def build(d):", "    o = _new(_cls)", "    get = d.get"]
    for i, f in enumerate(fields):
        ns[f"_s{i}"] = getattr(cls, f.name).__set__  # the slot's own setter: a frozen class refuses setattr
        if f.default is not dataclasses.MISSING:
            ns[f"_d{i}"], default = f.default, f"_d{i}"
        elif f.default_factory is not dataclasses.MISSING:
            ns[f"_d{i}"], default = f.default_factory, f"_d{i}()"
        else:
            default = None
        if default is None:
            value = f"d[{f.name!r}]"
        else:
            body.append(f"    v = get({f.name!r}, _M)")
            value = f"({default} if v is _M else v)"
        conv = _converter(hints[f.name])
        if conv is not None:
            ns[f"_c{i}"], value = conv, f"_c{i}({value})"
        body.append(f"    _s{i}(o, {value})")
    body.append("    return o")
    exec("\n".join(body), ns)  # noqa: S102 - the text is made here from the class's own field names
    return ns["build"]


def _keyword_decoder(cls: type, hints: dict[str, Any]) -> _Converter:
    """The general way, through ``__init__`` (a class with ``__post_init__`` or fields set after it)."""
    plan = [(f.name, _converter(hints[f.name])) for f in dataclasses.fields(cls) if f.init]

    def build(value: dict[str, Any]) -> Any:
        return cls(**{name: (v if conv is None else conv(v)) for name, conv in plan
                      if (v := value.get(name, _MISSING)) is not _MISSING})
    return build


_DECODERS: dict[str, _Converter] = {}


def from_dict(data: dict[str, Any]) -> Event:
    """Inverse of ``to_dict``; raises KeyError for an unknown kind."""
    kind = data["kind"]
    decoder = _DECODERS.get(kind)
    if decoder is None:
        decoder = _DECODERS[kind] = _dataclass_decoder(EVENT_TYPES[kind])
    return decoder(data)


def comparable(event: Event | dict[str, Any]) -> dict[str, Any]:
    """The event as a dict without the fields that comparisons leave out."""
    data = to_dict(event) if isinstance(event, Event) else dict(event)
    for name in VOLATILE_FIELDS.get(data["kind"], ()):
        data.pop(name, None)
    if data["kind"] == "RunFinished" and isinstance(data.get("totals"), dict):
        data["totals"] = {k: v for k, v in data["totals"].items() if k not in _VOLATILE_TOTALS}
    return data
