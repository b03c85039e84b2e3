"""Evaluation: narration, then the comparative judge (one joint call) or the independent judge."""

from __future__ import annotations

import re

from alpha_trace.derived import DerivedImage, mark_recipe, zoom_recipe
from alpha_trace.marks import last_point
from alpha_trace.recording import Recording, Slot
from alpha_trace.search.calls import CallSkipped
from alpha_trace.search.context import RunContext
from alpha_trace.search.expansion import _first_failure
from alpha_trace.search.judging import parse_scores
from alpha_trace.search.messages import history_text, independent_prompt, judge_prompt, narrate_prompt
from alpha_trace.tree import Node

__all__ = ["narrate", "judge", "parse_facts"]

_ANSWER = re.compile(r"\(answer\)(.*)", re.S | re.I)


def parse_facts(text: str) -> str:
    """The narrator's list of changes (the part after ``(answer)``), or the whole text."""
    m = _ANSWER.search(text or "")
    body = (m.group(1) if m else text or "").replace("(answer)", "").strip()
    return body


def narrate(ctx: RunContext, leaf: Node, children: list[tuple[int, Node]]) -> CallSkipped | None:
    """One narrator call per child, in parallel: before screenshot with the marks, the after screenshot
    and a zoomed crop around the last pointer action. The marked and zoomed images go by their
    recipes (alpha_trace.derived): nothing is drawn unless a live model is sent the pixels."""
    before = ctx.shot(leaf.screenshot)

    def one(index: int, buf: Slot) -> None:
        slot, child = children[index]
        after = ctx.shot(child.screenshot)
        point = last_point(child.actions)
        zoom = DerivedImage(zoom_recipe(child.screenshot, point), after[1]) if point else None
        marks = mark_recipe(leaf.screenshot, child.actions)
        marked = DerivedImage(marks, before[1]) if marks is not None else before
        told = child.actions + ((child.code,) if child.code else ())  # a code agent's report beside its call
        messages, images = narrate_prompt(told, leaf.a11y, child.a11y, marked, after, zoom)
        resp = ctx.caller.call(buf, purpose="narrate", node=leaf.id, sample=slot, chunk_step=0,
                               messages=messages, images=images)
        child.facts = parse_facts(resp.text)

    return _first_failure(ctx.parallel(one, list(range(len(children)))))


def _scored(ctx: RunContext, out: Recording | Slot, leaf: Node, sample: int, prompt, count: int) -> tuple[list[float], bool]:
    """One judge call with one retry on an unusable answer; 0.0 with the error flag after that."""
    messages, images = prompt
    for attempt in (0, 1):
        resp = ctx.caller.call(out, purpose="judge", node=leaf.id, sample=sample, chunk_step=0,
                               messages=messages, images=images, attempt=attempt)
        scores = parse_scores(resp.text, count)
        if scores is not None:
            return scores, False
    return [0.0] * count, True


def judge(ctx: RunContext, leaf: Node, children: list[tuple[int, Node]]) -> CallSkipped | tuple[list[float], list[bool]]:
    """Score the new siblings; emits NodeEvaluated. Both judges get the same facts (history, narration,
    element lists, screenshots): comparative scores them in one joint call, independent one call each."""
    parent_png = ctx.shot(leaf.screenshot)
    kind = ctx.config.judge
    history = history_text(ctx.tree.path(leaf.id))
    if kind == "comparative":
        prompt = judge_prompt(ctx.task.instruction, history, leaf, parent_png,
                              [(ch, ctx.shot(ch.screenshot)) for _s, ch in children])
        scores, error = _scored(ctx, ctx.rec, leaf, 0, prompt, len(children))
        errors = [error] * len(children)
    else:
        def one(index: int, buf: Slot) -> tuple[float, bool]:
            slot, child = children[index]
            prompt = independent_prompt(ctx.task.instruction, history, leaf, parent_png, child,
                                        ctx.shot(child.screenshot))
            values, err = _scored(ctx, buf, leaf, slot, prompt, 1)
            return values[0], err

        results = ctx.parallel(one, list(range(len(children))))
        failure = _first_failure(results)
        if failure is not None:
            return failure
        scores = [r[0] for r in results]  # type: ignore[index]
        errors = [r[1] for r in results]  # type: ignore[index]
    ctx.rec.evaluated(leaf.id, kind, [ch.id for _s, ch in children], scores, [ch.facts for _s, ch in children], errors)
    return scores, errors
