"""A GNOME-Settings-like OS settings app: scrolling sidebar, search, nested System pages, time zones."""

from __future__ import annotations

from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import (Row, button, combo, label, list_view, panel, radio, slider, switch,
                                      textfield)
from alpha_trace.envs.sim.menus import dialog
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler

__all__ = ["APP", "PAGES", "CITIES", "setup_settings"]

PAGES = ("Wi-Fi", "Network", "Bluetooth", "Displays", "Sound", "Power", "Multitasking", "Appearance", "Apps",
         "Notifications", "Search", "Online Accounts", "Sharing", "Mouse & Touchpad", "Keyboard", "Color",
         "Printers", "Accessibility", "Privacy & Security", "System")
_SYSTEM = ("Region & Language", "Date & Time", "Users", "Remote Desktop", "Secure Shell", "About")
CITIES = {"Amsterdam": "Europe/Amsterdam", "Athens": "Europe/Athens", "Auckland": "Pacific/Auckland",
          "Berlin": "Europe/Berlin", "Buenos Aires": "America/Argentina/Buenos_Aires", "Cairo": "Africa/Cairo",
          "Chicago": "America/Chicago", "Dubai": "Asia/Dubai", "Helsinki": "Europe/Helsinki",
          "Hong Kong": "Asia/Hong_Kong", "Istanbul": "Europe/Istanbul", "Lisbon": "Europe/Lisbon",
          "London": "Europe/London", "Los Angeles": "America/Los_Angeles", "Madrid": "Europe/Madrid",
          "Mexico City": "America/Mexico_City", "Mumbai": "Asia/Kolkata", "New York": "America/New_York",
          "Paris": "Europe/Paris", "Rome": "Europe/Rome", "Seoul": "Asia/Seoul", "Singapore": "Asia/Singapore",
          "Sydney": "Australia/Sydney", "Tokyo": "Asia/Tokyo", "Toronto": "America/Toronto",
          "Vancouver": "America/Vancouver"}
_BLANK = ("1 minute", "2 minutes", "3 minutes", "4 minutes", "5 minutes", "8 minutes", "10 minutes",
          "12 minutes", "15 minutes", "Never")
SEARCH, TZ_SEARCH = "os.search", "os.tz.search"


def setup_settings(state: SimState, page: str) -> None:
    state.v.update({"os.page": page, "os.sub": "", "os.auto_dt": True, "os.auto_tz": True, "os.tz": "Europe/London",
                    "os.clock": "24-hour", "os.blank": "5 minutes", "os.dim": True, "os.power_mode": "Balanced",
                    "os.auto_saver": True, "os.style": "Default", "os.dnd": False, "os.wifi": True,
                    "os.bluetooth": False, "os.volume": 60})


def _open(page: str, sub: str = "") -> Handler:
    def handler(state: SimState) -> None:
        state.v["os.page"], state.v["os.sub"] = page, sub
    return handler


def _city(tz: str) -> str:
    return next((name for name, zone in CITIES.items() if zone == tz), tz)


def _sidebar_rows(state: SimState) -> list[Row]:
    query = state.text.get(SEARCH, "").strip().lower()
    if not query:
        return [Row(key=p, name=p, icon="gear") for p in PAGES]
    rows = [Row(key=p, name=p, icon="gear") for p in PAGES if query in p.lower()]
    rows += [Row(key=f"System/{p}", name=p, value="System", icon="gear") for p in _SYSTEM if query in p.lower()]
    return rows


def _pick(state: SimState, key: str) -> None:
    page, _, sub = key.partition("/")
    _open(page, sub)(state)


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    side_w = 260
    panel(f, "os.side", x, y, side_w, h, colour=C.SIDEBAR)
    label(f, "os.title", "Settings", x + 16, y + 10, look="subheading", h=26)
    textfield(f, SEARCH, "Search settings", x + 10, y + 42, side_w - 20, h=30, placeholder="Search settings")
    rows = _sidebar_rows(s)
    list_h = (h - 86) // 34 * 34 + 2
    selected = s.v["os.page"] if not s.text.get(SEARCH, "") else f"System/{s.v['os.sub']}"
    list_view(f, "os.nav", "Settings pages", x + 8, y + 80, side_w - 16, list_h, rows, row_h=34,
              selected=selected, on_select=_pick, look="sideitem")
    main = (x + side_w + 40, y + 20, min(w - side_w - 80, 700), h - 40)
    if s.v["os.page"] == "System" and s.v["os.sub"] == "Date & Time":
        _date_time(f, main)
    elif s.v["os.page"] == "System" and s.v["os.sub"]:
        _back_heading(f, main, s.v["os.sub"])
        label(f, "os.sub.none", "Nothing to change on this page.", main[0], main[1] + 60, look="muted")
    else:
        _page(f, main, s.v["os.page"])
    if "os.tzdlg" in s.dialogs:
        _tz_dialog(f)


def _back_heading(f: Frame, box: Box, title: str) -> None:
    x, y, _, _ = box
    button(f, "os.back", "Back", x, y, w=32, h=30, icon="back", look="icon", on=_open("System"))
    label(f, "os.heading", title, x + 44, y + 2, look="subheading", h=26)


def _row(f: Frame, id: str, x: int, y: int, w: int, title: str, sub: str = "") -> None:
    panel(f, id, x, y, w, 52, colour=C.WHITE, border=True)
    label(f, id + ":title", title, x + 16, y + (7 if sub else 15))
    if sub:
        label(f, id + ":sub", sub, x + 16, y + 27, look="muted")


def _page(f: Frame, box: Box, page: str) -> None:
    s = f.state
    x, y, w, _ = box
    label(f, "os.heading", page, x, y, look="subheading", h=26)
    cy = y + 44
    if page == "Power":
        label(f, "os.pw.mode", "Power Mode", x, cy, look="caption")
        for i, mode in enumerate(("Performance", "Balanced", "Power Saver")):
            radio(f, f"os.pw.mode.{i}", mode, x + 16, cy + 28 + i * 30, "os.power_mode", mode)
        cy += 130
        label(f, "os.pw.saving", "Power Saving Options", x, cy, look="caption")
        _row(f, "os.pw.dim", x, cy + 28, w, "Dim Screen", "Reduces the screen brightness when idle")
        switch(f, "os.pw.dim.switch", "Dim Screen", x + w - 66, cy + 42, "os.dim")
        _row(f, "os.pw.blank", x, cy + 82, w, "Screen Blank", "Turns the screen off after a period of inactivity")
        combo(f, "os.pw.blank.combo", "Screen Blank", x + w - 200, cy + 94, 180, "os.blank", _BLANK)
        _row(f, "os.pw.saver", x, cy + 136, w, "Automatic Power Saver", "Turns on when the battery is low")
        switch(f, "os.pw.saver.switch", "Automatic Power Saver", x + w - 66, cy + 150, "os.auto_saver")
        _row(f, "os.pw.suspend", x, cy + 190, w, "Automatic Suspend", "Off")
    elif page == "System":
        for i, sub in enumerate(_SYSTEM):
            button(f, f"os.sys.{i}", sub, x, cy + i * 56, w=w, h=52, look="flat", on=_open("System", sub))
    elif page == "Appearance":
        label(f, "os.ap.style", "Style", x, cy, look="caption")
        radio(f, "os.ap.default", "Default", x + 16, cy + 30, "os.style", "Default")
        radio(f, "os.ap.dark", "Dark", x + 160, cy + 30, "os.style", "Dark")
    elif page in ("Wi-Fi", "Bluetooth", "Notifications"):
        key, title = {"Wi-Fi": ("os.wifi", "Wi-Fi"), "Bluetooth": ("os.bluetooth", "Bluetooth"),
                      "Notifications": ("os.dnd", "Do Not Disturb")}[page]
        _row(f, "os.pg.toggle", x, cy, w, title)
        switch(f, "os.pg.toggle.switch", title, x + w - 66, cy + 14, key)
        if page == "Wi-Fi" and s.v["os.wifi"]:
            for i, net in enumerate(("HomeNetwork-5G", "Cafe Guest", "Neighbour-2.4")):
                label(f, f"os.wifi.{i}", net + ("  (Connected)" if i == 0 else ""), x + 16, cy + 70 + i * 28)
    elif page == "Sound":
        label(f, "os.snd.out", "Output Volume", x, cy, look="caption")
        slider(f, "os.snd.volume", "Output Volume", x + 16, cy + 34, w - 80, "os.volume",
               shown=f"{s.v['os.volume']}%")
    else:
        label(f, "os.pg.none", f"No {page.lower()} settings need attention.", x, cy, look="muted")


def _date_time(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, _ = box
    _back_heading(f, box, "Date & Time")
    cy = y + 50
    _row(f, "os.dt.auto", x, cy, w, "Automatic Date & Time", "Requires internet access")
    switch(f, "os.dt.auto.switch", "Automatic Date & Time", x + w - 66, cy + 14, "os.auto_dt")
    _row(f, "os.dt.date", x, cy + 54, w, "Date & Time")
    button(f, "os.dt.date.button", "Date & Time", x + w - 220, cy + 64, w=200, h=32, value="14 May 2024, 10:24",
           enabled=not s.v["os.auto_dt"], on=lambda st: None)
    _row(f, "os.dt.autotz", x, cy + 108, w, "Automatic Time Zone", "Requires location services")
    switch(f, "os.dt.autotz.switch", "Automatic Time Zone", x + w - 66, cy + 122, "os.auto_tz")
    _row(f, "os.dt.tz", x, cy + 162, w, "Time Zone", f"{_city(s.v['os.tz'])} ({s.v['os.tz']})")

    def open_tz(state: SimState) -> None:
        state.set_text(TZ_SEARCH, "")
        state.scroll["os.tz.list"] = 0
        state.open_dialog("os.tzdlg")
        state.focus_field(TZ_SEARCH)

    button(f, "os.dt.tz.button", "Time Zone", x + w - 220, cy + 172, w=200, h=32, value=_city(s.v["os.tz"]),
           enabled=not s.v["os.auto_tz"], on=open_tz)
    label(f, "os.dt.format", "Time Format", x, cy + 230, look="caption")
    radio(f, "os.dt.24h", "24-hour", x + 16, cy + 258, "os.clock", "24-hour")
    radio(f, "os.dt.ampm", "AM / PM", x + 140, cy + 258, "os.clock", "AM / PM")


def _tz_dialog(f: Frame) -> None:
    s = f.state
    with dialog(f, "os.tzdlg", "Select Time Zone", 460, 380) as (x, y, w, h):
        textfield(f, TZ_SEARCH, "Search for a city", x, y, w, placeholder="Search for a city")
        query = s.text.get(TZ_SEARCH, "").strip().lower()
        rows = [Row(key=zone, name=city, value=zone) for city, zone in CITIES.items() if query in city.lower()]

        def choose(state: SimState, zone: str) -> None:
            state.v["os.tz"] = zone
            state.close_dialog()

        list_view(f, "os.tz.list", "Cities", x, y + 40, w, 8 * 32 + 2, rows, row_h=32, on_select=choose)
        if not rows:
            label(f, "os.tz.none", "No matching cities", x + 10, y + 60, look="muted")


def _title(state: SimState) -> str:
    return "Settings"


APP = App(name="Settings", title=_title, build=_build)
