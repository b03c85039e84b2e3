"""Helpers behind the CLI's trace commands: info, table, stats, recover and export."""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path
from typing import Any

import pandas as pd

from alpha_trace.errors import UsageError
from alpha_trace.outputs import writable_file
from recorder.foxglove import export_foxglove
from recorder.reader import TraceReader
from recorder.recovery import recover
from recorder.stats import stats_dict, stats_frame

__all__ = ["TABLES", "TABLE_FORMATS", "info_dict", "format_info", "table_frame", "write_table", "stats_frame",
           "stats_dict", "recover_file", "export_foxglove"]

TABLES = ("nodes", "calls", "iterations", "selections", "code")
TABLE_FORMATS = ("csv", "json", "parquet")


def info_dict(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The JSON of ``alpha-trace info --json``: schema_version, task, config, outcome, stop_reason,
    counts, bytes (and path, complete, run_id, options, seed, error, error_detail)."""
    return TraceReader(path).info.to_dict()


def _size(n: int) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return str(n)


def format_info(info: dict[str, Any]) -> str:
    """``info_dict`` as a few aligned lines of text."""
    task = info.get("task") or {}
    c, b = info.get("counts", {}), info.get("bytes", {})
    config = info.get("config") or {}
    outcome = info.get("outcome") or "unfinished"
    stop = f" ({info['stop_reason']})" if info.get("stop_reason") else ""
    lines = [
        ("trace", f"{info.get('path', '')}  (schema {info.get('schema_version')}"
                  f"{'' if info.get('complete', True) else ', damaged: read up to the damage'})"),
        ("task", f"{task.get('id', '?')} [{task.get('domain', '?')}] {task.get('instruction', '')}".rstrip()),
        ("outcome", f"{outcome}{stop}"),
        ("config", " ".join(f"{k}={v}" for k, v in config.items()) or "-"),
        ("seed", str(info.get("seed"))),
        ("counts", f"{c.get('nodes', 0)} nodes, {c.get('iterations', 0)} iterations, {c.get('llm_calls', 0)} LLM "
                   f"calls, {c.get('screenshots', 0)} screenshot references ({c.get('unique_screenshots', 0)} unique)"),
        ("bytes", f"{_size(b.get('total', 0))} total: {_size(b.get('screenshots', 0))} screenshots, "
                  f"{_size(b.get('events', 0))} events"),
    ]
    if info.get("error"):
        lines.insert(3, ("error", info.get("error_detail") or info["error"]))
    return "\n".join(f"{k:<8} {v}" for k, v in lines)


def table_frame(path: str | os.PathLike[str], which: str) -> pd.DataFrame:
    """One of the trace's DataFrames by name."""
    if which not in TABLES:
        raise UsageError(f"unknown table {which!r}; valid tables: {', '.join(TABLES)}")
    return getattr(TraceReader(path), which)()


def _cell(value: Any) -> Any:
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _table_format(fmt: str | None, out: str | os.PathLike[str] | None) -> str:
    """The format a table is written in: ``fmt`` when given, else the one ``out``'s suffix names
    (``.csv``, ``.json``, ``.parquet``), else csv.

    Raises:
        UsageError: ``fmt`` is unknown, or names another format than ``out``'s suffix.
    """
    named = Path(out).suffix.lower().lstrip(".") if out is not None else ""
    named = named if named in TABLE_FORMATS else ""
    if fmt is None:
        return named or "csv"
    if fmt not in TABLE_FORMATS:
        raise UsageError(f"unknown format {fmt!r}; valid formats: {', '.join(TABLE_FORMATS)}")
    if named and named != fmt:
        raise UsageError(f"--format {fmt} but -o {out} names {named}: drop --format, or give -o a .{fmt} file")
    return fmt


def write_table(path: str | os.PathLike[str], which: str, fmt: str | None = None,
                out: str | os.PathLike[str] | None = None) -> str | None:
    """Write one table of a trace as csv, json (records) or parquet.

    Args:
        fmt: csv, json or parquet; None: the one ``out``'s suffix names, else csv.

    Returns:
        the text when ``out`` is None (csv, json), else None after writing the file.

    Raises:
        UsageError: an unknown table or format, a format the output's suffix contradicts, or parquet
            without an output path.
        OutputPathError: ``out`` cannot be written (checked before the trace is read).
    """
    fmt = _table_format(fmt, out)
    if fmt == "parquet" and out is None:
        raise UsageError("parquet is binary: give an output file (-o FILE.parquet)")
    if out is not None:
        out = writable_file(out, option="-o", suffix=f".{fmt}", inputs=(path,))
    df = table_frame(path, which)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "parquet":
        df = df.copy()
        for col in df.columns[df.dtypes == object]:
            df[col] = df[col].map(lambda v: list(v) if isinstance(v, tuple) else v)
        df.to_parquet(out, index=False)
        return None
    if fmt == "json":
        records = [{k: _cell(v) for k, v in row.items()} for row in df.to_dict(orient="records")]
        text = json.dumps(records, indent=1, ensure_ascii=False) + "\n"
    else:
        flat = df.copy()
        for col in flat.columns[flat.dtypes == object]:  # sequences as JSON arrays, not Python reprs
            flat[col] = flat[col].map(lambda v: json.dumps(list(v), ensure_ascii=False) if isinstance(v, tuple) else v)
        buf = io.StringIO()
        flat.to_csv(buf, index=False)
        text = buf.getvalue()
    if out is None:
        return text
    out.write_text(text, encoding="utf-8")
    return None


def recover_file(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> dict[str, Any]:
    """``recover`` as JSON-ready data: source, target, events, last_iteration, images, complete,
    lost_bytes, detail."""
    return recover(src, writable_file(dst, option="-o", suffix=".mcap", inputs=(src,))).to_dict()
