"""A screenshot is a function of the page's state, not of how Chromium happened to paint its way there.

The search's full runs of miniwob/click-dialog-2 all ended in RestoreMismatch: a click on a dialog
button is a press and a release with no pause between them, and whether Chromium painted a frame
between the two (the button in its blue :active style) depends on the machine's load. When it did,
the button was repainted afterwards into the tiles it had just drawn (partial raster), and its
rounded corners came out one shade off the full raster of the same page. These tests hold the press
over a painted frame on purpose, so the other paint history happens every time, and ask for the same
pixels.
"""

from __future__ import annotations

from typing import Any

import pytest

from alpha_trace.a11y import parse_tree
from alpha_trace.envs.miniwob import environment, get_miniwob_task
from alpha_trace.envs.miniwob.translate import Gesture, perform

pytestmark = pytest.mark.browser

CLICK_DIALOG_2 = get_miniwob_task("miniwob/click-dialog-2")

_PAINTED = """
var done = arguments[arguments.length - 1];
requestAnimationFrame(function () { requestAnimationFrame(function () { done(true); }); });
"""
_PRESSED = """
var hit = document.elementFromPoint(arguments[0], arguments[1]);
var button = hit && hit.closest('button');
return !!button && button.matches(':active');
"""


def _held_press(pressed: list[bool]):
    """perform() whose clicks hold the button down until the page has painted a frame of it pressed."""
    from selenium.webdriver.common.action_chains import ActionChains

    def held(driver: Any, gesture: Gesture, pointer: tuple[int, int]) -> None:
        if gesture.kind != "click" or gesture.point is None:
            return perform(driver, gesture, pointer)
        down = ActionChains(driver, duration=0)
        down.w3c_actions.pointer_action.move_to_location(*gesture.point)
        down.w3c_actions.pointer_action.pointer_down()
        down.w3c_actions.perform()
        driver.execute_async_script(_PAINTED)  # two animation frames: the pressed button has been painted
        pressed.append(bool(driver.execute_script(_PRESSED, *gesture.point)))
        up = ActionChains(driver, duration=0)
        up.w3c_actions.pointer_action.pointer_up()
        up.w3c_actions.perform()

    return held


def _button(a11y: str, name: str) -> str:
    nodes = [n for n in parse_tree(a11y) if n.role == "push-button" and n.name == name]
    assert nodes, f"no button {name!r} in\n{a11y}"
    x, y = nodes[0].center
    return f"click({x}, {y})"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_restore_whose_click_painted_the_pressed_button_is_exact(miniwob_env, monkeypatch, seed):
    env = miniwob_env
    start = env.reset(CLICK_DIALOG_2, seed)
    answer = _button(start.a11y_tree, env.instruction.split('"')[1])  # the button the page asks for
    first = env.step(answer)  # a click as the search plays it: press and release at once
    assert first.reward == 1.0 and first.done

    pressed: list[bool] = []
    monkeypatch.setattr(environment, "perform", _held_press(pressed))
    env.restore(())
    again = env.restore((answer,))  # before the fix: RestoreMismatch, the page's screenshot differs
    assert pressed == [True], "the replayed click did not show the pressed button in a painted frame"
    assert again.screenshot == first.observation.screenshot
    assert again.a11y_tree == first.observation.a11y_tree


def test_a_click_outside_the_task_area_is_refused_not_played(miniwob_env):
    """click(-8, 227), from the report's seed-1 error, is a no-op that says so, and the page is unchanged."""
    env = miniwob_env
    start = env.reset(CLICK_DIALOG_2, 1)
    for action in ("click(-8, 227)", "click(5, -1)", "click(160, 20)", "click(20, 210)", "dragTo(-1, 50)"):
        result = env.step(action)
        assert result.info == {"noop": "off-screen"}, action
        assert (result.observation.screenshot, result.observation.a11y_tree) == (start.screenshot, start.a11y_tree)
        assert not result.done and not env.episode.done
