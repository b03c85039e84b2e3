"""Each package's public surface is a written list (httpx's test_exported_members): what a user imports,
and nothing else. A name added to or dropped from a package's ``__all__`` changes this file too."""

from __future__ import annotations

import importlib

import pytest

EXPORTED = {
    "alpha_trace": [
        "__version__",
        # the built-in agent
        "run_search", "SearchConfig", "RunOptions", "SearchResult", "list_tasks", "resolve_task",
        "environment_factory", "ScriptedModel", "OpenAIClient", "client_from_spec",
        # your own agent, recorded into any sink (recorder.record writes the file)
        "Recording", "ChatClient", "ChatCallFailed", "ChatCallSkipped", "UnknownNodeError",
        # a tree search of your own: a parallel branch, and the records inside the events
        "Slot", "Candidate", "CandidateStat", "SelectionStep", "NodeUpdate",
        # the protocols and their values
        "TaskSpec", "Observation", "StepResult", "Environment", "CodeEnvironment", "CodeSurface", "CodeRun",
        "LLMClient", "LLMRequest", "LLMResponse",
        "EventSink", "ListSink",
        # the events
        "Event", "RunStarted", "ObservationCaptured", "NodeSelected", "LLMCalled", "NodeExpanded", "ActionExecuted",
        "CodeExecuted", "NodeEvaluated", "ReflectionMade", "Backpropagated", "IterationFinished", "RunFinished",
        # errors
        "AlphaTraceError", "UsageError", "ConfigError", "LLMError",
    ],
    "recorder": [
        "record", "McapRecorder", "Redactor",
        "TraceReader", "TraceInfo", "recover", "RecoveryReport", "export_foxglove", "import_osworld", "ImportedTrace",
        "nodes_frame", "calls_frame", "iterations_frame", "selections_frame", "runs_frame", "stats_frame",
        "SCHEMA_VERSION",
        "TraceError", "TraceNotFoundError", "NotATraceError", "NotMcapError", "UnsupportedSchemaError",
        "TruncatedTraceError", "CorruptTraceError", "TraceWarning", "TruncatedTraceWarning", "OSWorldImportError",
    ],
    "replay": [
        "cassette", "Cassette", "recorded_environment", "GoldenRun",
        "replay_trace", "ReplayResult", "check_trace", "check_traces", "CheckResult", "diff_traces", "TraceDiff",
        "Divergence", "first_divergence", "resume_trace", "rerecord", "OnMiss", "EnvMode", "CoverageReport",
        "ReplayError", "CacheMiss", "EnvironmentMiss", "NotReplayableError",
    ],
    "replay.sweep": [
        "SweepOptions", "sweep", "run_sweep", "replay_jobs", "live_jobs", "SweepResult", "SweepInterrupted",
        "grid_cells", "cell_of", "Cell", "Executor", "LocalExecutor", "RayExecutor",
        "COLUMNS", "results_frame", "ResultStore", "cell_table", "domain_table", "delta_table",
        "GridError", "TraceSourceError", "SweepBusyError",
    ],
    "recorder.importers": [
        "import_osworld", "import_task", "ImportedTrace", "OSWorldImportError", "NotAResultsTreeError",
        "ResultsNotFoundError",
    ],
    "alpha_trace.envs.osworld": [
        "OSWorldEnvironment", "OSWorldTask", "load_tasks", "osworld_task", "osworld_tasks", "get_osworld_task",
        "osworld_factory", "INSTALL",
    ],
    "alpha_trace.envs.miniwob": [
        "MiniWoBEnvironment", "MiniWoBTask", "miniwob_tasks", "get_miniwob_task", "require_browser",
        "BrowserMissingError", "ExtraMissingError",
    ],
    "viz": [
        "export_rrd", "log_trace", "RerunSink", "open_live_sink", "explain", "explain_events", "format_explanation",
        "Explanation", "Finding", "default_blueprint", "serve_rrd", "spawn_rrd",
        "VizError", "OutputError", "ViewerError",
    ],
}


@pytest.mark.parametrize("package", sorted(EXPORTED))
def test_all_is_the_written_list(package):
    module = importlib.import_module(package)
    assert sorted(module.__all__) == sorted(EXPORTED[package])
    assert len(module.__all__) == len(set(module.__all__))


@pytest.mark.parametrize("package", sorted(EXPORTED))
def test_every_exported_name_resolves(package):
    module = importlib.import_module(package)
    missing = [name for name in module.__all__ if getattr(module, name, None) is None]
    assert not missing, f"{package}.__all__ names missing attributes: {missing}"


def test_star_imports_give_the_list_only():
    for package, names in EXPORTED.items():
        scope: dict = {}
        exec(f"from {package} import *", scope)  # noqa: S102 - what `from X import *` gives a user
        assert sorted(k for k in scope if k != "__builtins__") == sorted(names)
