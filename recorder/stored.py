"""StoredImage: a screenshot stored in a trace, by name and place, whose bytes are read only when asked for."""

from __future__ import annotations

import threading
from collections.abc import Callable

__all__ = ["StoredImage"]


class StoredImage:
    """A handle on the attachment named ``digest`` (its sha256) in the trace at ``path``.

    ``len()`` is the stored size and costs nothing; ``bytes()`` reads the bytes once, through the
    reader that made the handle (checked against the name), then keeps them. A recorder given a
    handle copies the attachment record from ``path`` as stored, never reading it into Python
    (``McapRecorder.put_image``). A replay serves handles only where nothing but its own recorder
    and memory reads the screenshots (``replay.replay_trace``); everything else gets bytes.

    Attributes:
        digest: the attachment's name, which its writer checked is the sha256 of its bytes.
        path: the trace file.
        offset, length: where the whole attachment record lies in the file (its index entry).
        size: the bytes of the image.
        media_type: as stored.
    """

    __slots__ = ("digest", "path", "offset", "length", "size", "media_type", "_read", "_data", "_lock")

    def __init__(self, digest: str, path: str, *, offset: int, length: int, size: int, media_type: str,
                 read: Callable[[str], bytes]) -> None:
        self.digest, self.path = digest, path
        self.offset, self.length, self.size, self.media_type = offset, length, size, media_type
        self._read = read
        self._data: bytes | None = None
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return self.size

    def __bytes__(self) -> bytes:
        with self._lock:
            if self._data is None:
                self._data = self._read(self.digest)
            return self._data

    @property
    def loaded(self) -> bool:
        """Whether the bytes were read."""
        return self._data is not None

    def __repr__(self) -> str:
        return f"StoredImage({self.digest[:12]}, {self.size} bytes in {self.path!r}{', read' if self.loaded else ''})"
