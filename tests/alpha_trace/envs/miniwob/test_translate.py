"""Action translation without a browser: every action of the language by name, and clear errors."""

from __future__ import annotations

import pytest

from alpha_trace.actions import ACTION_NAMES, read_for_environment
from alpha_trace.envs.miniwob import instruction_of, score_of
from alpha_trace.envs.miniwob.page import Episode
from alpha_trace.envs.miniwob.translate import KEYS, Gesture, translate
from alpha_trace.errors import ActionSyntaxError

ENTER, TAB, CTRL = KEYS["enter"], KEYS["tab"], KEYS["ctrl"]


@pytest.mark.parametrize("text,expected", [
    ("click(12, 34)", Gesture(kind="click", name="click", point=(12, 34))),
    ("pyautogui.click(12.4, 33.6)", Gesture(kind="click", name="click", point=(12, 34))),
    ("double_click(5, 6)", Gesture(kind="double_click", name="double_click", point=(5, 6))),
    ("doubleClick(5, 6)", Gesture(kind="double_click", name="double_click", point=(5, 6))),
    ("right_click(7, 8)", Gesture(kind="right_click", name="right_click", point=(7, 8))),
    ("moveTo(9, 10)", Gesture(kind="move", name="moveTo", point=(9, 10))),
    ("dragTo(11, 12)", Gesture(kind="drag", name="dragTo", point=(11, 12))),
    ("write('ab\\n')", Gesture(kind="keys", name="write", keys=("a", "b", ENTER))),
    ("press('Enter')", Gesture(kind="keys", name="press", keys=(ENTER,))),
    ("press('tab')", Gesture(kind="keys", name="press", keys=(TAB,))),
    ("press('x')", Gesture(kind="keys", name="press", keys=("x",))),
    ("hotkey('ctrl', 'a')", Gesture(kind="hotkey", name="hotkey", keys=(CTRL, "a"))),
    ("scroll(-3)", Gesture(kind="scroll", name="scroll", amount=-3)),
    ("wait()", Gesture(kind="none", name="wait")),
    ("done()", Gesture(kind="none", name="done")),
    ("fail()", Gesture(kind="none", name="fail")),
])
def test_each_action_translates_by_its_name(text, expected):
    assert translate(text) == expected


def test_every_action_name_of_the_language_is_translated():
    samples = {"click": "click(1, 2)", "double_click": "double_click(1, 2)", "right_click": "right_click(1, 2)",
               "moveTo": "moveTo(1, 2)", "dragTo": "dragTo(1, 2)", "write": "write('a')", "press": "press('a')",
               "hotkey": "hotkey('a')", "scroll": "scroll(1)", "wait": "wait()", "done": "done()", "fail": "fail()"}
    # call_code_agent is the search's (the code agent), never browser input: MiniWoB++ refuses it before translating
    assert set(samples) == set(ACTION_NAMES) - {"call_code_agent"}
    assert {translate(text).name for text in samples.values()} == set(ACTION_NAMES) - {"call_code_agent"}
    action, info = read_for_environment("call_code_agent('rename the file')", translate)
    assert action is None and "call_code_agent is not offered here" in info["invalid_action"]


@pytest.mark.parametrize("text,needle", [
    ("press('hyperdrive')", "unknown key 'hyperdrive'"),
    ("hotkey('ctrl', 'warp')", "unknown key 'warp'"),
    ("tap(3, 4)", "unknown command 'tap'"),
    ("click(3)", "click takes 2 argument(s), got 1"),
    ("write(42)", "write takes a quoted string"),
    ("", "empty"),
])
def test_a_bad_action_raises_an_error_naming_what_is_wrong(text, needle):
    with pytest.raises(ActionSyntaxError) as info:
        translate(text)
    assert needle in str(info.value)
    assert repr(text) in str(info.value)


def test_the_score_maps_the_raw_reward_and_an_open_episode_scores_zero():
    assert score_of(Episode(done=True, raw_reward=1.0, reason="")) == 1.0
    assert score_of(Episode(done=True, raw_reward=-1.0, reason="")) == 0.0
    assert score_of(Episode(done=True, raw_reward=0.5, reason="")) == 0.75
    assert score_of(Episode(done=False, raw_reward=0.0, reason="")) == 0.0


def test_instructions_are_the_utterance_and_flight_fields_become_one_line():
    assert instruction_of('Enter "Kasie" into the text field.') == 'Enter "Kasie" into the text field.'
    text = instruction_of('{"Departure City":"Austin","Returning Day":"23"}')
    assert text == "Search for the flight with Departure City: 'Austin', Returning Day: '23'."
