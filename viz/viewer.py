"""Opening a recording: spawn the native viewer, or serve the web viewer on 127.0.0.1, or just save the .rrd."""

from __future__ import annotations

import importlib.util
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping
from urllib.parse import quote

from alpha_trace.errors import UsageError
from viz.errors import ViewerError

__all__ = ["ViewChoice", "choose_view", "has_display", "rerun_binary", "free_port", "web_viewer_url", "ServedViewer", "serve_rrd", "spawn_rrd",
           "open_command", "rerun_script"]


def has_display(environ: Mapping[str, str] | None = None) -> bool:
    """True when a native window can open (DISPLAY or WAYLAND_DISPLAY is set)."""
    env = os.environ if environ is None else environ
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))


def rerun_binary() -> str:
    """The viewer executable shipped in the rerun-sdk wheel (run directly: the ``rerun`` script is a Python
    wrapper whose child outlives it when the wrapper is stopped)."""
    override = os.environ.get("RERUN_CLI_PATH")
    if override:
        return override
    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or not spec.submodule_search_locations:
        raise ViewerError("the Rerun viewer is not installed (rerun-sdk ships it): run `pip install rerun-sdk`")
    folder = Path(list(spec.submodule_search_locations)[0])
    bundled = folder / "Rerun.app" / "Contents" / "MacOS" / "Rerun"
    exe = bundled if sys.platform == "darwin" and bundled.exists() else folder / (
        "rerun.exe" if sys.platform.startswith("win") else "rerun")
    if not exe.exists():
        raise ViewerError(f"the Rerun viewer binary is missing at {exe}")
    return str(exe)


def rerun_script(environ: Mapping[str, str] | None = None) -> str:
    """How to name the ``rerun`` command in a printed hint: ``rerun`` when it is the one on PATH, else the
    one installed beside this Python (``.venv/bin/rerun`` run from the project, where the venv is not activated)."""
    beside = Path(sys.executable).parent / ("rerun.exe" if sys.platform.startswith("win") else "rerun")
    if not beside.exists():
        return "rerun"
    env = os.environ if environ is None else environ
    found = shutil.which("rerun", path=env.get("PATH", os.defpath))
    if found is not None and Path(found).resolve() == beside.resolve():
        return "rerun"
    try:
        relative = os.path.relpath(beside)
    except ValueError:  # another drive (Windows)
        return str(beside)
    return relative if not relative.startswith("..") else str(beside)


def open_command(*rrd_paths: str | os.PathLike[str]) -> str:
    """The shell command that opens saved recordings."""
    return " ".join([rerun_script(), *(os.fspath(p) for p in rrd_paths)])


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def web_viewer_url(web_port: int, grpc_port: int, host: str = "127.0.0.1") -> str:
    """The page that loads the recording served at ``grpc_port`` into the web viewer at ``web_port``."""
    return f"http://{host}:{web_port}?url=" + quote(f"rerun+http://{host}:{grpc_port}/proxy", safe="")


@dataclass
class ServedViewer:
    """A running ``rerun --serve-web`` process serving one recording."""

    process: subprocess.Popen[Any]
    url: str
    web_port: int
    grpc_port: int

    def stop(self, timeout: float = 10.0) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout)

    def wait(self) -> None:
        """Block until the viewer exits or Ctrl-C reaches this process; stop it either way.

        The caller decides what else interrupts the wait: the CLI turns SIGTERM into KeyboardInterrupt at its
        entry point (a library call leaves the process's signal handlers alone).
        """
        try:
            self.process.wait()
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def __enter__(self) -> "ServedViewer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _wait_for_port(port: int, host: str, proc: subprocess.Popen[Any], timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise ViewerError(f"the Rerun web viewer exited with code {proc.returncode} before serving")
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.settimeout(0.2)
            if s.connect_ex((host, port)) == 0:
                return
        time.sleep(0.1)
    raise ViewerError(f"the Rerun web viewer did not open port {port} within {timeout:.0f} s")


def serve_rrd(*rrd_paths: str | os.PathLike[str], web_port: int | None = None, grpc_port: int | None = None,
              host: str = "127.0.0.1", timeout: float = 30.0, quiet: bool = True) -> ServedViewer:
    """Serve .rrd files in the web viewer (offline: the viewer comes with the wheel) and wait until it listens.
    Several files open as several recordings, each with its own blueprint.

    Raises:
        ViewerError: the viewer is missing, exits, or does not listen in time.
    """
    paths = [Path(p) for p in rrd_paths]
    for path in paths:
        if not path.is_file():
            raise ViewerError(f"no recording at {path}")
    web, grpc = web_port or free_port(host), grpc_port or free_port(host)
    out = subprocess.DEVNULL if quiet else None
    proc = subprocess.Popen([rerun_binary(), "--serve-web", "--bind", host, "--web-viewer-port", str(web),
                             "--port", str(grpc), *map(str, paths)], stdout=out, stderr=out, stdin=subprocess.DEVNULL)
    served = ServedViewer(process=proc, url=web_viewer_url(web, grpc, host), web_port=web, grpc_port=grpc)
    try:
        _wait_for_port(web, host, proc, timeout)
        _wait_for_port(grpc, host, proc, timeout)
    except BaseException:
        served.stop()
        raise
    return served


def spawn_rrd(*rrd_paths: str | os.PathLike[str]) -> subprocess.Popen[Any]:
    """Open .rrd files in the native viewer, detached (it keeps running after alpha-trace exits)."""
    if not has_display():
        raise ViewerError("no display to open the viewer on (DISPLAY and WAYLAND_DISPLAY are unset); "
                          "use --save, or --serve for the web viewer")
    return subprocess.Popen([rerun_binary(), *map(os.fspath, rrd_paths)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


@dataclass(frozen=True, slots=True, kw_only=True)
class ViewChoice:
    """What ``alpha-trace view`` does: save the .rrd (and print how to open it), spawn the viewer, or serve it."""

    action: str  # "save", "spawn" or "serve"
    rrd: Path


def choose_view(trace: str | os.PathLike[str], *, save: str | os.PathLike[str] | None = None, serve: bool = False,
                spawn: bool = False, environ: Mapping[str, str] | None = None) -> ViewChoice:
    """``--serve`` serves, ``--spawn`` spawns, ``--save`` alone saves; with no option, spawn where a display
    exists and otherwise save beside the trace. The .rrd goes to ``save`` or beside the trace.

    Raises:
        UsageError: --serve and --spawn together.
    """
    if serve and spawn:
        raise UsageError("--serve and --spawn exclude each other: serve the web viewer or spawn the native one")
    rrd = Path(save) if save is not None else Path(trace).with_suffix(".rrd")
    if serve:
        return ViewChoice(action="serve", rrd=rrd)
    if spawn or (save is None and has_display(environ)):
        return ViewChoice(action="spawn", rrd=rrd)
    return ViewChoice(action="save", rrd=rrd)
