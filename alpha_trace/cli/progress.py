"""Progress of long commands on stderr: a live line on a terminal, plain flushed lines elsewhere.

A search's progress is an EventSink that only reads the events the search emits (RunStarted's
iteration budget, LLMCalled, IterationFinished's tree size and best value), so showing it can never
change what is recorded. Nothing here writes to stdout: ``--json`` output stays clean.
"""

from __future__ import annotations

import io
import math
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO, TypeVar

from alpha_trace.events import (
    Event,
    IterationFinished,
    LLMCalled,
    RunFinished,
    RunStarted,
)
from alpha_trace.sink import NullSink

__all__ = ["Display", "SearchProgress", "below", "counted", "display", "per_finished", "per_trace", "search_progress"]

T = TypeVar("T")


class Display:
    """Where progress goes: ``status`` is the current state (drawn live on a terminal, dropped
    elsewhere), ``line`` a step worth a line of its own in a log (kept on a terminal too)."""

    def __init__(self, stream: TextIO, *, live: bool, clock: Callable[[], float] = time.monotonic) -> None:
        self.stream, self.clock = stream, clock
        self._status: Callable[[], str] = lambda: ""
        self.final: Callable[[], str] | None = None  # what stays on the terminal at the end (default: the status)
        self._live = None
        self._closed: str | None = None
        self._stderr: TextIO | None = None
        self._above = _LinesAbove(self)
        self._lock = threading.Lock()
        if live:
            from rich.console import Console
            from rich.live import Live
            from rich.spinner import Spinner

            self._spinner = Spinner("dots", style="cyan")
            # stdout is never redirected into the live display: it belongs to the command's result
            self._live = Live(console=Console(file=stream, force_terminal=True, highlight=False),
                              get_renderable=self._render, refresh_per_second=8, transient=False,
                              redirect_stdout=False, redirect_stderr=False)
            self._live.start()
            if stream is sys.stderr:  # what else the command writes to stderr (warnings) goes above the line
                self._stderr, sys.stderr = sys.stderr, self._above

    @property
    def live(self) -> bool:
        return self._live is not None

    def status(self, text: Callable[[], str]) -> None:
        """Show ``text()`` as the live line from now on (it is called at each redraw, so times tick)."""
        self._status = text
        if self._live is not None:
            self._live.refresh()

    def line(self, text: str) -> None:
        """One line: printed above the live line on a terminal, written and flushed elsewhere."""
        with self._lock:
            if self._live is not None:
                self._live.console.print(text, markup=False, highlight=False, soft_wrap=True)  # whole, as written
            else:
                self.stream.write(text + "\n")
                self.stream.flush()

    def close(self) -> None:
        """Stop the live line, leaving its last state on the terminal."""
        if self._stderr is not None:
            sys.stderr, self._stderr = self._stderr, None
            self._above.close()
        live, self._live = self._live, None
        if live is not None:
            final = (self.final or self._status)()
            self._closed = final
            live.transient = not final  # nothing to keep: the line is wiped
            live.refresh()
            live.stop()

    def _render(self):
        from rich.text import Text

        if self._closed is not None:  # the last state, without the spinner
            return Text(self._closed, no_wrap=True, overflow="ellipsis")
        self._spinner.update(text=Text(self._status(), no_wrap=True, overflow="ellipsis"))
        return self._spinner


class _LinesAbove(io.TextIOBase):
    """sys.stderr while a live line is drawn: each complete line written is printed above it.

    Not rich's own redirection: typer's echo unwraps that proxy to the terminal's buffer, and its
    warnings would land in the middle of the live line.
    """

    encoding, errors = "utf-8", "strict"

    def __init__(self, display: Display) -> None:
        self.display, self._pending = display, ""

    def writable(self) -> bool:
        return True

    def isatty(self) -> bool:
        return True

    def write(self, text: str) -> int:
        if not isinstance(text, str):
            raise TypeError(f"write() argument must be str, not {type(text).__name__}")
        *lines, self._pending = (self._pending + text).split("\n")
        for line in lines:
            self.display.line(line)
        return len(text)

    def flush(self) -> None:
        pass

    def close(self) -> None:
        """Print what is left of a last line that had no newline."""
        if self._pending:
            self.display.line(self._pending)
            self._pending = ""
        super().close()


@contextmanager
def display(*, quiet: bool = False, stream: TextIO | None = None) -> Iterator[Display | None]:
    """A Display on ``stream`` (stderr by default), live when it is a terminal; None with ``quiet``."""
    if quiet:
        yield None
        return
    out = stream if stream is not None else sys.stderr
    shown = Display(out, live=bool(getattr(out, "isatty", lambda: False)()))
    try:
        yield shown
    finally:
        shown.close()


class SearchProgress(NullSink):
    """An EventSink that shows a search as it goes: the iteration out of the budget, nodes, calls,
    best value and elapsed time. It keeps no event and changes none.

    Args:
        display: where the progress goes.
        prefix: put before every line (``"replay "``, ``"check 2/5 a.mcap: "``).
        interval: least seconds between two plain iteration lines (0: one line per iteration); the
            live line shows every iteration whatever it is.
    """

    def __init__(self, display: Display, *, prefix: str = "", interval: float = 0.0) -> None:
        self.display, self.prefix, self.interval = display, prefix, interval
        self.clock = display.clock
        self.budget: int | None = None
        self.iteration = self.calls = 0
        self.nodes = 1
        self.best = math.nan
        self.started = False
        self._start = self.clock()
        self._end: float | None = None  # the clock stops when the run has finished
        self._last_line = self._start if interval else -math.inf  # with an interval, a short search prints no line
        display.status(self.text)
        display.final = lambda: self.text() if self.started else ""  # a search that never started leaves no line

    def text(self) -> str:
        """``iteration 3/20: 14 nodes, 61 calls, best 0.62, 4.1 s`` (``starting, 0.4 s`` before the run starts)."""
        elapsed = f"{(self._end if self._end is not None else self.clock()) - self._start:.1f} s"
        if not self.started:
            return f"{self.prefix}starting, {elapsed}"
        budget = f"/{self.budget}" if self.budget is not None else ""
        best = f"{self.best:.2f}" if math.isfinite(self.best) else "-"
        return (f"{self.prefix}iteration {max(self.iteration, 1)}{budget}: {self.nodes} node{'s' * (self.nodes != 1)}, "
                f"{self.calls} call{'s' * (self.calls != 1)}, best {best}, {elapsed}")

    def emit(self, event: Event) -> None:
        if isinstance(event, RunStarted):
            iterations = event.config.get("iterations")
            self.budget = iterations if isinstance(iterations, int) else None
            self.started, self._start = True, self.clock()
        elif isinstance(event, LLMCalled):
            self.calls += 1
        elif isinstance(event, RunFinished):
            self._end = self.clock()
        self.iteration = max(self.iteration, event.iteration)
        if isinstance(event, IterationFinished):
            self.nodes, self.best = event.tree_size, event.best_value
            now = self.clock()
            if not self.display.live and now - self._last_line >= self.interval:
                self._last_line = now
                self.display.line(self.text())


@contextmanager
def search_progress(*, quiet: bool = False, prefix: str = "",
                    stream: TextIO | None = None) -> Iterator[SearchProgress | None]:
    """A SearchProgress on stderr for one search (``run``, ``replay``); None with ``quiet``."""
    with display(quiet=quiet, stream=stream) as shown:
        yield SearchProgress(shown, prefix=prefix) if shown is not None else None


def per_trace(shown: Display | None, *, verb: str = "check",
              interval: float = 10.0) -> Callable[[int, int, Path], SearchProgress] | None:
    """The hook ``check_traces`` calls before each trace: that trace's search progress, after a line
    naming it (off a terminal, then an iteration line only every ``interval`` seconds of a long one);
    on a terminal each finished trace's last state stays as a line above the live one."""
    if shown is None:
        return None
    previous: list[SearchProgress] = []

    def start(index: int, total: int, path: Path) -> SearchProgress:
        if not shown.live:
            shown.line(f"{verb} {index}/{total}: {path}")
        elif previous and previous[-1].started:
            shown.line(previous[-1].text())
        previous[:] = [SearchProgress(shown, prefix=f"{verb} {index}/{total} {path.name}: ", interval=interval)]
        return previous[0]

    return start


def per_finished(shown: Display | None, *, verb: str = "check") -> Callable[[int, int, Any], None] | None:
    """The hook ``check_traces`` calls as each trace checked in parallel ends: ``verb k/n done: path`` (a
    line off a terminal; the live line on one), the result's own line following at the end."""
    if shown is None:
        return None
    start = shown.clock()

    def ended(count: int, total: int, result: Any) -> None:
        text = f"{verb} {count}/{total} done: {result.path}"
        if shown.live:
            shown.status(lambda: f"{text}, {shown.clock() - start:.1f} s")
        else:
            shown.line(text)

    return ended


def counted(items: Iterable[T], shown: Display | None, *, verb: str, name: Callable[[T], str] = str) -> Iterator[T]:
    """Yield ``items``, showing ``verb i/n: name`` for each as it starts (a line per item off a terminal)."""
    items = list(items)
    start = shown.clock() if shown is not None else 0.0
    for index, item in enumerate(items, 1):
        if shown is not None:
            text = f"{verb} {index}/{len(items)}: {name(item)}"
            if shown.live:
                shown.status(lambda text=text: f"{text}, {shown.clock() - start:.1f} s")
            else:
                shown.line(text)
        yield item


def below(path: Path, root: Path) -> str:
    """``path`` relative to ``root`` (its name when it is ``root``; whole when it is elsewhere)."""
    try:
        inner = path.relative_to(root)
    except ValueError:
        return str(path)
    return str(inner) if inner.parts else path.name
