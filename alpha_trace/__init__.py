"""alpha-trace: the Agent Alpha search, its event stream, LLM and environment protocols.

What a user imports (``__all__``); each name is imported from its module on first use, so
``import alpha_trace`` stays light::

    from alpha_trace import SearchConfig, resolve_task, run_search, ScriptedModel, ListSink

    result = run_search(resolve_task("sim/os/never-blank-screen"), SearchConfig(), ScriptedModel(), ListSink())
"""

from __future__ import annotations

__version__ = "0.1.0"  # before the import below: modules it loads read it

from alpha_trace.lazy import lazy_attributes  # noqa: E402

_MODULES = {
    # the built-in agent
    "alpha_trace.runner": ("run_search",),
    "alpha_trace.config": ("SearchConfig", "RunOptions"),
    "alpha_trace.search.agent": ("SearchResult",),
    "alpha_trace.tasks": ("list_tasks", "resolve_task", "environment_factory"),
    "alpha_trace.llm.scripted": ("ScriptedModel",),
    "alpha_trace.llm.openai_client": ("OpenAIClient",),
    "alpha_trace.llm.factory": ("client_from_spec",),
    # your own agent, recorded into any sink (recorder.record writes the file)
    "alpha_trace.recording": ("Recording", "UnknownNodeError", "Slot"),
    "alpha_trace.llm.chat": ("ChatClient", "ChatCallFailed", "ChatCallSkipped"),
    # the protocols and their values
    "alpha_trace.env": ("TaskSpec", "Observation", "StepResult", "Environment"),
    "alpha_trace.code.programs": ("CodeEnvironment", "CodeSurface", "CodeRun"),
    "alpha_trace.llm.types": ("LLMClient", "LLMRequest", "LLMResponse"),
    "alpha_trace.sink": ("EventSink", "ListSink"),
    # the events
    "alpha_trace.events": ("Event", "RunStarted", "ObservationCaptured", "NodeSelected", "LLMCalled", "NodeExpanded",
                           "ActionExecuted", "CodeExecuted", "NodeEvaluated", "ReflectionMade", "Backpropagated", "IterationFinished",
                           "RunFinished", "Candidate", "CandidateStat", "SelectionStep", "NodeUpdate"),
    # errors
    "alpha_trace.errors": ("AlphaTraceError", "UsageError", "ConfigError", "LLMError"),
}
__all__ = ["__version__", *(name for names in _MODULES.values() for name in names)]

__getattr__, __dir__ = lazy_attributes("alpha_trace", _MODULES, globals())
