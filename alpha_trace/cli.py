"""The `alpha-trace` command line: the composition root, importing each layer inside its commands."""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path
from typing import List, Optional

import typer

from alpha_trace.errors import AlphaTraceError

__all__ = ["app", "main"]

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Record, replay, inspect and visualise Agent Alpha tree searches.")
export_app = typer.Typer(no_args_is_help=True, help="Write a trace in another tool's format.")
app.add_typer(export_app, name="export")
import_app = typer.Typer(no_args_is_help=True, help="Make traces from other agents' recorded runs.")
app.add_typer(import_app, name="import")


def _one_line_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                      file: object = None, line: str | None = None) -> None:
    typer.echo(f"warning: {message}", err=True)


@app.callback()
def _every_command() -> None:
    # A warning (a damaged trace read up to the damage, say) is one line on stderr, as errors are,
    # not Python's "file:line: Category: ..." with a line of source under it.
    warnings.showwarning = _one_line_warning


def _fail(exc: AlphaTraceError) -> None:
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(exc.exit_code)


def _emit_json(data: object) -> None:
    typer.echo(json.dumps(data, indent=2, sort_keys=False, default=str))


def _parse_sets(values: list[str]) -> dict[str, str]:
    from alpha_trace.config import CONFIG_KEYS
    from alpha_trace.errors import UsageError

    out = {}
    for item in values:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--set takes key=value, got {item!r}; valid keys: {', '.join(CONFIG_KEYS)}")
        out[key.strip()] = value.strip()
    return out


@app.command()
def run(
    task: str = typer.Argument(..., help="Task id, e.g. sim/chrome/bing-default-search (see `alpha-trace tasks`)."),
    llm: str = typer.Option("scripted", help="scripted, or openai:MODEL for any OpenAI-compatible server."),
    base_url: Optional[str] = typer.Option(None, help="Base URL of an OpenAI-compatible server (vLLM, Ollama, LM Studio)."),
    seed: int = typer.Option(0, help="Run seed; every random choice and every call's seed derives from it."),
    iterations: Optional[int] = typer.Option(None, help="Search iterations (default 20)."),
    expansion: Optional[int] = typer.Option(None, help="Candidates per expansion, K (default 5)."),
    chunk: Optional[int] = typer.Option(None, help="Atomic actions per node (default 1)."),
    c: Optional[float] = typer.Option(None, "--c", help="Alpha-UCT exploration constant."),
    backup: Optional[str] = typer.Option(None, help="max or mean."),
    judge: Optional[str] = typer.Option(None, help="comparative or independent."),
    set_: List[str] = typer.Option([], "--set", help="Any other config key, key=value (repeatable)."),
    workers: int = typer.Option(1, help="Parallel workers (environment instances); never changes the result."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Trace file (default runs/<task>-s<seed>.mcap)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    view: bool = typer.Option(False, "--view", help="Stream the search to the Rerun viewer as it runs (never changes the events)."),
) -> None:
    """Run the full agent on a task and record the trace."""
    try:
        from alpha_trace.config import RunOptions, SearchConfig
        from alpha_trace.llm.factory import client_from_spec
        from alpha_trace.runner import result_summary, run_search
        from alpha_trace.tasks import instantiate_task, resolve_task
        from recorder import McapRecorder

        overrides = _parse_sets(set_)
        for key, value in (("iterations", iterations), ("expansion", expansion), ("chunk", chunk), ("c", c),
                           ("backup", backup), ("judge", judge)):
            if value is not None:
                overrides[key] = str(value)
        overrides["seed"] = str(seed)
        config = SearchConfig().with_overrides(overrides)
        spec = resolve_task(task)
        client = client_from_spec(llm, base_url=base_url)
        out = output or Path("runs") / f"{spec.id.replace('/', '_')}-s{seed}.mcap"
        out.parent.mkdir(parents=True, exist_ok=True)
        options = RunOptions(workers=workers, output=str(out), view=view)
        # before any file is opened: a seed-drawn instruction is read here, and a missing browser stops here
        spec, factory = instantiate_task(spec, config.seed)
        live = None
        if view:
            from alpha_trace.sink import TeeSink
            from viz.sink import open_live_sink

            live, where = open_live_sink(out)
            typer.echo(where, err=True)
        with McapRecorder(out) as recorder:
            result = run_search(spec, config, client, TeeSink(recorder, live) if live else recorder, options=options,
                                env_factory=factory)
        if live is not None:
            live.close()
            if live.error:
                typer.echo(f"warning: the viewer stopped streaming: {live.error}", err=True)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    summary = result_summary(result, str(out))
    if as_json:
        _emit_json(summary)
    else:
        typer.echo(f"{spec.id}: {result.outcome} ({result.stop_reason}) after {result.iterations} iterations, "
                   f"{result.nodes} nodes, {result.llm_calls} LLM calls, {result.wall_s:.1f} s")
        typer.echo(f"final path: {' > '.join(result.final_path)}")
        typer.echo(f"trace: {out}")
    if result.outcome == "error":
        typer.echo(f"error: the run failed: {result.error}", err=True)
        raise typer.Exit(1)


@app.command()
def tasks(
    prefix: str = typer.Argument("", help="Only ids starting with this, e.g. sim/chrome."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON list."),
) -> None:
    """List the tasks `alpha-trace run` knows."""
    from alpha_trace.tasks import list_tasks

    specs = list_tasks(prefix)
    if as_json:
        _emit_json([{"id": t.id, "domain": t.domain, "instruction": t.instruction, "difficulty": t.difficulty,
                     "feasible": t.feasible, "expected_steps": t.expected_steps} for t in specs])
        return
    for t in specs:
        flag = "" if t.feasible else "  [infeasible]"
        typer.echo(f"{t.id:45s} {t.difficulty:7s} {t.expected_steps:3d} steps  {t.instruction}{flag}")


@app.command()
def info(trace: Path = typer.Argument(..., help="A .mcap trace."),
         as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Summarise a trace: task, config, outcome, counts and bytes."""
    try:
        from recorder.commands import format_info, info_dict

        data = info_dict(trace)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    _emit_json(data) if as_json else typer.echo(format_info(data))


@app.command()
def table(
    trace: Path = typer.Argument(..., help="A .mcap trace."),
    which: str = typer.Argument(..., help="nodes, calls, iterations or selections."),
    fmt: str = typer.Option("csv", "--format", help="csv, json or parquet."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="File to write (stdout for csv/json if absent)."),
) -> None:
    """Write one of the trace's tables."""
    try:
        from recorder.commands import write_table

        text = write_table(trace, which, fmt, output)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    if text:
        typer.echo(text, nl=False)


@app.command()
def stats(traces: List[Path] = typer.Argument(..., help="Traces or folders of traces."),
          as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Success per domain (like the paper's table 1) and mean cost per task."""
    try:
        from recorder.commands import stats_dict, stats_frame

        if as_json:
            _emit_json(stats_dict(traces))
        else:
            per_domain, means = stats_frame(traces)
            typer.echo(per_domain.to_string(index=False))
            typer.echo("")
            typer.echo(means.to_string(index=False) if hasattr(means, "to_string") else str(means))
    except AlphaTraceError as exc:
        _fail(exc)


@app.command()
def recover(broken: Path = typer.Argument(..., help="A truncated or damaged trace."),
            output: Path = typer.Option(..., "-o", "--output", help="Where to write the whole, indexed trace.")) -> None:
    """Rewrite a truncated trace as a whole, indexed file."""
    try:
        from recorder.commands import recover_file

        summary = recover_file(broken, output)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    typer.echo(json.dumps(summary, default=str))


@export_app.command("foxglove")
def export_foxglove(trace: Path = typer.Argument(..., help="A .mcap trace."),
                    output: Path = typer.Option(..., "-o", "--output", help="The Foxglove-ready copy.")) -> None:
    """A copy whose screenshots are foxglove.CompressedImage messages."""
    try:
        from recorder.commands import export_foxglove as export

        export(trace, output)
    except AlphaTraceError as exc:
        _fail(exc)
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
) -> None:
    """One trace per task of an OSWorld (or Agent-S3) results tree: a chain of one node per action, for info,
    stats, view and explain."""
    def bar(tasks):
        with typer.progressbar(list(tasks), label="importing OSWorld tasks", file=sys.stderr) as items:
            yield from items

    try:
        from recorder.importers import import_osworld

        imported = import_osworld(src, output, examples=examples, progress=bar)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    for trace in imported:
        for line in trace.warnings:
            typer.echo(f"warning: {line}", err=True)
    bare = sum(not t.instruction for t in imported)
    if bare and examples is None:
        typer.echo(f"note: {bare} of {len(imported)} tasks record no instruction (OSWorld's results do not); "
                   f"pass --examples evaluation_examples/examples", err=True)
    if as_json:
        _emit_json([t.to_dict() for t in imported])
        return
    for t in imported:
        typer.echo(f"{t.trace}: {t.task} {t.outcome} (score {t.score}), {t.actions} actions, "
                   f"{len(t.warnings)} warnings")
    typer.echo(f"imported {len(imported)} tasks into {output}")


@app.command()
def demo(
    task: str = typer.Option("sim/chrome/bing-default-search", help="The sim task to run."),
    out_dir: Path = typer.Option(Path("runs/demo"), "--out", help="Folder for the trace and its companions."),
    seed: int = typer.Option(0, help="Run seed."),
) -> None:
    """The whole loop on the built-in simulator: run and record, replay and verify, explain, save an .rrd."""
    try:
        from alpha_trace.config import RunOptions, SearchConfig
        from alpha_trace.llm.factory import client_from_spec
        from alpha_trace.runner import run_search
        from recorder import McapRecorder
        from recorder.commands import info_dict
        from replay import replay_trace
        from viz import explain, export_rrd, format_explanation

        out_dir.mkdir(parents=True, exist_ok=True)
        trace = out_dir / "demo.mcap"
        typer.echo(f"[1/5] running Agent Alpha on {task} (scripted model, seed {seed}) ...")
        with McapRecorder(trace) as recorder:
            result = run_search(task, SearchConfig(seed=seed), client_from_spec("scripted"), recorder,
                                options=RunOptions(output=str(trace)))
        typer.echo(f"      {result.outcome} ({result.stop_reason}): {result.iterations} iterations, {result.nodes} nodes,"
                   f" {result.llm_calls} LLM calls, {result.wall_s:.1f} s")
        info = info_dict(trace)
        typer.echo(f"[2/5] trace recorded: {trace} ({info['bytes']['total'] / 1e6:.1f} MB,"
                   f" {info['counts']['unique_screenshots']} unique screenshots)")
        typer.echo("[3/5] replaying from the trace's cache with --verify ...")
        replayed = replay_trace(trace, verify=True, output=out_dir / "demo.replay.mcap")
        cov = replayed.coverage.to_dict()
        verdict = "identical" if replayed.identical else f"DIVERGED: {replayed.first_divergence}"
        typer.echo(f"      {verdict}; calls served: {cov.get('cached', 0)} cached, {cov.get('live', 0)} live,"
                   f" {cov.get('skipped', 0)} skipped")
        typer.echo("[4/5] explaining the run ...")
        typer.echo("\n".join("      " + line for line in format_explanation(explain(trace)).splitlines()))
        rrd = out_dir / "demo.rrd"
        export_rrd(trace, rrd)
        typer.echo(f"[5/5] Rerun recording saved: {rrd}")
        typer.echo(f"      open it with:  .venv/bin/rerun {rrd}   (or: alpha-trace view {trace} --serve)")
        if not replayed.identical:
            raise typer.Exit(1)
    except AlphaTraceError as exc:
        _fail(exc)


@app.command("replay")
def replay_command(
    trace: Path = typer.Argument(..., help="A recorded .mcap trace."),
    set_: List[str] = typer.Option([], "--set", help="Ablation: a config key to change, key=value (repeatable)."),
    on_miss: str = typer.Option("error", "--on-miss", help="A call no recording answers: error, live or skip."),
    llm: Optional[str] = typer.Option(None, help="The model that answers misses with --on-miss live (scripted, openai:MODEL)."),
    env: str = typer.Option("recorded", "--env", help="recorded (the trace's observations) or live (the task's environment, checked)."),
    workers: int = typer.Option(1, help="Parallel workers; never changes the result."),
    verify: bool = typer.Option(False, "--verify", help="Assert event-for-event equality with the recording (no --set)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="The new trace (default X.replay.mcap beside X.mcap)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Re-run a recorded search from the LLM calls cached in its trace; with --set, an ablation."""
    try:
        from replay.replayer import default_output, replay_trace

        result = replay_trace(trace, overrides=_parse_sets(set_), on_miss=on_miss, llm=llm, env=env, workers=workers,
                              verify=verify, output=output or default_output(trace))
    except AlphaTraceError as exc:
        _fail(exc)
        return
    _emit_json(result.to_dict()) if as_json else typer.echo("\n".join(result.describe()))
    if verify and not result.identical:
        raise typer.Exit(1)
    if not verify and result.outcome == "error":
        typer.echo(f"error: the replay failed: {result.result.error}", err=True)
        raise typer.Exit(1)


@app.command("diff")
def diff_command(a: Path = typer.Argument(..., help="A trace."), b: Path = typer.Argument(..., help="Another trace."),
                 as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Compare two traces event by event: the first divergence, then how the trees differ (exit 1 if they do)."""
    try:
        from replay.diff import diff_traces

        result = diff_traces(a, b)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    _emit_json(result.to_dict()) if as_json else typer.echo("\n".join(result.describe()))
    if not result.identical:
        raise typer.Exit(1)


@app.command("check")
def check_command(paths: List[Path] = typer.Argument(..., help="Traces, or folders (every *.mcap under them)."),
                  workers: int = typer.Option(1, help="Parallel workers per replay."),
                  as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Regression test: every trace must replay identically under the current code (exit 1 otherwise)."""
    try:
        from replay.check import check_traces

        results = check_traces(paths, workers=workers)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    failed = [r for r in results if not r.identical]
    if as_json:
        _emit_json({"identical": not failed, "traces": [r.to_dict() for r in results]})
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
    no_progress: bool = typer.Option(False, "--no-progress", help="No progress bar on stderr."),
    as_json: bool = typer.Option(False, "--json", help="Print the counts, the summary tables and every row as JSON."),
) -> None:
    """Replay every trace under every grid cell (or, with --live, run tasks x seeds x cells fresh) into one DataFrame."""
    try:
        from replay.sweep.commands import SweepOptions, describe_sweep, sweep, sweep_dict

        options = SweepOptions(paths=tuple(paths or ()), output=str(output), grid=tuple(grid), cells=tuple(cell),
                               on_miss=on_miss, env=env, llm=llm, base_url=base_url, executor=executor, workers=workers,
                               address=address, live=live, tasks=tuple(tasks), seeds=seeds,
                               traces_dir=str(traces) if traces else None, base=base, progress=not no_progress)
        result = sweep(options)
        _emit_json(sweep_dict(result, base)) if as_json else typer.echo("\n".join(describe_sweep(result, base)))
    except AlphaTraceError as exc:
        _fail(exc)
        return
    if result.errors:
        typer.echo(f"error: {result.errors} of {len(result.frame)} cells failed (see the error column)", err=True)
        raise typer.Exit(1)


@app.command("view")
def view_command(
    trace: Path = typer.Argument(..., help="A .mcap trace."),
    save: Optional[Path] = typer.Option(None, "--save", help="Write the recording here (default: X.rrd beside X.mcap)."),
    serve: bool = typer.Option(False, "--serve", help="Serve the web viewer on 127.0.0.1 and print its URL (Ctrl-C stops)."),
    spawn: bool = typer.Option(False, "--spawn", help="Open the native viewer (needs a display)."),
) -> None:
    """Open a trace in Rerun: the viewer where a display exists, else save the .rrd and print how to open it."""
    try:
        from viz.export import export_rrd
        from viz.viewer import choose_view, open_command, serve_rrd, spawn_rrd

        choice = choose_view(trace, save=save, serve=serve, spawn=spawn)
        counts = export_rrd(trace, choice.rrd)
        typer.echo(f"wrote {choice.rrd}: {counts['nodes']} nodes, {counts['images']} screenshots, "
                   f"{counts['findings']} findings")
        if choice.action == "save":
            typer.echo(f"open it with: {open_command(choice.rrd)}")
        elif choice.action == "spawn":
            spawn_rrd(choice.rrd)
            typer.echo("opened the Rerun viewer")
        else:
            with serve_rrd(choice.rrd) as served:
                typer.echo(f"serving the web viewer at {served.url} (Ctrl-C to stop)")
                served.wait()
    except AlphaTraceError as exc:
        _fail(exc)


@app.command("explain")
def explain_command(trace: Path = typer.Argument(..., help="A .mcap trace."),
                    as_json: bool = typer.Option(False, "--json", help="Print JSON: outcome and findings.")) -> None:
    """Why a run failed or cost so much: findings (ineffective actions, loops, judge disagreements, ...) with their nodes."""
    try:
        from viz.explain import explain, format_explanation

        explanation = explain(trace)
    except AlphaTraceError as exc:
        _fail(exc)
        return
    _emit_json(explanation.to_dict()) if as_json else typer.echo(format_explanation(explanation), nl=False)


def main() -> None:
    app(prog_name="alpha-trace")


if __name__ == "__main__":
    sys.exit(main())
