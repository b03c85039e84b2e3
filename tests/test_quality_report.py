"""The search-quality report (benchmarks/quality.py) on a tiny grid of the paper's shape: the sweep's rows,
resume, the markdown report and the PNG plots. (Whether the targets hold is what the real report measures.)"""

from __future__ import annotations

import pandas as pd
import pytest
from PIL import Image

from benchmarks.quality import PAPER, TINY, main
from replay.sweep.plots import HYPERPARAMETER_PLOTS

TASKS = "sim/chrome"  # 2 tasks


def test_the_paper_grid_has_every_cell_of_the_issue():
    cells = {c.name: c.settings for c in PAPER.cells()}
    assert list(cells)[:4] == ["full", "greedy", "mean backup", "independent judge"]
    assert set(cells) == {"full", "greedy", "mean backup", "independent judge", "dive", "K=3", "K=8",  # K=1 is greedy
                          "iterations=5", "iterations=10", "iterations=40", "chunk=3", "chunk=5",
                          "without code agent", "greedy without code agent"}
    assert cells["without code agent"] == {**cells["full"], "code_agent": "false"}
    assert cells["full"] == {"iterations": "20", "expansion": "5", "chunk": "1", "backup": "max",
                             "judge": "comparative"}
    assert cells["greedy"] == {**cells["full"], "expansion": "1"}  # one chain at full's budget
    assert cells["K=8"]["expansion"] == "8" and cells["K=8"]["iterations"] == "20"


@pytest.mark.slow
def test_tiny_report_runs_resumes_and_writes_tables_and_plots(tmp_path, capsys):
    out, docs = tmp_path / "runs", tmp_path / "docs"
    args = ["--tiny", "--seeds", "1", "--tasks", TASKS, "--out", str(out), "--docs", str(docs), "--no-progress"]
    assert main(args) == 0
    rows = pd.read_parquet(out / "sim.parquet")
    assert len(rows) == 2 * len(TINY.cells()) and (rows["mode"] == "live").all()
    assert rows["outcome"].isin(["success", "failure"]).all()
    assert rows["stop_reason"].isin(["accepted", "exhausted", "depth_limit", "budget"]).all()
    by = rows.set_index(["task", "cell"])
    for task in rows["task"].unique():
        greedy, full = by.loc[(task, "greedy")], by.loc[(task, "full")]
        assert greedy["nodes"] >= 2  # a reactive agent, not a single click
        # full asks K=2 at every expansion; its second sample may repeat the first (φ merges it), so its tree
        # need not be larger than the chain's (sim/chrome/clear-cookies-keep-history, seed 0, noise model v4)
        assert full["nodes"] >= greedy["nodes"] and full["calls"] > greedy["calls"]

    report = (docs / "quality.md").read_text()
    for heading in ("## Targets", "## Success per cell", "## Success per domain", "## Hyperparameters",
                    "## Full and greedy per task", "## MiniWoB++"):
        assert heading in report
    for target in ("full >= 2 x greedy", "max backup > mean backup", "comparative judge > independent judge"):
        assert target in report
    for stem in HYPERPARAMETER_PLOTS:
        png = docs / "quality" / f"{stem}.png"
        assert f"](quality/{stem}.png)" in report
        with Image.open(png) as image:
            assert image.format == "PNG" and image.size[0] > 300

    before = rows.set_index("job")["wall_s"]
    assert main(args) == 0  # everything finished: nothing runs again
    after = pd.read_parquet(out / "sim.parquet").set_index("job")["wall_s"]
    assert after.loc[before.index].tolist() == before.tolist()
    assert f"{len(rows)} of {len(rows)} sim runs" in capsys.readouterr().out


def test_report_only_writes_a_partial_report_from_what_finished(tmp_path):
    docs = tmp_path / "docs"
    assert main(["--tiny", "--seeds", "1", "--tasks", TASKS, "--out", str(tmp_path / "none"), "--docs", str(docs),
                 "--report-only", "--miniwob", "--miniwob-tasks", "miniwob/no-such-task"]) == 0
    report = (docs / "quality.md").read_text()
    assert f"0 of {2 * len(TINY.cells())} sim runs finished" in report
    assert "Not run: none of the MiniWoB++ tasks asked for is registered" in report


def test_a_part_of_the_report_made_by_two_code_versions_says_so():
    from benchmarks.quality import _versions_warning

    assert _versions_warning(None, "miniwob") == []
    assert _versions_warning(pd.DataFrame({"agent": ["a1", "a1"]}), "miniwob") == []
    (line, blank) = _versions_warning(pd.DataFrame({"agent": ["a1", "b2", None]}), "miniwob")
    assert "2 versions" in line and "a1, b2" in line and "runs/quality/miniwob.parquet" in line and blank == ""


def test_the_code_agent_section_is_made_from_its_cells_and_replaces_its_old_self():
    from benchmarks.quality_code import BEGIN, END, code_agent_lines, insert_section

    frame = pd.DataFrame({"cell": ["full", "full", "without code agent", "without code agent"],
                          "success": [True, False, False, False], "depth": [3, 5, 4, 4], "calls": [10, 20, 30, 40]})
    lines = code_agent_lines(frame, note="measured here")
    assert "| full | 2 | 1 | 50.0 | 4.0 | 15 |" in lines and "| without code agent | 2 | 0 | 0.0 | 4.0 | 35 |" in lines
    assert code_agent_lines(frame[frame["cell"] == "full"]) == []  # no code-agent cell: no section
    page = "# Search quality\n\n## Targets\n\n## Success per cell\n\nrows\n"
    once = insert_section(page, lines)
    assert once.index(BEGIN) < once.index("## Success per cell") and once.count(BEGIN) == 1
    again = insert_section(once, code_agent_lines(frame, note="measured again"))
    assert again.count(BEGIN) == again.count(END) == 1 and "measured again" in again and "measured here" not in again
