"""The simulated desktop: determinism, rendering, a11y, restore/snapshots, bad input, GUI behaviour."""

from __future__ import annotations

import hashlib
import io
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from alpha_trace.a11y import HEADER, parse_tree
from alpha_trace.env import Environment, TaskSpec
from alpha_trace.envs.sim import SimEnvironment, get_sim_task, sim_tasks
from alpha_trace.envs.sim.desktop import build_frame
from alpha_trace.envs.sim.state import clone
from alpha_trace.errors import ConfigError, EnvironmentFailure, UnknownTaskError
from tests.alpha_trace.envs.sim_driver import Driver
from tests.alpha_trace.envs.test_sim_tasks import SOLUTIONS, bing, rename

BING = "sim/chrome/bing-default-search"
ROOT = Path(__file__).resolve().parents[3]


def _names(obs_tree: str) -> list[str]:
    return [n.name for n in parse_tree(obs_tree)]


def test_is_an_environment() -> None:
    env = SimEnvironment()
    assert isinstance(env, Environment)
    assert env.native_snapshot is True and env.deterministic is True


@pytest.mark.parametrize("task_id", list(sim_tasks()))
def test_same_actions_give_same_bytes_in_two_fresh_envs(task_id: str) -> None:
    runs = []
    for _ in range(2):
        d = Driver(task_id, seed=7)
        shots = [d.obs.screenshot]
        for action in ("click(640, 60)", "moveTo(300, 300)", "press('tab')", "write('x')", "scroll(-2)"):
            shots.append(d.do(action).observation.screenshot)
        runs.append((shots, d.obs.a11y_tree))
    assert runs[0] == runs[1]


def test_seeds_change_the_layout_a_little_but_not_the_task() -> None:
    observations = [Driver(BING, seed=seed).obs for seed in range(6)]
    assert len({o.screenshot for o in observations}) > 1
    assert len({tuple(_names(o.a11y_tree)) for o in observations}) == 1


def test_png_bytes_do_not_depend_on_the_hash_seed() -> None:
    code = ("import hashlib; from alpha_trace.envs.sim import SimEnvironment, get_sim_task;"
            "e = SimEnvironment(); e.reset(get_sim_task('sim/files/rename-report'), 4);"
            "o = e.step('right_click(700, 300)').observation;"
            "print(hashlib.sha256(o.screenshot + o.a11y_tree.encode()).hexdigest())")
    digests = set()
    for hash_seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=hash_seed)
        out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                             check=True)
        digests.add(out.stdout.strip())
    d = Driver("sim/files/rename-report", seed=4)
    obs = d.do("right_click(700, 300)").observation
    digests.add(hashlib.sha256(obs.screenshot + obs.a11y_tree.encode()).hexdigest())
    assert len(digests) == 1


@pytest.mark.parametrize("resolution", [(1280, 800), (1920, 1080)])
def test_screenshot_is_a_png_of_the_requested_size(resolution: tuple[int, int]) -> None:
    obs = SimEnvironment(resolution).reset(get_sim_task(BING), 0)
    image = Image.open(io.BytesIO(obs.screenshot))
    image.load()
    assert image.format == "PNG" and image.size == resolution
    assert (obs.width, obs.height) == resolution
    colours = image.convert("RGB").getcolors(maxcolors=1 << 16)
    assert colours is not None and len(colours) > 20  # a drawn desktop, not a blank image


def test_unsupported_resolution_is_refused() -> None:
    with pytest.raises(ConfigError):
        SimEnvironment((800, 600))


@pytest.mark.parametrize("task_id", list(sim_tasks()))
def test_a11y_lines_parse_back_and_lie_on_screen(task_id: str) -> None:
    obs = SimEnvironment().reset(get_sim_task(task_id), 0)
    lines = obs.a11y_tree.splitlines()
    assert lines[0] == HEADER
    nodes = parse_tree(obs.a11y_tree)
    assert len(nodes) == len(lines) - 1 > 10
    for node in nodes:
        assert node.w > 0 and node.h > 0
        assert 0 <= node.x and node.x + node.w <= 1280 and 0 <= node.y and node.y + node.h <= 800
    assert obs.instruction == get_sim_task(task_id).instruction
    assert obs.extras["task_id"] == task_id and obs.extras["step"] == 0


def test_restore_equals_stepping() -> None:
    d = Driver(BING, seed=2)
    frames = [(d.obs.screenshot, d.obs.a11y_tree)]
    bing(d)
    frames += [(r.observation.screenshot, r.observation.a11y_tree) for r in d.results]
    prefix = tuple(d.actions)
    env = SimEnvironment()
    env.reset(d.task, 2)
    for k in (3, 0, 5, 1, 4, 2):  # out of order, so cached snapshots and fresh replays both serve
        obs = env.restore(prefix[:k])
        assert (obs.screenshot, obs.a11y_tree) == frames[k]
        assert obs.extras["step"] == k
    assert env.evaluate() == 0.0
    env.restore(prefix)
    assert env.evaluate() == 1.0
    cold = SimEnvironment()
    cold.reset(d.task, 2)
    cold.step("click(5, 5)")  # restore ignores where the env was
    assert cold.restore(prefix[:4]).screenshot == frames[4][0]


def test_restore_before_reset_fails() -> None:
    with pytest.raises(EnvironmentFailure):
        SimEnvironment().restore(("click(1, 1)",))


def test_snapshot_round_trip() -> None:
    d = Driver("sim/writer/save-as-new-name", seed=1)
    d.click("File", "menu")
    d.click("Save As\u2026", "menu-item")
    snap = d.env.snapshot()
    here = d.obs
    d.write("changed.odt")
    assert d.obs.screenshot != here.screenshot
    back = d.env.load_snapshot(snap)
    assert (back.screenshot, back.a11y_tree) == (here.screenshot, here.a11y_tree)
    d.write("minutes-final.odt")
    d.click("Save", "push-button", inside="Save As")
    assert d.score() == 1.0
    again = d.env.load_snapshot(snap)  # the snapshot was copied, not shared
    assert again.screenshot == here.screenshot and d.score() == 0.0
    with pytest.raises(EnvironmentFailure):
        d.env.load_snapshot({"not": "a snapshot"})


@pytest.mark.parametrize("bad", ["click(abc)", "frobnicate(1, 2)", "click(1)", "", "write(5)", "hotkey()",
                                 "click(1e999, 5)",
                                 "click(1, 2", "import os"])
def test_malformed_action_changes_nothing(bad: str) -> None:
    d = Driver(BING)
    d.click("Customize and control Google Chrome")
    before = d.obs
    result = d.do(bad)
    assert "invalid_action" in result.info and result.info["invalid_action"]
    assert result.observation.screenshot == before.screenshot
    assert result.observation.a11y_tree == before.a11y_tree
    assert not result.done


@pytest.mark.parametrize("action", ["click(1280, 10)", "click(-1, 10)", "moveTo(10, 800)", "dragTo(5000, 5)",
                                    "double_click(10, -3)", "right_click(99999, 99999)"])
def test_off_screen_pointer_action_is_a_noop(action: str) -> None:
    d = Driver(BING)
    before = d.obs
    result = d.do(action)
    assert result.info == {"noop": "off-screen"}
    assert result.observation.screenshot == before.screenshot


def _empty_point(d: Driver) -> tuple[int, int]:
    """A point inside the window that only background widgets cover."""
    nodes = d.nodes()
    window = next(n for n in nodes if n.role == "window")
    for y in range(window.y + window.h - 12, window.y + 40, -16):
        for x in range(window.x + 12, window.x + window.w - 12, 16):
            under = [n for n in nodes if n.x <= x < n.x + n.w and n.y <= y < n.y + n.h]
            if all(n.role in ("window", "panel") for n in under):
                return x, y
    raise AssertionError("no empty space found")


@pytest.mark.parametrize("task_id", ["sim/chrome/bing-default-search", "sim/files/rename-report",
                                     "sim/vlc/hide-media-title"])
def test_click_on_empty_space_changes_nothing(task_id: str) -> None:
    d = Driver(task_id)
    x, y = _empty_point(d)
    moved = d.do(f"moveTo({x}, {y})").observation
    clicked = d.do(f"click({x}, {y})").observation
    assert clicked.screenshot == moved.screenshot and clicked.a11y_tree == moved.a11y_tree
    assert d.do(f"double_click({x}, {y})").observation.screenshot == moved.screenshot


def test_disabled_button_and_decorative_label_do_nothing() -> None:
    d = Driver(BING)
    for name, role in (("Forward", "push-button"), ("Google", "label"), ("Activities", "push-button")):
        x, y = d.need(name, role).center
        moved = d.do(f"moveTo({x}, {y})").observation
        assert d.do(f"click({x}, {y})").observation.screenshot == moved.screenshot


def test_terminal_actions_end_without_changing_the_screen() -> None:
    d = Driver(BING)
    before = d.obs.screenshot
    for action in ("wait()", "done()", "fail()"):
        result = d.do(action)
        assert result.observation.screenshot == before
        assert result.done == (action != "wait()")
        assert result.info == {}


def test_closed_menu_items_are_not_in_the_tree() -> None:
    d = Driver("sim/writer/save-as-new-name")
    assert "Save As\u2026" not in _names(d.obs.a11y_tree)
    d.click("File", "menu")
    assert "Save As\u2026" in _names(d.obs.a11y_tree)
    assert "Export as PDF\u2026" not in _names(d.obs.a11y_tree)  # a closed submenu
    d.click("Export As", "menu")
    assert "Export as PDF\u2026" in _names(d.obs.a11y_tree)
    d.press("escape")
    d.press("escape")
    assert "Save As\u2026" not in _names(d.obs.a11y_tree)


def test_modal_dialog_ignores_clicks_outside_it() -> None:
    d = Driver("sim/writer/save-as-new-name")
    d.click("File", "menu")
    d.click("Save As\u2026", "menu-item")
    x, y = d.need("Help", "menu").center  # the window's menu bar, behind the dialog
    moved = d.do(f"moveTo({x}, {y})").observation
    assert d.do(f"click({x}, {y})").observation.a11y_tree == moved.a11y_tree
    assert "Save As" in [n.name for n in d.nodes() if n.role == "dialog"]
    d.press("escape")
    assert "Save As" not in [n.name for n in d.nodes() if n.role == "dialog"]


def test_scrolled_list_target_appears_only_after_scrolling() -> None:
    for resolution in ((1280, 800), (1920, 1080)):
        d = Driver("sim/files/rename-report", resolution=resolution)
        assert "report-draft.txt" not in _names(d.obs.a11y_tree)
        x, y = d.need("Documents", "list").center
        d.do(f"moveTo({x}, {y})")
        d.do("scroll(-20)")
        names = _names(d.obs.a11y_tree)
        assert "report-draft.txt" in names and "Archive" not in names  # the top rows left the tree
        d.do("scroll(20)")
        assert "report-draft.txt" not in _names(d.obs.a11y_tree)


def test_scroll_without_a_pane_under_the_pointer_uses_the_only_pane() -> None:
    d = Driver("sim/calc/freeze-header-row")  # the sheet is the only scrollable pane
    assert "A40" not in _names(d.obs.a11y_tree)
    d.do("moveTo(5, 5)")
    d.do("scroll(-10)")
    names = _names(d.obs.a11y_tree)
    assert "A40" in names and "A2" not in names
    files = Driver("sim/files/rename-report")  # two panes, none under the pointer: nothing scrolls
    before = files.do("moveTo(5, 5)").observation
    assert files.do("scroll(-10)").observation.a11y_tree == before.a11y_tree


def test_typing_goes_to_the_focused_field_only() -> None:
    d = Driver(BING)
    before = d.obs
    d.write("nothing is focused")
    assert d.obs.a11y_tree == before.a11y_tree
    d.click("Address and search bar", "text-field")
    d.write("bing.com")
    field = d.need("Address and search bar", "text-field")
    assert field.value == "bing.com" and "focused" in field.states
    d.press("backspace")
    d.press("backspace")
    assert d.need("Address and search bar", "text-field").value == "bing.c"
    d.do("hotkey('ctrl', 'a')")
    d.write("weather")
    d.press("enter")
    assert d.find("Results for 'weather'", "label") is not None


def test_dropdown_opens_and_closes() -> None:
    d = Driver("sim/os/never-blank-screen")
    d.click("Power", "list-item")
    assert d.find("Never", "list-item") is None
    d.click("Screen Blank", "combo-box")
    assert d.find("Never", "list-item") is not None
    assert "expanded" in d.need("Screen Blank", "combo-box").states
    d.press("escape")
    assert d.find("Never", "list-item") is None and d.score() == 0.0


def test_building_a_frame_does_not_change_the_state() -> None:
    for task_id, scripts in SOLUTIONS.items():
        d = Driver(task_id)
        scripts[0](d)
        for k in range(len(d.actions) + 1):
            d.env.restore(tuple(d.actions[:k]))
            state = d.env.snapshot()
            kept = clone(state)
            build_frame(state)
            assert state == kept, (task_id, k)


def test_reset_refuses_tasks_of_other_environments() -> None:
    with pytest.raises(UnknownTaskError):
        SimEnvironment().reset(TaskSpec(id="osworld/abc", instruction="x", environment="osworld", domain="os"), 0)
    with pytest.raises(EnvironmentFailure):
        SimEnvironment().step("click(1, 1)")


def test_minimise_and_restore_from_the_taskbar() -> None:
    d = Driver("sim/calc/freeze-header-row")
    d.click("Minimize", "push-button")
    assert "window" not in [n.role for n in d.nodes()]
    d.click("LibreOffice Calc", "toggle-button")
    assert "window" in [n.role for n in d.nodes()]


def test_rename_survives_both_resolutions_and_restore_cache() -> None:
    d = Driver("sim/files/rename-report", seed=9)
    rename(d)
    env = SimEnvironment()
    env.reset(d.task, 9)
    for k in range(len(d.actions), -1, -1):
        env.restore(tuple(d.actions[:k]))
    assert env.restore(tuple(d.actions)).screenshot == d.obs.screenshot


def _random_action(rng: random.Random, d: Driver) -> str:
    nodes = [n for n in d.nodes() if n.role not in ("window", "panel")]
    roll = rng.random()
    if roll < 0.55 and nodes:
        x, y = rng.choice(nodes).center
        return f"{rng.choice(['click', 'click', 'click', 'double_click', 'right_click', 'moveTo'])}({x}, {y})"
    if roll < 0.65:
        return f"click({rng.randrange(1280)}, {rng.randrange(800)})"
    if roll < 0.75:
        return rng.choice(["press('enter')", "press('escape')", "press('tab')", "press('backspace')",
                           "hotkey('ctrl', 'a')", "press('down')", "press('f2')", "press('delete')"])
    if roll < 0.85:
        return f"write({rng.choice(['a', 'report-final.txt', 'Q3 total', 'chrome://settings', 'tok'])!r})"
    if roll < 0.93:
        return f"scroll({rng.choice([-5, -3, 3, 5])})"
    return f"dragTo({rng.randrange(1280)}, {rng.randrange(800)})"


@pytest.mark.parametrize("task_id", list(sim_tasks()))
def test_random_actions_never_raise_and_replay_exactly(task_id: str) -> None:
    rng = random.Random(task_id)
    d = Driver(task_id, seed=5)
    for _ in range(40):
        d.do(_random_action(rng, d))
    assert 0.0 <= d.score() <= 1.0
    replay = SimEnvironment()
    replay.reset(d.task, 5)
    obs = replay.restore(tuple(d.actions))
    assert (obs.screenshot, obs.a11y_tree) == (d.obs.screenshot, d.obs.a11y_tree)
    assert replay.evaluate() == d.score()
