"""A VLC-like media player: video area, seek and volume sliders, transport buttons, many menus."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import player_dialogs as dialogs
from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import button, label, panel, slider
from alpha_trace.envs.sim.menus import SEP, MenuItem, menubar
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Widget

__all__ = ["APP", "setup_player"]


def setup_player(state: SimState) -> None:
    state.v.update({"vl.file": "holiday-clip.mp4", "vl.playing": False, "vl.pos": 12, "vl.len": 105,
                    "vl.volume": 80, "vl.muted": False, "vl.loop": "No loop", "vl.random": False,
                    "vl.fullscreen": False, "vl.quit_end": False, "vl.converted": 0, "vl.snapshots": 0,
                    "vl.speed": "Normal Speed", "vl.crop": "Default", "vl.playlist": False})
    dialogs.reset_prefs(state, committed=True)


def _clock(seconds: int) -> str:
    return f"{seconds // 60:02d}:{seconds % 60:02d}"


def _toggle(key: str) -> Handler:
    def handler(state: SimState) -> None:
        state.v[key] = not state.v[key]
    return handler


def _set(key: str, value: object) -> Handler:
    def handler(state: SimState) -> None:
        state.v[key] = value
    return handler


def _jump(delta: int) -> Handler:
    def handler(state: SimState) -> None:
        state.v["vl.pos"] = min(max(0, state.v["vl.pos"] + delta), state.v["vl.len"])
    return handler


def _cycle_loop(state: SimState) -> None:
    order = ("No loop", "Loop all", "Loop one")
    state.v["vl.loop"] = order[(order.index(state.v["vl.loop"]) + 1) % len(order)]


def _stop(state: SimState) -> None:
    state.v["vl.playing"] = False
    state.v["vl.pos"] = 0


def _hide(state: SimState) -> None:
    state.window["minimized"] = 1


def _snapshot(state: SimState) -> None:
    state.v["vl.snapshots"] += 1


def _menus(s: SimState) -> list[tuple[str, tuple[MenuItem, ...]]]:
    no = MenuItem
    crops = tuple(MenuItem(label=c, checked=s.v["vl.crop"] == c, action=_set("vl.crop", c))
                  for c in ("Default", "16:9", "4:3", "1:1", "16:10"))
    speeds = tuple(MenuItem(label=c, checked=s.v["vl.speed"] == c, action=_set("vl.speed", c))
                   for c in ("Faster", "Normal Speed", "Slower"))
    return [
        ("Media", (no(label="Open File\u2026", shortcut="Ctrl+O"), no(label="Open Multiple Files\u2026"),
                   no(label="Open Folder\u2026"), no(label="Open Disc\u2026"), no(label="Open Network Stream\u2026"),
                   no(label="Open Capture Device\u2026"), SEP,
                   MenuItem(label="Open Recent Media", sub=(no(label="holiday-clip.mp4"), no(label="interview.mkv"))),
                   no(label="Save Playlist to File\u2026"),
                   MenuItem(label="Convert / Save\u2026", shortcut="Ctrl+R", action=dialogs.open_convert),
                   no(label="Stream\u2026", shortcut="Ctrl+S"), SEP,
                   MenuItem(label="Quit at the end of playlist", checked=bool(s.v["vl.quit_end"]),
                            action=_toggle("vl.quit_end")),
                   MenuItem(label="Quit", shortcut="Ctrl+Q", action=_hide))),
        ("Playback", (MenuItem(label="Speed", sub=speeds), SEP,
                      MenuItem(label="Jump Forward", action=_jump(10)),
                      MenuItem(label="Jump Backward", action=_jump(-10)),
                      no(label="Jump to Specific Time", shortcut="Ctrl+T"), SEP,
                      MenuItem(label="Play", action=_toggle("vl.playing")), MenuItem(label="Stop", action=_stop),
                      no(label="Previous"), no(label="Next"), no(label="Record", enabled=False))),
        ("Audio", (MenuItem(label="Audio Track", sub=(no(label="Disable"),
                                                     no(label="Track 1 - [English]", checked=True))),
                   MenuItem(label="Stereo Mode", sub=(no(label="Stereo", checked=True), no(label="Mono"))), SEP,
                   MenuItem(label="Increase Volume", action=lambda st: _volume(st, 10)),
                   MenuItem(label="Decrease Volume", action=lambda st: _volume(st, -10)),
                   MenuItem(label="Mute", checked=bool(s.v["vl.muted"]), action=_toggle("vl.muted")))),
        ("Video", (MenuItem(label="Fullscreen", checked=bool(s.v["vl.fullscreen"]), action=_toggle("vl.fullscreen")),
                   no(label="Always Fit Window", checked=True), no(label="Set as Wallpaper"), SEP,
                   MenuItem(label="Zoom", sub=(no(label="1:4 Quarter"), no(label="1:2 Half"),
                                               no(label="1:1 Original"))),
                   MenuItem(label="Aspect Ratio", sub=(no(label="Default"), no(label="16:9"), no(label="4:3"))),
                   MenuItem(label="Crop", sub=crops), SEP,
                   MenuItem(label="Take Snapshot", action=_snapshot))),
        ("Subtitle", (no(label="Add Subtitle File\u2026"), MenuItem(label="Sub Track", sub=(no(label="Disable"),)))),
        ("Tools", (no(label="Effects and Filters", shortcut="Ctrl+E"), no(label="Track Synchronization"),
                   no(label="Media Information", shortcut="Ctrl+I"), no(label="Codec Information", shortcut="Ctrl+J"),
                   no(label="VLM Configuration"), no(label="Program Guide"), no(label="Messages", shortcut="Ctrl+M"),
                   no(label="Plugins and extensions"), SEP, no(label="Customise Interface\u2026"),
                   MenuItem(label="Preferences", shortcut="Ctrl+P", action=dialogs.open_prefs))),
        ("View", (MenuItem(label="Playlist", shortcut="Ctrl+L", action=_toggle("vl.playlist")),
                  no(label="Docked Playlist", checked=True), no(label="Always on top"), no(label="Minimal Interface"),
                  no(label="Advanced Controls"), no(label="Status Bar"))),
        ("Help", (no(label="Help", shortcut="F1"), no(label="Check for Updates\u2026"),
                  no(label="About", shortcut="Shift+F1"))),
    ]


def _volume(state: SimState, delta: int) -> None:
    state.v["vl.volume"] = min(max(0, state.v["vl.volume"] + delta), 125)


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    bar = menubar(f, "vl.menubar", x, y, w, _menus(s))
    controls_h = 84
    vy = y + bar
    video_h = h - bar - controls_h
    video_w = w - (260 if s.v["vl.playlist"] else 0)
    f.add(Widget(id="vl.video", role="panel", name="Video", x=x, y=vy, w=video_w, h=video_h, look="video",
                 on_double=_toggle("vl.fullscreen")))
    if s.v["vl.playlist"]:
        panel(f, "vl.playlist", x + video_w, vy, w - video_w, video_h, colour=C.WHITE, name="Playlist", a11y=True)
        label(f, "vl.pl.item", f"{s.v['vl.file']}  {_clock(s.v['vl.len'])}", x + video_w + 12, vy + 12)
    cy = vy + video_h
    panel(f, "vl.controls", x, cy, w, controls_h, colour=C.WINDOW)
    label(f, "vl.time", _clock(s.v["vl.pos"]), x + 10, cy + 8, w=50)
    slider(f, "vl.seek", "Position", x + 66, cy + 10, w - 150, "vl.pos", lo=0, hi=s.v["vl.len"],
           shown=f"{_clock(s.v['vl.pos'])} / {_clock(s.v['vl.len'])}")
    label(f, "vl.length", _clock(s.v["vl.len"]), x + w - 70, cy + 8, w=60)
    by = cy + 42
    transport = (("Pause" if s.v["vl.playing"] else "Play", "play", _toggle("vl.playing")),
                 ("Previous", "prev", _jump(-105)), ("Stop", "stop", _stop), ("Next", "next", _jump(105)))
    for i, (name, icon, action) in enumerate(transport):
        button(f, f"vl.btn.{icon}", name, x + 10 + i * 38, by, w=34, h=32, icon=icon, look="icon", on=action)
    extras = (("Toggle the video to fullscreen", "F", _toggle("vl.fullscreen"), s.v["vl.fullscreen"]),
              ("Show extended settings", "E", lambda st: None, False),
              ("Toggle playlist", "P", _toggle("vl.playlist"), s.v["vl.playlist"]),
              (f"Loop: {s.v['vl.loop']}", "L", _cycle_loop, s.v["vl.loop"] != "No loop"),
              ("Random", "R", _toggle("vl.random"), s.v["vl.random"]))
    for i, (name, icon, action, pressed) in enumerate(extras):
        button(f, f"vl.btn.{icon.lower()}", name, x + 180 + i * 38, by, w=34, h=32, icon=icon, look="icon",
               on=action, pressed=bool(pressed))
    button(f, "vl.mute", "Mute", x + w - 210, by, w=34, h=32, icon="M", look="icon", on=_toggle("vl.muted"),
           pressed=bool(s.v["vl.muted"]))
    slider(f, "vl.volume", "Volume", x + w - 166, by + 6, 110, "vl.volume", lo=0, hi=125,
           shown=f"{s.v['vl.volume']}%")
    label(f, "vl.volume.text", f"{s.v['vl.volume']}%", x + w - 48, by + 5, w=44)
    f.key("space", _toggle("vl.playing"))
    f.key("ctrl+p", dialogs.open_prefs)
    f.key("ctrl+r", dialogs.open_convert)
    f.key("f", _toggle("vl.fullscreen"))
    dialogs.build_dialogs(f)


def _title(state: SimState) -> str:
    return f"{state.v['vl.file']} - VLC media player"


APP = App(name="VLC media player", title=_title, build=_build)
