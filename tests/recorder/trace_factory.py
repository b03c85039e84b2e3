"""Builds realistic synthetic Agent Alpha runs (events and real PNG screenshots) for the recorder tests."""

from __future__ import annotations

import hashlib
import io
import math
import random
from dataclasses import dataclass, field
from pathlib import Path

from PIL import Image

from alpha_trace.events import (ActionExecuted, Backpropagated, Candidate, CandidateStat, Event, IterationFinished,
                                LLMCalled, NodeEvaluated, NodeExpanded, NodeSelected, NodeUpdate, ObservationCaptured,
                                ReflectionMade, RunFinished, RunStarted, SelectionStep)
from recorder import McapRecorder, Redactor


def png(seed: int, size: tuple[int, int] = (48, 32)) -> bytes:
    """A small real PNG whose pixels depend on ``seed`` (noise, so it does not compress to nothing)."""
    rng = random.Random(seed)
    img = Image.new("RGB", size, (rng.randrange(256), rng.randrange(256), rng.randrange(256)))
    px = img.load()
    for _ in range(size[0] * size[1] // 4):
        px[rng.randrange(size[0]), rng.randrange(size[1])] = (rng.randrange(256),) * 3
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass
class Run:
    events: list[Event] = field(default_factory=list)
    images: dict[str, bytes] = field(default_factory=dict)

    def write(self, path: Path, *, redact: Redactor | None = None, **kw: object) -> Path:
        """Write with McapRecorder as the search would: images first, flush after every iteration."""
        with McapRecorder(path, redact=redact or Redactor(), **kw) as rec:
            for e in self.events:
                for digest in _refs(e):
                    rec.put_image(digest, self.images[digest])
                rec.emit(e)
                if isinstance(e, IterationFinished):
                    rec.flush()
        return path


def _refs(e: Event) -> list[str]:
    from recorder import image_refs
    return image_refs(e)


_POOL = ["click(120, 40)", "write('alice')", "press('enter')", "click(300, 220)", "hotkey('ctrl', 'l')",
         "scroll(-3)", "double_click(88, 140)", "wait()", "done()", "fail()"]


def synthetic_run(iterations: int = 10, expansion: int = 3, seed: int = 7) -> Run:
    """A whole run: selection, K plan/ground calls, φ de-duplication, execution, narration, a joint
    judge, reflection, max backup, for ``iterations`` iterations; ``wait()`` leaves the screen as it
    was, so some screenshots repeat."""
    rng = random.Random(seed)
    run = Run()
    seq = 0

    def emit(cls: type[Event], it: int, **kw: object) -> None:
        nonlocal seq
        run.events.append(cls(seq=seq, iteration=it, **kw))
        seq += 1

    def shot(prefix: tuple[str, ...]) -> str:
        effective = tuple(a for a in prefix if a != "wait()")
        data = png(int(sha(repr(effective).encode())[:8], 16))
        run.images[sha(data)] = data
        return sha(data)

    tree: dict[str, dict] = {"1": {"prefix": (), "children": [], "q": 0.0, "n": 1, "terminal": False}}
    emit(RunStarted, 0, run_id="run-7f3a", task={"id": "sim-login-3", "instruction": "Log in as alice",
                                                  "environment": "sim", "domain": "sim"},
         config={"iterations": iterations, "expansion": expansion, "chunk": 1, "c": 0.5, "backup": "max",
                 "judge": "comparative", "seed": seed},
         options={"workers": 4, "out": "runs/sim-login-3.mcap"}, seed=seed,
         versions={"alpha_trace": "0.1.0", "python": "3.11.7"})
    emit(ObservationCaptured, 0, node="1", prefix=(), screenshot=shot(()), size=len(run.images[shot(())]),
         width=48, height=32, a11y_digest=sha(b"root"), a11y_text="[1] button 'Log in' (120, 40)")
    best = ("1",)
    for it in range(1, iterations + 1):
        node, path, steps = "1", ["1"], []
        while tree[node]["children"]:
            kids = tree[node]["children"]
            stats = []
            for k in kids:
                t = tree[k]
                ok = not t["terminal"]
                uct = t["q"] + 0.5 * math.sqrt(math.log(tree[node]["n"] + 1) / t["n"]) if ok else None
                stats.append(CandidateStat(node=k, q=t["q"], n=t["n"], q_max=t["q"], uct=uct, selectable=ok))
            choices = [s for s in stats if s.selectable]
            winner = max(choices, key=lambda s: s.uct).node if choices else None
            steps.append(SelectionStep(node=node, candidates=tuple(stats), winner=winner))
            if winner is None:
                break
            node = winner
            path.append(node)
        emit(NodeSelected, it, path=tuple(path), steps=tuple(steps), leaf=node)
        parent_shot = shot(tree[node]["prefix"])
        actions = rng.sample(_POOL[:8] if it < 6 else _POOL, expansion)
        actions[-1] = actions[0] if it % 3 == 0 else actions[-1]  # φ rejects a duplicate now and then
        for slot, purpose in [(s, p) for p in ("plan", "ground") for s in range(expansion)]:
            emit(LLMCalled, it, key=sha(f"{it}{purpose}{slot}".encode()), purpose=purpose, source="live",
                 model="gpt-5-mini", node=node, sample=slot, chunk_step=0, attempt=0,
                 messages=({"role": "system", "content": [{"type": "text", "text": f"You {purpose} GUI actions."}]},
                           {"role": "user", "content": [{"type": "text", "text": "Task: Log in as alice — ünïcode"},
                                                        {"type": "image", "sha256": parent_shot,
                                                         "media_type": "image/png"}]}),
                 params={"temperature": 1.0, "max_tokens": 512, "seed": rng.randrange(2**31)},
                 response=actions[slot] if purpose == "ground" else f"Plan: {actions[slot]}",
                 usage={"prompt_tokens": 900 + slot, "completion_tokens": 40}, latency_s=round(rng.random(), 3),
                 finish_reason="stop", error=None)
        cands, children, first = [], [], {}
        for slot, action in enumerate(actions):
            dup = first.get(action)
            child = None if dup is not None else f"{node}.{len(tree[node]['children']) + len(children) + 1}"
            first.setdefault(action, slot)
            cands.append(Candidate(slot=slot, action=action, key=action.replace(" ", ""), plan=f"Plan: {action}",
                                   duplicate_of=dup, child=child))
            if child:
                children.append((child, action))
        emit(NodeExpanded, it, node=node, candidates=tuple(cands))
        for child, action in children:
            prefix = tree[node]["prefix"] + (action,)
            tree[child] = {"prefix": prefix, "children": [], "q": 0.0, "n": 1, "terminal": action in ("done()", "fail()")}
            tree[node]["children"].append(child)
            after = shot(prefix)
            emit(ActionExecuted, it, node=child, step=0, action=action, valid=True, obs_before=parent_shot,
                 obs_after=after, reward=0.0, done=False, info={"url": "http://sim/login"}, duration_s=0.01)
            emit(ObservationCaptured, it, node=child, prefix=prefix, screenshot=after, size=len(run.images[after]),
                 width=48, height=32, a11y_digest=sha(repr(prefix).encode()), a11y_text=f"[1] text '{action}'")
            emit(LLMCalled, it, key=sha(f"narrate{child}".encode()), purpose="narrate", source="live",
                 model="gpt-5-mini", node=child, sample=0, chunk_step=0, attempt=0,
                 messages=({"role": "user", "content": [{"type": "image", "sha256": parent_shot},
                                                        {"type": "image", "sha256": after},
                                                        {"type": "text", "text": f"What did {action} do?"}]},),
                 params={"temperature": 0.0}, response=f"The action {action} changed the form.",
                 usage={"prompt_tokens": 1200, "completion_tokens": 30}, latency_s=0.2, finish_reason="stop",
                 error=None)
        scores = tuple(round(rng.uniform(-1, 1), 2) for _ in children)
        emit(LLMCalled, it, key=sha(f"judge{it}".encode()), purpose="judge", source="live", model="gpt-5-mini",
             node=node, sample=0, chunk_step=0, attempt=0,
             messages=({"role": "user", "content": [{"type": "image", "sha256": parent_shot}] +
                        [{"type": "image", "sha256": shot(tree[c]["prefix"])} for c, _ in children]},),
             params={"temperature": 0.0}, response=repr(list(scores)), usage={"prompt_tokens": 3000,
                                                                             "completion_tokens": 90},
             latency_s=0.5, finish_reason="stop", error=None)
        emit(NodeEvaluated, it, node=node, judge="comparative", children=tuple(c for c, _ in children), scores=scores,
             reasons=tuple(f"because {a}" for _, a in children), errors=tuple(False for _ in children))
        emit(ReflectionMade, it, node=node, case="on_track" if max(scores) > 0 else "off_track",
             text="The login form is filling in.", alerts=("deep_search",) if len(path) > 3 else ())
        for (c, _), s in zip(children, scores):
            tree[c]["q"] = s
        v_new = max(scores)
        updates = []
        for p in path:
            t = tree[p]
            q_after = max(t["q"], v_new) if p != "1" or t["n"] > 1 else v_new
            updates.append(NodeUpdate(node=p, q_before=t["q"], n_before=t["n"], q_after=q_after, n_after=t["n"] + 1))
            t["q"], t["n"] = q_after, t["n"] + 1
        emit(Backpropagated, it, node=node, value=v_new, updates=tuple(updates))
        best_child = max((c for c, _ in children), key=lambda c: tree[c]["q"])
        if tree[best_child]["q"] >= tree[best[-1]]["q"] or best[-1] == "1":
            best = tuple(path) + (best_child,)
        emit(IterationFinished, it, tree_size=len(tree), best_value=tree[best[-1]]["q"], best_path=best)
    emit(RunFinished, iterations, outcome="failure", stop_reason="budget", score=0.0, final_path=best,
         final_actions=tuple(tree[best[-1]]["prefix"]),
         totals={"calls": sum(isinstance(e, LLMCalled) for e in run.events), "tokens": 123456, "wall_s": 42.5})
    return run
