"""Shared pytest fixtures: a local chat-completions server for the live LLM client's tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.chat_server import ChatServer


@pytest.fixture
def chat_server() -> Iterator[ChatServer]:
    """A ChatServer on 127.0.0.1 (ephemeral port), stopped when the test ends."""
    with ChatServer() as server:
        yield server
