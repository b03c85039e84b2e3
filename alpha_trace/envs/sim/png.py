"""A fast, deterministic PNG writer for palette images that recompresses only changed rows."""

from __future__ import annotations

# The image data is cut into bands of rows. Each band is deflated on its own (ending on a full
# flush, so its bytes depend on nothing before it) and the pieces are joined into one zlib stream.
# A band's compressed bytes therefore depend only on its pixels: an encoder keeps the previous
# image's bands and reuses those whose pixels are unchanged, and the same pixels always give the
# same file whatever came before.

import struct
import zlib

import numpy as np
from PIL import Image

__all__ = ["BandEncoder", "BAND_ROWS"]

BAND_ROWS = 16
_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_ZLIB_HEADER = b"\x78\x01"  # deflate, 32 KiB window, fastest level
_FINAL_BLOCK = zlib.compressobj(1, zlib.DEFLATED, -15).flush(zlib.Z_FINISH)
_ADLER_BASE = 65521


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def _adler_combine(first: int, second: int, second_len: int) -> int:
    """adler32(a + b) from adler32(a), adler32(b) and len(b), as zlib's adler32_combine."""
    rem = second_len % _ADLER_BASE
    sum1 = first & 0xFFFF
    sum2 = (rem * sum1) % _ADLER_BASE
    sum1 = (sum1 + (second & 0xFFFF) + _ADLER_BASE - 1) % _ADLER_BASE
    sum2 = (sum2 + ((first >> 16) & 0xFFFF) + ((second >> 16) & 0xFFFF) + _ADLER_BASE - rem) % _ADLER_BASE
    return sum1 | (sum2 << 16)


class BandEncoder:
    """Encodes palette images of one size, reusing the compressed bands of the previous image."""

    def __init__(self, palette: bytes, *, level: int = 1) -> None:
        self._palette = palette
        self._level = level
        self._rows: np.ndarray | None = None
        self._bands: list[tuple[bytes, int, int]] = []  # compressed, adler32, raw length

    def _band(self, raw: bytes) -> tuple[bytes, int, int]:
        squeezer = zlib.compressobj(self._level, zlib.DEFLATED, -15)
        return squeezer.compress(raw) + squeezer.flush(zlib.Z_FULL_FLUSH), zlib.adler32(raw), len(raw)

    def encode(self, image: Image.Image) -> bytes:
        if image.mode != "P":
            raise ValueError(f"expected a palette image, got mode {image.mode}")
        width, height = image.size
        rows = np.zeros((height, width + 1), dtype=np.uint8)  # a leading 0 per row: filter type None
        rows[:, 1:] = np.frombuffer(image.tobytes(), dtype=np.uint8).reshape(height, width)
        previous = self._rows if self._rows is not None and self._rows.shape == rows.shape else None
        bands = []
        for i, top in enumerate(range(0, height, BAND_ROWS)):
            block = rows[top:top + BAND_ROWS]
            if previous is not None and np.array_equal(block, previous[top:top + BAND_ROWS]):
                bands.append(self._bands[i])
            else:
                bands.append(self._band(block.tobytes()))
        self._rows, self._bands = rows, bands
        adler = 1
        for _, band_adler, size in bands:
            adler = _adler_combine(adler, band_adler, size)
        stream = b"".join([_ZLIB_HEADER, *(b for b, _, _ in bands), _FINAL_BLOCK, struct.pack(">I", adler)])
        header = struct.pack(">IIBBBBB", width, height, 8, 3, 0, 0, 0)
        return b"".join((_SIGNATURE, _chunk(b"IHDR", header), _chunk(b"PLTE", self._palette),
                         _chunk(b"IDAT", stream), _chunk(b"IEND", b"")))
