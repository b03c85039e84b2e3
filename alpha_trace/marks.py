"""Action marks on screenshots for the narrator: click/move/drag circles and a zoomed crop."""

from __future__ import annotations

import io

from PIL import Image, ImageDraw

from alpha_trace.actions import try_parse_action

__all__ = ["mark_actions", "zoom_crop", "last_point"]

_COLOURS = {"click": (230, 30, 30), "double_click": (230, 30, 30), "right_click": (230, 30, 30),
            "moveTo": (30, 90, 230), "dragTo": (20, 170, 60)}
_LABELS = {"click": "Click", "double_click": "Click", "right_click": "Click", "moveTo": "MoveTo", "dragTo": "DragTo"}


def _png(img: Image.Image) -> bytes:
    buf = io.BytesIO()
    img.save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


def _open(png: bytes) -> Image.Image:
    """Palette screenshots stay palette images: drawing and encoding them is four times cheaper."""
    img = Image.open(io.BytesIO(png))
    return img if img.mode in ("P", "RGB") else img.convert("RGB")


def mark_actions(png: bytes, actions: tuple[str, ...]) -> bytes:
    """The screenshot with each pointer action of a chunk marked; unchanged bytes if none."""
    parsed = [a for a in (try_parse_action(s) for s in actions) if a is not None and a.point is not None]
    if not parsed:
        return png
    img = _open(png)
    draw = ImageDraw.Draw(img)
    prev: tuple[int, int] | None = None
    for action in parsed:
        x, y = action.point  # type: ignore[misc]
        colour = _COLOURS[action.name]
        if action.name == "dragTo" and prev is not None:
            draw.line([prev, (x, y)], fill=colour, width=3)
        draw.ellipse([x - 12, y - 12, x + 12, y + 12], outline=colour, width=3)
        draw.text((x + 14, y - 14), _LABELS[action.name], fill=colour)
        prev = (x, y)
    return _png(img)


def last_point(actions: tuple[str, ...]) -> tuple[int, int] | None:
    for text in reversed(actions):
        action = try_parse_action(text)
        if action is not None and action.point is not None:
            return action.point
    return None


def zoom_crop(png: bytes, point: tuple[int, int], radius: int = 120, scale: int = 2) -> bytes:
    """An enlarged crop of the screenshot around a point."""
    img = _open(png)
    x, y = point
    left = max(0, min(img.width - 2 * radius, x - radius))
    top = max(0, min(img.height - 2 * radius, y - radius))
    crop = img.crop((left, top, left + 2 * radius, top + 2 * radius))
    return _png(crop.resize((crop.width * scale, crop.height * scale), Image.NEAREST))
