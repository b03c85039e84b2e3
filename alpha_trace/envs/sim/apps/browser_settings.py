"""The browser's Settings pages: sidebar sections, search engines, and the two confirm dialogs."""

from __future__ import annotations

from typing import Callable

from alpha_trace.envs.sim.apps.base import Box
from alpha_trace.envs.sim.kit import (Row, button, checkbox, combo, label, list_view, panel, radio,
                                      switch, textfield)
from alpha_trace.envs.sim.menus import dialog
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler

__all__ = ["ENGINES", "SECTION_SLUGS", "build_settings", "open_clear_dialog", "open_clear_from_menu"]

ENGINES = ("Google", "Bing", "DuckDuckGo", "Yahoo!", "Ecosia")
_HOSTS = {"Google": "google.com", "Bing": "bing.com", "DuckDuckGo": "duckduckgo.com", "Yahoo!": "yahoo.com",
          "Ecosia": "ecosia.org"}
SECTION_SLUGS = {"You and Google": "people", "Autofill and passwords": "autofill",
                 "Privacy and security": "privacy", "Performance": "performance", "Appearance": "appearance",
                 "Search engine": "search", "Reset settings": "reset", "Default browser": "defaultBrowser",
                 "On startup": "onStartup", "Languages": "languages", "Downloads": "downloads",
                 "Accessibility": "accessibility", "System": "system"}
_KEYWORDS = {"Privacy and security": "cookies history delete clear data site", "Search engine": "bing address bar",
             "Appearance": "theme font home button bookmarks", "On startup": "startup pages",
             "Reset settings": "restore defaults", "Autofill and passwords": "password payment address"}
_RANGES = ("Last hour", "Last 24 hours", "Last 7 days", "Last 4 weeks", "All time")
GoTo = Callable[..., Handler]


def open_clear_dialog(state: SimState) -> None:
    state.v.update({"br.clr.range": "Last hour", "br.clr.history": True, "br.clr.cookies": True,
                    "br.clr.cache": True})
    state.open_dialog("br.clear")


def open_clear_from_menu(state: SimState) -> None:
    here = (state.v["br.page"], state.v["br.section"])
    state.v["br.back"] = tuple(state.v["br.back"]) + (here,)
    state.v["br.page"], state.v["br.section"] = "settings", "Privacy and security"
    state.set_text("br.address", "chrome://settings/clearBrowserData")
    open_clear_dialog(state)


def _delete_data(state: SimState) -> None:
    what = tuple(k for k in ("history", "cookies", "cache") if state.v[f"br.clr.{k}"])
    state.v["br.cleared"] = tuple(state.v["br.cleared"]) + ((state.v["br.clr.range"],) + what,)
    whole = state.v["br.clr.range"] == "All time"
    if "history" in what:
        state.v["br.history"] = 0 if whole else max(0, state.v["br.history"] - 9)
    if "cookies" in what:
        state.v["br.cookies"] = 0 if whole else max(0, state.v["br.cookies"] - 3)
    if "cache" in what:
        state.v["br.cache_mb"] = 0 if whole else max(0, state.v["br.cache_mb"] - 40)
    state.close_dialog()


def _reset(state: SimState) -> None:
    state.v.update({"br.engine": "Google", "br.home_button": False, "br.bookmarks_bar": True,
                    "br.font_size": "Medium (Recommended)", "br.startup": "Open the New Tab page",
                    "br.resets": state.v["br.resets"] + 1})
    state.close_dialog()


def _search_settings(state: SimState) -> None:
    query = state.text.get("br.set.search", "").strip().lower()
    if not query:
        return
    for name in SECTION_SLUGS:
        if query in name.lower() or any(query in word or word in query.split()
                                         for word in _KEYWORDS.get(name, "").split()):
            state.v["br.page"], state.v["br.section"] = "settings", name
            state.set_text("br.address", "chrome://settings/" + SECTION_SLUGS[name])
            return


def _card(f: Frame, id: str, x: int, y: int, w: int, rows: int) -> None:
    panel(f, id, x, y, w, rows * 52 + 8, colour=C.WHITE, border=True)


def _row(f: Frame, id: str, x: int, y: int, title: str, subtitle: str = "") -> None:
    label(f, id + ":title", title, x + 18, y + (6 if subtitle else 15), w=0)
    if subtitle:
        label(f, id + ":sub", subtitle, x + 18, y + 26, look="muted")


def build_settings(f: Frame, box: Box, go_to: GoTo) -> None:
    s = f.state
    x, y, w, h = box
    label(f, "br.set.title", "Settings", x + 24, y + 14, h=30, look="heading")
    textfield(f, "br.set.search", "Search settings", x + w // 2 - 230, y + 12, 460, h=32,
              placeholder="Search settings", on_enter=_search_settings)
    side_w = 240
    section = s.v["br.section"]
    rows = [Row(key=name, name=name) for name in SECTION_SLUGS]

    def pick(state: SimState, name: str) -> None:
        state.v["br.page"], state.v["br.section"] = "settings", name
        state.set_text("br.address", "chrome://settings/" + SECTION_SLUGS[name])

    panel(f, "br.set.side", x, y + 56, side_w, h - 56, colour=C.SIDEBAR)
    list_view(f, "br.set.nav", "Settings sections", x + 8, y + 60, side_w - 16, 13 * 32 + 2, rows, row_h=32,
              selected=section, on_select=pick, look="sideitem")
    main = (x + side_w + 32, y + 60, min(w - side_w - 64, 720), h - 60)
    if s.v["br.page"] == "engines":
        _engines(f, main, go_to)
    else:
        _section(f, main, section, go_to)
    if "br.clear" in s.dialogs:
        _clear_dialog(f)
    if "br.reset" in s.dialogs:
        _reset_dialog(f)


def _section(f: Frame, box: Box, section: str, go_to: GoTo) -> None:
    x, y, w, _ = box
    label(f, "br.sec.heading", section, x, y, h=30, look="subheading")
    cy = y + 40
    key = "br.sec"
    if section == "Search engine":
        _card(f, key, x, cy, w, 2)
        _row(f, key + ".engine", x, cy + 4, "Search engine used in the address bar",
             "Search from the address bar and the new tab page")
        combo(f, "br.engine.combo", "Search engine used in the address bar", x + w - 200, cy + 16, 180,
              "br.engine", ENGINES)
        _row(f, key + ".manage", x, cy + 56, "Manage search engines and site search")
        button(f, "br.engine.manage", "Manage search engines and site search", x + 8, cy + 60, w=w - 16, h=44,
               look="flat", on=go_to("engines", "Search engine"))
    elif section == "Privacy and security":
        items = (("Delete browsing data", "Delete history, cookies, cache and more", open_clear_dialog),
                 ("Third-party cookies", "Third-party cookies are blocked in Incognito mode", None),
                 ("Security", "Safe Browsing (protection from dangerous sites)", None),
                 ("Site settings", "Controls what information sites can use and show", None))
        _card(f, key, x, cy, w, len(items))
        for i, (title, sub, action) in enumerate(items):
            button(f, f"{key}.{i}", title, x + 8, cy + 6 + i * 52, w=w - 16, h=46, look="flat",
                   on=action or (lambda st: None))
            label(f, f"{key}.{i}:sub", sub, x + 24, cy + 34 + i * 52, h=16, look="muted")
    elif section == "Reset settings":
        _card(f, key, x, cy, w, 1)
        button(f, key + ".restore", "Restore settings to their original defaults", x + 8, cy + 8, w=w - 16, h=46,
               look="flat", on=lambda st: st.open_dialog("br.reset"))
    elif section == "Appearance":
        _card(f, key, x, cy, w, 3)
        _row(f, key + ".home", x, cy + 4, "Show home button", "Disabled" if not f.state.v["br.home_button"] else "")
        switch(f, "br.home.switch", "Show home button", x + w - 66, cy + 18, "br.home_button")
        _row(f, key + ".bar", x, cy + 56, "Show bookmarks bar")
        switch(f, "br.bar.switch", "Show bookmarks bar", x + w - 66, cy + 70, "br.bookmarks_bar")
        _row(f, key + ".font", x, cy + 108, "Font size")
        combo(f, "br.font.combo", "Font size", x + w - 230, cy + 120, 210, "br.font_size",
              ("Very small", "Small", "Medium (Recommended)", "Large", "Very large"))
    elif section == "On startup":
        _card(f, key, x, cy, w, 3)
        for i, option in enumerate(("Open the New Tab page", "Continue where you left off",
                                    "Open a specific page or set of pages")):
            radio(f, f"{key}.{i}", option, x + 18, cy + 18 + i * 52, "br.startup", option)
    elif section == "Performance":
        _card(f, key, x, cy, w, 1)
        _row(f, key + ".mem", x, cy + 4, "Memory Saver", "Frees up memory from inactive tabs")
        switch(f, "br.mem.switch", "Memory Saver", x + w - 66, cy + 18, "br.memory_saver")
    else:
        texts = {"You and Google": "Sync and Google services",
                 "Default browser": "Google Chrome is your default browser",
                 "Autofill and passwords": "Google Password Manager", "Languages": "English (United States)",
                 "Downloads": "Location: /home/user/Downloads", "Accessibility": "Live Caption is off",
                 "System": "Use graphics acceleration when available"}
        _card(f, key, x, cy, w, 1)
        _row(f, key + ".info", x, cy + 4, texts.get(section, section), "")
        if section == "You and Google":
            button(f, key + ".sync", "Turn on sync\u2026", x + w - 150, cy + 14, w=130, h=30, look="primary",
                   on=lambda st: None)


def _engines(f: Frame, box: Box, go_to: GoTo) -> None:
    s = f.state
    x, y, w, _ = box
    button(f, "br.eng.back", "Back", x, y, w=30, h=30, icon="back", look="icon", on=go_to("settings", "Search engine"))
    label(f, "br.eng.heading", "Manage search engines and site search", x + 40, y + 2, h=26, look="subheading")
    label(f, "br.eng.sub", "Search engines", x, y + 44, look="caption")
    _card(f, "br.eng", x, y + 70, w, len(ENGINES))
    for i, engine in enumerate(ENGINES):
        ry = y + 78 + i * 52
        default = s.v["br.engine"] == engine
        label(f, f"br.eng.{i}", engine + (" (Default)" if default else ""), x + 18, ry + 4)
        label(f, f"br.eng.{i}:host", _HOSTS[engine], x + 18, ry + 24, look="muted")
        if not default:
            button(f, f"br.eng.{i}:make", "Make default", x + w - 150, ry + 8, w=130, h=30,
                   on=lambda st, e=engine: st.v.__setitem__("br.engine", e))
    sy = y + 86 + len(ENGINES) * 52
    label(f, "br.eng.site", "Site search", x, sy + 10, look="caption")
    button(f, "br.eng.add", "Add", x + w - 90, sy + 4, w=70, h=30)
    label(f, "br.eng.site.none", "No site search engines added", x, sy + 44, look="muted")


def _clear_dialog(f: Frame) -> None:
    with dialog(f, "br.clear", "Delete browsing data", 520, 330) as (x, y, w, h):
        label(f, "br.clr.range:label", "Time range", x, y + 4)
        combo(f, "br.clr.range", "Time range", x + 100, y, 200, "br.clr.range", _RANGES)
        checkbox(f, "br.clr.history", "Browsing history", x, y + 48, "br.clr.history")
        label(f, "br.clr.history:sub", "Clears history from all synced devices", x + 26, y + 72, look="muted")
        checkbox(f, "br.clr.cookies", "Cookies and other site data", x, y + 104, "br.clr.cookies")
        label(f, "br.clr.cookies:sub", "Signs you out of most sites", x + 26, y + 128, look="muted")
        checkbox(f, "br.clr.cache", "Cached images and files", x, y + 160, "br.clr.cache")
        label(f, "br.clr.cache:sub", "Frees up 320 MB", x + 26, y + 184, look="muted")
        button(f, "br.clr.cancel", "Cancel", x + w - 230, y + h - 36, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "br.clr.delete", "Delete data", x + w - 120, y + h - 36, w=120, h=32, look="primary",
               on=_delete_data)


def _reset_dialog(f: Frame) -> None:
    with dialog(f, "br.reset", "Reset settings?", 500, 210) as (x, y, w, h):
        label(f, "br.rst.text", "This will reset your startup page, new tab page, search engine,", x, y + 4)
        label(f, "br.rst.text2", "theme and font size to their original defaults.", x, y + 26)
        button(f, "br.rst.cancel", "Cancel", x + w - 260, y + h - 36, w=100, h=32, on=lambda st: st.close_dialog())
        button(f, "br.rst.ok", "Reset settings", x + w - 150, y + h - 36, w=150, h=32, look="primary", on=_reset)
