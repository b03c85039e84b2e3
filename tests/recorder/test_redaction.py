"""Redaction: secrets from the environment, headers and key-shaped strings never reach the file."""

from __future__ import annotations

import dataclasses

import pytest

from alpha_trace.events import LLMCalled, RunStarted
from recorder import REDACTED, McapRecorder, Redactor, TraceReader

SECRET = "sk-test-abcdef123456"
OTHER = "tok_live_4f8a9b1c2d"


def _call(text: str, error: str | None) -> LLMCalled:
    return LLMCalled(seq=1, iteration=1, key="k" * 64, purpose="plan", source="live", model="gpt-5-mini", node="1",
                     sample=0, chunk_step=0, attempt=0,
                     messages=({"role": "user", "content": [{"type": "text", "text": text}]},),
                     params={"temperature": 0.0, "headers": {"Authorization": "Bearer abcdefghijklmnop"}},
                     response="click(1, 2)", usage={"prompt_tokens": 3}, latency_s=0.1, finish_reason="stop",
                     error=error)


def _started(options: dict) -> RunStarted:
    return RunStarted(seq=0, iteration=0, run_id="r", task={"id": "t", "instruction": f"use key {OTHER}"},
                      config={"c": 0.5}, options=options, seed=0, versions={})


def test_env_secret_and_headers_never_reach_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("MY_SERVICE_API_KEY", SECRET)
    monkeypatch.setenv("DEPLOY_TOKEN", OTHER)
    monkeypatch.setenv("TINY_SECRET", "abc")  # under 6 characters: not redacted (documented)
    path = tmp_path / "t.mcap"
    with McapRecorder(path) as rec:  # the default Redactor reads the environment
        rec.emit(_started({"api_key": "plain-value-123", "out": "runs/a.mcap"}))
        rec.emit(_call(f"the key is {SECRET}; send Authorization: Bearer {OTHER}xyz please",
                       f"401 Unauthorized: invalid api key {SECRET} (header 'authorization': 'Bearer {SECRET}')"))
    raw = path.read_bytes()
    for secret in (SECRET, OTHER, "abcdefghijklmnop", "plain-value-123"):
        assert secret.encode() not in raw, secret
    assert REDACTED.encode() in raw
    reader = TraceReader(path)
    started, call = reader.events()
    text = call.messages[0]["content"][0]["text"]
    assert text == f"the key is {REDACTED}; send Authorization: Bearer {REDACTED} please"
    assert SECRET not in call.error and REDACTED in call.error
    assert call.params["headers"]["Authorization"] == REDACTED
    assert started.options == {"api_key": REDACTED, "out": "runs/a.mcap"}
    assert reader.metadata["task"].count(REDACTED) == 1 and OTHER not in reader.metadata["task"]


def test_short_values_and_ordinary_text_are_left_alone():
    r = Redactor.from_env(environ={"X_TOKEN": "abc", "HOME": "/root", "Y_SECRET": "hunter22"})
    assert r.secrets == ("hunter22",)
    assert r.text("abc and /root stay") == "abc and /root stay"
    assert r.text("pw hunter22!") == f"pw {REDACTED}!"
    assert r.text("skills sk-learn and the bearer of news") == "skills sk-learn and the bearer of news"
    assert r.value({"prompt_tokens": 12, "max_tokens": 7, "api_key": "short"}) == {
        "prompt_tokens": 12, "max_tokens": 7, "api_key": "short"}


@pytest.mark.parametrize("text, expected", [
    ("Authorization: Bearer abc.def-ghi", f"Authorization: Bearer {REDACTED}"),
    ('{"authorization": "Basic dXNlcjpwYXNz"}', f'{{"authorization": "{REDACTED}"}}'),
    ("{'Authorization': 'Bearer x1y2z3w4'}", f"{{'Authorization': '{REDACTED}'}}"),
    ("token ghp_abcdefghijklmnopqrstuvwxyz0123 leaked", f"token {REDACTED} leaked"),
    ("aws AKIAABCDEFGHIJKLMNOP key", f"aws {REDACTED} key"),
    ("key=sk-ant-api03-abcdefghijklmnop", f"key={REDACTED}"),
])
def test_patterns(text, expected):
    assert Redactor().text(text) == expected


def test_explicit_names_and_no_patterns():
    r = Redactor.from_env(["CUSTOM_PASSWORD"], environ={"CUSTOM_PASSWORD": "correct-horse"}, patterns=False)
    assert r.text("correct-horse sk-test-abcdef123456") == f"{REDACTED} sk-test-abcdef123456"
    assert dataclasses.replace(r, patterns=True).text("sk-test-abcdef123456") == REDACTED


def _payload(value) -> bytes:
    import json

    return json.dumps(value, ensure_ascii=False, separators=(",", ":")).encode("utf-8")


@pytest.mark.parametrize("value", [
    {"text": f"the key is {SECRET}"},
    {"text": "hunter22"}, {"hunter22": 1},  # a literal secret, in a value or a key
    {"text": 'say hunter"22 now'},  # a secret with a quote: found in its escaped form
    {"h": "Authorization: Bearer abcdefghijklmnop"}, {"h": "ghp_" + "a" * 30}, {"h": "AKIA" + "B" * 16},
    {"password": "opensesame"}, {"Access_Token": "abcdefgh"}, {"my_api_key": "abcdefgh"}, {"x-api-key": "abcdefgh"},
    {"client_secret": "abcdefgh"}, {"password\n": "opensesame"}, {"\u017fecret": "abcdefgh"},
    [{"deep": [{"auth_token": "abcdefgh"}]}],
    {"text": "line one\nline two abcde\\nmore"},  # a secret ending in a backslash, before a letter n
    {"text": "line one\nsk-" + "x" * 20 + "\nline three"},
])
def test_a_text_that_redaction_would_change_is_never_passed_as_unchanged(value):
    r = Redactor(secrets=("hunter22", 'hunter"22', "abcde\\"))
    assert r.value(value) != value  # each case is one the walk redacts
    assert not r.leaves_unchanged(_payload(value))
    clean: set[bytes] = set()  # with what a recorder remembers of earlier, clean text
    assert r.leaves_unchanged(_payload({"text": "line one\nline two\nline three", "more": ["line one"]}), clean)
    assert clean and not r.leaves_unchanged(_payload(value), clean)


@pytest.mark.parametrize("value", [
    {"params": {"max_tokens": 800, "temperature": 1.0}, "usage": {"prompt_tokens": 3}},
    {"text": "menu\tPasswords and autofill\tenabled — café", "tokens": ["secret of the bearer"[:6]]},
])
def test_ordinary_text_passes_the_one_scan(value):
    r = Redactor(secrets=("hunter22",))
    assert r.leaves_unchanged(_payload(value)) and r.value(value) == value


def test_the_recorder_writes_what_the_walk_would(tmp_path):
    """The recorder's one-scan path and the walk give the same file contents."""
    from alpha_trace.events import to_dict

    call = _call("Passwords and autofill — nothing secret", None)
    plain = dataclasses.replace(call, params={"temperature": 0.0, "max_tokens": 5})
    with McapRecorder(tmp_path / "t.mcap", redact=Redactor(secrets=("hunter22",))) as rec:
        rec.emit(plain)
        rec.emit(call)
    back = TraceReader(tmp_path / "t.mcap").events()
    assert back[0] == plain  # nothing to redact: as emitted
    assert to_dict(back[1]) == Redactor().value(to_dict(call)) != to_dict(call)
