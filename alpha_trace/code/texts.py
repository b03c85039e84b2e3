"""The code agent's texts: the planner's code-agent section, the deep-search hint, the code prompt, and
reading a code answer back into a program or a DONE line."""

from __future__ import annotations

import re
from dataclasses import dataclass

from alpha_trace.code.programs import CodeSurface
from alpha_trace.llm.types import message
from alpha_trace.prompting import render

__all__ = ["planner_section", "alert_hint", "code_prompt", "CodeAnswer", "read_answer", "step_text",
           "PROMPT_OUTPUT_CHARS"]

PROMPT_OUTPUT_CHARS = 4000  # of each earlier output in the next code call's prompt
_BLOCK = re.compile(r"```([\w+-]*)[ \t]*\n(.*?)```", re.S)
_DONE = re.compile(r"^\s*DONE\s*:?\s*(.*)$", re.M)


def planner_section(surface: CodeSurface | None) -> str:
    """The plan prompt's code-agent section: the offer where the environment has a surface, else the
    sentence that there is none."""
    if surface is None:
        return render("code_none") + "\n"
    return render("code_offer", summary=surface.summary) + "\n"


def alert_hint(surface: CodeSurface | None, tried: bool) -> str:
    """The deep-search alert's extra line: try the code agent, where there is one and the path has not."""
    return render("code_alert") if surface is not None and not tried else ""


def step_text(step: int, language: str, program: str, exit_status: int | None, stdout: str, stderr: str,
              limit: str = "") -> str:
    """One earlier step as the next code call reads it."""
    if not program:
        return f"### Step {step + 1}\n(no program)\n{stderr or 'the answer held no program'}\n"
    cut = f" (stopped early: {limit} limit)" if limit else ""
    out, err = (_shown(t.strip()) or "(empty)" for t in (stdout, stderr))
    return (f"### Step {step + 1}\n```{language}\n{program.strip()}\n```\nexit status {exit_status}{cut}\n"
            f"stdout:\n{out}\nstderr:\n{err}\n")


def _shown(text: str) -> str:
    """An earlier output as the next call reads it: its first PROMPT_OUTPUT_CHARS (the trace keeps the rest)."""
    if len(text) <= PROMPT_OUTPUT_CHARS:
        return text
    return text[:PROMPT_OUTPUT_CHARS] + f"\n[... {len(text) - PROMPT_OUTPUT_CHARS} more characters not shown]"


def code_prompt(surface: CodeSurface, instruction: str, task: str, history: list[str]) -> tuple[dict, ...]:
    """The messages of one code call (text only: the code agent does not see the screen)."""
    system = render("code_system", surface=surface.summary, manual=surface.manual,
                    languages=", ".join(surface.languages))
    user = render("code_user", instruction=instruction, task=task, history="\n".join(history) or "none yet")
    return (message("system", system), message("user", user))


@dataclass(frozen=True, slots=True, kw_only=True)
class CodeAnswer:
    program: str = ""
    language: str = ""
    done: bool = False
    summary: str = ""


def read_answer(text: str, surface: CodeSurface) -> CodeAnswer:
    """The program (the first code block; an untagged or unknown tag means the surface's first language)
    and whether the answer declared the job done (a DONE: line outside the block)."""
    text = text or ""
    block = _BLOCK.search(text)
    program, language = "", ""
    if block is not None:
        tag = block.group(1).lower()
        language = tag if tag in surface.languages else surface.languages[0]
        program = block.group(2).strip()
    rest = _BLOCK.sub("", text)
    done = _DONE.search(rest)
    return CodeAnswer(program=program, language=language, done=done is not None,
                      summary=done.group(1).strip() if done else "")
