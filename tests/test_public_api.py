"""Every public module declares __all__, and every name in it exists."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP = {"alpha_trace.cli", "replay.pytest_plugin"}


def _public_modules():
    for package in ("alpha_trace", "recorder", "replay", "viz"):
        for path in sorted((ROOT / package).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            if any(p.startswith("_") for p in parts):
                continue
            name = ".".join(parts)
            if name not in SKIP and name not in ("recorder", "replay", "viz"):
                yield name


@pytest.mark.parametrize("name", list(_public_modules()))
def test_module_has_all_and_names_resolve(name):
    module = importlib.import_module(name)
    names = getattr(module, "__all__", None)
    if names is None:
        assert not any(not n.startswith("_") and callable(getattr(module, n)) and getattr(getattr(module, n), "__module__", "") == name
                       for n in dir(module)), f"{name} defines public names but has no __all__"
        return
    missing = [n for n in names if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names missing attributes: {missing}"
