"""Pillow renderer: a frame's display list to palette-mode PNG bytes, deterministically and fast."""

from __future__ import annotations

# Speed comes from caching: the wallpaper per resolution, every text run as a ready-quantised
# tile (text.py), whole frames keyed by their display list, and unchanged row bands (png.py).

from collections import OrderedDict
from functools import lru_cache

from PIL import Image, ImageDraw

from alpha_trace.envs.sim import glyphs
from alpha_trace.envs.sim.png import BandEncoder
from alpha_trace.envs.sim.text import LOOK_SIZES, draw_text, text_width
from alpha_trace.envs.sim.theme import PALETTE_BYTES, PALETTE_IMAGE, WALL_BANDS, C, index, wallpaper_colour
from alpha_trace.envs.sim.widgets import Frame, Paint

__all__ = ["Renderer"]

Colour = tuple[int, int, int]
_TEXT_LOOKS: dict[str, tuple[Colour, int, bool]] = {
    "label": (C.TEXT, 13, False), "heading": (C.TEXT, LOOK_SIZES["heading"], True),
    "subheading": (C.TEXT, LOOK_SIZES["subheading"], True),
    "muted": (C.MUTED, 13, False), "link": (C.ACCENT, 13, False), "caption": (C.TEXT, 13, True),
    "light": (C.TASKBAR_TEXT, 13, False), "clock": (C.TASKBAR_TEXT, 13, True),
}


@lru_cache(maxsize=8)
def _background(width: int, height: int) -> Image.Image:
    image = Image.new("P", (width, height))
    image.putpalette(PALETTE_IMAGE.getpalette() or [])
    draw = ImageDraw.Draw(image)
    band_h = -(-height // WALL_BANDS)
    for band in range(WALL_BANDS):
        draw.rectangle((0, band * band_h, width, (band + 1) * band_h), fill=index(wallpaper_colour(band)))
    ridge = [(0, height * 0.72), (width * 0.3, height * 0.58), (width * 0.55, height * 0.66),
             (width * 0.8, height * 0.5), (width, height * 0.6), (width, height), (0, height)]
    draw.polygon(ridge, fill=index(wallpaper_colour(WALL_BANDS - 3)))
    return image


class Renderer:
    """Draws frames at one resolution and remembers the most recent encoded screenshots."""

    def __init__(self, width: int, height: int, *, cache_size: int = 256) -> None:
        self.width, self.height = width, height
        self._png: OrderedDict[object, bytes] = OrderedDict()
        self._base: OrderedDict[tuple[Paint, ...], Image.Image] = OrderedDict()
        self._cache_size = cache_size
        self._encoder = BandEncoder(PALETTE_BYTES)

    def png(self, frame: Frame, pointer: tuple[int, int]) -> bytes:
        display = frame.display_list()
        key = (display, pointer)
        cached = self._png.get(key)
        if cached is not None:
            self._png.move_to_end(key)
            return cached
        image = self.image(display)
        x, y = pointer
        box = (x, y, x + 14, y + 22)
        under = image.crop(box)  # draw the pointer on the cached frame, then put the pixels back
        glyphs.cursor(ImageDraw.Draw(image), x, y)
        data = self._encoder.encode(image)
        image.paste(under, box[:2])
        self._png[key] = data
        if len(self._png) > self._cache_size:
            self._png.popitem(last=False)
        return data

    def image(self, display: tuple[Paint, ...]) -> Image.Image:
        """The frame without the pointer, as a palette image."""
        cached = self._base.get(display)
        if cached is not None:
            self._base.move_to_end(display)
            return cached
        image = _background(self.width, self.height).copy()
        draw = ImageDraw.Draw(image)
        for item in display:
            _draw(image, draw, item)
        self._base[display] = image
        if len(self._base) > 8:
            self._base.popitem(last=False)
        return image


def _box(draw: ImageDraw.ImageDraw, x: int, y: int, w: int, h: int, fill: Colour | None,
         outline: Colour | None = None, width: int = 1) -> None:
    draw.rectangle((x, y, x + w - 1, y + h - 1), fill=None if fill is None else index(fill),
                   outline=None if outline is None else index(outline), width=width)


def _draw(img: Image.Image, d: ImageDraw.ImageDraw, item: Paint) -> None:
    look, name, value, st, x, y, w, h, ex = item
    disabled = "disabled" in st
    fg = C.DISABLED if disabled else C.TEXT
    if look in _TEXT_LOOKS:
        colour, size, bold = _TEXT_LOOKS[look]
        size = int(ex[0]) if ex and isinstance(ex[0], int) and look == "label" else size
        draw_text(img, name, x + 2, y, h, fg=colour, size=size, bold=bold, w=w - 2)
    elif look == "panel":
        colour, border = ex
        _box(d, x, y, w, h, colour, C.BORDER if border else None)  # type: ignore[arg-type]
    elif look in ("window", "dialog", "popup"):
        _box(d, x + 3, y + 5, w, h, C.SHADOW)
        _box(d, x, y, w, h, C.WHITE if look == "popup" else C.WINDOW, C.BORDER_DARK)
        if look == "dialog":
            _box(d, x + 1, y + 1, w - 2, 32, C.TITLE)
            d.line((x + 1, y + 33, x + w - 2, y + 33), fill=index(C.BORDER))
            draw_text(img, name, x, y + 1, 32, bold=True, w=w, align="center")
    elif look == "titlebar":
        _box(d, x, y, w, h, C.TITLE)
        d.line((x, y + h - 1, x + w - 1, y + h - 1), fill=index(C.BORDER))
        draw_text(img, name, x + 110, y, h, bold=True, w=w - 220, align="center")
    elif look in ("menubar", "toolbar"):
        _box(d, x, y, w, h, C.WINDOW)
        d.line((x, y + h - 1, x + w - 1, y + h - 1), fill=index(C.BORDER))
    elif look == "menubar-item":
        if "expanded" in st:
            _box(d, x, y, w, h, C.MENU_HI)
        draw_text(img, name, x, y, h, w=w, align="center")
    elif look == "separator":
        d.line((x, y + h // 2, x + w - 1, y + h // 2), fill=index(C.BORDER))
    elif look == "menuitem":
        _box(d, x, y, w, h, C.MENU_HI if "expanded" in st else C.WHITE)
        shortcut, has_sub, checked = ex
        if checked:
            glyphs.check(d, x + 6, y + 6, C.ACCENT)
        draw_text(img, name, x + 26, y, h, fg=fg, w=w - 60)
        if shortcut:
            draw_text(img, str(shortcut), x, y, h, fg=C.MUTED, w=w - 12, align="right")
        if has_sub:
            glyphs.arrow_right(d, x + w - 14, y + h // 2, fg)
    elif look in ("button", "primary", "danger", "flat", "tool"):
        _button(img, d, look, value or name, x, y, w, h, st, disabled)
    elif look == "icon":
        _box(d, x, y, w, h, C.SELECT if "pressed" in st else C.WINDOW)
        glyphs.icon(img, d, str(ex[0]) if ex else "", name, x, y, w, h, C.DISABLED if disabled else C.TEXT)
    elif look == "taskbutton":
        _box(d, x, y, w, h, C.TASKBAR_HI if "pressed" in st else C.TASKBAR)
        if "pressed" in st:
            _box(d, x + 6, y + h - 3, w - 12, 3, C.ACCENT)
        draw_text(img, name, x, y, h, fg=C.TASKBAR_TEXT, w=w, align="center")
    else:
        _widget(img, d, look, name, value, st, x, y, w, h, ex, fg)


def _button(img: Image.Image, d: ImageDraw.ImageDraw, look: str, name: str, x: int, y: int, w: int, h: int,
            st: tuple[str, ...], disabled: bool) -> None:
    fills = {"button": (C.BUTTON, C.BORDER, C.TEXT), "primary": (C.ACCENT, C.ACCENT_DARK, C.WHITE),
             "danger": (C.WHITE, C.DANGER, C.DANGER), "flat": (C.WHITE, None, C.TEXT),
             "tool": (C.WINDOW, None, C.TEXT)}
    fill, outline, colour = fills[look]
    if disabled:
        fill, outline, colour = (C.BUTTON, C.BORDER, C.DISABLED) if look != "flat" else (C.WHITE, None, C.DISABLED)
    if "pressed" in st:
        fill = C.SELECT
    _box(d, x, y, w, h, fill, outline)
    draw_text(img, name, x + 4, y, h, fg=colour, w=w - 8, align="left" if look == "flat" else "center")


def _widget(img: Image.Image, d: ImageDraw.ImageDraw, look: str, name: str, value: str, st: tuple[str, ...],
            x: int, y: int, w: int, h: int, ex: tuple[object, ...], fg: Colour) -> None:
    if look == "textfield":
        placeholder, caret, selected = ex
        focused = "focused" in st
        _box(d, x, y, w, h, C.WHITE, C.ACCENT if focused else C.BORDER, 2 if focused else 1)
        shown = value
        while shown and text_width(shown) > w - 16:
            shown = shown[1:]  # keep the end of a long entry in view, like a real field
        if selected and shown:
            _box(d, x + 6, y + 5, min(w - 12, text_width(shown) + 4), h - 10, C.SELECT)
        if shown:
            draw_text(img, shown, x + 8, y, h, fg=fg)
        elif placeholder and not focused:
            draw_text(img, str(placeholder), x + 8, y, h, fg=C.MUTED, w=w - 16)
        if focused and isinstance(caret, int) and caret >= 0 and not selected:
            cut = len(value) - len(shown)
            cx = x + 8 + text_width(value[cut:max(cut, caret)]) + 1
            d.line((cx, y + 6, cx, y + h - 7), fill=index(C.TEXT))
    elif look in ("checkbox", "radio"):
        glyphs.toggle_mark(d, look, x + 2, y + (h - 16) // 2, "checked" in st, "disabled" in st)
        draw_text(img, name, x + 26, y, h, fg=fg)
    elif look == "switch":
        glyphs.switch(d, x, y, w, h, "checked" in st, "disabled" in st)
    elif look == "combo":
        _box(d, x, y, w, h, C.WHITE if "disabled" not in st else C.BUTTON, C.BORDER)
        draw_text(img, value, x + 8, y, h, fg=fg, w=w - 30)
        glyphs.arrow_down(d, x + w - 16, y + h // 2, fg)
    elif look == "option":
        _box(d, x, y, w, h, C.SELECT if "selected" in st else C.WHITE)
        draw_text(img, name, x + 10, y, h, w=w - 14)
    elif look == "tab":
        selected = "selected" in st
        _box(d, x, y, w, h, C.WHITE if selected else C.TITLE, C.BORDER)
        if selected:
            _box(d, x + 1, y + h - 3, w - 2, 3, C.ACCENT)
        draw_text(img, name, x, y, h, w=w, align="center", bold=selected)
    elif look == "listbox":
        _box(d, x, y, w, h, C.WHITE, C.BORDER)
    elif look == "sidebox":
        _box(d, x, y, w, h, C.SIDEBAR)
    elif look in ("listitem", "sideitem", "mailitem"):
        _list_item(img, d, look, name, value, st, x, y, w, h, ex)
    elif look == "scrollbar":
        thumb_y, thumb_h = ex
        _box(d, x, y, w, h, C.HEADER)
        _box(d, x + 2, int(thumb_y), w - 4, int(thumb_h), C.BORDER_DARK)  # type: ignore[call-overload]
    elif look == "slider":
        glyphs.slider(d, x, y, w, h, float(ex[0]))  # type: ignore[arg-type]
    elif look == "grid":  # the table's white sheet and lines, so blank cells need no drawing
        head_w, head_h, col_w, row_h = (int(v) for v in ex)  # type: ignore[call-overload]
        _box(d, x, y, w, h, C.WHITE)
        line = index(C.GRID)
        for gx in range(x + head_w, x + w + 1, col_w):
            d.line((gx, y, gx, y + h - 1), fill=line)
        for gy in range(y + head_h, y + h + 1, row_h):
            d.line((x, gy, x + w - 1, gy), fill=line)
    elif look == "cell":
        selected = "selected" in st
        draw_text(img, value, x + 4, y, h, w=w - 6, align="right" if ex and ex[0] == "num" else "left")
        if selected:
            _box(d, x - 1, y - 1, w + 2, h + 2, None, C.ACCENT, 2)
    elif look == "blank":
        pass
    elif look == "colheader":
        _box(d, x, y, w, h, C.HEADER, C.GRID)
        draw_text(img, name, x, y, h, fg=C.MUTED, w=w, align="center")
    elif look == "document":
        glyphs.document(img, d, value, x, y, w, h, "focused" in st, bool(ex and ex[0] == "Landscape"))
    elif look == "mailbody":
        glyphs.text_block(img, d, value, x, y, w, h, "focused" in st, "editable" in st)
    elif look == "video":
        glyphs.video(d, x, y, w, h)
    elif look == "desktop-icon":
        glyphs.icon(img, d, str(ex[0]) if ex else "folder", name, x + (w - 32) // 2, y, 32, 32, C.WHITE)
        draw_text(img, name, x, y + 34, 18, fg=C.WHITE, w=w, align="center")


def _list_item(img: Image.Image, d: ImageDraw.ImageDraw, look: str, name: str, value: str,
               st: tuple[str, ...], x: int, y: int, w: int, h: int, ex: tuple[object, ...]) -> None:
    selected = "selected" in st
    base = C.SIDEBAR if look == "sideitem" else C.WHITE
    _box(d, x, y, w, h, C.SELECT if selected else base)
    if look == "sideitem" and selected:
        _box(d, x, y + 4, 3, h - 8, C.ACCENT)
    left = x + 10
    icon = str(ex[0]) if ex and ex[0] else ""
    if icon:
        glyphs.small_icon(d, icon, left, y + (h - 16) // 2)
        left += 24
    if look == "mailitem":
        split = x + int(w * 0.58)
        draw_text(img, name, left, y, h, w=split - left - 8, bold=icon == "mail-unread")
        draw_text(img, value, split, y, h, fg=C.MUTED, w=x + w - split - 8)
        return
    value_w = min(150, text_width(value) + 14) if value else 0
    draw_text(img, name, left, y, h, w=w - (left - x) - value_w - 6)
    if value:
        draw_text(img, value, x + w - value_w, y, h, fg=C.MUTED, w=value_w - 8, align="right")
