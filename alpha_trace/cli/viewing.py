"""`view` and `explain`: a trace in the Rerun viewer, and findings in words."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Optional

import typer

from alpha_trace.cli._app import app, emit_json, fail
from alpha_trace.errors import AlphaTraceError

__all__: list[str] = []


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


@app.command("view")
def view_command(
    trace: Path = typer.Argument(..., help="A .mcap trace."),
    other: Optional[Path] = typer.Argument(None, help="A second trace to compare with (e.g. its ablation replay): "
                                                      "both open, their first divergence marked on both trees."),
    save: Optional[Path] = typer.Option(None, "--save", help="Write the recording here (default: X.rrd beside X.mcap)."),
    serve: bool = typer.Option(False, "--serve", help="Serve the web viewer on 127.0.0.1 and print its URL (Ctrl-C stops)."),
    spawn: bool = typer.Option(False, "--spawn", help="Open the native viewer (needs a display)."),
    node: Optional[str] = typer.Option(None, "--node", help="Open on this node (an id such as 1.2.3) instead of "
                                                            "where the run ended."),
    walk: Optional[str] = typer.Option(None, "--path", help="Walk the path to this node on the step timeline "
                                                            "(default: the final path)."),
) -> None:
    """Open a trace in Rerun: the viewer where a display exists, else save the .rrd and print how to open it.

    The viewer opens paused on the node where the run ended (or --node); type a node's # (its tree label)
    into the time panel's time field to show that node's screenshot, calls, judge, reflection and selections.
    """
    try:
        from alpha_trace.errors import UsageError
        from alpha_trace.gcpause import collector_paused
        from alpha_trace.outputs import writable_file
        from viz.export import export_rrd
        from viz.viewer import choose_view, open_command, serve_rrd, spawn_rrd

        if other is not None and save is not None:
            raise UsageError("--save names one recording; with two traces each .rrd goes beside its trace")
        choice = choose_view(trace, save=save, serve=serve, spawn=spawn)
        jobs = [(trace, choice.rrd)] + ([(other, other.with_suffix(".rrd"))] if other is not None else [])
        for path, rrd in jobs:
            writable_file(rrd, option="--save", suffix=".rrd", inputs=(path,))
        marks = _divergences(trace, other) if other is not None else [None]
        for (path, rrd), mark in zip(jobs, marks):
            first = path == trace
            with collector_paused():  # this command owns its process; see alpha_trace.gcpause and docs/decisions.md
                counts = export_rrd(path, rrd, focus=node if first else None, divergence=mark,
                                    walk=walk if first else None)
            typer.echo(f"wrote {rrd}: {counts['nodes']} nodes, {counts['images']} screenshots, "
                       f"{counts['findings']} findings; opens on node {counts['focus']}")
            if mark is not None:
                typer.echo(f"  first divergence from {mark.other}: {mark.text}")
        rrds = [rrd for _, rrd in jobs]
        if choice.action == "save":
            typer.echo(f"open it with: {open_command(*rrds)}")
        elif choice.action == "spawn":
            spawn_rrd(*rrds)
            typer.echo("opened the Rerun viewer")
        else:
            # SIGTERM stops the server as Ctrl-C does; set before the URL is printed, so a caller that reads
            # the URL and then terminates the command never finds the default handler still in place.
            signal.signal(signal.SIGTERM, _interrupt)
            try:
                with serve_rrd(*rrds) as served:
                    typer.echo(f"serving the web viewer at {served.url} (Ctrl-C to stop)")
                    served.wait()
            except KeyboardInterrupt:  # Ctrl-C or SIGTERM before wait() took it: leaving the block stopped the server
                pass
    except AlphaTraceError as exc:
        fail(exc)


def _divergences(a: Path, b: Path) -> list[object]:
    """The first divergence ``diff`` finds (in the search, past an ablation's config), as each trace's mark.

    The composition root joins replay and viz: replay finds the divergence, viz draws it."""
    from replay.diff import diff_traces
    from viz.compare import Divergence

    found = diff_traces(a, b)
    d = found.search_divergence or found.first_divergence
    text = d.describe() if d is not None else f"none: the traces are identical ({found.events_a} events)"
    node = d.node if d is not None else None
    return [Divergence(node=node, text=text, this=a.name, other=b.name),
            Divergence(node=node, text=text, this=b.name, other=a.name)]


@app.command("explain")
def explain_command(trace: Path = typer.Argument(..., help="A .mcap trace."),
                    as_json: bool = typer.Option(False, "--json", help="Print JSON: outcome and findings.")) -> None:
    """Why a run failed or cost so much: findings (ineffective actions, loops, judge disagreements, ...) with their nodes."""
    try:
        from viz.explain import explain, format_explanation

        explanation = explain(trace)
    except AlphaTraceError as exc:
        fail(exc)
        return
    emit_json(explanation.to_dict()) if as_json else typer.echo(format_explanation(explanation), nl=False)
