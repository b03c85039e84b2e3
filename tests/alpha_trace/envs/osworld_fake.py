"""A local fake of an OSWorld VM: the VM server's HTTP API on 127.0.0.1 over a tiny "Notes" desktop,
and a fake provider and VM manager for desktop_env's factory (the stubs for the modules desktop_env
imports that these tests do not exercise are in osworld_stubs.py).

The HTTP surface follows desktop_env 1.0.2's controllers: GET /screenshot (PNG bytes),
/accessibility ({"AT": xml}), /terminal ({"output": ...}); POST /execute ({"command": [...],
"shell": bool} -> {"status", "output", "error", "returncode"}; pyautogui commands arrive as
``["python", "-c", "import pyautogui; import time; pyautogui.FAILSAFE = False; <command>"]``),
/setup/<step> (launch, execute, open_file, upload, activate_window, close_window, ...),
/start_recording, /end_recording, /screen_size, and the code agent's /run_bash_script and /run_python
(osworld_fake_code.py).
"""

from __future__ import annotations

import copy
import io
import json
import threading
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from PIL import Image, ImageDraw

from tests.alpha_trace.envs.osworld_fake_code import run_bash_script, run_python_snippet

WIDTH, HEIGHT = 800, 500
SETTINGS = "/home/user/.config/notes/settings"
STATE_NS = "https://accessibility.ubuntu.example.org/ns/state"
COMPONENT_NS = "https://accessibility.ubuntu.example.org/ns/component"
VALUE_NS = "https://accessibility.ubuntu.example.org/ns/value"

TASK_CONFIG = {
    "id": "5c1e7d2a-notes-spellcheck",
    "snapshot": "notes",
    "instruction": "Turn on Spell check in the Notes preferences and apply it.",
    "source": "alpha-trace test",
    "config": [{"type": "launch", "parameters": {"command": ["notes"]}}],
    "related_apps": ["notes"],
    "evaluator": {
        "postconfig": [{"type": "execute", "parameters": {"command": ["pkill", "notes"]}}],
        "func": "exact_match",
        "result": {"type": "vm_command_line", "command": ["cat", SETTINGS]},
        "expected": {"type": "rule", "rules": {"expected": "spellcheck=on\n"}},
    },
}
INFEASIBLE_CONFIG = {**TASK_CONFIG, "id": "9f0b-notes-teleport", "instruction": "Teleport the Notes window to Mars.",
                     "evaluator": {"func": "infeasible"}}


@dataclass
class Element:
    role: str
    name: str
    x: int
    y: int
    w: int
    h: int
    states: tuple[str, ...] = ()
    value: str = ""
    showing: bool = True

    def hit(self, x: int, y: int) -> bool:
        return self.showing and self.x <= x < self.x + self.w and self.y <= y < self.y + self.h


@dataclass
class Desktop:
    """The VM's state: the Notes app, its preferences dialog and its settings file."""

    app: bool = False
    prefs: bool = False
    spell: bool = False
    lines: bool = False
    applied: bool = False
    focus: str = ""
    text: str = ""
    pointer: tuple[int, int] = (WIDTH // 2, HEIGHT // 2)

    def elements(self) -> list[Element]:
        if not self.app:
            return [Element("icon", "Notes", 20, 20, 64, 64, ("enabled",))]
        out = [Element("frame", "Notes", 0, 0, WIDTH, HEIGHT, ("enabled", "active")),
               Element("push-button", "Preferences", 20, 40, 120, 30, ("enabled",)),
               Element("push-button", "Help", 160, 40, 80, 30, ("enabled",)),
               Element("text-field", "Note", 20, 90, 420, 200, ("enabled", "editable") +
                       (("focused",) if self.focus == "Note" else ()), value=self.text),
               Element("label", f"Spell check: {'on' if self.applied else 'off'}", 20, 460, 220, 20, ("enabled",)),
               Element("push-button", "Hidden tools", 700, 40, 80, 30, ("enabled",), showing=False)]
        if self.prefs:
            out += [Element("dialog", "Preferences", 200, 120, 400, 220, ("enabled", "modal")),
                    Element("check-box", "Spell check", 220, 160, 200, 24, ("enabled",) + (("checked",) if self.spell else ())),
                    Element("check-box", "Line numbers", 220, 200, 200, 24, ("enabled",) + (("checked",) if self.lines else ())),
                    Element("push-button", "Apply", 400, 300, 80, 30, ("enabled",)),
                    Element("push-button", "Cancel", 500, 300, 80, 30, ("enabled",))]
        return out

    # -- input ----------------------------------------------------------------------------
    def click(self, x: int, y: int, clicks: int = 1) -> None:
        self.pointer = (x, y)
        hits = [e for e in self.elements() if e.hit(x, y)]
        if not hits:
            return
        target = hits[-1]  # topmost
        if target.role == "icon" and clicks >= 2:
            self.app = True
        elif self.prefs and target.name not in ("Spell check", "Line numbers", "Apply", "Cancel", "Preferences"):
            return  # the modal dialog takes every click
        elif target.name == "Preferences" and target.role == "push-button":
            self.prefs = True
        elif target.name == "Spell check":
            self.spell = not self.spell
        elif target.name == "Line numbers":
            self.lines = not self.lines
        elif target.name == "Apply":
            self.applied, self.prefs = self.spell, False
        elif target.name == "Cancel":
            self.spell, self.prefs = self.applied, False
        elif target.name == "Note":
            self.focus = "Note"

    def type(self, text: str) -> None:
        if self.focus == "Note" and self.app and not self.prefs:
            self.text += text

    def key(self, *keys: str) -> None:
        if keys == ("escape",) and self.prefs:
            self.spell, self.prefs = self.applied, False
        elif keys == ("enter",) and self.focus == "Note":
            self.text += "\n"

    def files(self) -> dict[str, str]:
        return {SETTINGS: f"spellcheck={'on' if self.applied else 'off'}\n"}

    def write_file(self, path: str, text: str) -> bool:
        """A program writing the settings file changes what Notes applies (False: no such file here)."""
        if path != SETTINGS:
            return False
        self.applied = self.spell = text.strip() == "spellcheck=on"
        return True

    # -- output ---------------------------------------------------------------------------
    def png(self) -> bytes:
        img = Image.new("RGB", (WIDTH, HEIGHT), (52, 101, 164) if not self.app else (240, 240, 236))
        draw = ImageDraw.Draw(img)
        for e in self.elements():
            if not e.showing:
                continue
            fill = (210, 230, 255) if "checked" in e.states or "focused" in e.states else None
            draw.rectangle([e.x, e.y, e.x + e.w - 1, e.y + e.h - 1], outline=(30, 30, 30), fill=fill)
            draw.text((e.x + 4, e.y + 4), e.name + (f": {e.value}" if e.value else ""), fill=(0, 0, 0))
        px, py = self.pointer
        draw.polygon([(px, py), (px + 10, py + 14), (px + 3, py + 12)], fill=(0, 0, 0))
        buf = io.BytesIO()
        img.save(buf, format="PNG", compress_level=1)
        return buf.getvalue()

    def accessibility(self) -> str:
        for prefix, uri in (("st", STATE_NS), ("cp", COMPONENT_NS), ("val", VALUE_NS)):
            ET.register_namespace(prefix, uri)
        root = ET.Element("desktop-frame", {"name": "main"})
        parent = root
        for e in self.elements():
            attrs = {"name": e.name, f"{{{STATE_NS}}}visible": "true",
                     f"{{{STATE_NS}}}showing": "true" if e.showing else "false",
                     f"{{{COMPONENT_NS}}}screencoord": f"({e.x}, {e.y})", f"{{{COMPONENT_NS}}}size": f"({e.w}, {e.h})"}
            attrs.update({f"{{{STATE_NS}}}{s}": "true" for s in e.states})
            if e.value:
                attrs[f"{{{VALUE_NS}}}value"] = e.value
            el = ET.SubElement(parent, e.role, attrs)
            if e.role == "frame":
                parent = el
        return ET.tostring(root, encoding="unicode")


class _FakePyAutoGUI:
    """The part of pyautogui the VM server's `python -c` commands reach, acting on the desktop."""

    def __init__(self, desktop: Desktop) -> None:
        self.d = desktop
        self.FAILSAFE = True

    def _at(self, x: Any, y: Any) -> tuple[int, int]:
        return (int(x), int(y)) if x is not None and y is not None else self.d.pointer

    def click(self, x=None, y=None, clicks=1, interval=0.0, button="left", **_kw):
        if button == "left":
            self.d.click(*self._at(x, y), clicks=int(clicks))
        else:
            self.d.pointer = self._at(x, y)

    def doubleClick(self, x=None, y=None, **kw):
        self.d.click(*self._at(x, y), clicks=2)

    def rightClick(self, x=None, y=None, **kw):
        self.d.pointer = self._at(x, y)

    def moveTo(self, x=None, y=None, *args, **kw):
        self.d.pointer = self._at(x, y)

    def dragTo(self, x=None, y=None, *args, **kw):
        self.d.pointer = self._at(x, y)

    def typewrite(self, text, interval=0.0):
        self.d.type(text if isinstance(text, str) else "".join(text))

    write = typewrite

    def press(self, key, *args, **kw):
        self.d.key(str(key).lower())

    def hotkey(self, *keys, **kw):
        self.d.key(*[str(k).lower() for k in keys])

    def scroll(self, clicks, *args, **kw):
        pass

    hscroll = vscroll = scroll


class _FakeTime:
    @staticmethod
    def sleep(seconds: float) -> None:
        pass


@dataclass
class FakeVM:
    """The VM: its desktop, its snapshots, and a log of every request its server answered."""

    desktop: Desktop = field(default_factory=Desktop)
    snapshots: dict[str, Desktop] = field(default_factory=dict)
    requests: list[tuple[str, str, Any]] = field(default_factory=list)
    commands: list[str] = field(default_factory=list)  # pyautogui code the VM ran
    running: bool = False
    port: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def __post_init__(self) -> None:
        self.snapshots["init_state"] = copy.deepcopy(self.desktop)

    def save(self, name: str) -> None:
        with self.lock:
            self.snapshots[name] = copy.deepcopy(self.desktop)

    def revert(self, name: str) -> None:
        with self.lock:
            self.desktop = copy.deepcopy(self.snapshots[name])
            self.running = False  # vmrun revertToSnapshot leaves the VM to be started again

    def run_python(self, code: str) -> dict[str, Any]:
        fakes = {"pyautogui": _FakePyAutoGUI(self.desktop), "time": _FakeTime()}

        def importer(name, *args, **kwargs):
            if name in fakes:
                return fakes[name]
            raise ImportError(f"No module named {name!r} on the fake VM")

        self.commands.append(code.split("pyautogui.FAILSAFE = False; ", 1)[-1])
        try:
            exec(code, {"__builtins__": {"__import__": importer}})
        except Exception as exc:  # what `python -c` prints on the VM
            return {"status": "error", "output": "", "error": f"{type(exc).__name__}: {exc}", "returncode": 1}
        return {"status": "success", "output": "", "error": "", "returncode": 0}

    def run_bash(self, script: str, timeout: int) -> dict[str, Any]:
        self.commands.append("bash: " + script)
        return run_bash_script(self.desktop, script, timeout)

    def run_python_code(self, code: str) -> dict[str, Any]:
        self.commands.append("python: " + code)
        return run_python_snippet(code)

    def run(self, command: Any, shell: bool) -> dict[str, Any]:
        argv = command.split() if isinstance(command, str) else list(command)
        if argv[:2] == ["python", "-c"] and len(argv) >= 3 and not isinstance(command, str):
            return self.run_python(argv[2])
        if argv and argv[0] == "cat":
            files = self.desktop.files()
            if argv[1] in files:
                return {"status": "success", "output": files[argv[1]], "error": "", "returncode": 0}
            return {"status": "error", "output": "", "error": f"cat: {argv[1]}: No such file", "returncode": 1}
        if argv[:2] == ["pkill", "notes"]:
            self.desktop.app = self.desktop.prefs = False
            self.desktop.focus = ""
        return {"status": "success", "output": "", "error": "", "returncode": 0}

    def handle(self, method: str, path: str, body: Any) -> tuple[int, str, bytes]:
        with self.lock:
            self.requests.append((method, path, body))
            d = self.desktop
            if method == "GET" and path == "/screenshot":
                return 200, "image/png", d.png()
            if method == "GET" and path == "/accessibility":
                return 200, "application/json", json.dumps({"AT": d.accessibility()}).encode()
            if method == "GET" and path == "/terminal":
                return 200, "application/json", json.dumps({"output": ""}).encode()
            if method == "POST" and path in ("/execute", "/setup/execute"):
                return 200, "application/json", json.dumps(self.run(body["command"], body.get("shell", False))).encode()
            if method == "POST" and path == "/run_bash_script":
                return 200, "application/json", json.dumps(self.run_bash(body["script"], body.get("timeout", 30))).encode()
            if method == "POST" and path == "/run_python":
                return 200, "application/json", json.dumps(self.run_python_code(body["code"])).encode()
            if method == "POST" and path == "/setup/launch":
                if list(body["command"])[:1] == ["notes"]:
                    d.app = True
                return 200, "application/json", json.dumps({"status": "success"}).encode()
            if method == "POST" and path == "/screen_size":
                return 200, "application/json", json.dumps({"width": WIDTH, "height": HEIGHT}).encode()
            if method == "POST" and path in ("/start_recording", "/end_recording") or path.startswith("/setup/"):
                return 200, "application/octet-stream" if path == "/end_recording" else "text/plain", b""
            return 404, "text/plain", b"not found"


class FakeVMServer:
    """The fake VM's HTTP server on 127.0.0.1 (ephemeral port), in a thread; a context manager."""

    def __init__(self, vm: FakeVM | None = None) -> None:
        self.vm = vm or FakeVM()
        vm_ref = self.vm

        class Handler(BaseHTTPRequestHandler):
            def _answer(self, method: str) -> None:
                length = int(self.headers.get("Content-Length") or 0)
                raw = self.rfile.read(length) if length else b""
                kind = self.headers.get("Content-Type", "")
                body: Any = json.loads(raw) if raw and "json" in kind else raw
                status, ctype, data = vm_ref.handle(method, self.path, body)
                self.send_response(status)
                self.send_header("Content-Type", ctype)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def do_GET(self) -> None:  # noqa: N802 (http.server's names)
                self._answer("GET")

            def do_POST(self) -> None:  # noqa: N802
                self._answer("POST")

            def log_message(self, *args: Any) -> None:
                pass

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self.vm.port = self._server.server_address[1]
        self._thread = threading.Thread(target=self._server.serve_forever, name="fake-osworld-vm", daemon=True)

    def __enter__(self) -> "FakeVMServer":
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=10)


def fake_factory(vm: FakeVM, base: Any):
    """A replacement for desktop_env.providers.create_vm_manager_and_provider, whose provider drives ``vm``."""

    class FakeProvider(base.Provider):
        calls: list[tuple[str, ...]] = []

        def start_emulator(self, path_to_vm: str, headless: bool, os_type: str = "Ubuntu") -> None:
            FakeProvider.calls.append(("start", path_to_vm))
            vm.running = True

        def get_ip_address(self, path_to_vm: str) -> str:
            return f"127.0.0.1:{vm.port}:9222:8006:8080"  # ip:server:chromium:vnc:vlc, as the docker provider says

        def save_state(self, path_to_vm: str, snapshot_name: str) -> None:
            FakeProvider.calls.append(("save", snapshot_name))
            vm.save(snapshot_name)

        def revert_to_snapshot(self, path_to_vm: str, snapshot_name: str) -> str:
            FakeProvider.calls.append(("revert", snapshot_name))
            vm.revert(snapshot_name)
            return path_to_vm

        def stop_emulator(self, path_to_vm: str, *args: Any, **kwargs: Any) -> None:
            FakeProvider.calls.append(("stop", path_to_vm))
            vm.running = False

    class FakeManager(base.VMManager):
        def initialize_registry(self, **kwargs: Any) -> None: ...
        def add_vm(self, vm_path: str, **kwargs: Any) -> None: ...
        def delete_vm(self, vm_path: str, **kwargs: Any) -> None: ...
        def occupy_vm(self, vm_path: str, pid: int, **kwargs: Any) -> None: ...
        def list_free_vms(self, **kwargs: Any) -> list[str]: return ["fake.vmx"]
        def check_and_clean(self, **kwargs: Any) -> None: ...
        def get_vm_path(self, **kwargs: Any) -> str: return "fake.vmx"

    def factory(provider_name: str, region: str | None, use_proxy: bool = False):
        return FakeManager(), FakeProvider(region)

    factory.calls = FakeProvider.calls  # type: ignore[attr-defined]
    return factory
