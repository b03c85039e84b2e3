"""pandas DataFrames of a run's events: nodes, LLM calls, iterations and selection steps."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from alpha_trace.events import (ActionExecuted, Event, IterationFinished, LLMCalled, NodeExpanded, NodeSelected,
                                ObservationCaptured)
from alpha_trace.reducer import TreeReducer

__all__ = ["ROOT", "NODE_COLUMNS", "CALL_COLUMNS", "ITERATION_COLUMNS", "SELECTION_COLUMNS", "image_refs",
           "node_table", "nodes_frame", "calls_frame", "iterations_frame", "selections_frame"]

ROOT = "1"  # the tree's root; children are "1.1", "1.2", grandchildren "1.1.1"

# column -> dtype; object columns hold strings, None, or tuples of strings
NODE_COLUMNS = {"id": object, "parent": object, "depth": "int64", "iteration": "int64", "actions": object,
                "key": object, "q": "float64", "n": "int64", "value": "float64", "screenshot": object,
                "terminal": bool, "on_final_path": bool}
CALL_COLUMNS = {"key": object, "purpose": object, "source": object, "model": object, "node": object,
                "sample": "int64", "prompt_tokens": "int64", "completion_tokens": "int64", "latency_s": "float64",
                "error": object, "iteration": "int64", "seq": "int64"}
ITERATION_COLUMNS = {"iteration": "int64", "tree_size": "int64", "best_value": "float64", "best_path": object,
                     "calls": "int64", "nodes_created": "int64"}
TUPLE_COLUMNS = frozenset({"actions", "best_path"})  # object columns holding tuples of strings
SELECTION_COLUMNS = {"iteration": "int64", "seq": "int64", "depth": "int64", "parent": object, "child": object,
                     "q": "float64", "n": "int64", "q_max": "float64", "uct": "float64", "selectable": bool,
                     "winner": bool}


def columns_frame(data: Mapping[str, Sequence[Any]], columns: dict[str, Any]) -> pd.DataFrame:
    """A frame of ``columns`` (name -> dtype) from one value list per column.

    Each column is made as a numpy array of its dtype and the frame from those, not from a Series per
    column (which pandas aligns on their indexes: 2.3 of the 2.9 ms a 990-row node table took).
    Object columns are wrapped in an object Series, so that pandas keeps them as objects (None stays
    None, tuples stay tuples) instead of inferring its string dtype.

    Raises:
        ValueError or TypeError: a value that is not of its column's dtype (a float or None in an
        integer column, text in a float one).
    """
    out: dict[str, Any] = {}
    for name, dtype in columns.items():
        values = data[name]
        if dtype is object:
            if name in TUPLE_COLUMNS:  # stored as JSON lists
                values = [tuple(v) if isinstance(v, list) else v for v in values]
            out[name] = pd.Series(np.fromiter(values, dtype=object, count=len(values)), dtype=object, copy=False)
        elif dtype == "float64":  # None (e.g. an unselectable child's UCT) becomes NaN
            out[name] = np.array([math.nan if v is None else v for v in values], dtype=np.float64)
        elif dtype == "int64":
            out[name] = _integers(name, values)
        else:
            out[name] = np.array(values, dtype=dtype)
    return pd.DataFrame(out, columns=list(columns), copy=False)


def _integers(name: str, values: Sequence[Any]) -> np.ndarray:
    """An int64 column; numpy alone would truncate a float to fit, as pandas does not."""
    array = np.asarray(values)
    if len(values) and array.dtype.kind not in "ib":
        raise ValueError(f"column {name!r} holds values that are not integers (numpy makes them {array.dtype})")
    return array.astype(np.int64, copy=False)


def _frame(rows: Sequence[dict[str, Any]], columns: dict[str, Any]) -> pd.DataFrame:
    return columns_frame({name: [r[name] for r in rows] for name in columns}, columns)


def image_refs(event: Event) -> list[str]:
    """Every stored screenshot hash an event names, in order, repeats included.

    A prompt's derived images (marked screenshots, zoom crops) are recipes, not stored images: they
    name their source inside the recipe (``alpha_trace.derived.derived_parts``) and are left out here.
    """
    if isinstance(event, ObservationCaptured):
        return [event.screenshot]
    if isinstance(event, ActionExecuted):
        return [h for h in (event.obs_before, event.obs_after) if h]
    if isinstance(event, LLMCalled):
        out = []
        for message in event.messages:
            content = message.get("content")
            for part in content if isinstance(content, list) else ():
                if isinstance(part, dict) and part.get("type") == "image" and isinstance(part.get("sha256"), str):
                    out.append(part["sha256"])
        return out
    return []


def node_table(events: Iterable[Event]) -> dict[str, dict[str, Any]]:
    """Node id -> its row, in creation order, root first.

    Q, N, V and the terminal flag are the tree reducer's (``alpha_trace.reducer``): Q and N start at
    V and 1 when a node is judged and then follow every backup of it; the root keeps Q = NaN, N = 0
    until a backup reaches it. The screenshot is the node's last observation, else its last action's
    after-image.
    """
    events = list(events)
    tree = TreeReducer()
    shots: dict[str, str] = {}
    afters: dict[str, str] = {}
    if events:  # the root exists once the run has started
        tree.node(ROOT)
    for e in events:
        tree.apply(e)
        if isinstance(e, ObservationCaptured):
            shots[e.node] = e.screenshot
        elif isinstance(e, ActionExecuted) and e.obs_after:
            afters[e.node] = e.obs_after
    final = set(tree.final_path)
    return {node.id: {"id": node.id, "parent": node.parent, "depth": node.depth, "iteration": node.created,
                      "actions": tuple(node.actions), "key": node.key, "q": _nan(node.q), "n": node.n,
                      "value": _nan(node.value), "screenshot": shots.get(node.id) or afters.get(node.id),
                      "terminal": node.terminal, "on_final_path": node.id in final}
            for node in tree.nodes.values()}


def _nan(value: float | None) -> float:
    return math.nan if value is None else value


def nodes_frame(events: Iterable[Event]) -> pd.DataFrame:
    """One row per node: id, parent, depth, iteration created, actions, key, final q and n, value V,
    screenshot (hash of the last observation), terminal, on_final_path."""
    return _frame(list(node_table(events).values()), NODE_COLUMNS)


def calls_frame(events: Iterable[Event]) -> pd.DataFrame:
    """One row per LLM call."""
    return _frame([call_row(e) for e in events if isinstance(e, LLMCalled)], CALL_COLUMNS)


def call_row(e: LLMCalled) -> dict[str, Any]:
    """The calls table's row of one LLMCalled."""
    return {"key": e.key, "purpose": e.purpose, "source": e.source, "model": e.model, "node": e.node,
            "sample": e.sample, "prompt_tokens": int(e.usage.get("prompt_tokens", 0)),
            "completion_tokens": int(e.usage.get("completion_tokens", 0)), "latency_s": e.latency_s,
            "error": e.error, "iteration": e.iteration, "seq": e.seq}


def iterations_frame(events: Iterable[Event]) -> pd.DataFrame:
    """One row per finished iteration, with the calls made and nodes created in it."""
    return _frame(iteration_rows(events), ITERATION_COLUMNS)


def iteration_rows(events: Iterable[Event], calls: Mapping[int, int] | None = None) -> list[dict[str, Any]]:
    """The iterations table's rows; ``calls`` (iteration -> LLM calls) when the LLMCalled events
    were counted elsewhere, else they are counted among ``events``."""
    counted = calls is None
    calls = {} if calls is None else dict(calls)
    created: dict[int, int] = {}
    rows = []
    for e in events:
        if isinstance(e, LLMCalled):
            if counted:
                calls[e.iteration] = calls.get(e.iteration, 0) + 1
        elif isinstance(e, NodeExpanded):
            created[e.iteration] = created.get(e.iteration, 0) + sum(c.child is not None for c in e.candidates)
        elif isinstance(e, IterationFinished):
            rows.append({"iteration": e.iteration, "tree_size": e.tree_size, "best_value": e.best_value,
                         "best_path": tuple(e.best_path)})
    for r in rows:
        r.update(calls=calls.get(r["iteration"], 0), nodes_created=created.get(r["iteration"], 0))
    return rows


def selections_frame(events: Iterable[Event]) -> pd.DataFrame:
    """One row per candidate child at each step of each selection descent."""
    rows = [{"iteration": e.iteration, "seq": e.seq, "depth": depth, "parent": step.node, "child": c.node,
             "q": c.q, "n": c.n, "q_max": c.q_max, "uct": c.uct, "selectable": c.selectable,
             "winner": c.node == step.winner}
            for e in events if isinstance(e, NodeSelected)
            for depth, step in enumerate(e.steps) for c in step.candidates]
    return _frame(rows, SELECTION_COLUMNS)
