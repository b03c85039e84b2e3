"""Markdown text for the viewer: the run, each expansion's calls, the judge's scores and the reflections."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from alpha_trace.events import LLMCalled, NodeEvaluated, NodeExpanded, ReflectionMade, RunFinished, RunStarted

__all__ = ["fenced", "cell", "run_doc", "calls_doc", "expansion_doc", "system_prompts", "MIN_REPEAT", "Shown",
           "TextIndex"]

def _longest_ticks(text: str) -> int:
    """The longest run of three or more backticks in ``text`` (2 when there is none), found with
    ``str.find`` (prompts run to tens of kB; a regular expression walks every character)."""
    longest, at, size = 2, text.find("```"), len(text)
    while at >= 0:
        end = at + 3
        while end < size and text[end] == "`":
            end += 1
        longest = max(longest, end - at)
        at = text.find("```", end)
    return longest


def fenced(text: str, info: str = "text") -> str:
    """A fenced code block longer than any backtick run inside ``text``."""
    fence = "`" * (_longest_ticks(text) + 1)
    return f"{fence}{info}\n{text.rstrip()}\n{fence}"


def cell(text: Any) -> str:
    """Text safe inside one markdown table cell."""
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("\n", "<br>").strip() or " "


def _kv(data: Mapping[str, Any]) -> str:
    return " · ".join(f"`{k}={v}`" for k, v in data.items())


def run_doc(started: RunStarted | None, finished: RunFinished | None) -> str:
    """The run at a glance: task, config, options, and (once known) outcome and totals."""
    lines = ["# Run"]
    if started is not None:
        task = started.task
        lines += [f"**{task.get('id', '?')}** [{task.get('domain', '')}] — {task.get('instruction', '')}", "",
                  f"- run `{started.run_id}`, seed {started.seed}, expected steps {task.get('expected_steps', '?')}",
                  f"- config: {_kv(started.config)}", f"- options: {_kv(started.options)}"]
    if finished is not None:
        lines += ["", f"## Outcome: {finished.outcome} ({finished.stop_reason})",
                  f"- evaluator score: {finished.score}", f"- final path: {' › '.join(finished.final_path)}",
                  f"- final actions: {'; '.join(finished.final_actions) or 'none'}",
                  f"- totals: {_kv({k: v for k, v in finished.totals.items() if not isinstance(v, dict)})}"]
        if finished.error:
            lines.append(f"- error: {finished.error_detail or finished.error}")
    return "\n".join(lines) + "\n"


def system_prompts(calls: Iterable[LLMCalled]) -> dict[str, str]:
    """purpose -> the first system prompt seen for it (shown once, not in every call)."""
    out: dict[str, str] = {}
    for call in calls:
        if call.purpose not in out:
            text = _system(call)
            if text:
                out[call.purpose] = text
    return out


def _system(call: LLMCalled) -> str:
    return "\n".join(_texts(m) for m in call.messages if m.get("role") == "system")


def _texts(message: Mapping[str, Any]) -> str:
    content = message.get("content")
    if isinstance(content, str):
        return content
    return "\n".join(p.get("text", "") for p in content or () if isinstance(p, dict) and p.get("type") == "text")


def _content(message: Mapping[str, Any]) -> tuple[str, list[str]]:
    """A message's text parts joined (``_texts``) and its images as short labels: a screenshot by hash,
    a derived one (the narrator's marked screenshot or zoom crop, kept as a recipe) by its operation
    and source hash."""
    content = message.get("content")
    if isinstance(content, str):
        return content, []
    texts, out, listed = [], [], isinstance(content, list)
    for p in content or ():
        if not isinstance(p, dict):
            continue
        kind = p.get("type")
        if kind == "text":
            texts.append(p.get("text", ""))
        elif kind == "image" and listed:
            derived = p.get("derived")
            if isinstance(derived, dict) and isinstance(derived.get("from"), str):
                out.append(f"{derived.get('op')} of {derived['from'][:12]}")
            elif isinstance(p.get("sha256"), str):
                out.append(p["sha256"][:12])
    return "\n".join(texts), out


MIN_REPEAT = 160  # a prompt or prompt section at least this long is shown once, then referred to


class TextIndex:
    """Long texts seen so far, each with a value, looked up without hashing a whole text (a prompt runs
    to tens of kB and most are looked up once): by length and both ends, then compared in full."""

    __slots__ = ("_by_key",)
    _END = 48

    def __init__(self) -> None:
        self._by_key: dict[tuple[int, str, str], list[tuple[str, Any]]] = {}

    def get(self, text: str) -> Any:
        """The value kept for ``text``, or None."""
        for seen, value in self._by_key.get((len(text), text[:self._END], text[-self._END:]), ()):
            if seen == text:
                return value
        return None

    def put(self, text: str, value: Any) -> None:
        """Keep ``value`` for ``text`` (not seen before)."""
        self._by_key.setdefault((len(text), text[:self._END], text[-self._END:]), []).append((text, value))

    def __len__(self) -> int:
        return sum(map(len, self._by_key.values()))


@dataclass(slots=True)
class Shown:
    """What a recording's documents already show in full, and where: whole prompts (the K plan and
    ground samples of an expansion send the same one) and long prompt sections (the screen elements
    the reflection, the plans, the narrations and the judge all repeat). A later occurrence is shown
    as a reference to that place: a document's entity path and the heading of the call in it."""

    prompts: TextIndex = field(default_factory=TextIndex)  # prompt -> place
    sections: TextIndex = field(default_factory=TextIndex)  # body -> (its heading, place)


def _sections(text: str, where: str, seen: TextIndex) -> str:
    """The prompt with every long section ("## ..." to the next) already shown replaced by a reference
    to where it was shown. ``seen`` maps a section's body to its heading there and that place."""
    if len(text) < MIN_REPEAT:
        return text
    parts = text.split("\n## ")
    out = []
    for i, part in enumerate(parts):
        head, _, body = part.partition("\n")
        if len(body) >= MIN_REPEAT:  # keyed by the body: the same elements come under different headings
            first = seen.get(body)
            name = head if i == 0 else "## " + head
            if first is not None:
                out.append(f"{head} — same as in {first[1]}\n" if first[0] == name else
                           f"{head} — same as “{first[0]}” in {first[1]}\n")
                continue
            seen.put(body, (name, where))
        out.append(part)
    return "\n## ".join(out)


def _call(call: LLMCalled, systems: Mapping[str, str], shown: Shown, doc: str) -> str:
    usage = call.usage or {}
    where = f"{call.purpose} · sample {call.sample}" + (f" · step {call.chunk_step}" if call.chunk_step else "")
    head = f"### {where}" + (f" · attempt {call.attempt}" if call.attempt else "") + f" · {call.source}"
    meta = [f"`{call.model}`", f"{usage.get('prompt_tokens', 0)} → {usage.get('completion_tokens', 0)} tokens",
            *(f"{k} {v}" for k, v in call.params.items()), f"key `{call.key[:12]}`"]
    parts = [head, " · ".join(meta)]
    if call.error:
        parts.append(f"**error:** {call.error}")
    system, user, images = [], [], []
    for m in call.messages:
        if m.get("role") == "system":
            system.append(_texts(m))
        else:
            text, shown_images = _content(m)
            user.append(text)
            images += shown_images
    system_text = "\n".join(system)
    if system_text and systems.get(call.purpose) != system_text:
        parts += ["**system**", fenced(system_text)]
    prompt = "\n\n".join(user)
    place = f"{doc}, {where}" if doc else where
    first = shown.prompts.get(prompt) if len(prompt) >= MIN_REPEAT else None  # a short one: shown again
    if first is None:
        if len(prompt) >= MIN_REPEAT:
            shown.prompts.put(prompt, place)
        parts += ["**prompt**", fenced(_sections(prompt, place, shown.sections))]
    else:  # the same prompt as an earlier call: the K samples of a plan or a ground step
        parts.append(f"**prompt** — same as in {first}")
    if images:
        parts.append("images: " + ", ".join(f"`{h}`" for h in images))
    parts += ["**response**", fenced(call.response or "(empty)")]
    return "\n\n".join(parts)


def _calls(calls: Sequence[LLMCalled], systems: Mapping[str, str], shown: Shown | None, doc: str) -> list[str]:
    shown = Shown() if shown is None else shown
    return [_call(call, systems, shown, doc) for call in calls]


def calls_doc(title: str, calls: Sequence[LLMCalled], systems: Mapping[str, str], *,
              seen: Shown | None = None, doc: str = "") -> str:
    """A heading, then every call's prompt and answer (a long prompt or prompt section repeated is
    shown once, then referred to).

    Args:
        title: the document's heading.
        calls: the calls, in seq order.
        systems: purpose -> the system prompt shown elsewhere (left out here when the same).
        seen: the prompts and long prompt sections already shown, and where; shared across documents
            to show each once.
        doc: this document's entity path, named by later references to its sections.
    """
    return "\n\n".join([f"# {title}", *_calls(calls, systems, seen, doc)]) + "\n"


def expansion_doc(node: str, *, reflection: ReflectionMade | None = None, expansion: NodeExpanded | None = None,
                  evaluation: NodeEvaluated | None = None, actions: Mapping[str, str] | None = None,
                  calls: Sequence[LLMCalled] = (), systems: Mapping[str, str] | None = None,
                  seen: Shown | None = None, doc: str = "") -> str:
    """Everything about one expansion, in the order it happened: the reflection on the node, the K
    candidates (with the duplicates φ rejected and the judge's score and reason for each child), then
    every call (reflect, plan, ground, narrate, judge) with its prompt and answer."""
    actions = actions or {}
    where = f" (iteration {expansion.iteration})" if expansion is not None else ""
    out = [f"# Expansion of {node}{where}"]
    if reflection is not None:
        alerts = f" — alerts: **{', '.join(reflection.alerts)}**" if reflection.alerts else ""
        out.append(f"## Reflection: {reflection.case}{alerts}\n\n{reflection.text.strip() or '(empty)'}")
    if expansion is not None and expansion.abandoned:
        out.append(f"**abandoned:** {expansion.reason or 'a call was skipped'}")
    scores: dict[str, tuple[float, str, bool]] = {}
    if evaluation is not None:
        for i, child in enumerate(evaluation.children):
            scores[child] = (evaluation.scores[i] if i < len(evaluation.scores) else float("nan"),
                             evaluation.reasons[i] if i < len(evaluation.reasons) else "",
                             bool(evaluation.errors[i]) if i < len(evaluation.errors) else False)
    if expansion is not None and expansion.candidates:
        judge = f" · judge: {evaluation.judge}" if evaluation is not None else ""
        rows = [f"## Candidates{judge}", "", "| slot | action | result | score | judge's reason |",
                "|---|---|---|---|---|"]
        for c in expansion.candidates:
            result = (f"node {c.child}" if c.child else
                      f"duplicate of slot {c.duplicate_of}" if c.duplicate_of is not None else "dropped")
            score, reason, error = scores.get(c.child or "", (None, "", False))
            shown = "" if score is None else f"{score:+.3f}" + (" ⚠ unparseable" if error else "")
            rows.append(f"| {c.slot} | `{cell(actions.get(c.child or '', c.action))}` | {result} | {shown} | "
                        f"{cell(reason)} |")
        out.append("\n".join(rows))
    if calls:
        out += ["## Calls", *_calls(calls, systems or {}, seen, doc)]
        if systems:
            out.append("*system prompts are under `prompts/<purpose>`*")
    return "\n\n".join(out) + "\n"
