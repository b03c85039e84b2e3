"""Small drawings made of Pillow primitives: the pointer, icons, check marks, switches, pages."""

from __future__ import annotations

from functools import lru_cache

from PIL import Image, ImageDraw

from alpha_trace.envs.sim.text import draw_text, text_width
from alpha_trace.envs.sim.theme import C, index

__all__ = ["cursor", "check", "arrow_right", "arrow_down", "icon", "small_icon", "toggle_mark", "switch",
           "slider", "document", "text_block", "video", "wrap"]

Colour = tuple[int, int, int]
_ARROW = ((0, 0), (0, 17), (4, 13), (7, 20), (10, 19), (7, 12), (12, 12))


def cursor(d: ImageDraw.ImageDraw, x: int, y: int) -> None:
    d.polygon([(x + px, y + py) for px, py in _ARROW], fill=index(C.WHITE), outline=index(C.BLACK))


def check(d: ImageDraw.ImageDraw, x: int, y: int, colour: Colour) -> None:
    d.line((x, y + 7, x + 4, y + 11, x + 12, y + 2), fill=index(colour), width=2)


def arrow_right(d: ImageDraw.ImageDraw, x: int, y: int, colour: Colour) -> None:
    d.polygon([(x, y - 4), (x + 5, y), (x, y + 4)], fill=index(colour))


def arrow_down(d: ImageDraw.ImageDraw, x: int, y: int, colour: Colour) -> None:
    d.polygon([(x - 5, y - 2), (x + 5, y - 2), (x, y + 4)], fill=index(colour))


def _line(d: ImageDraw.ImageDraw, pts: tuple[float, ...], c: int, width: int = 2) -> None:
    d.line(pts, fill=c, width=width)


def icon(img: Image.Image, d: ImageDraw.ImageDraw, kind: str, name: str, x: int, y: int, w: int, h: int,
         colour: Colour) -> None:
    """An icon centred in (x, y, w, h); unknown kinds show the name's first letter."""
    c = index(colour)
    cx, cy = x + w // 2, y + h // 2
    if kind == "close":
        _line(d, (cx - 5, cy - 5, cx + 5, cy + 5), c)
        _line(d, (cx - 5, cy + 5, cx + 5, cy - 5), c)
    elif kind == "arrowdown":
        arrow_down(d, cx, cy, colour)
    elif kind == "plus":
        _line(d, (cx - 6, cy, cx + 6, cy), c)
        _line(d, (cx, cy - 6, cx, cy + 6), c)
    elif kind in ("new", "pdf"):
        d.polygon([(cx - 6, cy - 8), (cx + 2, cy - 8), (cx + 6, cy - 4), (cx + 6, cy + 8), (cx - 6, cy + 8)],
                  outline=c, fill=index(C.DANGER) if kind == "pdf" else None)
    elif kind == "open":
        d.rectangle((cx - 8, cy - 5, cx + 8, cy + 7), outline=c, width=2)
        d.line((cx - 8, cy - 7, cx - 2, cy - 7), fill=c, width=2)
    elif kind == "save":
        d.rectangle((cx - 7, cy - 7, cx + 7, cy + 7), outline=c, width=2)
        d.rectangle((cx - 3, cy - 7, cx + 3, cy - 2), fill=c)
    elif kind == "print":
        d.rectangle((cx - 8, cy - 2, cx + 8, cy + 5), outline=c, width=2)
        d.rectangle((cx - 4, cy - 8, cx + 4, cy - 2), outline=c)
    elif kind in ("undo", "redo"):
        d.arc((cx - 6, cy - 5, cx + 6, cy + 7), 180, 360, fill=c, width=2)
        tip = cx - 6 if kind == "undo" else cx + 6
        d.polygon([(tip - 4, cy), (tip + 4, cy), (tip, cy + 5)], fill=c)
    elif kind == "minimize":
        _line(d, (cx - 6, cy + 4, cx + 6, cy + 4), c)
    elif kind == "maximize":
        d.rectangle((cx - 6, cy - 5, cx + 6, cy + 5), outline=c, width=2)
    elif kind == "kebab":
        for dy in (-6, 0, 6):
            d.ellipse((cx - 2, cy + dy - 2, cx + 2, cy + dy + 2), fill=c)
    elif kind == "hamburger":
        for dy in (-6, 0, 6):
            _line(d, (cx - 7, cy + dy, cx + 7, cy + dy), c)
    elif kind in ("back", "forward"):
        s = -1 if kind == "back" else 1
        _line(d, (cx - 7 * s, cy, cx + 7 * s, cy), c)
        _line(d, (cx + 7 * s, cy, cx + 2 * s, cy - 5), c)
        _line(d, (cx + 7 * s, cy, cx + 2 * s, cy + 5), c)
    elif kind == "reload":
        d.arc((cx - 7, cy - 7, cx + 7, cy + 7), 40, 330, fill=c, width=2)
        d.polygon([(cx + 7, cy - 8), (cx + 8, cy - 1), (cx + 2, cy - 3)], fill=c)
    elif kind == "star":
        pts = [(cx, cy - 8), (cx + 2, cy - 2), (cx + 8, cy - 2), (cx + 3, cy + 2), (cx + 5, cy + 8),
               (cx, cy + 4), (cx - 5, cy + 8), (cx - 3, cy + 2), (cx - 8, cy - 2), (cx - 2, cy - 2)]
        d.polygon(pts, outline=c)
    elif kind == "search":
        d.ellipse((cx - 7, cy - 7, cx + 3, cy + 3), outline=c, width=2)
        _line(d, (cx + 2, cy + 2, cx + 7, cy + 7), c)
    elif kind in ("play", "next", "prev"):
        if kind == "play":
            d.polygon([(cx - 5, cy - 7), (cx + 7, cy), (cx - 5, cy + 7)], fill=c)
        else:
            s = 1 if kind == "next" else -1
            d.polygon([(cx - 6 * s, cy - 6), (cx + 3 * s, cy), (cx - 6 * s, cy + 6)], fill=c)
            _line(d, (cx + 5 * s, cy - 6, cx + 5 * s, cy + 6), c)
    elif kind == "stop":
        d.rectangle((cx - 6, cy - 6, cx + 6, cy + 6), fill=c)
    elif kind == "profile":
        d.ellipse((cx - 9, cy - 9, cx + 9, cy + 9), fill=index(C.ACCENT))
        draw_text(img, "Y", cx - 4, cy - 9, 18, fg=C.WHITE, size=12, bold=True)
    elif kind in ("folder", "file", "doc", "sheet", "mail", "media", "gear", "home", "trash"):
        _big(d, kind, x + (w - 32) // 2, y + (h - 32) // 2)
    else:
        letter = kind if len(kind) == 1 else (name or kind or "?")[:1]
        draw_text(img, letter, x, y, h, fg=colour, w=w, align="center", bold=True, size=14)


_FILL = {"folder": (232, 184, 76), "file": C.WHITE, "doc": (66, 133, 244), "sheet": (52, 168, 83),
         "mail": (240, 240, 244), "media": (236, 120, 40), "gear": (150, 154, 160), "home": (232, 184, 76),
         "trash": (150, 154, 160), "image": (170, 110, 200), "zip": (120, 120, 130)}


def _big(d: ImageDraw.ImageDraw, kind: str, x: int, y: int) -> None:
    fill = index(_FILL.get(kind, C.WHITE))
    d.rectangle((x + 2, y + 6, x + 30, y + 28), fill=fill, outline=index(C.BORDER_DARK))
    if kind in ("folder", "home"):
        d.rectangle((x + 2, y + 3, x + 13, y + 7), fill=fill, outline=index(C.BORDER_DARK))


def small_icon(d: ImageDraw.ImageDraw, kind: str, x: int, y: int) -> None:
    fill = index(_FILL.get(kind.replace("-unread", ""), C.WHITE))
    outline = index(C.BORDER_DARK)
    if kind == "folder":
        d.rectangle((x, y + 1, x + 6, y + 4), fill=fill, outline=outline)
        d.rectangle((x, y + 3, x + 15, y + 14), fill=fill, outline=outline)
    elif kind in ("mail", "mail-unread"):
        if kind == "mail-unread":
            d.ellipse((x - 8, y + 6, x - 4, y + 10), fill=index(C.ACCENT))
        d.rectangle((x, y + 2, x + 15, y + 13), fill=fill, outline=outline)
        d.line((x, y + 2, x + 8, y + 8, x + 15, y + 2), fill=outline)
    else:
        d.rectangle((x + 2, y, x + 13, y + 15), fill=fill, outline=outline)
        d.line((x + 4, y + 5, x + 11, y + 5), fill=outline)
        d.line((x + 4, y + 9, x + 11, y + 9), fill=outline)


def toggle_mark(d: ImageDraw.ImageDraw, look: str, x: int, y: int, checked: bool, disabled: bool) -> None:
    edge = index(C.DISABLED if disabled else C.BORDER_DARK)
    on = index(C.DISABLED if disabled else C.ACCENT)
    if look == "checkbox":
        d.rectangle((x, y, x + 15, y + 15), fill=on if checked else index(C.WHITE), outline=on if checked else edge)
        if checked:
            check(d, x + 2, y + 1, C.WHITE)
    else:
        d.ellipse((x, y, x + 15, y + 15), fill=index(C.WHITE), outline=on if checked else edge,
                  width=2 if checked else 1)
        if checked:
            d.ellipse((x + 4, y + 4, x + 11, y + 11), fill=on)


def switch(d: ImageDraw.ImageDraw, x: int, y: int, w: int, h: int, on: bool, disabled: bool) -> None:
    track = C.DISABLED if disabled else (C.ACCENT if on else C.BORDER_DARK)
    d.rounded_rectangle((x, y, x + w - 1, y + h - 1), radius=h // 2, fill=index(track))
    knob = x + w - h + 2 if on else x + 2
    d.ellipse((knob, y + 2, knob + h - 5, y + h - 3), fill=index(C.WHITE))


def slider(d: ImageDraw.ImageDraw, x: int, y: int, w: int, h: int, fraction: float) -> None:
    mid = y + h // 2
    d.rectangle((x, mid - 2, x + w - 1, mid + 2), fill=index(C.BORDER))
    knob = x + round(w * min(max(fraction, 0.0), 1.0))
    d.rectangle((x, mid - 2, knob, mid + 2), fill=index(C.ACCENT))
    d.ellipse((knob - 7, mid - 7, knob + 7, mid + 7), fill=index(C.WHITE), outline=index(C.ACCENT_DARK))


@lru_cache(maxsize=512)
def wrap(text: str, width: int) -> tuple[str, ...]:
    """Greedy word wrap by rendered width; paragraphs are separated by newlines."""
    lines: list[str] = []
    for paragraph in text.split("\n"):
        line = ""
        for word in paragraph.split(" "):
            trial = f"{line} {word}" if line else word
            if line and text_width(trial) > width:
                lines.append(line)
                line = word
            else:
                line = trial
        lines.append(line)
    return tuple(lines)


def document(img: Image.Image, d: ImageDraw.ImageDraw, text: str, x: int, y: int, w: int, h: int,
             focused: bool, landscape: bool = False) -> None:
    d.rectangle((x, y, x + w - 1, y + h - 1), fill=index(C.PAGE_BG))
    page_w = min(w - 40, 900 if landscape else 640)
    px = x + (w - page_w) // 2
    d.rectangle((px, y + 14, px + page_w, y + h - 1), fill=index(C.WHITE), outline=index(C.BORDER))
    ty = y + 50
    lines = wrap(text, page_w - 120)
    for line in lines:
        if ty > y + h - 24:
            break
        draw_text(img, line, px + 60, ty, 20)
        ty += 21
    if focused:
        last = lines[-1] if lines else ""
        cx = px + 61 + text_width(last)
        cy = min(ty - 21, y + h - 45)
        d.line((cx, cy + 3, cx, cy + 17), fill=index(C.TEXT))


def text_block(img: Image.Image, d: ImageDraw.ImageDraw, text: str, x: int, y: int, w: int, h: int,
               focused: bool, editable: bool) -> None:
    """A plain white box of wrapped text, with a caret after the text when focused."""
    d.rectangle((x, y, x + w - 1, y + h - 1), fill=index(C.WHITE),
                outline=index(C.ACCENT if focused else C.BORDER) if editable else None)
    lines = wrap(text, w - 28) if text else ("",)
    ty = y + 8
    for line in lines:
        if ty > y + h - 22:
            break
        draw_text(img, line, x + 12, ty, 20)
        ty += 20
    if focused:
        cx = x + 13 + text_width(lines[-1])
        cy = min(ty - 20, y + h - 24)
        d.line((cx, cy + 3, cx, cy + 17), fill=index(C.TEXT))


def video(d: ImageDraw.ImageDraw, x: int, y: int, w: int, h: int) -> None:
    d.rectangle((x, y, x + w - 1, y + h - 1), fill=index(C.VIDEO))
    sw, sh = int(w * 0.7), int(h * 0.78)
    sx, sy = x + (w - sw) // 2, y + (h - sh) // 2
    d.rectangle((sx, sy, sx + sw, sy + sh), fill=index(C.SKY))
    d.ellipse((sx + sw * 0.7, sy + sh * 0.12, sx + sw * 0.82, sy + sh * 0.3), fill=index(C.SUN))
    d.polygon([(sx, sy + sh), (sx, sy + sh * 0.62), (sx + sw * 0.35, sy + sh * 0.45),
               (sx + sw * 0.7, sy + sh * 0.66), (sx + sw, sy + sh * 0.55), (sx + sw, sy + sh)], fill=index(C.HILL))
