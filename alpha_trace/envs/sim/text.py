"""Text on palette images: width measurement, ellipsis fitting and cached, pre-quantised tiles."""

from __future__ import annotations

# FreeType rasterising is the slow part of drawing a frame, so each distinct run of text is drawn
# once, quantised to the fixed palette, and pasted from then on. The background of a tile is read
# from the pixel under it, so callers never pass it.

from functools import lru_cache

from PIL import Image, ImageDraw

from alpha_trace.envs.sim.theme import PALETTE, PALETTE_IMAGE, C, ascii_safe, font

__all__ = ["LOOK_SIZES", "text_width", "draw_text"]

Colour = tuple[int, int, int]
LOOK_SIZES = {"heading": 20, "subheading": 15}  # font sizes of the label looks that are not 13 px


@lru_cache(maxsize=8192)
def text_width(text: str, size: int = 13) -> int:
    """Rendered width of one line in pixels."""
    return int(font(size).getlength(ascii_safe(text)))


@lru_cache(maxsize=16384)
def _tile(text: str, size: int, fg: Colour, bg: Colour, bold: bool) -> Image.Image:
    face = font(size)
    ascent, descent = face.getmetrics()
    width = max(1, int(face.getlength(text)) + 2 + int(bold))
    rgb = Image.new("RGB", (width, ascent + descent), bg)
    draw = ImageDraw.Draw(rgb)
    draw.text((0, 0), text, font=face, fill=fg)
    if bold:
        draw.text((1, 0), text, font=face, fill=fg)
    return rgb.quantize(palette=PALETTE_IMAGE, dither=Image.Dither.NONE)


@lru_cache(maxsize=16384)
def _fit(text: str, size: int, width: int) -> str:
    text = ascii_safe(text)
    if width <= 0 or text_width(text, size) <= width:
        return text
    while text and text_width(text + "\u2026", size) > width:
        text = text[:-1]
    return text + "\u2026"


def draw_text(img: Image.Image, text: str, x: int, y: int, h: int, *, fg: Colour = C.TEXT, size: int = 13,
              bold: bool = False, w: int = 0, align: str = "left") -> None:
    """Draw one line of text vertically centred in the box (x, y, w, h), clipped with an ellipsis."""
    if not text:
        return
    shown = _fit(text, size, w)
    face_h = sum(font(size).getmetrics())
    ty = y + (h - face_h) // 2
    tx = x
    if align == "center" and w:
        tx = x + max(0, (w - text_width(shown, size)) // 2)
    elif align == "right" and w:
        tx = x + max(0, w - text_width(shown, size))
    px = min(max(tx, 0), img.width - 1), min(max(ty, 0), img.height - 1)
    bg = PALETTE[img.getpixel(px)]  # type: ignore[index]
    img.paste(_tile(shown, size, fg, bg, bold), (tx, ty))
