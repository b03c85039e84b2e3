"""`run`, `tasks` and `demo`: running the agent."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from alpha_trace.cli._app import app, emit_json, fail, parse_sets
from alpha_trace.config import DEFAULT_MAX_CALL_FAILURES, SearchConfig
from alpha_trace.errors import AlphaTraceError

__all__: list[str] = []

_DEFAULT = SearchConfig()  # the defaults --help shows for the options that leave a key unset


@app.command()
def run(
    task: str = typer.Argument(..., help="Task id, e.g. sim/chrome/bing-default-search (see `alpha-trace tasks`)."),
    llm: str = typer.Option("scripted", help="scripted, or openai:MODEL for any OpenAI-compatible server."),
    base_url: Optional[str] = typer.Option(None, help="Base URL of an OpenAI-compatible server (vLLM, Ollama, LM Studio)."),
    seed: int = typer.Option(0, help="Run seed; every random choice and every call's seed derives from it."),
    iterations: Optional[int] = typer.Option(None, help=f"Search iterations (default {_DEFAULT.iterations})."),
    expansion: Optional[int] = typer.Option(None, help=f"Candidates per expansion, K (default {_DEFAULT.expansion})."),
    chunk: Optional[int] = typer.Option(None, help=f"Atomic actions per node (default {_DEFAULT.chunk})."),
    c: Optional[float] = typer.Option(None, "--c", help=f"Alpha-UCT exploration constant (default {_DEFAULT.c})."),
    backup: Optional[str] = typer.Option(None, help=f"max or mean (default {_DEFAULT.backup})."),
    judge: Optional[str] = typer.Option(None, help=f"comparative or independent (default {_DEFAULT.judge})."),
    set_: List[str] = typer.Option([], "--set", help="Any other config key, key=value (repeatable)."),
    workers: int = typer.Option(1, help="Parallel workers (environment instances); never changes the result."),
    max_call_failures: int = typer.Option(DEFAULT_MAX_CALL_FAILURES, help="This many failed LLM calls in a row (each after its retries) end the run as an error."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Trace file (default runs/<task>-s<seed>.mcap)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    view: bool = typer.Option(False, "--view", help="Stream the search to the Rerun viewer as it runs (never changes the events)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress on stderr (a live line on a terminal, else a line per iteration)."),
) -> None:
    """Run the full agent on a task and record the trace."""
    try:
        from alpha_trace.config import RunOptions
        from alpha_trace.llm.factory import client_from_spec
        from alpha_trace.outputs import writable_file
        from alpha_trace.runner import result_summary, run_search
        from alpha_trace.tasks import instantiate_task, resolve_task
        from recorder import McapRecorder

        overrides = parse_sets(set_)
        for key, value in (("iterations", iterations), ("expansion", expansion), ("chunk", chunk), ("c", c),
                           ("backup", backup), ("judge", judge)):
            if value is not None:
                overrides[key] = str(value)
        overrides["seed"] = str(seed)
        config = SearchConfig().with_overrides(overrides)
        spec = resolve_task(task)
        client = client_from_spec(llm, base_url=base_url)
        out = writable_file(output or Path("runs") / f"{spec.id.replace('/', '_')}-s{seed}.mcap", option="-o",
                            suffix=".mcap")  # before the search is spent
        out.parent.mkdir(parents=True, exist_ok=True)
        options = RunOptions(workers=workers, max_call_failures=max_call_failures, llm=llm,
                             base_url=getattr(client, "endpoint", None), output=str(out), view=view)
        # before any file is opened: a seed-drawn instruction is read here, and a missing browser stops here
        spec, factory = instantiate_task(spec, config.seed)
        live = None
        if view:
            from viz.sink import open_live_sink

            live, where = open_live_sink(out)
            typer.echo(where, err=True)
        from alpha_trace.cli.progress import search_progress
        from alpha_trace.sink import TeeSink

        with McapRecorder(out) as recorder, search_progress(quiet=quiet) as progress:
            sinks = [s for s in (recorder, live, progress) if s is not None]
            result = run_search(spec, config, client, TeeSink(*sinks), options=options, env_factory=factory)
        if live is not None:
            live.close()
            if live.error:
                typer.echo(f"warning: the viewer stopped streaming: {live.error}", err=True)
    except AlphaTraceError as exc:
        fail(exc)
        return
    except KeyboardInterrupt:  # Ctrl-C outside the search (which records it and returns): before it began
        typer.echo("interrupted (Ctrl-C) before the search began", err=True)
        raise typer.Exit(130) from None
    summary = result_summary(result, str(out))
    if as_json:
        emit_json(summary)
    else:
        typer.echo(f"{spec.id}: {result.outcome} ({result.stop_reason}) after {result.iterations} iterations, "
                   f"{result.nodes} nodes, {result.llm_calls} LLM calls, {result.wall_s:.1f} s")
        typer.echo(f"final path: {' > '.join(result.final_path)}")
        typer.echo(f"trace: {out}")
    from alpha_trace.cli.resuming import stopped_early, warn_failed_calls

    if result.outcome == "error":  # a dead model or Ctrl-C: one line with the command that continues the run
        stopped_early(result.stop_reason, result.error, getattr(client, "endpoint", None), out)
        typer.echo(f"error: the run failed: {result.error}", err=True)
        raise typer.Exit(1)
    warn_failed_calls(out)


@app.command()
def tasks(
    prefix: str = typer.Argument("", help="Only ids starting with this, e.g. sim/chrome."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON list."),
) -> None:
    """List the tasks `alpha-trace run` knows."""
    from alpha_trace.errors import UsageError
    from alpha_trace.tasks import list_tasks

    specs = list_tasks(prefix)
    if not specs:
        known = sorted({t.id.rsplit("/", 1)[0] + "/" for t in list_tasks()})
        fail(UsageError(f"no task id starts with {prefix!r}; known prefixes: {', '.join(known)}"))
    if as_json:
        emit_json([{"id": t.id, "domain": t.domain, "instruction": t.instruction, "difficulty": t.difficulty,
                     "feasible": t.feasible, "expected_steps": t.expected_steps} for t in specs])
        return
    for t in specs:
        flag = "" if t.feasible else "  [infeasible]"
        typer.echo(f"{t.id:45s} {t.difficulty:7s} {t.expected_steps:3d} steps  {t.instruction}{flag}")


@app.command()
def demo(
    task: str = typer.Option("sim/chrome/bing-default-search", help="The sim task to run."),
    out_dir: Path = typer.Option(Path("runs/demo"), "-o", "--output", help="Folder for the trace and its companions."),
    seed: int = typer.Option(0, help="Run seed."),
) -> None:
    """The whole loop on the built-in simulator: run and record, replay and verify, explain, save an .rrd."""
    try:
        from alpha_trace.config import RunOptions
        from alpha_trace.llm.factory import client_from_spec
        from alpha_trace.outputs import writable_file, writable_folder
        from alpha_trace.runner import run_search
        from recorder import McapRecorder
        from recorder.commands import info_dict
        from replay import replay_trace
        from viz import explain, export_rrd, format_explanation
        from viz.viewer import open_command

        folder = writable_folder(out_dir, option="-o")
        for name in ("demo.mcap", "demo.replay.mcap", "demo.rrd"):  # each checked before the run is spent
            writable_file(folder / name, option="-o")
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
        typer.echo(f"      open it with:  {open_command(rrd)}   (or: alpha-trace view {trace} --serve)")
        if not replayed.identical:
            raise typer.Exit(1)
    except AlphaTraceError as exc:
        fail(exc)
