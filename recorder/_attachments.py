"""Attachment records appended to the mcap Writer's file whole: an image written without the library's copies,
or copied from another trace as stored.

The library builds an attachment record in memory (the image copied four times) and has no call for a
record copied whole, so these append the record to its stream between records and add the index entry
and the count it would have added (mcap 1.6's private fields). Each call first checks that the writer
is in the state this relies on and returns False otherwise, writing nothing; the caller then uses the
library's ``add_attachment``. Records written here are read back by the library in the tests.
"""

from __future__ import annotations

import struct
import zlib
from typing import IO, Any

from mcap.opcode import Opcode
from mcap.records import AttachmentIndex
from mcap.writer import Writer

__all__ = ["AttachmentAppender", "record_head"]

_PIECE = 1 << 23  # a copy never holds more than 8 MiB


def record_head(name: str, media_type: str, size: int, log_time: int, create_time: int) -> bytes:
    """The bytes an attachment record starts with, up to its data: opcode, length, both times, name,
    media type and data length. The data and a CRC of all but opcode and length follow."""
    n, m = name.encode("utf-8"), media_type.encode("utf-8")
    body = 8 + 8 + 4 + len(n) + 4 + len(m) + 8 + size + 4
    return (struct.pack("<BQQQI", Opcode.ATTACHMENT, body, log_time, create_time, len(n)) + n
            + struct.pack("<I", len(m)) + m + struct.pack("<Q", size))


class AttachmentAppender:
    """Appends whole attachment records to ``writer``'s output ``file`` and indexes them in ``writer``."""

    def __init__(self, writer: Writer, file: IO[bytes]) -> None:
        self._writer, self._file = writer, file

    def _state(self) -> tuple[list[AttachmentIndex], Any] | None:
        """The writer's attachment index list and statistics, when nothing of its own is waiting to be
        written and it keeps no running CRC of the data section (which these writes would skip)."""
        w = self._writer
        indexes = getattr(w, "_Writer__attachment_indexes", None)
        stats = getattr(w, "_Writer__statistics", None)
        builder = getattr(w, "_Writer__record_builder", None)
        if (not isinstance(indexes, list) or stats is None or builder is None or builder.count
                or getattr(w, "_Writer__stream", None) is not self._file or getattr(w, "_Writer__enable_data_crcs", True)):
            return None
        return indexes, stats

    def write(self, name: str, data: bytes, media_type: str, *, log_time: int) -> bool:
        """The record of an image, its CRC computed, the bytes written once."""
        state = self._state()
        if state is None:
            return False
        head = record_head(name, media_type, len(data), log_time, log_time)
        crc = zlib.crc32(data, zlib.crc32(memoryview(head)[9:]))
        at = self._file.tell()
        self._file.write(head)
        self._file.write(data)
        self._file.write(struct.pack("<I", crc))
        self._index(state, at, head, name, media_type, len(data), log_time, log_time)
        return True

    def copy(self, path: str, *, offset: int, length: int, name: str, media_type: str, size: int) -> bool:
        """The attachment record at ``offset`` of the trace ``path``, copied as stored (bytes and CRC
        untouched: nothing is decompressed, hashed or checked again), when it is the record of these
        fields and of ``length`` bytes; False otherwise."""
        state = self._state()
        if state is None:
            return False
        with open(path, "rb", buffering=0) as src:
            src.seek(offset)
            start = src.read(25)
            if len(start) != 25:
                return False
            log_time, create_time = struct.unpack_from("<QQ", start, 9)
            head = record_head(name, media_type, size, log_time, create_time)
            src.seek(offset)
            if len(head) + size + 4 != length or src.read(len(head)) != head:
                return False
            src.seek(offset)
            at = self._file.tell()
            done = 0
            while done < length:
                piece = src.read(min(length - done, _PIECE))
                if not piece:
                    raise OSError(f"{path} ended inside the attachment record at byte {offset}")
                self._file.write(piece)
                done += len(piece)
        self._index(state, at, head, name, media_type, size, log_time, create_time)
        return True

    @staticmethod
    def _index(state: tuple[list[AttachmentIndex], Any], at: int, head: bytes, name: str, media_type: str, size: int,
               log_time: int, create_time: int) -> None:
        indexes, stats = state
        indexes.append(AttachmentIndex(offset=at, length=len(head) + size + 4, log_time=log_time,
                                       create_time=create_time, data_size=size, name=name, media_type=media_type))
        stats.attachment_count += 1
