"""The sim shell's settings and mail commands: each app's own settings by name, and mail folders.

Settings are the model values an app's preferences show, listed here by key with the label the app
gives them; ``set`` takes a value of the setting's kind (true/false, a number, one of its choices).
"""

from __future__ import annotations

from typing import Any, Callable

from alpha_trace.envs.sim.apps.mail import FOLDERS
from alpha_trace.envs.sim.apps.player_dialogs import PREFS
from alpha_trace.envs.sim.apps.settings import _BLANK, CITIES
from alpha_trace.envs.sim.shell_types import ShellError, Usage, arity
from alpha_trace.envs.sim.state import SimState

__all__ = ["COMMANDS", "SETTINGS"]

_VLC_LABELS = {"osd": "Enable On Screen Display (OSD)", "title": "Show media title on video start",
               "title_pos": "Media title position", "sub_size": "Subtitle font size", "language": "Menus language",
               "fs_controls": "Show controls in full screen mode", "pause_min": "Pause playback when minimized",
               "one_instance": "Allow only one instance", "audio": "Enable audio", "audio_out": "Audio output module",
               "normalize": "Normalize volume", "video": "Enable video", "decorations": "Window decorations",
               "video_out": "Video output module", "hw": "Hardware-accelerated decoding",
               "net_sync": "Network synchronisation"}
# key -> (label, choices or None for a free value of the current value's kind)
SETTINGS: dict[str, tuple[str, tuple[str, ...] | None]] = {
    "os.auto_dt": ("Automatic Date & Time", None), "os.auto_tz": ("Automatic Time Zone", None),
    "os.tz": ("Time Zone", tuple(sorted(CITIES.values()))), "os.clock": ("Time Format", ("24-hour", "AM / PM")),
    "os.blank": ("Screen Blank", _BLANK), "os.dim": ("Dim Screen", None),
    "os.power_mode": ("Power Mode", ("Performance", "Balanced", "Power Saver")),
    "os.auto_saver": ("Automatic Power Saver", None), "os.style": ("Style", ("Default", "Dark")),
    "os.dnd": ("Do Not Disturb", None), "os.wifi": ("Wi-Fi", None), "os.bluetooth": ("Bluetooth", None),
    "os.volume": ("Output Volume", None),
    **{f"vl.p.{k}": (label, None) for k, label in _VLC_LABELS.items() if k in PREFS},
    "vl.loop": ("Loop", None), "vl.random": ("Random", None), "vl.volume": ("Volume", None),
    "vl.muted": ("Mute", None), "vl.speed": ("Playback Speed", None),
    "wr.orientation": ("Page Orientation", ("Portrait", "Landscape")), "wr.format": ("Paper Format", None),
    "wr.header": ("Header", None), "wr.spell": ("Automatic Spell Checking", None),
    "wr.track": ("Track Changes", None), "wr.statusbar": ("Status Bar", None),
}
_APPS = {"os": "Settings", "vl": "Media Player", "wr": "Writer"}


def _present(state: SimState) -> list[str]:
    return [k for k in SETTINGS if k in state.v and isinstance(state.v[k], (bool, int, str))]


def _show(value: Any) -> str:
    return ("true" if value else "false") if isinstance(value, bool) else str(value)


def settings(state: SimState, args: list[str]) -> str:
    arity(args, 0, 1)
    keys = _present(state)
    if not keys:
        raise ShellError("no application on this desktop has settings the shell can change")
    if args:
        app = args[0].lower().rstrip(".")
        keys = [k for k in keys if k.split(".", 1)[0] == app]
        if not keys:
            known = sorted({k.split(".", 1)[0] for k in _present(state)})
            raise Usage(f"no settings for {args[0]!r} here; apps: {', '.join(known)}")
    lines = []
    for key in keys:
        label, choices = SETTINGS[key]
        extra = f"  (one of: {', '.join(choices)})" if choices else ""
        lines.append(f"{key} = {_show(state.v[key])}  [{_APPS[key.split('.', 1)[0]]}: {label}]{extra}")
    return "\n".join(lines)


def get(state: SimState, args: list[str]) -> str:
    arity(args, 1)
    return f"{args[0]} = {_show(state.v[_known(state, args[0])])}"


def set_(state: SimState, args: list[str]) -> str:
    arity(args, 2)
    key = _known(state, args[0])
    old, raw = state.v[key], args[1].strip()
    label, choices = SETTINGS[key]
    if isinstance(old, bool):
        if raw.lower() not in ("true", "false", "on", "off", "1", "0", "yes", "no"):
            raise Usage(f"{key} ({label}) is true or false, got {raw!r}")
        value: Any = raw.lower() in ("true", "on", "1", "yes")
    elif isinstance(old, int):
        try:
            value = int(raw)
        except ValueError:
            raise Usage(f"{key} ({label}) is a whole number, got {raw!r}") from None
        if not 0 <= value <= 200:
            raise Usage(f"{key} ({label}) takes 0 to 200, got {value}")
    else:
        value = raw
        if choices is not None and value not in choices:
            near = [c for c in choices if raw.lower() in c.lower()]
            hint = f"; did you mean {', '.join(near[:3])}?" if near else f"; choices: {', '.join(choices[:12])}"
            raise Usage(f"{key} ({label}) cannot be {raw!r}{hint}")
    state.v[key] = value
    return f"{key} = {_show(value)} (was {_show(old)})"


def _known(state: SimState, key: str) -> str:
    if key not in SETTINGS or key not in state.v:
        present = _present(state)
        raise Usage(f"unknown setting {key!r}; list them with: settings"
                    + (f" (e.g. {', '.join(present[:4])})" if present else ""))
    return key


def _messages(state: SimState) -> list[dict[str, Any]]:
    msgs = state.v.get("tb.messages")
    if not isinstance(msgs, list):
        raise ShellError("this desktop has no mail client")
    return msgs


def mail(state: SimState, args: list[str]) -> str:
    if not args:
        raise Usage("a subcommand: folders, list, find or move")
    sub, rest = args[0], args[1:]
    msgs = _messages(state)
    if sub == "folders":
        arity(rest, 0)
        return "\n".join(f"{f}  ({sum(1 for m in msgs if m['folder'] == f)} messages)" for f in FOLDERS)
    if sub in ("list", "find"):
        arity(rest, 1)
        if sub == "list":
            folder = _folder(rest[0])
            hits = [m for m in msgs if m["folder"] == folder]
        else:
            needle = rest[0].strip().lower()
            hits = [m for m in msgs if needle and needle in f"{m['subject']} {m['sender']}".lower()]
        lines = [f"{m['id']}  [{m['folder']}]  {m['sender']}  {m['subject']}" for m in hits]
        return "\n".join(lines) if lines else "(no messages)"
    if sub == "move":
        arity(rest, 2)
        found = next((m for m in msgs if m["id"] == rest[0]), None)
        if found is None:
            raise ShellError(f"{rest[0]}: no such message id (mail find TEXT lists ids)")
        folder = _folder(rest[1])
        old = found["folder"]
        found["folder"] = folder
        if state.v.get("tb.sel") == found["id"]:
            state.v["tb.sel"] = ""
        return f"moved {found['id']} from {old} to {folder}"
    raise Usage(f"unknown subcommand {sub!r}")


def _folder(name: str) -> str:
    match = next((f for f in FOLDERS if f.lower() == name.strip().lower()), None)
    if match is None:
        raise Usage(f"no mail folder {name!r}; folders: {', '.join(FOLDERS)}")
    return match


COMMANDS: dict[str, tuple[Callable[[SimState, list[str]], str], str]] = {
    "settings": (settings, "settings [APP]               list app settings (key = value [label])"),
    "get": (get, "get KEY                      one setting's value"),
    "set": (set_, "set KEY VALUE                change a setting (true/false, a number, or a choice)"),
    "mail": (mail, "mail folders | list FOLDER | find TEXT | move ID FOLDER"),
}
