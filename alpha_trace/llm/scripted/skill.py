"""The scripted model's skill and noise model (version 4: version 3 plus the code agent).

The model is task-agnostic: it reads only the prompt text (instruction, element lists, history,
reflection, change reports) and draws every random choice from a generator seeded by the call's
content (its derived seed, purpose and sample), so the same request always gets the same answer.
It stands in for an LLM: results measured with it test the search machinery, not a model.

A change to it bumps NOISE_MODEL_VERSION (it is in the model's name, hence in every call key), says
why in docs/decisions.md ("The scripted model's history", which also says what each version was
written after), and re-records sample_runs/.

Noise model:
- planning: a softmax (temperature ``plan_temperature``) over step scores built from word overlap
  between the instruction (and the lexicon's related labels) and element names, plus small priors for navigation words ("Settings",
  "Menu"), text fields when there is text to type, scrolling when a target is not visible, and
  done when the targets look realised; with probability ``distractor_rate`` it picks any step.
- grounding: the element's centre plus Gaussian jitter of ``jitter_px``; with probability
  ``miss_rate`` the jitter is ``miss_px`` (a click that may land on nothing or on a neighbour).
- narration: an exact element-list diff, except that with probability ``narrator_miss_rate`` one
  reported change is dropped.
- the code agent (version 4): after the deep-search alert names it, on a request or screen that shows a
  file, settings or mail job, the planner hands it the whole request (``code_alert_prior``); its
  programs are coder.py's (look up, then act, then DONE); the narrator passes on what it reported, and
  a report of a change named like the goal counts as the evidence a confirmed dialog does.
- judging (comparative and independent alike): a progress score per candidate read from the same
  facts (history, change report, element lists), plus one draw of noise per call shared by the
  call's candidates (``judge_shared_sigma``) and one per candidate (``judge_item_sigma``); with
  probability ``malformed_rate`` an answer for several candidates has the wrong length. A
  comparative call holds all siblings, so the shared draw cannot reorder them; an independent call
  holds one, so siblings get unrelated draws: the range instability joint comparison removes.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Skill", "NOISE_MODEL_VERSION"]

NOISE_MODEL_VERSION = 4


@dataclass(frozen=True, slots=True, kw_only=True)
class Skill:
    plan_temperature: float = 0.2
    distractor_rate: float = 0.06
    base_prior: float = 0.05
    unrelated_penalty: float = 0.6
    nav_prior: float = 0.35
    field_prior: float = 0.6
    type_prior: float = 1.6
    name_type_prior: float = 0.3
    enter_prior: float = 2.2
    scroll_prior: float = 0.55
    confirm_prior: float = 1.2
    done_gain: float = 2.5
    evidence_weight: float = 0.8
    fail_alert_prior: float = 2.5
    fail_prior: float = 0.4
    fail_min_depth: int = 6
    code_alert_prior: float = 2.5  # the deep-search alert's advice to try the code agent (version 4)
    context_prior: float = 0.7
    keep_prior: float = 1.4
    unset_prior: float = 0.4
    unconfirmed_factor: float = 0.3
    jitter_px: float = 3.0
    miss_px: float = 30.0
    miss_rate: float = 0.08
    narrator_miss_rate: float = 0.05
    judge_shared_sigma: float = 0.15
    judge_item_sigma: float = 0.08
    malformed_rate: float = 0.02
