"""The typer application and what every command shares: one-line errors and warnings, JSON output, `--set`."""

from __future__ import annotations

import json
import warnings

import typer

from alpha_trace.errors import AlphaTraceError

__all__ = ["app", "emit_json", "export_app", "fail", "import_app", "parse_sets"]

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Record, replay, inspect and visualise Agent Alpha tree searches.")
export_app = typer.Typer(no_args_is_help=True, help="Write a trace in another tool's format.")
app.add_typer(export_app, name="export")
import_app = typer.Typer(no_args_is_help=True, help="Make traces from other agents' recorded runs.")
app.add_typer(import_app, name="import")


def _one_line_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                      file: object = None, line: str | None = None) -> None:
    typer.echo(f"warning: {message}", err=True)


def _print_version(value: bool) -> None:
    if value:
        import platform

        import alpha_trace

        typer.echo(f"alpha-trace {alpha_trace.__version__} (Python {platform.python_version()})")
        raise typer.Exit()


@app.callback()
def _every_command(
        version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                     help="Print the version and exit."),
) -> None:
    # A warning (a damaged trace read up to the damage, say) is one line on stderr, as errors are,
    # not Python's "file:line: Category: ..." with a line of source under it.
    warnings.showwarning = _one_line_warning


def fail(exc: AlphaTraceError) -> None:
    """Print the error as one line on stderr and exit with its code."""
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(exc.exit_code)


def emit_json(data: object) -> None:
    typer.echo(json.dumps(data, indent=2, sort_keys=False, default=str))


def parse_sets(values: list[str]) -> dict[str, str]:
    """``--set key=value`` items as a dict (keys are checked later, against the config)."""
    from alpha_trace.config import CONFIG_KEYS
    from alpha_trace.errors import UsageError

    out = {}
    for item in values:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--set takes key=value, got {item!r}; valid keys: {', '.join(CONFIG_KEYS)}")
        out[key.strip()] = value.strip()
    return out
