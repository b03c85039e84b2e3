"""Building each purpose's prompt from the templates: text, plus images referenced by hash or by recipe."""

from __future__ import annotations

from typing import Any

from alpha_trace.derived import DerivedImage, ImageTable
from alpha_trace.llm.types import message
from alpha_trace.prompting import render
from alpha_trace.tree import Node

__all__ = ["Prompt", "Shot", "plan_prompt", "ground_prompt", "narrate_prompt", "judge_prompt", "independent_prompt",
           "reflect_prompt", "history_text"]

Prompt = tuple[tuple[dict[str, Any], ...], ImageTable]
Shot = tuple[str, bytes]  # a screenshot as (sha256, PNG bytes): the search hashes each one once, when it is seen


def _with_images(system: str, user: str, images: list[Shot | DerivedImage]) -> Prompt:
    """Screenshots go by the sha256 of their bytes, derived images (marks, zoom) by their recipe."""
    parts: list[Any] = [user]
    table = ImageTable()
    for image in images:
        if isinstance(image, DerivedImage):
            parts.append(table.add_derived(image))
        else:
            digest, data = image
            parts.append(table.add_source(data, digest))
    return (message("system", system), message("user", *parts)), table


def history_text(path: list[Node], pending: tuple[str, ...] = ()) -> str:
    """The steps from the root to the current state; depends on the path alone."""
    lines = []
    for node in path[1:]:
        effect = node.facts.strip().replace("\n", "; ") if node.facts else "no report"
        intent = f" [{node.intent}]" if node.intent else ""
        lines.append(f"{node.depth}. {' ; '.join(node.actions)}{intent} -> {effect}")
    for action in pending:
        lines.append(f"{len(path)}. {action} -> (in this step)")
    return "\n".join(lines) if lines else "none yet"


def plan_prompt(instruction: str, history: str, reflection: str, alerts: str, a11y: str, screenshot: Shot,
                code: str = "") -> Prompt:
    """``code``: the code-agent section (alpha_trace.code.texts.planner_section)."""
    block = render("reflection_block", reflection=reflection) + "\n" if reflection else ""
    user = render("plan_user", instruction=instruction, history=history, reflection=block, alerts=alerts, a11y=a11y,
                  code=code)
    return _with_images(render("plan_system"), user, [screenshot])


def ground_prompt(plan: str, a11y: str, screenshot: Shot) -> Prompt:
    return _with_images(render("ground_system"), render("ground_user", plan=plan, a11y=a11y), [screenshot])


def narrate_prompt(actions: tuple[str, ...], before_a11y: str, after_a11y: str, marked: Shot | DerivedImage,
                   after: Shot, zoom: DerivedImage | None) -> Prompt:
    user = render("narrate_user", actions="\n".join(actions), before=before_a11y, after=after_a11y,
                  zoom_note=", then an enlarged crop around the last pointer action" if zoom else "")
    return _with_images(render("narrate_system"), user, [marked, after] + ([zoom] if zoom else []))


def judge_prompt(instruction: str, history: str, parent: Node, parent_png: Shot,
                 children: list[tuple[Node, Shot]]) -> Prompt:
    blocks = "".join(_candidate(i + 1, ch) + "\n" for i, (ch, _png) in enumerate(children))
    user = render("judge_user", instruction=instruction, history=history, before=parent.a11y, count=len(children),
                  candidates=blocks)
    return _with_images(render("judge_system"), user, [parent_png] + [png for _ch, png in children])


def _candidate(index: int, child: Node) -> str:
    return render("judge_candidate", index=index, actions=" ; ".join(child.actions),
                  facts=child.facts.strip() or "- no report", after=child.a11y)


def independent_prompt(instruction: str, history: str, parent: Node, parent_png: Shot, child: Node,
                       child_png: Shot) -> Prompt:
    """The comparative judge's facts (history, narration, elements) for one child alone."""
    user = render("independent_user", instruction=instruction, history=history, before=parent.a11y,
                  candidate=_candidate(1, child))
    return _with_images(render("independent_system"), user, [parent_png, child_png])


def reflect_prompt(instruction: str, path: str, weaker: str, a11y: str, screenshot: Shot) -> Prompt:
    user = render("reflect_user", instruction=instruction, path=path, weaker=weaker, a11y=a11y)
    return _with_images(render("reflect_system"), user, [screenshot])
