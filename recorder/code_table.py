"""The ``code`` table: one row per code-agent step (``CodeExecuted``), in the order they ran."""

from __future__ import annotations

from collections.abc import Iterable

import pandas as pd

from alpha_trace.events import CodeExecuted, Event
from recorder.frames import columns_frame

__all__ = ["CODE_COLUMNS", "code_frame"]

CODE_COLUMNS = {"iteration": "int64", "seq": "int64", "node": object, "step": "int64", "language": object,
                "program": object, "exit_status": "float64", "stdout": object, "stderr": object,
                "stdout_cut": bool, "stderr_cut": bool, "limit": object, "changed": object, "stop": object, "summary": object,
                "duration_s": "float64", "obs_before": object, "obs_after": object}


def code_frame(events: Iterable[Event]) -> pd.DataFrame:
    """Every code-agent step; ``exit_status`` is NaN for a step that ran no program (an answer that only
    said DONE, or held no program). A trace from before the code agent gives an empty frame."""
    rows = [e for e in events if isinstance(e, CodeExecuted)]
    data = {name: [getattr(e, name) for e in rows] for name in CODE_COLUMNS}
    data["exit_status"] = [float("nan") if v is None else float(v) for v in data["exit_status"]]
    return columns_frame(data, CODE_COLUMNS)
