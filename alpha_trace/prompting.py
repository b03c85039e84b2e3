"""Prompt templates: files under alpha_trace/prompts/, loaded once and filled by name."""

from __future__ import annotations

import functools
from importlib import resources

__all__ = ["template", "render", "TEMPLATE_NAMES"]

TEMPLATE_NAMES = (
    "plan_system", "plan_user", "reflection_block", "alert_deep", "alert_infeasible",
    "ground_system", "ground_user", "narrate_system", "narrate_user",
    "judge_system", "judge_user", "judge_candidate", "independent_system", "independent_user",
    "reflect_system", "reflect_user", "code_system", "code_user", "code_offer", "code_none", "code_alert",
)


@functools.cache
def template(name: str) -> str:
    """The raw text of one template."""
    if name not in TEMPLATE_NAMES:
        raise KeyError(f"unknown prompt template {name!r}")
    return resources.files("alpha_trace").joinpath("prompts", f"{name}.md").read_text(encoding="utf-8")


def render(name: str, **fields: object) -> str:
    """Fill a template's ``{placeholders}``; a missing field raises KeyError naming it."""
    return template(name).format_map(fields).strip() + "\n"
