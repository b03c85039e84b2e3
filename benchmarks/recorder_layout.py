"""Where screenshots go in a trace: MCAP attachments vs an image topic in isolated chunks (vs naive JSONL).

Writes the same run (text events plus ~200 MB of PNG-like, incompressible image bytes) in each
layout and measures write speed, file size, the time to read every text event, and the time to
fetch one image by its hash from a freshly opened file. Figures are also printed as ratios
against the naive JSONL baseline (events and base64 images in one file) measured in the same run.

    .venv/bin/python benchmarks/recorder_layout.py [--mb 200] [--image-kb 500] [--events 3000]

The files are read back right after they are written, so reads come from the page cache: they
measure the bytes each layout makes the reader touch and decode, not the disk.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import io
import json
import random
import statistics
import struct
import tempfile
import time
import zlib
from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from alpha_trace.events import LLMCalled, to_dict
from recorder import McapRecorder, Redactor, TraceReader

_WORDS = ("click the button then type the name into the field and press enter to submit the form "
          "the judge says the page shows a login dialog with a username box").split()


def _real_pngs(rng: random.Random, count: int = 24) -> list[bytes]:
    """Screenshot-like PNGs drawn by Pillow: flat UI panels, text, and a photo-like noisy wallpaper."""
    from PIL import Image, ImageDraw

    out = []
    for _ in range(count):
        img = Image.effect_noise((1280, 800), rng.uniform(20, 80)).convert("RGB")
        draw = ImageDraw.Draw(img)
        for _ in range(30):
            x, y = rng.randrange(1200), rng.randrange(760)
            draw.rectangle((x, y, x + rng.randrange(40, 500), y + rng.randrange(20, 200)),
                           fill=tuple(rng.randrange(256) for _ in range(3)))
            draw.text((x + 4, y + 4), " ".join(rng.choice(_WORDS) for _ in range(6)), fill=(0, 0, 0))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        out.append(buf.getvalue())
    return out


def _png_variant(png: bytes, n: int) -> bytes:
    """The same PNG with a tEXt chunk naming ``n``: still a valid PNG, with its own hash."""
    body = b"tEXt" + b"copy\x00" + str(n).encode()
    chunk = struct.pack(">I", len(body) - 4) + body + struct.pack(">I", zlib.crc32(body))
    return png[:-12] + chunk + png[-12:]


def make_images(mb: int, image_kb: int, real: bool, seed: int = 1) -> list[tuple[str, bytes]]:
    rng = random.Random(seed)
    images, total = [], 0
    bases = _real_pngs(rng) if real else []
    while total < mb * 1_000_000:
        if real:
            data = _png_variant(bases[len(images) % len(bases)], len(images))
        else:
            data = b"\x89PNG\r\n\x1a\n" + rng.randbytes(image_kb * 1024 - 8)  # PNG-like: incompressible
        images.append((hashlib.sha256(data).hexdigest(), data))
        total += len(data)
    return images


def make_events(images: list[tuple[str, bytes]], n_events: int, seed: int = 2) -> list[LLMCalled]:
    rng = random.Random(seed)
    events = []
    for i in range(n_events):
        digest = images[i * len(images) // n_events][0]
        text = " ".join(rng.choice(_WORDS) for _ in range(400))
        events.append(LLMCalled(seq=i, iteration=i // 20, key=f"{i:064x}", purpose="plan", source="live",
                                model="m", node="1", sample=0, chunk_step=0, attempt=0,
                                messages=({"role": "user", "content": [{"type": "text", "text": text},
                                                                       {"type": "image", "sha256": digest}]},),
                                params={"temperature": 1.0}, response=text[:200], usage={"prompt_tokens": 900},
                                latency_s=0.1, finish_reason="stop", error=None))
    return events


def _schedule(images, events):
    """Images and events interleaved as the search emits them (image before first reference)."""
    per = len(images) / len(events)
    out, k = [], 0
    for i, e in enumerate(events):
        while k < len(images) and k <= i * per:
            out.append(("image", images[k]))
            k += 1
        out.append(("event", e))
        if (i + 1) % 20 == 0:
            out.append(("flush", None))
    out.extend(("image", im) for im in images[k:])
    return out


# ---- writers -------------------------------------------------------------------------------
def write_recorder(path, schedule):
    with McapRecorder(path, redact=Redactor(patterns=False)) as rec:
        for what, item in schedule:
            if what == "image":
                rec.put_image(*item)
            elif what == "event":
                rec.emit(item)
            else:
                rec.flush()


def write_raw(path, schedule, *, topic_images: bool, compression=CompressionType.ZSTD):
    """The raw mcap Writer: attachments, or an image topic with a chunk of its own per image."""
    index = {}
    with open(path, "wb") as f:
        w = Writer(f, compression=compression)
        w.start(profile="bench", library="bench")
        sid = w.register_schema("LLMCalled", "jsonschema", b"{}")
        text = w.register_channel("/alpha_trace/LLMCalled", "json", sid)
        img = w.register_channel("/images", "", 0) if topic_images else 0
        t = 0
        for what, item in schedule:
            t += 1
            if what == "image":
                digest, data = item
                if topic_images:
                    w.flush()  # end the text chunk: the image gets a chunk of its own
                    w.add_message(img, log_time=t, data=data, publish_time=t)
                    w.flush()
                    index[digest] = t
                else:
                    w.add_attachment(t, t, digest, "image/png", data)
            elif what == "event":
                w.add_message(text, log_time=t, data=json.dumps(to_dict(item)).encode(), publish_time=t)
            else:
                w.flush()
        if topic_images:
            w.add_metadata("images", {k: str(v) for k, v in index.items()})
        w.finish()


def write_jsonl(path, schedule):
    with open(path, "w") as f:
        for what, item in schedule:
            if what == "image":
                f.write(json.dumps({"kind": "image", "sha256": item[0],
                                    "data": base64.b64encode(item[1]).decode()}) + "\n")
            elif what == "event":
                f.write(json.dumps(to_dict(item)) + "\n")
            else:
                f.flush()


# ---- readers -------------------------------------------------------------------------------
def read_text_mcap(path):
    with open(path, "rb") as f:
        return [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/alpha_trace/LLMCalled"])]


def read_text_recorder(path):
    return TraceReader(path).events()


def read_text_jsonl(path):
    out = []
    with open(path) as f:
        for line in f:
            d = json.loads(line)
            if d["kind"] != "image":
                out.append(d)
    return out


def fetch_recorder(path, digest):
    return TraceReader(path).screenshot(digest)


def fetch_attachment(path, digest):
    with open(path, "rb") as f:
        reader = make_reader(f)
        index = next(a for a in reader.get_summary().attachment_indexes if a.name == digest)
        f.seek(index.offset + 9)
        from mcap.data_stream import ReadDataStream
        from mcap.records import Attachment
        return Attachment.read(ReadDataStream(f)).data


def fetch_topic(path, digest):
    with open(path, "rb") as f:
        reader = make_reader(f)
        (meta,) = [m for m in reader.iter_metadata() if m.name == "images"]
        t = int(meta.metadata[digest])
        (msg,) = [m for _, _, m in reader.iter_messages(topics=["/images"], starting_at=t, ending_at=t)]
        return msg.data


def fetch_jsonl(path, digest):
    with open(path) as f:
        for line in f:
            if line.startswith('{"kind": "image", "sha256": "' + digest):
                return base64.b64decode(json.loads(line)["data"])
    raise KeyError(digest)


def measure(name, write, read_text, fetch, schedule, images, n_events, tmp):
    path = Path(tmp) / f"{name.split()[0]}.bin"
    payload = sum(len(d) for _, d in images)
    t0 = time.perf_counter()
    write(path)
    write_s = time.perf_counter() - t0
    size = path.stat().st_size
    reads = []
    for _ in range(3):
        t0 = time.perf_counter()
        got = read_text(path)
        reads.append(time.perf_counter() - t0)
    assert len(got) == n_events, (name, len(got))
    rng = random.Random(3)
    fetches = []
    for digest, data in rng.sample(images, 5):
        t0 = time.perf_counter()
        assert fetch(path, digest) == data
        fetches.append(time.perf_counter() - t0)
    path.unlink()
    return {"layout": name, "write_s": write_s, "write_MBps": payload / write_s / 1e6, "size_MB": size / 1e6,
            "read_text_s": min(reads), "fetch_ms": statistics.median(fetches) * 1e3}


LAYOUTS = (
    ("(a) attachments: McapRecorder", lambda p, s: write_recorder(p, s), read_text_recorder, fetch_recorder),
    ("(a') attachments: raw mcap Writer", lambda p, s: write_raw(p, s, topic_images=False), read_text_mcap,
     fetch_attachment),
    ("(b) image topic, isolated zstd chunks", lambda p, s: write_raw(p, s, topic_images=True), read_text_mcap,
     fetch_topic),
    ("(b') image topic, isolated chunks, no compression",
     lambda p, s: write_raw(p, s, topic_images=True, compression=CompressionType.NONE), read_text_mcap, fetch_topic),
    ("baseline: JSONL, base64 images", lambda p, s: write_jsonl(p, s), read_text_jsonl, fetch_jsonl),
)


def run_one(images, events, tmp) -> list[dict]:
    schedule = _schedule(images, events)
    only_images = [("image", im) for im in images]
    rows = []
    for name, write, read_text, fetch in LAYOUTS:
        row = measure(name, lambda p: write(p, schedule), read_text, fetch, schedule, images, len(events), tmp)
        t0 = time.perf_counter()
        path = Path(tmp) / "images-only.bin"
        write(path, only_images)
        row["images_MBps"] = sum(len(d) for _, d in images) / (time.perf_counter() - t0) / 1e6
        path.unlink()
        rows.append(row)
    return rows


def report(rows) -> None:
    base = rows[-1]
    print(f"{'layout':50s} {'write MB/s':>10s} {'images MB/s':>11s} {'size MB':>8s} {'read text s':>11s} "
          f"{'fetch 1 ms':>10s}   vs JSONL: write, size, read text, fetch")
    for r in rows:
        print(f"{r['layout']:50s} {r['write_MBps']:10.0f} {r['images_MBps']:11.0f} {r['size_MB']:8.1f} "
              f"{r['read_text_s']:11.3f} {r['fetch_ms']:10.2f}   x{r['write_MBps'] / base['write_MBps']:.2f} "
              f"x{r['size_MB'] / base['size_MB']:.2f} x{r['read_text_s'] / base['read_text_s']:.3f} "
              f"x{r['fetch_ms'] / base['fetch_ms']:.4f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mb", type=int, default=200, help="MB of image bytes")
    ap.add_argument("--image-kb", type=int, default=500, help="KiB per PNG-like image")
    ap.add_argument("--events", type=int, default=3000)
    ap.add_argument("--data", choices=("both", "random", "png"), default="both")
    args = ap.parse_args()
    kinds = ("random", "png") if args.data == "both" else (args.data,)
    with tempfile.TemporaryDirectory() as tmp:
        for kind in kinds:
            images = make_images(args.mb, args.image_kb, real=kind == "png")
            events = make_events(images, args.events)
            text_mb = sum(len(json.dumps(to_dict(e))) for e in events) / 1e6
            what = ("PNG-like incompressible bytes" if kind == "random"
                    else "screenshot-like PNGs drawn by Pillow (unique tEXt per copy)")
            print(f"\n{len(images)} images ({what}), {sum(len(d) for _, d in images) / 1e6:.0f} MB; "
                  f"{len(events)} text events, {text_mb:.1f} MB of JSON; flush every 20 events")
            report(run_one(images, events, tmp))
    print("\nwrite MB/s: image MB per second of the whole run (events included); images MB/s: images alone."
          "\nread text: every text event, from a fresh open; fetch 1: one image by hash from a fresh open.")


if __name__ == "__main__":
    main()
