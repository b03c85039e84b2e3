"""Recording: the events of any agent loop (linear, best-of-N, a tree search of one's own, the built-in
search itself), handed to a sink, so every reader of a trace (tables, ``info``, ``view``, ``explain``,
``diff``, the cassette) reads it.

``Recording`` has two layers. The agent-level calls say what the agent did and the recording works
out the rest (node ids, steps, the final path):

- starting -> ``RunStarted`` (the task, the agent's config as given, ``options`` with
  ``recorded_with: "record"``), and the root node ``1``;
- ``observe(screenshot, a11y=...)`` -> ``ObservationCaptured`` of the current node (the screenshot
  stored once, by sha256), and, for a node just made by ``act``, its ``ActionExecuted``;
- ``act(action, parent=...)`` -> ``NodeExpanded`` of the parent with one candidate, the new child
  (ids as the tree's: ``1.2`` is the second child of ``1``); the child becomes the current node;
- each call through ``llm(client)`` -> ``LLMCalled`` at the current node, failures included;
- ``score(node, value, reason)`` -> ``NodeEvaluated`` of that node by the agent's own judge;
- ``finish(outcome, score)`` -> ``RunFinished`` with the final path (the current node's).

There an iteration is the agent's step: it begins with the first call or action after the previous
step's action and ends (``IterationFinished``, then a flush: what was recorded survives a crash)
when the next one begins, or at ``finish``.

The event-level calls, named in the past tense, record one event each with every field given; the
agent-level calls are made of them, and a tree search uses them directly (the built-in one does,
from ``Recording.builtin_search``): ``observed``, ``called``, ``executed`` (also inside a parallel
branch), ``selected``, ``expanded``, ``abandoned``, ``evaluated``, ``reflected``, ``backed_up``,
``begin_iteration``/``end_iteration``, ``run_finished``, ``flush``; ``emit(kind, **fields)`` records
an event of any kind, a new one included. ``with rec.slots(n) as slots:`` gives a parallel step's
``n`` branches a ``Slot`` each (``observed``, ``called``, ``executed``, ``emit``, ``image``, from any
thread), recorded slot by slot when the block ends, so replays compare event for event whatever
order the threads finish in. Everything else is thread-safe and recorded in the order it happens.
"""

from alpha_trace.recording._recording import Recording
from alpha_trace.recording._run import OUTCOMES, RECORDED_WITH, own_agent_run
from alpha_trace.recording._writes import RecordingFinishedError, Slot, UnknownNodeError

__all__ = ["Recording", "Slot", "UnknownNodeError", "RecordingFinishedError", "RECORDED_WITH", "OUTCOMES",
           "own_agent_run"]
