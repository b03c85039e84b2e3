"""Derived images addressed by recipe: the narrator's marked before-image and zoom crop.

A derived image is fully determined by its source screenshot (by sha256), the operation and its
parameters, and ``MARKS_VERSION``. A request names it by that recipe instead of by its pixels::

    {"type": "image", "derived": {"op": "mark", "from": <sha256>, "marks": [["click", x, y]], "v": 1},
     "recipe": <sha256 of the canonical recipe>, "media_type": "image/png"}

so the call key needs no pixels and nothing is drawn unless someone looks: a live client sending the
request (``ImageTable`` draws on first access), or a trace reader asked for the image (``derive``
from the stored source). Traces store the recipe only, never the drawn bytes.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable, Iterator, Mapping
from typing import Any, NamedTuple

from alpha_trace.canonical import canonical_json
from alpha_trace.env import sha256_hex
from alpha_trace.errors import DerivedImageError
from alpha_trace.marks import MARKS_VERSION, ZOOM_RADIUS, ZOOM_SCALE, draw_marks, pointer_marks, zoom_crop

__all__ = ["DERIVED_OPS", "PNG", "DerivedImage", "ImageTable", "mark_recipe", "zoom_recipe", "recipe_digest",
           "source_part", "derived_part", "image_id", "is_derived", "derive", "resolve", "stored_images",
           "derived_parts"]

DERIVED_OPS = ("mark", "zoom")
PNG = "image/png"


class DerivedImage(NamedTuple):
    """A derived image for a prompt: its recipe and the bytes of the source it is drawn from."""

    recipe: dict[str, Any]
    source: bytes


def mark_recipe(source: str, actions: tuple[str, ...]) -> dict[str, Any] | None:
    """The recipe of the before-image with the chunk's pointer actions marked; None when nothing is
    drawn (the image is then the source itself)."""
    marks = pointer_marks(actions)
    if not marks:
        return None
    return {"op": "mark", "from": source, "marks": [list(m) for m in marks], "v": MARKS_VERSION}


def zoom_recipe(source: str, point: tuple[int, int], radius: int = ZOOM_RADIUS,
                scale: int = ZOOM_SCALE) -> dict[str, Any]:
    """The recipe of an enlarged crop of the source around a point."""
    return {"op": "zoom", "from": source, "at": [int(point[0]), int(point[1])], "radius": int(radius),
            "scale": int(scale), "v": MARKS_VERSION}


def recipe_digest(recipe: Mapping[str, Any]) -> str:
    """sha256 of the canonical JSON of a recipe (``alpha_trace.canonical``): the derived image's id."""
    return hashlib.sha256(canonical_json(recipe)).hexdigest()


def source_part(digest: str, media_type: str = PNG) -> dict[str, Any]:
    return {"type": "image", "sha256": digest, "media_type": media_type}


def derived_part(recipe: Mapping[str, Any], media_type: str = PNG) -> dict[str, Any]:
    return {"type": "image", "derived": dict(recipe), "recipe": recipe_digest(recipe), "media_type": media_type}


def is_derived(part: Mapping[str, Any]) -> bool:
    return part.get("type") == "image" and isinstance(part.get("derived"), Mapping)


def image_id(part: Mapping[str, Any]) -> str | None:
    """The id an image part goes by: the sha256 of a stored image, the recipe digest of a derived one."""
    if part.get("type") != "image":
        return None
    ident = part.get("recipe") if is_derived(part) else part.get("sha256")
    return ident if isinstance(ident, str) else None


def derived_parts(messages: Any) -> list[dict[str, Any]]:
    """Every derived image part of a request's messages, in order."""
    out = []
    for m in messages or ():
        content = m.get("content") if isinstance(m, Mapping) else None
        for part in content if isinstance(content, list) else ():
            if isinstance(part, Mapping) and is_derived(part):
                out.append(dict(part))
    return out


def derive(recipe: Mapping[str, Any], source: Callable[[str], bytes]) -> bytes:
    """Draw a derived image from its recipe; ``source`` gives the bytes of a stored image by sha256.

    Raises:
        DerivedImageError: an unknown operation, a malformed recipe, or one drawn by another
            version of the marks (re-drawing it now would not give what the model saw).
    """
    op, version = recipe.get("op"), recipe.get("v")
    if op not in DERIVED_OPS:
        raise DerivedImageError(f"unknown derived-image operation {op!r}", hint=f"known: {', '.join(DERIVED_OPS)}")
    if version != MARKS_VERSION:
        raise DerivedImageError(f"a {op} image drawn by marks version {version!r}; this alpha-trace draws version "
                                f"{MARKS_VERSION}", hint="open it with the alpha-trace release that recorded it")
    png = source(str(recipe.get("from")))  # an unknown source raises the source's own error
    try:
        if op == "mark":
            marks = [(str(n), int(x), int(y)) for n, x, y in recipe["marks"]]
        else:
            x, y = recipe["at"]
            point, radius, scale = (int(x), int(y)), int(recipe["radius"]), int(recipe["scale"])
    except (KeyError, TypeError, ValueError) as exc:
        raise DerivedImageError(f"malformed {op} recipe ({exc!r})") from None
    return draw_marks(png, marks) if op == "mark" else zoom_crop(png, point, radius, scale)


class ImageTable(Mapping[str, bytes]):
    """A request's images by id: stored ones by sha256 (bytes given), derived ones by recipe digest
    (drawn on first access, then kept). ``sources`` is what a trace stores."""

    def __init__(self) -> None:
        self.sources: dict[str, bytes] = {}
        self.recipes: dict[str, dict[str, Any]] = {}
        self._drawn: dict[str, bytes] = {}
        self._lock = threading.Lock()

    def add_source(self, data: bytes, digest: str | None = None) -> dict[str, Any]:
        """Register a stored image (``digest``, when known, saves hashing it again); returns its part."""
        digest = digest or sha256_hex(data)
        self.sources.setdefault(digest, data)
        return source_part(digest)

    def add_derived(self, image: DerivedImage, source_digest: str | None = None) -> dict[str, Any]:
        """Register a derived image and its source; returns its part."""
        self.add_source(image.source, source_digest or str(image.recipe["from"]))
        part = derived_part(image.recipe)
        self.recipes.setdefault(part["recipe"], part["derived"])
        return part

    def __getitem__(self, ident: str) -> bytes:
        if ident in self.sources:
            return self.sources[ident]
        recipe = self.recipes[ident]  # KeyError: not an image of this request
        with self._lock:
            if ident not in self._drawn:
                self._drawn[ident] = derive(recipe, self.sources.__getitem__)
            return self._drawn[ident]

    def __iter__(self) -> Iterator[str]:
        yield from self.sources
        yield from self.recipes

    def __len__(self) -> int:
        return len(self.sources) + len(self.recipes)

    def __contains__(self, ident: object) -> bool:
        return ident in self.sources or ident in self.recipes

    def __repr__(self) -> str:
        return f"ImageTable({len(self.sources)} stored, {len(self.recipes)} derived)"


def stored_images(images: Mapping[str, bytes]) -> Mapping[str, bytes]:
    """The images a trace stores: an ImageTable's sources (never drawing its derived ones), or the mapping."""
    return images.sources if isinstance(images, ImageTable) else images


def resolve(part: Mapping[str, Any], images: Mapping[str, bytes]) -> bytes | None:
    """The bytes of an image part from a request's images; a derived part whose recipe the mapping
    lacks is drawn from its source when the source is there. None when neither is."""
    ident = image_id(part)
    if ident is None:
        return None
    if ident in images:
        return images[ident]
    if is_derived(part):
        recipe = part["derived"]
        if recipe.get("from") in images:
            return derive(recipe, images.__getitem__)
    return None
