"""The media player's dialogs: Simple Preferences (tabs, Save/Cancel/Reset) and Convert / Save."""

from __future__ import annotations

from alpha_trace.envs.sim.kit import Row, button, checkbox, combo, label, list_view, radio, tabs, textfield
from alpha_trace.envs.sim.menus import dialog
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.widgets import Frame

__all__ = ["PREFS", "reset_prefs", "open_prefs", "open_convert", "build_dialogs"]

PREFS = {"osd": True, "title": True, "title_pos": "Bottom", "sub_size": "Auto", "language": "Auto",
         "fs_controls": True, "pause_min": False, "one_instance": True, "audio": True, "audio_out": "Automatic",
         "normalize": False, "video": True, "decorations": True, "video_out": "Automatic", "hw": "Automatic",
         "net_sync": False}
_TABS = ("Interface", "Audio", "Video", "Subtitles / OSD", "Input / Codecs", "Hotkeys")


def reset_prefs(state: SimState, *, committed: bool) -> None:
    """Default preferences, into the saved values or (from the dialog's button) into the draft."""
    prefix = "vl.p." if committed else "vl.d."
    state.v.update({prefix + k: v for k, v in PREFS.items()})


def open_prefs(state: SimState) -> None:
    if "vl.prefs" in state.dialogs:
        return
    state.v.update({"vl.d." + k: state.v["vl.p." + k] for k in PREFS})
    state.v.update({"vl.d.tab": "Interface", "vl.d.show": "Simple"})
    state.open_dialog("vl.prefs")


def _save(state: SimState) -> None:
    state.v.update({"vl.p." + k: state.v["vl.d." + k] for k in PREFS})
    state.close_dialog()


def _reset_confirmed(state: SimState) -> None:
    state.close_dialog()
    reset_prefs(state, committed=False)


def _prefs(f: Frame) -> None:
    s = f.state
    with dialog(f, "vl.prefs", "Simple Preferences", 720, 500) as (x, y, w, h):
        tabs(f, "vl.d.tabs", _TABS, x, y, "vl.d.tab", h=34)
        tab = s.v["vl.d.tab"]
        ty = y + 54
        label(f, "vl.d.heading", f"{tab} Settings", x, ty, look="subheading", h=24)
        ty += 38
        if tab == "Interface":
            label(f, "vl.d.lang:label", "Language", x + 10, ty + 4)
            combo(f, "vl.d.lang", "Language", x + 150, ty, 200, "vl.d.language",
                  ("Auto", "English", "Deutsch", "Francais"))
            checkbox(f, "vl.d.fs", "Show controls in full screen mode", x + 10, ty + 44, "vl.d.fs_controls")
            checkbox(f, "vl.d.pause", "Pause playback when minimized", x + 10, ty + 74, "vl.d.pause_min")
            checkbox(f, "vl.d.one", "Allow only one instance", x + 10, ty + 104, "vl.d.one_instance")
        elif tab == "Audio":
            checkbox(f, "vl.d.audio", "Enable audio", x + 10, ty, "vl.d.audio")
            label(f, "vl.d.aout:label", "Output module", x + 10, ty + 38)
            combo(f, "vl.d.aout", "Output module", x + 150, ty + 34, 200, "vl.d.audio_out",
                  ("Automatic", "PulseAudio", "ALSA"))
            checkbox(f, "vl.d.norm", "Normalize volume", x + 10, ty + 76, "vl.d.normalize")
        elif tab == "Video":
            checkbox(f, "vl.d.video", "Enable video", x + 10, ty, "vl.d.video")
            checkbox(f, "vl.d.deco", "Window decorations", x + 10, ty + 30, "vl.d.decorations")
            label(f, "vl.d.vout:label", "Output", x + 10, ty + 68)
            combo(f, "vl.d.vout", "Output", x + 150, ty + 64, 200, "vl.d.video_out", ("Automatic", "OpenGL", "X11"))
        elif tab == "Subtitles / OSD":
            osd = bool(s.v["vl.d.osd"])
            checkbox(f, "vl.d.osd", "Enable On Screen Display (OSD)", x + 10, ty, "vl.d.osd")
            checkbox(f, "vl.d.title", "Show media title on video start", x + 30, ty + 30, "vl.d.title", enabled=osd)
            label(f, "vl.d.pos:label", "Position", x + 30, ty + 66)
            combo(f, "vl.d.pos", "Position", x + 150, ty + 62, 200, "vl.d.title_pos",
                  ("Bottom", "Top", "Center", "Left", "Right"))
            label(f, "vl.d.subs", "Subtitle Effects", x + 10, ty + 108, look="caption")
            label(f, "vl.d.size:label", "Font size", x + 30, ty + 140)
            combo(f, "vl.d.size", "Font size", x + 150, ty + 136, 200, "vl.d.sub_size",
                  ("Auto", "Small", "Normal", "Large"))
        elif tab == "Input / Codecs":
            label(f, "vl.d.hw:label", "Hardware-accelerated decoding", x + 10, ty + 4)
            combo(f, "vl.d.hw", "Hardware-accelerated decoding", x + 250, ty, 200, "vl.d.hw",
                  ("Automatic", "VA-API video decoder", "Disable"))
            checkbox(f, "vl.d.sync", "Use network synchronisation", x + 10, ty + 44, "vl.d.net_sync")
        else:
            for i, (action, key) in enumerate((("Play/Pause", "Space"), ("Fullscreen", "F"),
                                               ("Jump forward", "Shift+Right"), ("Quit", "Ctrl+Q"))):
                label(f, f"vl.d.hk.{i}", f"{action}: {key}", x + 10, ty + i * 26)
        by = y + h - 34
        label(f, "vl.d.show:label", "Show settings", x, by - 30, look="muted")
        radio(f, "vl.d.simple", "Simple", x + 110, by - 32, "vl.d.show", "Simple")
        radio(f, "vl.d.all", "All", x + 200, by - 32, "vl.d.show", "All")
        button(f, "vl.d.reset", "Reset Preferences", x, by, w=160, h=32, on=lambda st: st.open_dialog("vl.resetq"))
        button(f, "vl.d.cancel", "Cancel", x + w - 220, by, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "vl.d.save", "Save", x + w - 110, by, w=110, h=32, look="primary", on=_save)
    if "vl.resetq" in s.dialogs:
        with dialog(f, "vl.resetq", "Reset Preferences", 460, 170) as (x, y, w, h):
            label(f, "vl.rq.text", "Are you sure you want to reset your VLC media player preferences?", x, y + 4,
                  w=w)
            button(f, "vl.rq.cancel", "Cancel", x + w - 220, y + h - 34, w=100, h=32, on=lambda st: st.close_dialog())
            button(f, "vl.rq.ok", "OK", x + w - 110, y + h - 34, w=110, h=32, look="primary", on=_reset_confirmed)


def open_convert(state: SimState) -> None:
    if "vl.convert" in state.dialogs:
        return
    state.v["vl.cv.tab"] = "File"
    state.v["vl.cv.profile"] = "Video - H.264 + MP3 (MP4)"
    state.set_text("vl.cv.dest", "/home/user/Videos/holiday-clip-converted.mp4")
    state.open_dialog("vl.convert")


def _convert(state: SimState) -> None:
    state.v["vl.converted"] += 1
    state.close_dialog()


def _convert_dialog(f: Frame) -> None:
    s = f.state
    with dialog(f, "vl.convert", "Convert", 640, 400) as (x, y, w, h):
        tabs(f, "vl.cv.tabs", ("File", "Disc", "Network", "Capture Device"), x, y, "vl.cv.tab")
        label(f, "vl.cv.sel", "File Selection", x, y + 46, look="caption")
        list_view(f, "vl.cv.files", "File Selection", x, y + 70, w - 120, 3 * 28 + 2,
                  [Row(key="clip", name="/home/user/Videos/" + s.v["vl.file"], icon="file")], row_h=28)
        button(f, "vl.cv.add", "Add\u2026", x + w - 110, y + 70, w=110, h=30, on=lambda st: None)
        button(f, "vl.cv.remove", "Remove", x + w - 110, y + 106, w=110, h=30, on=lambda st: None)
        label(f, "vl.cv.profile:label", "Profile", x, y + 180)
        combo(f, "vl.cv.profile", "Profile", x + 110, y + 176, 300, "vl.cv.profile",
              ("Video - H.264 + MP3 (MP4)", "Video - VP80 + Vorbis (Webm)", "Audio - MP3"))
        label(f, "vl.cv.dest:label", "Destination file", x, y + 222)
        textfield(f, "vl.cv.dest", "Destination file", x + 130, y + 218, w - 130)
        button(f, "vl.cv.cancel", "Cancel", x + w - 230, y + h - 34, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "vl.cv.start", "Start", x + w - 120, y + h - 34, w=120, h=32, look="primary", on=_convert)


def build_dialogs(f: Frame) -> None:
    s = f.state
    if "vl.prefs" in s.dialogs:
        _prefs(f)
    if "vl.convert" in s.dialogs:
        _convert_dialog(f)
