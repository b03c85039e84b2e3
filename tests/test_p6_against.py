"""benchmarks.p6_against: both codes measured in one run, each on its own trace, and the worktree removed."""

from __future__ import annotations

import statistics
import subprocess
from pathlib import Path

import pytest

from benchmarks.p6_against import _RATIO, measure_p6_against, merge

REPO = Path(__file__).resolve().parents[1]


def _in_git_checkout() -> bool:
    done = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--is-inside-work-tree"], capture_output=True,
                          text=True)
    return done.returncode == 0 and done.stdout.strip() == "true"


@pytest.mark.skipif(not _in_git_checkout(), reason="needs the repository's git history")
def test_both_sides_are_measured_interleaved_and_the_worktree_goes(tmp_path):
    before = subprocess.run(["git", "-C", str(REPO), "worktree", "list"], capture_output=True, text=True).stdout
    r = measure_p6_against("HEAD", rounds=2, repeat=1,
                           run_args=("run", "sim/writer/landscape-page", "--iterations", "1", "--expansion", "2"))
    assert r["rounds"] == 2 and r["trace_command"].startswith("alpha-trace run sim/writer/landscape-page")
    for side in ("before", "now"):
        runs = r[side]["runs"]
        assert len(runs) == 2
        assert all(x["ratio"] > 0 and x["export_s"] > 0 and x["images_s"] > 0 for x in runs)
        assert r[side]["median"] == statistics.median(x["ratio"] for x in runs)
    assert r["holds"] is (r["now"]["median"] <= r["before"]["median"])
    after = subprocess.run(["git", "-C", str(REPO), "worktree", "list"], capture_output=True, text=True).stdout
    assert after == before  # the earlier revision's checkout is removed


def test_bad_counts_are_refused_before_anything_is_checked_out():
    with pytest.raises(ValueError, match="at least 1"):
        measure_p6_against("HEAD", rounds=0)


@pytest.mark.skipif(not _in_git_checkout(), reason="needs the repository's git history")
def test_an_unknown_revision_is_one_line_and_exit_1(capsys):
    from benchmarks.p6_against import main

    assert main(["--rev", "no-such-revision", "--rounds", "1"]) == 1
    assert capsys.readouterr().err == ("error: 'no-such-revision' is not a commit of "
                                       f"{REPO} (give a commit, tag or branch its git history has)\n")


def test_the_ratio_line_of_viz_export_is_what_is_parsed():
    line = "P6 ratio   3.82  (wall clock, best of 5, both sides as `view --save` runs them, collector paused; ...)"
    assert float(_RATIO.search("export     0.5 s\n" + line).group(1)) == 3.82


def test_merge_replaces_the_entry_and_lists_the_run():
    results = {"sim": {"P6": {"value": 4.2}, "P6_against": {"old": True}}, "meta": {"runs": [{"parts": ["sim"]}]}}
    measured = {"rev": "864f2b4", "rounds": 3, "repeat": 5, "load": (0.5, 0.4, 0.3), "holds": True}
    out = merge(results, measured)
    assert out["sim"]["P6_against"] is measured and out["sim"]["P6"] == {"value": 4.2}
    assert out["meta"]["runs"][-1]["command"].startswith("python -m benchmarks.p6_against --rev 864f2b4 --rounds 3")
    assert len(out["meta"]["runs"]) == 2
