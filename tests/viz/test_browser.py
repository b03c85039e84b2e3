"""The web viewer, served offline on 127.0.0.1, in headless Chromium (Playwright): open a failed sample run,
do the documented interaction to reach a node that is not on the final path, and see that node's own
screenshot in the node panel.

The documented interaction (README): the tree labels each node "#k ..."; double-click the time field at
the right end of the time panel, type k, press Enter. Every panel follows the ``node`` timeline, so the
node screenshot view then shows node k. The test compares that view's pixels with the node's stored
screenshot, scaled to where the viewer drew it, and with the screenshot of the node the viewer opened on.

The viewer takes 10-60 s to draw under software rendering on a loaded 2-core machine: the test polls for
each condition under a generous timeout instead of waiting fixed times. It saves its captures under
docs/viewer/ (the README shows them) and the time until the tree was drawn, by its own clock.
"""

from __future__ import annotations

import json
import shutil
import time
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest

from recorder import TraceReader
from tests.viz.panels import indexes

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[2]
# A failed run (budget spent) with an off-path node whose screenshot differs clearly from the final node's,
# so the pixel comparison can tell which of the two the view shows (chrome-bing's off-path screens, since the
# code agent's re-recording, differ from its final one by a mean of 4.8 levels: too close to tell apart).
SAMPLE = ROOT / "sample_runs" / "thunderbird-move-comparative-mean.mcap"
DOCS = ROOT / "docs" / "viewer"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
VIEWPORT = {"width": 1280, "height": 800}
# where the default blueprint puts things in a 1280x800 page (the panels collapsed)
SCREEN_VIEW = (768, 63, 1280, 476)  # the node screenshot view's content: left, top, right, bottom
TREE_VIEW = (2, 64, 764, 472)
TIME_FIELD = (1230, 786)  # the time panel's time field, at the right end of the collapsed time panel
WAIT_S = 240.0
RETRY_S = 40.0  # how long one attempt at the interaction waits for the view to move
POLL_MS = 2000


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.int16)


def _crop(px: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    left, top, right, bottom = box
    return px[top:bottom, left:right]


def _distance(px: np.ndarray, png: bytes) -> float:
    """Mean absolute difference between the node screenshot view and ``png`` fitted into it as the viewer
    fits an image (scaled to the view, aspect kept, centred), over the inner nine tenths of the image."""
    from PIL import Image

    left, top, right, bottom = SCREEN_VIEW
    image = Image.open(BytesIO(png)).convert("RGB")
    scale = min((right - left) / image.width, (bottom - top) / image.height)
    w, h = round(image.width * scale), round(image.height * scale)
    x0, y0 = left + (right - left - w) // 2, top + (bottom - top - h) // 2
    want = np.asarray(image.resize((w, h)), dtype=np.int16)
    mx, my = w // 20, h // 20
    shown = px[y0 + my:y0 + h - my, x0 + mx:x0 + w - mx]
    return float(np.abs(shown - want[my:h - my, mx:w - mx]).mean())


def _tree_drawn(px: np.ndarray) -> bool:
    """The tree view shows coloured nodes (value colours are saturated; the empty view is white and grey)."""
    tree = _crop(px, TREE_VIEW)
    return float(((tree.max(axis=2) - tree.min(axis=2)) > 60).mean()) > 0.002


def _poll(page, until, timeout: float) -> tuple[bytes, float]:
    t0 = time.monotonic()
    shot = page.screenshot()
    while not until(_pixels(shot)) and time.monotonic() - t0 < timeout:
        page.wait_for_timeout(POLL_MS)
        shot = page.screenshot()
    return shot, time.monotonic() - t0


def _target(reader: TraceReader) -> tuple[str, str]:
    """A node off the final path whose screenshot differs most from the final node's, and the final node."""
    from PIL import Image

    nodes = reader.nodes()
    shots = dict(zip(nodes.id, nodes.screenshot))
    final = reader.run_finished.final_path[-1]

    def px(node: str) -> np.ndarray:
        return np.asarray(Image.open(BytesIO(reader.screenshot(shots[node]))).convert("L").resize((160, 100)), dtype=float)

    off = [n for n in nodes.id if n not in set(reader.run_finished.final_path)]
    return max(off, key=lambda n: (float(np.abs(px(n) - px(final)).mean()), n)), final


@pytest.mark.timeout(2 * WAIT_S + 180)
def test_typing_a_node_index_shows_that_nodes_screenshot(tmp_path: Path) -> None:
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")
    from viz import export_rrd, serve_rrd

    reader = TraceReader(SAMPLE)
    assert reader.run_finished.outcome == "failure"
    target, final = _target(reader)
    k = indexes(reader)[target]
    png = {n: reader.screenshot(dict(zip(reader.nodes().id, reader.nodes().screenshot))[n]) for n in (target, final)}
    apart = float(np.abs(_pixels(png[target]) - _pixels(png[final])).mean())
    assert apart > 30, (f"{SAMPLE.name}: node {target}'s screenshot differs from the final node's by {apart:.1f} "
                        "levels, too little for the view's pixels to tell them apart: pick another failed sample run")
    rrd = tmp_path / "sample.rrd"
    export_rrd(SAMPLE, rrd)
    with serve_rrd(rrd) as served, sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport=VIEWPORT)
            page.set_default_timeout(WAIT_S * 1000)  # a screenshot of a busy page may take long too
            t0 = time.monotonic()
            page.goto(served.url)

            def opened(px: np.ndarray) -> bool:  # the tree, and the node the run ended at beside it
                return _tree_drawn(px) and _distance(px, png[final]) < 12

            first, _ = _poll(page, opened, WAIT_S)
            tree_s = time.monotonic() - t0
            def moved(px: np.ndarray) -> bool:
                return _distance(px, png[target]) < _distance(px, png[final])

            # The documented interaction: the time field, the node's index. A viewer still busy drawing can
            # drop the double-click or the keys (seen once in a CI-like run), so a user's retry is allowed:
            # the interaction is made again each RETRY_S until the view moves or WAIT_S runs out.
            t1 = time.monotonic()
            while True:
                page.mouse.dblclick(*TIME_FIELD)
                page.keyboard.press("Control+A")
                page.keyboard.type(str(k))
                page.keyboard.press("Enter")
                shot, _ = _poll(page, moved, min(RETRY_S, max(0.0, WAIT_S - (time.monotonic() - t1))))
                if moved(_pixels(shot)) or time.monotonic() - t1 >= WAIT_S:
                    break
            moved_s = time.monotonic() - t1
        finally:
            browser.close()
    DOCS.mkdir(parents=True, exist_ok=True)
    (DOCS / "opened.png").write_bytes(first)
    (DOCS / "node.png").write_bytes(shot)
    near, far = _distance(_pixels(shot), png[target]), _distance(_pixels(shot), png[final])
    (DOCS / "timing.json").write_text(json.dumps(
        {"trace": SAMPLE.name, "tree_drawn_s": round(tree_s, 1), "node_shown_s": round(moved_s, 1), "node": target,
         "index": k, "distance_to_node": round(near, 1), "distance_to_final": round(far, 1)}, indent=1) + "\n")
    assert opened(_pixels(first)), f"the viewer never drew the tree beside node {final} (capture: {DOCS / 'opened.png'})"
    assert near < 12 and near < far / 2, (f"after typing #{k} the node view shows no screenshot of {target} "
                                          f"(distance {near:.1f}, to the final node's {far:.1f}; {DOCS / 'node.png'})")
