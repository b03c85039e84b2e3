"""Reading and rewriting traces: `info`, `table`, `stats`, `recover`, `export`, `import`."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from alpha_trace.cli._app import app, emit_json, export_app, fail, import_app
from alpha_trace.errors import AlphaTraceError

__all__: list[str] = []


@app.command()
def info(trace: Path = typer.Argument(..., help="A .mcap trace."),
         as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Summarise a trace: task, config, outcome, counts and bytes."""
    try:
        from recorder.commands import format_info, info_dict

        data = info_dict(trace)
    except AlphaTraceError as exc:
        fail(exc)
        return
    emit_json(data) if as_json else typer.echo(format_info(data))


@app.command()
def table(
    trace: Path = typer.Argument(..., help="A .mcap trace."),
    which: str = typer.Argument(..., help="nodes, calls, iterations, selections or code."),
    fmt: Optional[str] = typer.Option(None, "--format",
                                      help="csv, json or parquet (default: the one -o names by its suffix, else csv)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="File to write (stdout for csv/json if absent)."),
) -> None:
    """Write one of the trace's tables."""
    try:
        from recorder.commands import write_table

        text = write_table(trace, which, fmt, output)
    except AlphaTraceError as exc:
        fail(exc)
        return
    if text:
        typer.echo(text, nl=False)


@app.command()
def stats(traces: List[Path] = typer.Argument(..., help="Traces or folders of traces."),
          as_json: bool = typer.Option(False, "--json", help="Print JSON."),
          quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress on stderr (a live line on a terminal, else a line per trace).")) -> None:
    """Success per domain (like the paper's table 1) and mean cost per task.

    A file that is no readable trace is named on stderr and left out, the others counted; then exit 1."""
    unreadable: list = []  # recorder.stats.Unreadable, one per file left out
    try:
        from alpha_trace.cli.progress import counted, display
        from recorder.commands import stats_dict, stats_frame

        with display(quiet=quiet) as shown:
            def progress(files):
                return counted(files, shown, verb="stats")

            if as_json:
                data = stats_dict(traces, unreadable=unreadable, progress=progress)
            else:
                per_domain, means = stats_frame(traces, unreadable=unreadable, progress=progress)
    except AlphaTraceError as exc:
        _name_unreadable(unreadable)
        fail(exc)
        return
    if as_json:
        emit_json(data)
    else:
        typer.echo(per_domain.to_string(index=False))
        typer.echo("")
        typer.echo(means.round(2).to_string(index=False) if hasattr(means, "to_string") else str(means))  # as shown
    if unreadable:
        _name_unreadable(unreadable)
        one = len(unreadable) == 1
        what = "1 file left out of the counts, not a readable trace (remove it" if one else (
            f"{len(unreadable)} files left out of the counts, not readable traces (remove them")
        typer.echo(f"error: {what}, or pass the traces alone)", err=True)
        raise typer.Exit(1)


def _name_unreadable(unreadable: list) -> None:
    for u in unreadable:
        typer.echo(f"skipped: {u.error}", err=True)


@app.command()
def recover(broken: Path = typer.Argument(..., help="A truncated or damaged trace."),
            output: Path = typer.Option(..., "-o", "--output", help="Where to write the whole, indexed trace."),
            as_json: bool = typer.Option(False, "--json", help="Print what was kept and lost as JSON.")) -> None:
    """Rewrite a truncated trace as a whole, indexed file."""
    try:
        from recorder.commands import recover_file

        summary = recover_file(broken, output)
    except AlphaTraceError as exc:
        fail(exc)
        return
    if as_json:
        emit_json(summary)
        return
    upto = "" if summary["last_iteration"] is None else f" up to iteration {summary['last_iteration']}"
    kept = f"{summary['events']} events{upto} and {summary['images']} screenshots"
    lost = (f"nothing was lost ({summary['detail']})" if summary["complete"] else
            f"{summary['lost_bytes']} bytes from the damage on were lost ({summary['detail']})")
    typer.echo(f"wrote {summary['target']}: {kept} from {summary['source']}; {lost}")


@export_app.command("foxglove")
def export_foxglove(trace: Path = typer.Argument(..., help="A .mcap trace."),
                    output: Path = typer.Option(..., "-o", "--output", help="The Foxglove-ready copy.")) -> None:
    """A copy whose screenshots are foxglove.CompressedImage messages."""
    try:
        from alpha_trace.outputs import writable_file
        from recorder.commands import export_foxglove as export

        export(trace, writable_file(output, option="-o", suffix=".mcap", inputs=(trace,)))
    except AlphaTraceError as exc:
        fail(exc)
        return
    typer.echo(f"wrote {output}")


@import_app.command("osworld")
def import_osworld_command(
    src: Path = typer.Argument(..., help="An OSWorld results folder, results/<action_space>/<observation>/<model>/"
                                         "<domain>/<task_id>/, at any level: every task below it is imported."),
    output: Path = typer.Option(..., "-o", "--output", help="Folder for the traces (mirroring the folders below SRC)."),
    examples: Optional[Path] = typer.Option(None, "--examples", help="OSWorld's evaluation_examples/examples, for the "
                                            "instructions its results do not record."),
    as_json: bool = typer.Option(False, "--json", help="Print the traces written, with task ids and warnings, as JSON."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress on stderr (a live line on a terminal, else a line per task)."),
) -> None:
    """One trace per task of an OSWorld (or Agent-S3) results tree: a chain of one node per action, for info,
    stats, view and explain."""
    try:
        from alpha_trace.cli.progress import below, counted, display
        from alpha_trace.outputs import writable_folder
        from recorder.importers import import_osworld

        writable_folder(output, option="-o")
        with display(quiet=quiet) as shown:
            imported = import_osworld(src, output, examples=examples,
                                      progress=lambda tasks: counted(tasks, shown, verb="import",
                                                                     name=lambda task: below(task, src)))
    except AlphaTraceError as exc:
        fail(exc)
        return
    for trace in imported:
        for line in trace.warnings:
            typer.echo(f"warning: {line}", err=True)
    bare = sum(not t.instruction for t in imported)
    if bare and examples is None:
        typer.echo(f"note: {bare} of {len(imported)} tasks record no instruction (OSWorld's results do not); "
                   f"pass --examples evaluation_examples/examples", err=True)
    if as_json:
        emit_json([t.to_dict() for t in imported])
        return
    for t in imported:
        typer.echo(f"{t.trace}: {t.task} {t.outcome} (score {t.score}), {t.actions} actions, "
                   f"{len(t.warnings)} warnings")
    typer.echo(f"imported {len(imported)} tasks into {output}")
