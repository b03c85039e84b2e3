"""A Chrome-like browser: tab strip, toolbar, address bar, app menu, new-tab and result pages."""

from __future__ import annotations

from alpha_trace.envs.sim.apps import browser_settings as pages
from alpha_trace.envs.sim.apps.base import App, Box
from alpha_trace.envs.sim.kit import button, label, panel, textfield
from alpha_trace.envs.sim.menus import SEP, MenuItem, menu_button
from alpha_trace.envs.sim.state import SimState
from alpha_trace.envs.sim.theme import C
from alpha_trace.envs.sim.widgets import Frame, Handler, Widget

__all__ = ["APP", "ENGINES", "setup_browser", "navigate"]

ENGINES = pages.ENGINES
ADDRESS = "br.address"
_TITLES = {"newtab": "New Tab", "settings": "Settings", "engines": "Settings - Search engines",
           "results": "Search results", "history": "History", "offline": "No internet"}


def setup_browser(state: SimState) -> None:
    state.v.update({"br.page": "newtab", "br.section": "You and Google", "br.engine": "Google",
                    "br.back": (), "br.query": "", "br.history": 214, "br.cookies": 87, "br.cache_mb": 320,
                    "br.cleared": (), "br.home_button": False, "br.bookmarks_bar": True,
                    "br.font_size": "Medium (Recommended)", "br.startup": "Open the New Tab page",
                    "br.memory_saver": True, "br.bookmarked": False, "br.resets": 0})
    state.set_text(ADDRESS, "")


def _url(state: SimState) -> str:
    page = state.v["br.page"]
    if page == "settings":
        return "chrome://settings/" + pages.SECTION_SLUGS[state.v["br.section"]]
    if page == "engines":
        return "chrome://settings/searchEngines"
    if page == "history":
        return "chrome://history"
    if page == "results":
        host = {"Google": "www.google.com", "Bing": "www.bing.com", "DuckDuckGo": "duckduckgo.com",
                "Yahoo!": "search.yahoo.com", "Ecosia": "www.ecosia.org"}[state.v["br.engine"]]
        return f"{host}/search?q={state.v['br.query']}"
    if page == "offline":
        return state.v.get("br.site", "")
    return ""


def _go(state: SimState, page: str, section: str | None = None) -> None:
    here = (state.v["br.page"], state.v["br.section"])
    state.v["br.back"] = tuple(state.v["br.back"]) + (here,)
    state.v["br.page"] = page
    if section is not None:
        state.v["br.section"] = section
    state.close_popups()
    state.set_text(ADDRESS, _url(state))
    if state.focus == ADDRESS:
        state.focus = ""


def go_to(page: str, section: str | None = None) -> Handler:
    return lambda state: _go(state, page, section)


def navigate(state: SimState, typed: str) -> None:
    """What Enter in the address bar or the new-tab search box does with the typed text."""
    text = typed.strip()
    low = text.lower()
    for scheme in ("chrome://settings", "about:settings", "chrome://setting"):
        if low.startswith(scheme):
            rest = low[len(scheme):].strip("/").split("?")[0]
            if rest == "searchengines":
                _go(state, "engines", "Search engine")
            elif rest == "clearbrowserdata":
                _go(state, "settings", "Privacy and security")
                pages.open_clear_dialog(state)
            else:
                by_slug = {slug.lower(): name for name, slug in pages.SECTION_SLUGS.items()}
                _go(state, "settings", by_slug.get(rest, "You and Google"))
            return
    if low.startswith("chrome://history"):
        _go(state, "history")
    elif low in ("", "chrome://newtab", "about:blank", "chrome://newtab/"):
        _go(state, "newtab")
    elif "." in low and " " not in low:
        state.v["br.site"] = text
        _go(state, "offline")
    else:
        state.v["br.query"] = text
        _go(state, "results")


def _back(state: SimState) -> None:
    stack = tuple(state.v["br.back"])
    if stack:
        state.v["br.page"], state.v["br.section"] = stack[-1]
        state.v["br.back"] = stack[:-1]
        state.set_text(ADDRESS, _url(state))


def _focus_address(state: SimState) -> None:
    state.close_popups()
    state.focus_field(ADDRESS, select=True)


def _hide(state: SimState) -> None:
    state.window["minimized"] = 1


def _toggle_bookmark(state: SimState) -> None:
    state.v["br.bookmarked"] = not state.v["br.bookmarked"]


def _app_menu() -> tuple[MenuItem, ...]:
    settings = go_to("settings", "You and Google")
    clear = pages.open_clear_from_menu
    nothing = MenuItem
    return (
        MenuItem(label="New tab", shortcut="Ctrl+T", action=go_to("newtab")),
        nothing(label="New window", shortcut="Ctrl+N"),
        nothing(label="New Incognito window", shortcut="Ctrl+Shift+N"),
        SEP,
        MenuItem(label="Passwords and autofill", sub=(
            MenuItem(label="Google Password Manager", action=go_to("settings", "Autofill and passwords")),
            MenuItem(label="Payment methods", action=go_to("settings", "Autofill and passwords")),
            MenuItem(label="Addresses and more", action=go_to("settings", "Autofill and passwords")))),
        MenuItem(label="History", sub=(
            MenuItem(label="History", shortcut="Ctrl+H", action=go_to("history")),
            MenuItem(label="Delete browsing data\u2026", shortcut="Ctrl+Shift+Del", action=clear),
            SEP, MenuItem(label="Recently closed", enabled=False))),
        MenuItem(label="Delete browsing data\u2026", shortcut="Ctrl+Shift+Del", action=clear),
        nothing(label="Downloads", shortcut="Ctrl+J"),
        MenuItem(label="Bookmarks and lists", sub=(
            MenuItem(label="Bookmark this tab\u2026", shortcut="Ctrl+D", action=_toggle_bookmark),
            nothing(label="Show all bookmarks"), nothing(label="Bookmark manager", shortcut="Ctrl+Shift+O"))),
        SEP,
        nothing(label="Print\u2026", shortcut="Ctrl+P"),
        MenuItem(label="Find and edit", sub=(nothing(label="Find\u2026", shortcut="Ctrl+F"),
                                             nothing(label="Cut"), nothing(label="Copy"), nothing(label="Paste"))),
        MenuItem(label="Cast, save and share", sub=(nothing(label="Cast\u2026"), nothing(label="Save page as\u2026"),
                                                    nothing(label="Create QR Code"))),
        MenuItem(label="More tools", sub=(
            MenuItem(label="Performance", action=go_to("settings", "Performance")),
            nothing(label="Task manager", shortcut="Shift+Esc"), nothing(label="Developer tools"))),
        SEP,
        MenuItem(label="Help", sub=(nothing(label="About Google Chrome"), nothing(label="Help center"),
                                    nothing(label="Report an issue\u2026"))),
        MenuItem(label="Settings", action=settings),
        MenuItem(label="Exit", action=_hide),
    )


_MENU = _app_menu()


def _open_menu(state: SimState) -> None:
    state.dropdown = ""
    state.menu = ("br.menu",)


def _build(f: Frame, box: Box) -> None:
    s = f.state
    x, y, w, h = box
    page = s.v["br.page"]
    panel(f, "br.tabstrip", x, y, w, 36, colour=C.TITLE)
    f.add(Widget(id="br.tab", role="tab", name=_TITLES[page], x=x + 8, y=y + 4, w=230, h=32, look="tab",
                 states=("enabled", "selected")))
    button(f, "br.newtab", "New Tab", x + 244, y + 6, w=28, h=28, icon="plus", look="icon", on=go_to("newtab"))
    ty = y + 36
    panel(f, "br.toolbar", x, ty, w, 42, colour=C.WINDOW)
    button(f, "br.back", "Back", x + 6, ty + 7, w=30, h=28, icon="back", look="icon", on=_back,
           enabled=bool(s.v["br.back"]))
    button(f, "br.forward", "Forward", x + 38, ty + 7, w=30, h=28, icon="forward", look="icon", enabled=False)
    button(f, "br.reload", "Reload", x + 70, ty + 7, w=30, h=28, icon="reload", look="icon", on=lambda st: None)
    textfield(f, ADDRESS, "Address and search bar", x + 108, ty + 6, w - 108 - 118, h=30,
              placeholder="Search Google or type a URL", select_on_focus=True,
              on_enter=lambda st: navigate(st, st.text.get(ADDRESS, "")))
    button(f, "br.star", "Bookmark this tab", x + w - 104, ty + 7, w=30, h=28, icon="star", look="icon",
           on=_toggle_bookmark, pressed=bool(s.v["br.bookmarked"]))
    button(f, "br.profile", "You", x + 70 + w - 140, ty + 7, w=30, h=28, icon="profile", look="icon")
    menu_button(f, "br.menu", "Customize and control Google Chrome", x + w - 38, ty + 7, _MENU)
    f.add(Widget(id="br.toolbar:line", role="separator", x=x, y=ty + 41, w=w, h=1, look="separator", a11y=False))
    content = (x, ty + 42, w, h - 78)
    panel(f, "br.page", *content, colour=C.WHITE)
    if page in ("settings", "engines"):
        pages.build_settings(f, content, go_to)
    else:
        _simple_page(f, content, page)
    for combo in ("ctrl+l", "alt+d", "f6"):
        f.key(combo, _focus_address)
    f.key("ctrl+t", go_to("newtab"))
    f.key("ctrl+h", go_to("history"))
    f.key("ctrl+shift+delete", pages.open_clear_from_menu)
    f.key("alt+f", _open_menu)
    f.key("alt+e", _open_menu)


def _simple_page(f: Frame, box: Box, page: str) -> None:
    s = f.state
    x, y, w, h = box
    mid = x + w // 2
    if page == "newtab":
        label(f, "br.ntp.logo", "Google", mid - 40, y + h // 4 - 40, w=80, h=40, look="heading")
        textfield(f, "br.ntp.search", "Search Google or type a URL", mid - 260, y + h // 4 + 10, 520, h=36,
                  placeholder="Search Google or type a URL",
                  on_enter=lambda st: navigate(st, st.text.get("br.ntp.search", "")))
        for i, (name, site) in enumerate((("YouTube", "youtube.com"), ("Gmail", "mail.google.com"),
                                          ("Maps", "maps.google.com"), ("Web Store", "chromewebstore.google.com"))):
            def visit(st: SimState, site: str = site) -> None:
                st.v["br.site"] = site
                _go(st, "offline")
            button(f, f"br.ntp.{i}", name, mid - 230 + i * 120, y + h // 4 + 80, w=100, h=64,
                   role="link", on=visit)
        button(f, "br.ntp.customize", "Customize Chrome", x + w - 170, y + h - 48, w=150, h=30)
    elif page == "results":
        engine = s.v["br.engine"]
        label(f, "br.res.title", f"{engine} Search", x + 40, y + 24, look="heading", h=32)
        label(f, "br.res.query", f"Results for '{s.v['br.query']}'", x + 40, y + 70)
        label(f, "br.res.none", "You are offline: results cannot be loaded.", x + 40, y + 96, look="muted")
    elif page == "history":
        label(f, "br.hist.title", "History", x + 40, y + 24, look="heading", h=32)
        if s.v["br.history"]:
            for i, site in enumerate(("news.example.org", "docs.python.org", "weather.example.com",
                                      "en.wikipedia.org", "github.com")):
                label(f, f"br.hist.{i}", f"10:{12 + 7 * i:02d}  {site}", x + 40, y + 72 + i * 28)
        else:
            label(f, "br.hist.empty", "Your history is empty", x + 40, y + 72, look="muted")
    else:
        label(f, "br.off.title", "No internet", x + 80, y + 80, look="heading", h=32)
        label(f, "br.off.hint", "Try checking the network cables, modem and router.", x + 80, y + 120,
              look="muted")


def _title(state: SimState) -> str:
    return f"{_TITLES[state.v['br.page']]} - Google Chrome"


APP = App(name="Google Chrome", title=_title, build=_build)
