"""Agent Alpha: the search loop. Each phase is its own function; the loop only sequences them."""

from __future__ import annotations

import math
import uuid
from dataclasses import dataclass
from typing import Callable

from alpha_trace import __version__
from alpha_trace.code.programs import surface_of
from alpha_trace.config import RunOptions, SearchConfig
from alpha_trace.env import Environment, TaskSpec
from alpha_trace.errors import failure_texts
from alpha_trace.llm.types import LLMClient
from alpha_trace.recording import Recording
from alpha_trace.search.backup import backpropagate
from alpha_trace.search.calls import Caller, CallSkipped
from alpha_trace.search.context import EnvPool, RunContext
from alpha_trace.search.evaluation import judge, narrate
from alpha_trace.search.expansion import admit, execute, propose, record_observation, reflect
from alpha_trace.search.outcome import stuck_reason
from alpha_trace.search.selection import select
from alpha_trace.sink import EventSink
from alpha_trace.tree import Node, Tree

__all__ = ["AgentAlpha", "SearchResult", "STOP_REASONS", "OUTCOMES"]

STOP_REASONS = ("accepted", "exhausted", "depth_limit", "budget", "error", "interrupted")
OUTCOMES = ("success", "failure", "error", "unknown")


@dataclass(frozen=True, slots=True, kw_only=True)
class SearchResult:
    outcome: str
    stop_reason: str
    score: float | None
    final_path: tuple[str, ...]
    final_actions: tuple[str, ...]
    iterations: int
    nodes: int
    llm_calls: int
    tokens: int
    wall_s: float
    abandoned: int
    error: str | None = None


class AgentAlpha:
    """Runs one search over one task and records its events to a sink (through ``Recording``)."""

    def __init__(self, *, task: TaskSpec, config: SearchConfig, client: LLMClient,
                 env_factory: Callable[[], Environment], sink: EventSink, options: RunOptions | None = None,
                 run_id: str | None = None, versions: dict[str, str] | None = None) -> None:
        self.task, self.config, self.client, self.env_factory, self.sink = task, config, client, env_factory, sink
        self.options = options or RunOptions()
        self.run_id = run_id or uuid.uuid4().hex
        self.versions = {"alpha_trace": __version__, **(versions or {})}
        self.tree: Tree | None = None

    def run(self) -> SearchResult:
        cfg = self.config
        # The environments first: RunStarted records the code surface the planner will be told of. A reset
        # that fails (or is interrupted) is raised again once RunStarted is out, and ends the run as an error.
        envs, failure = _reset_pool(self.env_factory, self.options.workers, self.task, cfg.seed)
        surface = surface_of(envs.all[0]) if envs.all else None
        rec = Recording.builtin_search(self.sink, run_id=self.run_id, task=_task_dict(self.task), config=cfg.to_dict(),
                                       options=self.options.to_dict(), seed=cfg.seed, versions=self.versions,
                                       code_surface=surface.to_dict() if surface else {})
        caller = Caller(self.client, cfg.seed, max_failures=self.options.max_call_failures)
        ctx = RunContext(task=self.task, config=cfg, caller=caller, envs=envs, rec=rec, workers=self.options.workers,
                         code_surface=surface)
        self.tree = ctx.tree
        stop, error, detail, abandoned = "budget", None, None, 0
        try:
            if failure is not None:
                raise failure
            root = ctx.tree.root
            obs = ctx.envs.first_observation
            assert obs is not None
            root.screenshot = record_observation(ctx, rec, root.id, (), obs)
            root.a11y = obs.a11y_tree
            for _ in range(cfg.iterations):
                rec.begin_iteration()
                stop_now, was_abandoned = self._iterate(ctx)
                abandoned += was_abandoned
                self._finish_iteration(ctx)
                ctx.caller.check()  # a dead endpoint or a refused key ends the run (EndpointDown, ModelRejected)
                if stop_now:
                    stop = stop_now
                    break
            ctx.caller.check(stop)  # a search that stops right after failed calls stopped because of them
            leaf = ctx.scores.final_leaf(ctx.tree, ctx.config.accept)
            score = self._evaluate(ctx, leaf)
            if math.isnan(score):  # a recorded environment asked about a path it never evaluated
                outcome, score = "unknown", None
            else:
                outcome = "success" if score >= 1.0 else "failure"
        except Exception as exc:  # any failure ends the run as an error, with what was recorded kept
            (error, detail), stop, outcome, score = failure_texts(exc), "error", "error", None
            leaf = ctx.tree.root
        except KeyboardInterrupt:  # Ctrl-C: recorded as an interrupted run, which `alpha-trace resume` continues
            stop, error, detail, outcome, score = "interrupted", "interrupted (Ctrl-C)", None, "error", None
            leaf = ctx.tree.root
            ctx.caller.interrupt()  # no new call starts; calls under way are not waited for
        finally:
            ctx.close(wait=stop != "interrupted")
        finished = rec.run_finished(outcome, stop_reason=stop, score=score, final_path=ctx.tree.path_ids(leaf.id),
                                    final_actions=leaf.prefix, error=error, error_detail=detail, nodes=len(ctx.tree),
                                    abandoned=abandoned)
        totals = rec.totals
        return SearchResult(
            outcome=outcome, stop_reason=stop, score=score, final_path=finished.final_path,
            final_actions=leaf.prefix, iterations=rec.iteration, nodes=len(ctx.tree), llm_calls=totals.calls,
            tokens=totals.prompt_tokens + totals.completion_tokens, wall_s=finished.totals["wall_s"],
            abandoned=abandoned, error=detail or error,
        )

    # ---- one iteration ---------------------------------------------------------------
    def _iterate(self, ctx: RunContext) -> tuple[str | None, int]:
        """One iteration, the paper's: select a node by Alpha-UCT, expand it once (judge, back up).
        With ``dive`` the iteration goes on down the best new child until that child is a terminal,
        is valued at most ``dive_floor``, or sits at ``max_depth``.
        Returns (stop reason or None, number of abandoned expansions)."""
        cfg = ctx.config
        sel = select(ctx.tree, cfg.c, cfg.backup, cfg.max_depth)
        ctx.rec.selected(sel.path, sel.steps, sel.leaf)
        if sel.leaf is None:
            return stuck_reason(ctx.tree, cfg.max_depth), 0
        leaf = ctx.tree[sel.leaf]
        while True:
            children = self._expand(ctx, leaf)
            if children is None:
                return None, 1
            if any(ch.terminal and ch.value >= cfg.accept for ch in children):
                return "accepted", 0
            if cfg.oracle_stop and self._oracle(ctx, children):
                return "accepted", 0
            if not cfg.dive:
                return None, 0
            best = max(children, key=lambda ch: ch.value)
            if best.terminal or best.value <= cfg.dive_floor or best.depth >= cfg.max_depth:
                return None, 0
            leaf = best

    def _expand(self, ctx: RunContext, leaf: Node) -> list[Node] | None:
        """Reflect, propose, de-duplicate, execute, narrate, judge, back up. None when abandoned."""
        cfg = ctx.config
        try:
            guidance = reflect(ctx, leaf)
            proposals = propose(ctx, leaf, guidance)
            if isinstance(proposals, CallSkipped):
                raise proposals
            admitted = admit(ctx, leaf, proposals)
            failure = execute(ctx, leaf, admitted, guidance)
            if failure is not None:
                raise failure
            children = [(p.slot, node) for p, node in admitted]
            failure = narrate(ctx, leaf, children)  # both judges read the narrator's facts
            if failure is not None:
                raise failure
            judged = judge(ctx, leaf, children)
            if isinstance(judged, CallSkipped):
                raise judged
        except CallSkipped as skipped:
            self._abandon(ctx, leaf, skipped)
            return None
        scores, _errors = judged
        for (_slot, child), v in zip(children, scores):
            child.value, child.q, child.n, child.vmax = v, v, 1, v
            ctx.scores.scored(child)
        v_new, updates = backpropagate(ctx.tree, leaf.id, list(scores), cfg.backup)
        ctx.rec.backed_up(leaf.id, v_new, updates)
        ctx.rec.flush()  # an iteration may hold many expansions: keep each one durable
        return [ch for _s, ch in children]

    def _abandon(self, ctx: RunContext, leaf: Node, skipped: CallSkipped) -> None:
        for child_id in list(leaf.children):
            del ctx.tree.nodes[child_id]
        leaf.children.clear()
        leaf.expanded = False
        leaf.abandoned = True
        ctx.rec.abandoned(leaf.id, skipped.reason)

    def _finish_iteration(self, ctx: RunContext) -> None:
        leaf = ctx.scores.final_leaf(ctx.tree, ctx.config.accept)
        ctx.rec.end_iteration(tree_size=len(ctx.tree), best_value=ctx.scores.best_value(),
                              best_path=ctx.tree.path_ids(leaf.id))

    def _evaluate(self, ctx: RunContext, leaf: Node) -> float:
        """The task's evaluator, once, on the final path (restored first)."""
        with ctx.envs.lease() as env:
            env.restore(leaf.prefix)
            return float(env.evaluate())

    def _oracle(self, ctx: RunContext, children: list[Node]) -> bool:
        """oracle_stop (upper-bound studies only): the evaluator may end the search."""
        for child in children:
            if child.terminal and self._evaluate(ctx, child) >= 1.0:
                child.value = max(child.value, ctx.config.accept)
                ctx.scores.scored(child)
                return True
        return False


def _reset_pool(factory: Callable[[], Environment], workers: int, task: TaskSpec,
                seed: int) -> tuple[EnvPool, BaseException | None]:
    """One reset environment per worker, or an empty pool and what went wrong (raised again by ``run``)."""
    try:
        return EnvPool(factory, workers, task, seed), None
    except (Exception, KeyboardInterrupt) as exc:
        return EnvPool(factory, 0, task, seed), exc


def _task_dict(task: TaskSpec) -> dict:
    return {"id": task.id, "instruction": task.instruction, "environment": task.environment, "domain": task.domain,
            "difficulty": task.difficulty, "expected_steps": task.expected_steps, "feasible": task.feasible}
