"""Search configuration (what a run finds) and run options (how it executes)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping

from alpha_trace.errors import ConfigError

__all__ = ["SearchConfig", "RunOptions", "CONFIG_KEYS", "BACKUPS", "JUDGES", "DEFAULT_MAX_CALL_FAILURES",
           "parse_overrides"]

BACKUPS = ("max", "mean")
JUDGES = ("comparative", "independent")
DEFAULT_MAX_CALL_FAILURES = 10


@dataclass(frozen=True, slots=True, kw_only=True)
class SearchConfig:
    """The keys of DESIGN.md's config table; every run flag, override and column uses these names."""

    iterations: int = 20
    expansion: int = 5
    chunk: int = 1
    c: float = 0.5
    backup: str = "max"
    judge: str = "comparative"
    dedup_px: int = 10
    accept: float = 0.9
    deep_alert_depth: int = 8
    infeasible_depth: int = 17
    max_depth: int = 20
    dive: bool = False  # one iteration keeps expanding its best new child (see DESIGN.md); the paper's is one expansion
    dive_floor: float = -0.3  # with dive: a best new child valued at most this ends the iteration
    seed: int = 0
    oracle_stop: bool = False
    code_agent: bool = True  # call_code_agent runs where the environment has a code surface (alpha_trace/code)
    max_code_steps: int = 5  # code calls (one program each) per code-agent run

    def __post_init__(self) -> None:
        _check_int("iterations", self.iterations, 1)
        _check_int("expansion", self.expansion, 1)
        _check_int("chunk", self.chunk, 1)
        _check_int("dedup_px", self.dedup_px, 0)
        _check_int("deep_alert_depth", self.deep_alert_depth, 1)
        _check_int("infeasible_depth", self.infeasible_depth, 1)
        _check_int("max_depth", self.max_depth, 1)
        _check_int("seed", self.seed, 0)
        _check_int("max_code_steps", self.max_code_steps, 1)
        if isinstance(self.c, bool) or not isinstance(self.c, (int, float)) or self.c < 0:
            raise ConfigError("c", self.c, "a number >= 0")
        if isinstance(self.accept, bool) or not isinstance(self.accept, (int, float)) or not -1 <= self.accept <= 1:
            raise ConfigError("accept", self.accept, "a number in [-1, 1]")
        if isinstance(self.dive_floor, bool) or not isinstance(self.dive_floor, (int, float)) \
                or not -1 <= self.dive_floor <= 1:
            raise ConfigError("dive_floor", self.dive_floor, "a number in [-1, 1]")
        if self.backup not in BACKUPS:
            raise ConfigError("backup", self.backup, f"valid values: {', '.join(BACKUPS)}")
        if self.judge not in JUDGES:
            raise ConfigError("judge", self.judge, f"valid values: {', '.join(JUDGES)}")
        for key in ("dive", "oracle_stop", "code_agent"):
            if not isinstance(getattr(self, key), bool):
                raise ConfigError(key, getattr(self, key), "true or false")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SearchConfig":
        unknown = set(data) - set(CONFIG_KEYS)
        if unknown:
            raise ConfigError(sorted(unknown)[0], data[sorted(unknown)[0]], f"unknown key; valid keys: {', '.join(CONFIG_KEYS)}")
        return cls(**dict(data))

    def replace(self, **changes: Any) -> "SearchConfig":
        return dataclasses.replace(self, **changes)

    def with_overrides(self, overrides: Mapping[str, str]) -> "SearchConfig":
        """Apply ``key=value`` text overrides (``--set``/``--grid``), validating each."""
        return self.replace(**parse_overrides(overrides))


CONFIG_KEYS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(SearchConfig))


def _check_int(key: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(key, value, f"an integer >= {minimum}")


def parse_overrides(overrides: Mapping[str, str]) -> dict[str, Any]:
    """Convert text values to the config's types; unknown keys name the valid ones."""
    types = {f.name: f.type for f in dataclasses.fields(SearchConfig)}
    out: dict[str, Any] = {}
    for key, raw in overrides.items():
        if key not in types:
            raise ConfigError(key, raw, f"unknown key; valid keys: {', '.join(CONFIG_KEYS)}")
        kind = types[key]
        text = str(raw).strip()
        try:
            if kind == "int":
                out[key] = int(text)
            elif kind == "float":
                out[key] = float(text)
            elif kind == "bool":
                if text.lower() not in ("true", "false", "1", "0", "yes", "no"):
                    raise ValueError(text)
                out[key] = text.lower() in ("true", "1", "yes")
            else:
                out[key] = text
        except ValueError:
            valid = {"int": "an integer", "float": "a number", "bool": "true or false"}[kind]
            raise ConfigError(key, raw, valid) from None
    return out


@dataclass(frozen=True, slots=True, kw_only=True)
class RunOptions:
    """How a run executes; never changes what it finds and is left out of every comparison."""

    workers: int = 1
    # this many failed calls in a row (each after its retries) end the run as an error: a dead endpoint
    max_call_failures: int = DEFAULT_MAX_CALL_FAILURES
    llm: str | None = None  # the --llm spec and --base-url (without credentials): what `resume` asks again
    base_url: str | None = None
    output: str | None = None
    view: bool = False
    extras: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _check_int("workers", self.workers, 1)
        _check_int("max_call_failures", self.max_call_failures, 1)

    def to_dict(self) -> dict[str, Any]:
        return {"workers": self.workers, "max_call_failures": self.max_call_failures, "llm": self.llm,
                "base_url": self.base_url, "output": self.output, "view": self.view, **self.extras}
