"""Replay: re-run a recorded search from its cached calls, or your own agent from its cassette; ablate, diff,
regression-test.

The pytest plugin loads this package in every pytest run, so each name is imported from its module
on first use (``from replay import replay_trace`` works as usual).
"""

from __future__ import annotations

from alpha_trace.lazy import lazy_attributes

_MODULES = {
    "replay.errors": ("ReplayError", "CacheMiss", "EnvironmentMiss", "NotReplayableError", "ReplayOptionError",
                      "MissingOptionError", "NotResumableError"),
    "replay.modes": ("OnMiss", "EnvMode"),
    "replay.fields": ("FieldDifference", "differences", "first_difference", "same_value", "excerpt_pair",
                           "short"),
    "replay.cache": ("RecordedCall", "Nearest", "CallCache", "request_components"),
    "replay.coverage": ("Coverage", "CoverageReport", "MissedCall"),
    "replay.client": ("ReplayClient",),
    "replay.observations": ("RecordedObservation", "RecordedStep", "ObservationStore", "prefix_digest"),
    "replay.code_steps": ("RecordedCode", "recorded_code", "served"),
    "replay.environment": ("RecordedEnvironment", "CheckedEnvironment"),
    "replay.diff": ("Divergence", "NodeChange", "TreeSummary", "TraceDiff", "first_divergence", "tree_summary",
                    "diff_events", "diff_traces"),
    "replay.replayer": ("ReplayResult", "replay_trace", "default_output", "recorded_task"),
    "replay.check": ("CheckResult", "check_trace", "check_traces", "trace_files"),
    "replay.record": ("rerecord",),
    "replay.cassettes": ("Cassette", "cassette", "open_cassette", "recorded_environment"),
    "replay.golden": ("GoldenRun",),
    "replay.resume": ("ResumePlan", "resume_plan", "resume_trace", "default_resumed", "RESUMABLE_STOPS"),
}
# What a user imports. Every name above can be imported from ``replay`` (the command line, sweeps and
# tests use the others), but only these are the public surface.
__all__ = [
    # your own agent: its recorded calls and observations, its golden traces
    "cassette", "Cassette", "recorded_environment", "GoldenRun",
    # the built-in search: replay, ablate, verify, check, diff, resume, re-record
    "replay_trace", "ReplayResult", "check_trace", "check_traces", "CheckResult", "diff_traces", "TraceDiff",
    "Divergence", "first_divergence", "resume_trace", "rerecord", "OnMiss", "EnvMode", "CoverageReport",
    # errors
    "ReplayError", "CacheMiss", "EnvironmentMiss", "NotReplayableError",
]


__getattr__, __dir__ = lazy_attributes("replay", _MODULES, globals())
