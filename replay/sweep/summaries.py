"""Summaries of a sweep in the shape of the paper's tables: success rate per cell and per domain, and the
difference of each cell against the base config.

Rates are percentages over the rows whose outcome was evaluated: a row with outcome ``unknown`` (a
final path the recording never evaluated, replayed under ``--env recorded``) is counted apart and
left out of its rate; an ``error`` row counts as a failure. A row without a task (a file given as a
trace that could not be read as one) is no run: the tables leave it out, and ``format_summary`` names it.
"""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from alpha_trace.errors import UsageError

__all__ = ["CELL_COLUMNS", "cell_table", "domain_table", "delta_table", "summary_dict", "format_summary", "base_cell",
           "ALL"]

ALL = "all"
CELL_COLUMNS = ("cell", "runs", "successes", "unknown", "errors", "success_rate", "delta", "nodes", "calls",
                "cached_pct", "depth", "wall_s")


def base_cell(frame: pd.DataFrame, base: str | None = None) -> str:
    """The cell the differences are taken against: ``base``, else the first cell of the frame."""
    cells = _cells(frame)
    if base is None:
        if not cells:
            raise UsageError("a sweep with no rows has no base cell")
        return cells[0]
    if base not in cells:
        raise UsageError(f"--base {base!r} is not a cell of this sweep; its cells: {', '.join(cells)}")
    return base


def _cells(frame: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(str(c) for c in frame["cell"]))


def _runs(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows that are runs: those with a task (a file that could not be read as a trace has none)."""
    return rows[rows["task"].notna()]


def _unreadable(rows: pd.DataFrame) -> list[str]:
    """The files of the rows that are no runs, each once, in row order."""
    return list(dict.fromkeys(str(t) for t in rows[rows["task"].isna()]["trace"]))


def _rate(rows: pd.DataFrame) -> float:
    evaluated = rows[rows["outcome"] != "unknown"]
    if not len(evaluated):
        return math.nan
    return round(100.0 * float(evaluated["success"].sum()) / len(evaluated), 2)


def _mean(series: pd.Series) -> float:
    values = series.astype("float64")
    return round(float(values.mean()), 3) if len(values) else math.nan


def cell_table(frame: pd.DataFrame, base: str | None = None) -> pd.DataFrame:
    """One row per cell (sweep order): runs, successes, unknown and error rows, success rate (%), its
    difference against the base cell in points, and the mean nodes, calls, % of calls served from cache,
    final-path depth and wall seconds."""
    base = base_cell(frame, base)
    rates = {c: _rate(_runs(g)) for c, g in frame.groupby("cell", sort=False)}
    rows = []
    for cell, group in frame.groupby("cell", sort=False):
        group = _runs(group)
        calls = float((group["cached"] + group["live"] + group["skipped"]).sum())
        rows.append({"cell": cell, "runs": len(group), "successes": int(group["success"].sum()),
                     "unknown": int((group["outcome"] == "unknown").sum()),
                     "errors": int((group["outcome"] == "error").sum()), "success_rate": rates[cell],
                     "delta": round(rates[cell] - rates[base], 2), "nodes": _mean(group["nodes"]),
                     "calls": _mean(group["calls"]),
                     "cached_pct": round(100.0 * float(group["cached"].sum()) / calls, 1) if calls else math.nan,
                     "depth": _mean(group["depth"]), "wall_s": _mean(group["wall_s"])})
    return pd.DataFrame(rows, columns=list(CELL_COLUMNS))


def domain_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Success rate (%) with one row per cell and one column per domain, then ``all`` (the paper's Avg.)."""
    domains = sorted(str(d) for d in _runs(frame)["domain"].fillna("unknown").unique())
    rows = []
    for cell, group in frame.groupby("cell", sort=False):
        group = _runs(group)
        by = group.assign(domain=group["domain"].fillna("unknown"))
        row: dict[str, Any] = {"cell": cell}
        row.update({d: _rate(by[by["domain"] == d]) for d in domains})
        row[ALL] = _rate(group)
        rows.append(row)
    return pd.DataFrame(rows, columns=["cell", *domains, ALL])


def delta_table(frame: pd.DataFrame, base: str | None = None) -> pd.DataFrame:
    """``domain_table`` less the base cell's row: each cell's difference in points, per domain and overall."""
    base = base_cell(frame, base)
    table = domain_table(frame).set_index("cell")
    return (table - table.loc[base]).round(2).reset_index()


def summary_dict(frame: pd.DataFrame, base: str | None = None) -> dict[str, Any]:
    """JSON-ready: the base cell, the three tables as lists of records (NaN as None), and the files of the rows
    left out of them (``unreadable``: no trace could be read from them)."""
    if not len(frame):
        return {"base": None, "cells": [], "domains": [], "deltas": [], "unreadable": []}
    base = base_cell(frame, base)
    return {"base": base, "cells": _records(cell_table(frame, base)), "domains": _records(domain_table(frame)),
            "deltas": _records(delta_table(frame, base)),
            "unreadable": _unreadable(frame)}


def _records(table: pd.DataFrame) -> list[dict[str, Any]]:
    out = []
    for record in table.to_dict("records"):
        out.append({k: (None if isinstance(v, float) and math.isnan(v) else (v.item() if hasattr(v, "item") else v))
                    for k, v in record.items()})
    return out


def format_summary(frame: pd.DataFrame, base: str | None = None) -> str:
    """The text ``alpha-trace sweep`` prints: the per-cell table, then success rate per domain and the deltas."""
    if not len(frame):
        return "no rows"
    base = base_cell(frame, base)
    with pd.option_context("display.width", 200, "display.max_columns", 50):
        parts = ["success per cell (%, over evaluated runs; delta in points against the base cell "
                 f"{base!r}):", cell_table(frame, base).to_string(index=False), "",
                 "success rate per domain (%):", domain_table(frame).to_string(index=False), "",
                 f"difference against {base!r} (points):", delta_table(frame, base).to_string(index=False)]
    left_out = len(frame) - len(_runs(frame))
    if left_out:
        parts += ["", f"note: {left_out} of {len(frame)} rows left out of the tables: their file could not be read "
                      f"as a trace ({', '.join(_unreadable(frame))}); see their error column"]
    unscored = frame[(frame["outcome"] == "unknown") & (frame["env"] == "recorded")]
    if len(unscored):
        parts += ["", f"note: {len(unscored)} of {len(frame)} runs ended 'unknown': under --env recorded a final path "
                      "the recording never evaluated cannot be scored; sweep with --env live to evaluate it"]
    return "\n".join(parts)
