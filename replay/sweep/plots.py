"""Plots of a sweep shaped like the paper's hyperparameter figure: success rate against one config key
(K, iterations, chunk) with every other key at the reference config, and trajectory depth against K.

matplotlib is an optional dependency (the ``dev`` extra), imported when a plot is drawn; the figures
are drawn on an Agg canvas, never through pyplot's global state.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from alpha_trace.errors import MissingDependencyError

__all__ = ["curve", "depth_curve", "plot_curve", "plot_hyperparameters", "HYPERPARAMETER_PLOTS"]

# file stem -> (x key, y metric, x label, y label)
HYPERPARAMETER_PLOTS: dict[str, tuple[str, str, str, str]] = {
    "success_vs_k": ("expansion", "success_rate", "expansion factor K", "success rate (%)"),
    "success_vs_iterations": ("iterations", "success_rate", "maximum iterations", "success rate (%)"),
    "depth_vs_k": ("expansion", "depth", "expansion factor K", "mean depth of the final trajectory"),
    "success_vs_chunk": ("chunk", "success_rate", "action chunk size", "success rate (%)"),
}


def _matching(frame: pd.DataFrame, reference: Mapping[str, Any], key: str) -> pd.DataFrame:
    """The runs whose config equals ``reference`` on every key but ``key`` (a row without a task is a file
    that could not be read as a trace, no run)."""
    frame = frame[frame["task"].notna()]
    mask = pd.Series(True, index=frame.index)
    for k, v in reference.items():
        if k != key and k in frame.columns:
            mask &= frame[k] == v
    return frame[mask]


def curve(frame: pd.DataFrame, key: str, reference: Mapping[str, Any]) -> pd.DataFrame:
    """Success rate (%) against ``key``: columns ``key``, runs, successes, success_rate (over evaluated runs)."""
    rows = []
    for value, group in sorted(_matching(frame, reference, key).groupby(key), key=lambda kv: kv[0]):
        evaluated = group[group["outcome"] != "unknown"]
        rate = 100.0 * float(evaluated["success"].sum()) / len(evaluated) if len(evaluated) else math.nan
        rows.append({key: value, "runs": len(group), "successes": int(group["success"].sum()),
                     "success_rate": round(rate, 2)})
    return pd.DataFrame(rows, columns=[key, "runs", "successes", "success_rate"])


def depth_curve(frame: pd.DataFrame, key: str, reference: Mapping[str, Any]) -> pd.DataFrame:
    """Mean final-trajectory depth against ``key``: over successful runs (the paper's measure, NaN
    where none succeeded) and over every run."""
    rows = []
    for value, group in sorted(_matching(frame, reference, key).groupby(key), key=lambda kv: kv[0]):
        won = group[group["success"]]
        rows.append({key: value, "runs": len(group), "successes": len(won),
                     "depth_successful": round(float(won["depth"].mean()), 3) if len(won) else math.nan,
                     "depth_all": round(float(group["depth"].mean()), 3)})
    return pd.DataFrame(rows, columns=[key, "runs", "successes", "depth_successful", "depth_all"])


def _figure() -> Any:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingDependencyError("sweep plots", "pip install matplotlib (or 'alpha-trace[dev]')") from None
    figure = Figure(figsize=(4.8, 3.4), dpi=120, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def plot_curve(frame: pd.DataFrame, stem: str, reference: Mapping[str, Any], path: str | os.PathLike[str], *,
               title: str = "") -> pd.DataFrame:
    """Draw one of HYPERPARAMETER_PLOTS to a PNG; returns the numbers drawn."""
    key, metric, xlabel, ylabel = HYPERPARAMETER_PLOTS[stem]
    figure = _figure()
    ax = figure.add_subplot()
    if metric == "depth":
        data = depth_curve(frame, key, reference)
        ax.plot(data[key], data["depth_successful"], "o-", label="successful runs")
        ax.plot(data[key], data["depth_all"], "s--", color="grey", label="all runs")
        ax.legend(fontsize=8)
    else:
        data = curve(frame, key, reference)
        ax.plot(data[key], data["success_rate"], "o-")
        ax.set_ylim(-3, 112)  # room above 100% for the counts
        ax.set_yticks([0, 20, 40, 60, 80, 100])
        for x, y, n, s in zip(data[key], data["success_rate"], data["runs"], data["successes"]):
            if not (isinstance(y, float) and math.isnan(y)):
                ax.annotate(f"{s}/{n}", (x, y), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=7)
    ax.set_xticks(list(data[key]))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=10)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, format="png", metadata={"Software": None})
    return data


def plot_hyperparameters(frame: pd.DataFrame, reference: Mapping[str, Any], directory: str | os.PathLike[str], *,
                         stems: Sequence[str] = tuple(HYPERPARAMETER_PLOTS), title: str = "") -> dict[str, Path]:
    """Every plot of ``stems`` as ``directory/<stem>.png``; returns their paths by stem."""
    out = {}
    for stem in stems:
        path = Path(directory) / f"{stem}.png"
        plot_curve(frame, stem, reference, path, title=title)
        out[stem] = path
    return out
