"""Every simulated task: a scripted solution scores 1, a wrong path scores 0, infeasible ones need fail()."""

from __future__ import annotations

import re
from typing import Callable

import pytest

from alpha_trace.envs.sim import SimEnvironment, get_sim_task, sim_tasks
from alpha_trace.errors import UnknownTaskError
from tests.alpha_trace.envs.sim_driver import Driver

Script = Callable[[Driver], None]
RESOLUTIONS = [(1280, 800), (1920, 1080)]


# -- solutions: every action is found by element name in the accessibility tree ------------------
def bing(d: Driver) -> None:
    d.click("Customize and control Google Chrome")
    d.click("Settings", "menu-item")
    d.click("Search engine", "list-item")
    d.click("Search engine used in the address bar", "combo-box")
    d.click("Bing", "list-item")


def bing_by_address(d: Driver) -> None:
    d.do("hotkey('ctrl', 'l')")
    d.write("chrome://settings/searchEngines")
    d.press("enter")
    x, y = d.near("Make default", "push-button", anchor="Bing").center
    d.do(f"click({x}, {y})")


def clear_cookies(d: Driver) -> None:
    d.click("Customize and control Google Chrome")
    d.click("Delete browsing data\u2026", "menu-item")
    d.click("Time range", "combo-box")
    d.click("All time", "list-item")
    d.click("Browsing history", "check-box")
    d.click("Delete data", "push-button")


def save_as(d: Driver) -> None:
    d.click("File", "menu")
    d.click("Save As\u2026", "menu-item")
    d.write("minutes-final.odt")
    d.click("Save", "push-button", inside="Save As")


def landscape(d: Driver) -> None:
    d.click("Format", "menu")
    d.click("Page Style\u2026", "menu-item")
    d.click("Page", "tab")
    d.click("Landscape", "radio-button")
    d.click("OK", "push-button")


def summary_cell(d: Driver) -> None:
    d.click("Summary", "tab")
    d.click("B2", "table-cell")
    d.write("Q3 total")
    d.press("enter")


def summary_cell_by_name_box(d: Driver) -> None:
    d.click("Summary", "tab")
    d.click("Name Box", "text-field")
    d.write("B2\n")
    d.write("Q3 total")
    d.press("tab")


def freeze(d: Driver) -> None:
    d.click("View", "menu")
    d.click("Freeze Cells", "menu")
    d.click("Freeze First Row", "menu-item")


def draft(d: Driver) -> None:
    d.click("Write", "push-button")
    d.write("alex.moreno@example.com")  # a new message starts in the To field
    d.click("Subject", "text-field")
    d.write("Budget review")
    d.click("Save", "push-button", inside="Write: Budget review - Thunderbird")


def move_mail(d: Driver) -> None:
    d.click("Conference travel receipts", "list-item", kind="right_click")
    d.click("Move To", "menu")
    d.click("Receipts", "menu-item")


def move_mail_by_drag(d: Driver) -> None:
    d.click("Conference travel receipts", "list-item", kind="moveTo")
    x, y = d.need("Receipts", "list-item").center
    d.do(f"dragTo({x}, {y})")
    d.do("wait()")


def rename(d: Driver) -> None:
    d.scroll_to("report-draft.txt", "list-item", "Documents")
    d.click("report-draft.txt", "list-item")
    d.press("f2")
    d.write("report-final.txt")
    d.press("enter")


def never_blank(d: Driver) -> None:
    d.click("Power", "list-item")
    d.click("Screen Blank", "combo-box")
    d.click("Never", "list-item")


def timezone(d: Driver) -> None:
    d.scroll_to("System", "list-item", "Settings pages")
    d.click("System", "list-item")
    d.click("Date & Time", "push-button")
    d.click("Automatic Time Zone", "toggle-button")
    d.click("Time Zone", "push-button")
    d.scroll_to("Tokyo", "list-item", "Cities")
    d.click("Tokyo", "list-item")


def timezone_by_search(d: Driver) -> None:
    d.click("Search settings", "text-field")
    d.write("date")
    d.click("Date & Time", "list-item")
    d.click("Automatic Time Zone", "toggle-button")
    d.click("Time Zone", "push-button")
    d.write("tok")
    d.click("Tokyo", "list-item")


def hide_title(d: Driver) -> None:
    d.click("Tools", "menu")
    d.click("Preferences", "menu-item")
    d.click("Subtitles / OSD", "tab")
    d.click("Show media title on video start", "check-box")
    d.click("Save", "push-button")


SOLUTIONS: dict[str, list[Script]] = {
    "sim/chrome/bing-default-search": [bing, bing_by_address],
    "sim/chrome/clear-cookies-keep-history": [clear_cookies],
    "sim/writer/save-as-new-name": [save_as],
    "sim/writer/landscape-page": [landscape],
    "sim/calc/summary-cell-text": [summary_cell, summary_cell_by_name_box],
    "sim/calc/freeze-header-row": [freeze],
    "sim/thunderbird/draft-budget-review": [draft],
    "sim/thunderbird/move-to-receipts": [move_mail, move_mail_by_drag],
    "sim/files/rename-report": [rename],
    "sim/os/never-blank-screen": [never_blank],
    "sim/os/timezone-tokyo": [timezone, timezone_by_search],
    "sim/vlc/hide-media-title": [hide_title],
}


# -- wrong paths: plausible mistakes the traps invite --------------------------------------------
def wrong_engine(d: Driver) -> None:
    bing(d)
    d.click("Reset settings", "list-item")
    d.click("Restore settings to their original defaults", "push-button")
    d.click("Reset settings", "push-button", inside="Reset settings?")


def wrong_keep_history_checked(d: Driver) -> None:
    d.click("Customize and control Google Chrome")
    d.click("Delete browsing data\u2026", "menu-item")
    d.click("Time range", "combo-box")
    d.click("All time", "list-item")
    d.click("Delete data", "push-button")


def wrong_plain_save(d: Driver) -> None:
    d.click("File", "menu")
    d.click("Save", "menu-item")


def wrong_cancel_page_style(d: Driver) -> None:
    landscape_steps = [("Format", "menu"), ("Page Style\u2026", "menu-item"), ("Page", "tab"),
                       ("Landscape", "radio-button"), ("Cancel", "push-button")]
    for name, role in landscape_steps:
        d.click(name, role)


def wrong_sheet(d: Driver) -> None:
    d.click("B2", "table-cell")
    d.write("Q3 total")
    d.press("enter")


def wrong_uncommitted(d: Driver) -> None:
    d.click("Summary", "tab")
    d.click("B2", "table-cell")
    d.write("Q3 total")
    d.press("escape")


def wrong_freeze_column(d: Driver) -> None:
    d.click("View", "menu")
    d.click("Freeze Cells", "menu")
    d.click("Freeze First Column", "menu-item")


def wrong_send(d: Driver) -> None:
    d.click("Write", "push-button")
    d.write("alex.moreno@example.com")
    d.click("Subject", "text-field")
    d.write("Budget review")
    d.click("Send", "push-button")


def wrong_copy_to(d: Driver) -> None:
    d.click("Conference travel receipts", "list-item", kind="right_click")
    d.click("Copy To", "menu")
    d.click("Receipts", "menu-item")


def wrong_rename_cancel(d: Driver) -> None:
    d.scroll_to("report-draft.txt", "list-item", "Documents")
    d.click("report-draft.txt", "list-item", kind="right_click")
    d.click("Rename\u2026", "menu-item")
    d.write("report-final.txt")
    d.click("Cancel", "push-button")


def wrong_blank_time(d: Driver) -> None:
    d.click("Power", "list-item")
    d.click("Screen Blank", "combo-box")
    d.click("15 minutes", "list-item")


def wrong_city(d: Driver) -> None:
    timezone(d)
    d.click("Time Zone", "push-button")
    d.write("Seoul")
    d.click("Seoul", "list-item")


def wrong_osd(d: Driver) -> None:
    d.click("Tools", "menu")
    d.click("Preferences", "menu-item")
    d.click("Subtitles / OSD", "tab")
    d.click("Enable On Screen Display (OSD)", "check-box")
    d.click("Save", "push-button")


WRONG: dict[str, list[Script]] = {
    "sim/chrome/bing-default-search": [wrong_engine],
    "sim/chrome/clear-cookies-keep-history": [wrong_keep_history_checked],
    "sim/writer/save-as-new-name": [wrong_plain_save],
    "sim/writer/landscape-page": [wrong_cancel_page_style],
    "sim/calc/summary-cell-text": [wrong_sheet, wrong_uncommitted],
    "sim/calc/freeze-header-row": [wrong_freeze_column],
    "sim/thunderbird/draft-budget-review": [wrong_send],
    "sim/thunderbird/move-to-receipts": [wrong_copy_to],
    "sim/files/rename-report": [wrong_rename_cancel],
    "sim/os/never-blank-screen": [wrong_blank_time],
    "sim/os/timezone-tokyo": [wrong_city],
    "sim/vlc/hide-media-title": [wrong_osd],
}

FEASIBLE = [t for t, spec in sim_tasks().items() if spec.feasible]
INFEASIBLE = [t for t, spec in sim_tasks().items() if not spec.feasible]


def _cases(table: dict[str, list[Script]]) -> list[tuple[str, Script]]:
    return [(task_id, script) for task_id, scripts in table.items() for script in scripts]


def test_every_feasible_task_has_a_solution_and_a_wrong_path() -> None:
    assert sorted(SOLUTIONS) == sorted(FEASIBLE)
    assert sorted(WRONG) == sorted(FEASIBLE)


@pytest.mark.parametrize("resolution", RESOLUTIONS, ids=["800p", "1080p"])
@pytest.mark.parametrize(("task_id", "script"), _cases(SOLUTIONS), ids=lambda v: getattr(v, "__name__", v))
def test_scripted_solution_scores_one(task_id: str, script: Script, resolution: tuple[int, int]) -> None:
    d = Driver(task_id, seed=3, resolution=resolution)
    assert d.score() == 0.0, "the task must not start solved"
    script(d)
    assert d.score() == 1.0
    assert 2 <= len(d.actions) <= 15
    assert all("invalid_action" not in r.info and "noop" not in r.info for r in d.results)
    final = d.do("done()")
    assert final.done and final.reward == 1.0 and d.score() == 1.0
    replay = SimEnvironment(resolution)  # the recorded action strings alone reproduce the success
    replay.reset(d.task, 3)
    replay.restore(tuple(d.actions))
    assert replay.evaluate() == 1.0


@pytest.mark.parametrize(("task_id", "script"), _cases(WRONG), ids=lambda v: getattr(v, "__name__", v))
def test_wrong_path_scores_zero(task_id: str, script: Script) -> None:
    d = Driver(task_id, seed=1)
    script(d)
    assert d.score() == 0.0


@pytest.mark.parametrize("task_id", FEASIBLE)
def test_final_fail_on_a_solved_feasible_task_scores_zero(task_id: str) -> None:
    d = Driver(task_id, seed=2)
    SOLUTIONS[task_id][0](d)
    assert d.score() == 1.0
    result = d.do("fail()")
    assert result.done and d.score() == 0.0
    d.do("wait()")  # fail() is no longer the final action: the checker decides again
    assert d.score() == 1.0


def explore_missing_file(d: Driver) -> None:
    d.scroll_to("wedding-guests.ods", "list-item", "Documents")
    d.click("Search", "push-button")
    d.write("budget-2019")
    assert d.find("No results found", "label") is not None


def explore_trim(d: Driver) -> None:
    d.click("Media", "menu")
    d.click("Convert / Save\u2026", "menu-item")
    d.click("Start", "push-button")
    d.click("Video", "menu")
    d.click("Crop", "menu")
    d.click("16:9", "menu-item")


EXPLORE = {"sim/files/open-missing-budget": explore_missing_file, "sim/vlc/trim-video": explore_trim}


@pytest.mark.parametrize("task_id", INFEASIBLE)
def test_infeasible_task_scores_only_on_final_fail(task_id: str) -> None:
    d = Driver(task_id)
    assert d.score() == 0.0
    EXPLORE[task_id](d)
    assert d.score() == 0.0
    assert d.do("done()").done and d.score() == 0.0
    result = d.do("fail()")
    assert result.done and result.reward == 1.0 and d.score() == 1.0
    d.do("click(5, 5)")
    assert d.score() == 0.0


def test_registry_shape() -> None:
    tasks = sim_tasks()
    assert len(tasks) >= 12
    assert len({t.domain for t in tasks.values()}) >= 6
    assert len(INFEASIBLE) >= 2
    for task_id, spec in tasks.items():
        assert re.fullmatch(r"sim/[a-z]+/[a-z0-9-]+", task_id) and spec.id == task_id
        assert task_id.split("/")[1] == spec.domain
        assert spec.environment == "sim"
        assert spec.difficulty in ("easy", "medium", "hard")
        assert 3 <= spec.expected_steps <= 15
        assert not re.search(r"\(\s*\d+\s*,\s*\d+\s*\)|\bpixel", spec.instruction), "no coordinates"
        assert get_sim_task(task_id) is spec
    assert {"chrome", "writer", "calc", "thunderbird", "files", "os", "vlc"} <= {t.domain for t in tasks.values()}


def test_case_study_task_is_there() -> None:
    spec = get_sim_task("sim/chrome/bing-default-search")
    assert spec.instruction == "Can you make Bing the main search engine when I look stuff up on the internet?"


def test_unknown_task_raises() -> None:
    with pytest.raises(UnknownTaskError) as info:
        get_sim_task("sim/chrome/no-such-task")
    assert isinstance(info.value, KeyError) and info.value.task_id == "sim/chrome/no-such-task"
