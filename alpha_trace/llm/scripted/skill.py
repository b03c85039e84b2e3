"""The scripted model's skill and noise model, frozen before anything is measured against it.

The model is task-agnostic: it reads only the prompt text (instruction, element lists, history,
reflection, change reports) and draws every random choice from a generator seeded by the call's
content (its derived seed, purpose and sample), so the same request always gets the same answer.

Version 1 is frozen as of the first session's end (2026-12-14). Its last changes that session, made
against the sim sweep: look-alike groups weigh as one element, app names are context, selected list
items and typed search text do not count as settings, remembered steps earn done() at most 0.4.
Any further change bumps NOISE_MODEL_VERSION, says why in its commit, and re-records sample_runs/.

Noise model (version 1):
- planning: a softmax (temperature ``plan_temperature``) over step scores built from word overlap
  between the instruction and element names, plus small priors for navigation words ("Settings",
  "Menu"), text fields when there is text to type, scrolling when a target is not visible, and
  done when the targets look realised; with probability ``distractor_rate`` it picks any step.
- grounding: the element's centre plus Gaussian jitter of ``jitter_px``; with probability
  ``miss_rate`` the jitter is ``miss_px`` (a click that may land on nothing or on a neighbour).
- narration: an exact element-list diff, except that with probability ``narrator_miss_rate`` one
  reported change is dropped.
- comparative judge: a progress score per candidate, plus noise shared by all siblings of the call
  (``judge_shared_sigma``, which cannot change their order) and a smaller per-candidate noise
  (``judge_item_sigma``); with probability ``malformed_rate`` the answer has the wrong length.
- independent judge: the same progress score, but each call alone: per-call noise
  ``independent_sigma`` and overconfidence (``tanh(independent_gain * score)``), the range
  instability that comparative judging is meant to remove.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Skill", "NOISE_MODEL_VERSION"]

NOISE_MODEL_VERSION = 1


@dataclass(frozen=True, slots=True, kw_only=True)
class Skill:
    plan_temperature: float = 0.35
    distractor_rate: float = 0.15
    base_prior: float = 0.05
    nav_prior: float = 0.35
    field_prior: float = 0.6
    type_prior: float = 1.6
    name_type_prior: float = 0.8
    enter_prior: float = 1.0
    scroll_prior: float = 0.55
    confirm_prior: float = 1.2
    done_gain: float = 2.5
    evidence_weight: float = 0.8
    fail_alert_prior: float = 2.5
    fail_prior: float = 0.4
    fail_min_depth: int = 6
    jitter_px: float = 3.0
    miss_px: float = 30.0
    miss_rate: float = 0.08
    narrator_miss_rate: float = 0.05
    judge_shared_sigma: float = 0.15
    judge_item_sigma: float = 0.08
    independent_sigma: float = 0.25
    independent_gain: float = 1.6
    malformed_rate: float = 0.02
