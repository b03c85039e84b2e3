"""`replay`, `diff`, `check` and `sweep`: re-running recorded searches."""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import List, Optional

import typer

from alpha_trace.cli._app import app, emit_json, fail, parse_sets
from alpha_trace.errors import AlphaTraceError

__all__: list[str] = []


def from_trace_alone(on_miss: str = "error", env: str = "recorded") -> AbstractContextManager[None]:
    """The cyclic collector paused for a replay that runs from its trace alone (no live model, no live
    environment): this command owns its process, such a replay makes almost no cyclic garbage (415
    objects in a check of a 4,694-node trace), and the collector's full passes over the decoded trace
    were a third of the replay's time on large traces (docs/decisions.md). A replay that waits on a live
    model or environment keeps the collector running; the library itself never pauses it."""
    from alpha_trace.gcpause import collector_paused

    alone = on_miss.strip().lower() != "live" and env.strip().lower() == "recorded"  # as OnMiss/EnvMode parse them
    return collector_paused() if alone else nullcontext()


@app.command("replay")
def replay_command(
    trace: Path = typer.Argument(..., help="A recorded .mcap trace."),
    set_: List[str] = typer.Option([], "--set", help="Ablation: a config key to change, key=value (repeatable)."),
    on_miss: str = typer.Option("error", "--on-miss", help="A call no recording answers: error, live or skip."),
    llm: Optional[str] = typer.Option(None, help="The model that answers misses with --on-miss live (scripted, openai:MODEL)."),
    base_url: Optional[str] = typer.Option(None, help="Base URL of the OpenAI-compatible server for --llm openai:MODEL (the key comes from OPENAI_API_KEY)."),
    env: str = typer.Option("recorded", "--env", help="recorded (the trace's observations) or live (the task's environment, checked)."),
    workers: int = typer.Option(1, help="Parallel workers; never changes the result."),
    verify: bool = typer.Option(False, "--verify", help="Assert event-for-event equality with the recording (no --set)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="The new trace (default X.replay.mcap beside X.mcap)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress on stderr (a live line on a terminal, else a line per iteration)."),
) -> None:
    """Re-run a recorded search from the LLM calls cached in its trace; with --set, an ablation."""
    try:
        from alpha_trace.cli.progress import search_progress
        from alpha_trace.outputs import writable_file
        from replay.replayer import default_output, replay_trace

        out = writable_file(output or default_output(trace), option="-o", suffix=".mcap", inputs=(trace,))
        with search_progress(quiet=quiet, prefix="replay ") as progress, from_trace_alone(on_miss, env):
            result = replay_trace(trace, overrides=parse_sets(set_), on_miss=on_miss, llm=llm, env=env, workers=workers,
                                  verify=verify, output=out, sink=progress, base_url=base_url)
    except AlphaTraceError as exc:
        fail(exc)
        return
    emit_json(result.to_dict()) if as_json else typer.echo("\n".join(result.describe()))
    if verify and not result.identical:
        raise typer.Exit(1)
    if not verify and result.outcome == "error":
        from alpha_trace.cli.resuming import stopped_early

        stopped_early(result.stop_reason, result.result.error, base_url, out)  # Ctrl-C, a dead live model
        typer.echo(f"error: the replay failed: {result.result.error}", err=True)
        raise typer.Exit(1)


@app.command("diff")
def diff_command(a: Path = typer.Argument(..., help="A trace."), b: Path = typer.Argument(..., help="Another trace."),
                 as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Compare two traces event by event: the first divergence, then how the trees differ (exit 1 if they do).

    Numbers within a relative 1e-9 (1e-12 absolute near zero) count as equal, so float noise is no divergence; `replay --verify` and `check` compare exactly. Wall-clock fields, run ids, versions and run options are left out.
    """
    try:
        from replay.diff import diff_traces

        result = diff_traces(a, b)
    except AlphaTraceError as exc:
        fail(exc)
        return
    emit_json(result.to_dict()) if as_json else typer.echo("\n".join(result.describe()))
    if not result.identical:
        raise typer.Exit(1)


@app.command("check")
def check_command(paths: List[Path] = typer.Argument(..., help="Traces, or folders (every *.mcap under them)."),
                  workers: int = typer.Option(1, help="Parallel workers per replay."),
                  jobs: int = typer.Option(1, "--jobs", "-j", help="Traces checked at once, each in a process of "
                                           "its own (default 1: one after another, in this process)."),
                  as_json: bool = typer.Option(False, "--json", help="Print JSON."),
                  quiet: bool = typer.Option(False, "--quiet", "-q",
                                             help="No progress on stderr (a live line on a terminal, else a line per trace).")
                  ) -> None:
    """Regression test: every trace must replay identically under the current code (exit 1 otherwise)."""
    try:
        from alpha_trace.cli.progress import display, per_finished, per_trace
        from replay.check import check_traces

        with display(quiet=quiet) as shown, from_trace_alone():
            if jobs == 1:
                results = check_traces(paths, workers=workers, progress=per_trace(shown))
            else:
                results = check_traces(paths, workers=workers, jobs=jobs, finished=per_finished(shown))
    except AlphaTraceError as exc:
        fail(exc)
        return
    failed = [r for r in results if not r.identical]
    if as_json:
        emit_json({"identical": not failed, "traces": [r.to_dict() for r in results]})
    else:
        typer.echo("\n".join(r.describe() for r in results))
        typer.echo(f"{len(results) - len(failed)} of {len(results)} traces replay identically")
    if failed:
        raise typer.Exit(1)


@app.command("sweep")
def sweep_command(
    paths: Optional[List[str]] = typer.Argument(None, help="Traces, folders of traces, or fsspec URLs (s3://, gs://, file://)."),
    grid: List[str] = typer.Option([], "--grid", help="key=v1,v2: values of one config key; the cells are the product (repeatable)."),
    cell: List[str] = typer.Option([], "--cell", help="NAME:key=v[,key=v]: one named cell, before the grid's (repeatable)."),
    on_miss: str = typer.Option("error", "--on-miss", help="A call no recording answers: error, live or skip."),
    llm: Optional[str] = typer.Option(None, help="The live model: answers misses (--on-miss live), or runs --live sweeps (default scripted)."),
    base_url: Optional[str] = typer.Option(None, help="Base URL of an OpenAI-compatible server for --llm openai:MODEL."),
    env: str = typer.Option("recorded", "--env", help="recorded or live observations for replays."),
    executor: str = typer.Option("local", help="local (a process pool) or ray."),
    workers: Optional[int] = typer.Option(None, help="Jobs at once (local default 1, in-process; ray default: the cluster's CPUs)."),
    address: Optional[str] = typer.Option(None, "--ray-address", help="The Ray cluster (default: RAY_ADDRESS, else a local Ray)."),
    output: Path = typer.Option(..., "-o", "--output", help="The results (Parquet); finished rows in it are reused."),
    live: bool = typer.Option(False, "--live", help="Run tasks fresh instead of replaying traces (with --tasks, --seeds)."),
    tasks: List[str] = typer.Option([], "--tasks", help="--live: task ids or prefixes, e.g. sim/ or miniwob/ (repeatable)."),
    seeds: str = typer.Option("0", help="--live: run seeds, e.g. 0-2 or 0,3,5."),
    traces: Optional[Path] = typer.Option(None, "--traces", help="Write each job's new trace into this folder."),
    base: Optional[str] = typer.Option(None, "--base", help="The cell differences are taken against (default: the first)."),
    no_progress: bool = typer.Option(False, "--quiet", "-q", "--no-progress", help="No progress bar on stderr."),
    as_json: bool = typer.Option(False, "--json", help="Print the counts, the summary tables and every row as JSON."),
) -> None:
    """Replay every trace under every grid cell (or, with --live, run tasks x seeds x cells fresh) into one DataFrame."""
    try:
        from alpha_trace.outputs import writable_file, writable_folder
        from replay.sweep.commands import (
            SweepOptions,
            describe_sweep,
            sweep,
            sweep_dict,
        )

        writable_file(output, option="-o", suffix=".parquet")  # before a job runs; the journal goes beside it
        if traces is not None:
            writable_folder(traces, option="--traces")
        options = SweepOptions(paths=tuple(paths or ()), output=str(output), grid=tuple(grid), cells=tuple(cell),
                               on_miss=on_miss, env=env, llm=llm, base_url=base_url, executor=executor, workers=workers,
                               address=address, live=live, tasks=tuple(tasks), seeds=seeds,
                               traces_dir=str(traces) if traces else None, base=base, progress=not no_progress)
        result = sweep(options)
        emit_json(sweep_dict(result, base)) if as_json else typer.echo("\n".join(describe_sweep(result, base)))
    except AlphaTraceError as exc:
        fail(exc)
        return
    if result.errors:
        typer.echo(f"error: {result.errors} of {len(result.frame)} jobs failed (see the error column)", err=True)
        raise typer.Exit(1)
