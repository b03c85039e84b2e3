"""Colours, the fixed 256-colour palette and the fonts of the simulated desktop."""

from __future__ import annotations

from functools import lru_cache

from PIL import Image, ImageFont

__all__ = ["C", "PALETTE", "PALETTE_BYTES", "PALETTE_IMAGE", "WALL_BANDS", "index", "font", "ascii_safe",
           "wallpaper_colour"]


class C:
    """Named RGB colours; every one of them is an exact palette entry."""

    WALL_TOP = (31, 52, 84)
    WALL_BOTTOM = (78, 104, 148)
    TASKBAR = (26, 28, 34)
    TASKBAR_HI = (58, 62, 74)
    TASKBAR_TEXT = (232, 234, 240)
    WINDOW = (246, 246, 248)
    BORDER = (186, 189, 196)
    BORDER_DARK = (120, 124, 132)
    TITLE = (226, 228, 233)
    TEXT = (32, 34, 40)
    MUTED = (108, 112, 120)
    DISABLED = (165, 168, 174)
    WHITE = (255, 255, 255)
    ACCENT = (26, 115, 232)
    ACCENT_DARK = (18, 84, 178)
    SELECT = (208, 225, 251)
    MENU_HI = (224, 232, 247)
    BUTTON = (238, 239, 242)
    SIDEBAR = (236, 238, 242)
    SHADOW = (70, 72, 80)
    DANGER = (197, 48, 40)
    GREEN = (46, 160, 80)
    PAGE_BG = (210, 213, 219)
    GRID = (214, 217, 222)
    HEADER = (234, 235, 239)
    SKY = (118, 168, 220)
    HILL = (68, 134, 72)
    SUN = (250, 206, 76)
    VIDEO = (16, 16, 20)
    CLOSE = (222, 72, 60)
    BLACK = (0, 0, 0)


WALL_BANDS = 12


def wallpaper_colour(band: int) -> tuple[int, int, int]:
    """The colour of one horizontal band of the wallpaper gradient (an exact palette entry)."""
    t = band / (WALL_BANDS - 1)
    (r0, g0, b0), (r1, g1, b1) = C.WALL_TOP, C.WALL_BOTTOM
    return round(r0 + (r1 - r0) * t), round(g0 + (g1 - g0) * t), round(b0 + (b1 - b0) * t)


def _palette() -> list[tuple[int, int, int]]:
    named = [v for k, v in vars(C).items() if k.isupper()] + [wallpaper_colour(i) for i in range(WALL_BANDS)]
    seen: list[tuple[int, int, int]] = []
    for colour in named:
        if colour not in seen:
            seen.append(colour)
    for g in range(0, 256, 6):
        if (g, g, g) not in seen:
            seen.append((g, g, g))
    steps = (0, 64, 128, 192, 255)
    for r in steps:
        for g in steps:
            for b in steps:
                if (r, g, b) not in seen and len(seen) < 256:
                    seen.append((r, g, b))
    return seen[:256]


PALETTE: list[tuple[int, int, int]] = _palette()
_INDEX = {colour: i for i, colour in enumerate(PALETTE)}


def _palette_image() -> Image.Image:
    flat: list[int] = []
    for colour in PALETTE:
        flat.extend(colour)
    flat.extend([0, 0, 0] * (256 - len(PALETTE)))
    image = Image.new("P", (1, 1))
    image.putpalette(flat)
    return image


PALETTE_IMAGE = _palette_image()
PALETTE_BYTES = bytes(PALETTE_IMAGE.getpalette() or [])[:768].ljust(768, b"\0")


@lru_cache(maxsize=1024)
def index(colour: tuple[int, int, int]) -> int:
    """Palette index of a named colour (exact; unknown colours map to the nearest entry)."""
    found = _INDEX.get(colour)
    if found is not None:
        return found
    return min(range(len(PALETTE)), key=lambda i: sum((a - b) ** 2 for a, b in zip(PALETTE[i], colour)))


@lru_cache(maxsize=None)
def font(size: int = 13) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's bundled default font at a pixel size (no font files needed)."""
    return ImageFont.load_default(size=size)


_GLYPHS = {"\u22ee": ":", "\u25b8": ">", "\u2192": "->", "\u2190": "<-", "\u2014": "-",
           "\u2013": "-", "\u2011": "-", "\u2713": "v", "\u00d7": "x", "\u201c": '"', "\u201d": '"',
           "\u2018": "'", "\u2019": "'"}


def ascii_safe(text: str) -> str:
    """Replace the few symbols the bundled font lacks with ASCII look-alikes for drawing."""
    return "".join(_GLYPHS.get(ch, ch) for ch in text)
