"""Secret redaction: every string written to a trace passes through a Redactor first.

A Redactor replaces with ``[REDACTED]``:

- the values of the environment variables whose names end in ``_API_KEY``, ``_TOKEN`` or
  ``_SECRET`` (``from_env``), plus the variables named explicitly and any literal secrets given;
- the credential of anything that looks like an ``Authorization:`` header, a quoted
  ``"authorization": "..."`` value, or a ``Bearer <token>``;
- strings shaped like well-known API keys (``sk-...``, ``ghp_...``, ``xoxb-...``, ``AKIA...``,
  ``AIza...``, ``hf_...``);
- the string value of a mapping key that names a credential (``api_key``, ``authorization``,
  ``password``, ``access_token``, ...).

Literal secrets shorter than ``MIN_SECRET_LENGTH`` (6) characters are not redacted: short
values such as ``1`` or ``true`` would wipe out ordinary text. Redaction also changes the
strings inside recorded prompts, so a prompt that contained a secret no longer matches its
call key on replay; that is the intended trade.
"""

from __future__ import annotations

import functools
import json
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["Redactor", "REDACTED", "MIN_SECRET_LENGTH", "SECRET_SUFFIXES"]

REDACTED = "[REDACTED]"
MIN_SECRET_LENGTH = 6
SECRET_SUFFIXES = ("_API_KEY", "_TOKEN", "_SECRET")

# (pattern, replacement); a replacement keeps the groups that name the credential's kind.
_PATTERNS: tuple[tuple[re.Pattern[str], str], ...] = (
    # "authorization": "Bearer abc" / 'Authorization': 'abc' (JSON, Python reprs)
    (re.compile(r"""(?i)(["']authorization["']\s*:\s*)(["'])(?:(?!\2).)*\2"""), rf"\1\2{REDACTED}\2"),
    # Authorization: Bearer abc (HTTP header lines, logs, error messages)
    (re.compile(r"""(?i)(\b(?:proxy-)?authorization\s*[:=]\s*)((?:bearer|basic|token|digest)\s+)?[^\s"',;}\]]+"""),
     rf"\1\2{REDACTED}"),
    (re.compile(r"(?i)\b(bearer\s+)[A-Za-z0-9\-._~+/]{12,}=*"), rf"\1{REDACTED}"),
    (re.compile(r"\bsk-[A-Za-z0-9_\-]{12,}"), REDACTED),  # OpenAI, Anthropic, DeepSeek, ...
    (re.compile(r"\b(?:gh[pousr]_[A-Za-z0-9]{20,}|github_pat_[A-Za-z0-9_]{20,})"), REDACTED),
    (re.compile(r"\bxox[abprs]-[A-Za-z0-9\-]{10,}"), REDACTED),
    (re.compile(r"\bAKIA[0-9A-Z]{16}\b"), REDACTED),
    (re.compile(r"\bAIza[0-9A-Za-z\-_]{35}"), REDACTED),
    (re.compile(r"\bhf_[A-Za-z0-9]{30,}"), REDACTED),
)
_SECRET_KEY = re.compile(
    r"(?i)^(?:(?:proxy-)?authorization|x-api-key|api[-_]?key|password|passwd|secret|client_secret"
    r"|access_token|refresh_token|auth_token|bearer|.*_api_key|.*_secret)$")


@dataclass(frozen=True, slots=True, kw_only=True)
class Redactor:
    """Replaces secrets in strings and in nested JSON-like values.

    Attributes:
        secrets: literal values to remove wherever they appear (those shorter than
            ``MIN_SECRET_LENGTH`` are ignored).
        patterns: also remove header-, bearer- and key-shaped credentials.
    """

    secrets: tuple[str, ...] = ()
    patterns: bool = True

    def __post_init__(self) -> None:
        kept = sorted({s for s in self.secrets if len(s) >= MIN_SECRET_LENGTH}, key=lambda s: (-len(s), s))
        object.__setattr__(self, "secrets", tuple(kept))

    @classmethod
    def from_env(cls, names: Iterable[str] = (), *, environ: Mapping[str, str] | None = None,
                 secrets: Iterable[str] = (), patterns: bool = True) -> "Redactor":
        """A Redactor for the secrets in the environment.

        Args:
            names: further variable names whose values are secrets, whatever their suffix.
            environ: the environment to read (default ``os.environ``).
            secrets: further literal secrets.
            patterns: whether to also remove header- and key-shaped credentials.
        """
        env = os.environ if environ is None else environ
        wanted = set(names)
        values = [v for k, v in env.items() if k in wanted or k.upper().endswith(SECRET_SUFFIXES)]
        return cls(secrets=tuple(values) + tuple(secrets), patterns=patterns)

    @property
    def _literal(self) -> re.Pattern[str] | None:
        # Not cached on the frozen instance (slots); a module-level cache keyed by the tuple.
        return _literal_pattern(self.secrets)

    def text(self, value: str) -> str:
        """``value`` with every secret replaced by ``[REDACTED]``."""
        if len(value) < MIN_SECRET_LENGTH:
            return value
        return _redact_text(value, self.secrets, self.patterns)

    def leaves_unchanged(self, payload: bytes, clean: set[bytes] | None = None) -> bool:
        """True when redaction cannot change the value this UTF-8 JSON text encodes: no literal secret
        and (with ``patterns``) no pattern trigger or credential-naming key occurs in it.

        A scan of the text instead of a walk over every string: a recorder encodes an event, asks
        this, and redacts (and encodes again) only when it says False. JSON escapes only quotes,
        backslashes and control characters, none of which a trigger contains, so a trigger in a
        string is in its JSON; a key ends in an unescaped quote and a colon, which no string value
        holds. The four non-ASCII characters that match ASCII letters case-insensitively (İ ı ſ K)
        send the text to the walk.

        Args:
            payload: the JSON text.
            clean: pieces of the JSON text (between escaped newlines, as they are in it, not
                lower-cased) already found clean; the pieces found clean now are added. Prompts repeat the same screen lines many times,
                so a recorder that keeps this set scans each line once.
        """
        if not self.secrets and not self.patterns:
            return True
        pieces = payload.split(b"\\n")  # cut first, lower only the pieces not already known clean
        if clean is not None:
            pieces = [p for p in pieces if p not in clean]
            if not pieces:
                return True
        text = b"\n".join(pieces).lower()  # a real newline: in no trigger, and never in a JSON text
        low = None
        for secret in self.secrets:
            escaped = _json_escaped(secret).lower()
            if b"\\" in escaped:  # the pieces may cut a backslash pair: look in the whole text
                low = payload.lower() if low is None else low
                if escaped in low:
                    return False
            elif escaped in text:
                return False
        if self.patterns:
            for trigger in _PAYLOAD_TRIGGERS if not text.isascii() else _ASCII_TRIGGERS:  # a loop, not any()
                if trigger in text:
                    return False
            if b'\n":' in text or text.startswith(b'":'):  # a key ending in an escaped newline
                return False
        if clean is not None:
            if len(clean) > _MAX_CLEAN:
                clean.clear()
            clean.update(pieces)
        return True

    def value(self, value: Any) -> Any:
        """A copy of a JSON-like value (dicts, lists, tuples, strings) with every string redacted."""
        if isinstance(value, str):
            return self.text(value)
        if isinstance(value, dict):
            out = {}
            for k, v in value.items():
                key = self.text(k) if isinstance(k, str) else k
                if (self.patterns and isinstance(v, str) and isinstance(k, str) and _SECRET_KEY.match(k)
                        and len(v) >= MIN_SECRET_LENGTH):
                    out[key] = REDACTED
                else:
                    out[key] = self.value(v)
            return out
        if isinstance(value, (list, tuple)):
            return type(value)(self.value(v) for v in value)
        return value


# Every pattern above needs one of these (lower-cased) in the text; most strings have none, and
# the screen text of a search repeats in every prompt, so the check and a cache carry the cost.
_TRIGGERS = ("authoriz", "bearer", "sk-", "ghp_", "gho_", "ghu_", "ghs_", "ghr_", "github_pat_", "xox", "akia",
             "aiza", "hf_")


# For whole JSON texts: the triggers above, plus the end of every key _SECRET_KEY can match.
_PAYLOAD_TRIGGERS = tuple(t.encode() for t in _TRIGGERS) + (
    b'token":', b'password":', b'passwd":', b'secret":', b'api-key":', b'api_key":', b'apikey":')
_MAX_CLEAN = 200_000  # pieces of clean text a recorder remembers
_FOLDS_TO_ASCII = tuple(c.encode() for c in "\u0130\u0131\u017f\u212a")
_ASCII_TRIGGERS = _PAYLOAD_TRIGGERS
_PAYLOAD_TRIGGERS += _FOLDS_TO_ASCII


@functools.lru_cache(maxsize=256)
def _json_escaped(secret: str) -> bytes:
    return json.dumps(secret, ensure_ascii=False)[1:-1].encode("utf-8")


@functools.lru_cache(maxsize=2048)
def _redact_text(value: str, secrets: tuple[str, ...], patterns: bool) -> str:
    if patterns:
        low = value.lower()
        if any(t in low for t in _TRIGGERS):
            # Patterns first, so a token that merely contains a known secret goes whole.
            for pattern, replacement in _PATTERNS:
                value = pattern.sub(replacement, value)
    literal = _literal_pattern(secrets)
    if literal is not None:
        value = literal.sub(REDACTED, value)
    return value


_LITERALS: dict[tuple[str, ...], re.Pattern[str] | None] = {}


def _literal_pattern(secrets: tuple[str, ...]) -> re.Pattern[str] | None:
    if secrets not in _LITERALS:
        _LITERALS[secrets] = re.compile("|".join(map(re.escape, secrets))) if secrets else None
    return _LITERALS[secrets]
