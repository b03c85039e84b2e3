"""φ de-duplication and judge-answer parsing."""

import pytest

from alpha_trace.actions import normalise, parse_action, same_function
from alpha_trace.errors import ActionSyntaxError
from alpha_trace.search.judging import parse_scores


def test_nearby_clicks_merge_and_distinct_buttons_stay_apart():
    assert same_function("click(300,450)", "click(300, 452)", 10)
    assert not same_function("click(300, 450)", "click(420, 450)", 10)
    assert not same_function("click(300, 450)", "double_click(300, 450)", 10)


def test_hotkey_modifier_order_and_quoting_do_not_matter():
    assert same_function("hotkey('ctrl','shift','t')", "hotkey('shift', 'ctrl', 't')", 10)
    assert same_function("write('hello  world')", 'write("hello world")', 10)
    assert normalise("pyautogui.press('Enter')") == "press('enter')"
    assert not same_function("write('a')", "write('b')", 10)


@pytest.mark.parametrize("bad", ["click(abc)", "explode()", "click(1)", "write(3)", "", "click(1, 2"])
def test_malformed_actions_raise_a_named_error(bad):
    with pytest.raises(ActionSyntaxError):
        parse_action(bad)


def test_parse_scores_good_out_of_range_wrong_length_garbage():
    assert parse_scores("[0.8, -0.5, 0.1]", 3) == [0.8, -0.5, 0.1]
    assert parse_scores("Scores: [1.7, -3]", 2) == [1.0, -1.0]
    assert parse_scores("[0.1, 0.2]", 3) is None
    assert parse_scores("I think the first is best", 2) is None
    assert parse_scores('["a", "b"]', 2) is None


@pytest.mark.parametrize("text, expected", [
    ("click(3, 4)", None),
    ("click(3,", "invalid_action"),
    ("click(1e999, 0)", "invalid_action"),  # int() overflows: still only a bad action
])
def test_read_for_environment_refuses_what_it_cannot_read(text, expected):
    from alpha_trace.actions import read_for_environment

    action, info = read_for_environment(text)
    if expected is None:
        assert action is not None and action.point == (3, 4) and info == {}
    else:
        assert action is None and set(info) == {expected} and info[expected]


def test_off_screen():
    from alpha_trace.actions import off_screen

    assert not off_screen(None, 10, 10) and not off_screen((0, 9), 10, 10)
    assert off_screen((-1, 5), 10, 10) and off_screen((10, 5), 10, 10) and off_screen((5, 10), 10, 10)
