"""recover: rewrite a truncated or damaged trace as a whole, indexed file of everything that survived."""

from __future__ import annotations

import os
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from alpha_trace.events import IterationFinished
from alpha_trace.outputs import writable_file
from recorder._indexed import read_layout
from recorder._output import TraceOutput
from recorder._tables import TableCollector, write_tables
from recorder.errors import TraceWarning
from recorder.reader import TraceReader

__all__ = ["RecoveryReport", "recover"]


@dataclass(frozen=True, slots=True, kw_only=True)
class RecoveryReport:
    """What ``recover`` kept and what was lost."""

    source: str
    target: str
    events: int
    last_iteration: int | None  # the last iteration whose IterationFinished survived
    images: int
    complete: bool  # the source's data section was whole (only its index was missing or damaged)
    lost_bytes: int  # bytes of the source after the last record that could be kept
    detail: str

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def recover(broken: str | os.PathLike[str], fixed: str | os.PathLike[str]) -> RecoveryReport:
    """Rewrite ``broken`` as a whole, indexed trace at ``fixed``.

    The source is scanned record by record, whatever its summary says; every complete, checked
    record up to the first damaged one is kept (events, images and metadata, with their log
    times), so the result is a prefix of what was written. The target appears only when it is
    complete (written to a ``.partial`` file, then renamed).

    Raises:
        OutputPathError: ``fixed`` cannot be written, or is ``broken`` itself.
        TraceError: the source is not a trace, or not even its header is readable.
    """
    src = Path(broken)
    dst = writable_file(fixed, suffix=".mcap", inputs=(src,))  # before a .partial is written beside it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)
        reader = TraceReader(src, scan=True)
        indexed = read_layout(src).damage is None  # the scan ignores the summary: was it whole too?
    layout = reader._layout  # noqa: SLF001 - same package: the copy needs log times and schemas
    tmp = dst.with_name(dst.name + ".partial")
    out = TraceOutput(tmp, profile=layout.profile)
    try:
        for name, data in layout.metadata.items():
            out.metadata(name, dict(data))
        for digest, ref in layout.images.items():
            out.attachment(digest, reader.screenshot(digest), ref.media_type, log_time=ref.log_time)
        for rec in reader.iter_raw():
            cid = out.channel(rec.topic, schema=rec.schema_name, schema_data=rec.schema_data,
                              schema_encoding=rec.schema_encoding, message_encoding=rec.message_encoding)
            out.message(cid, rec.data, log_time=rec.log_time, sequence=rec.sequence)
        write_tables(out, TableCollector().extend(reader.events()))  # the source's (if any) were never read
        out.close()
        os.replace(tmp, dst)
    except BaseException:
        out.abandon()
        tmp.unlink(missing_ok=True)
        raise
    events = reader.events()
    damage = layout.damage
    return RecoveryReport(
        source=str(src), target=str(dst), events=len(events),
        last_iteration=max((e.iteration for e in events if isinstance(e, IterationFinished)), default=None),
        images=len(layout.images), complete=damage is None or damage.data_complete,
        lost_bytes=0 if damage is None or damage.data_complete else damage.lost_bytes,
        detail=("the source was already whole, its index too" if damage is None and indexed else
                "the data section was whole; only the index was missing or damaged"
                if damage is None or damage.data_complete else
                damage.detail))
