"""What model calls cost, counted one way everywhere: `Usage`, and its thread-safe `LLMStats`.

A call is one request for an answer (its re-prompts are `retries`, not calls). A cache hit is a
call that spends no tokens: it counts in `calls` and `cached`, never in the token totals, so a
rerun served from the cache reports the same calls and zero new tokens. `failures` counts calls
that ended without a valid answer.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping
from typing import Any, Protocol

from pydantic import Field, PrivateAttr

from gamellm.typed import Record

USAGE_KEYS: tuple[str, ...] = (
    "calls",
    "retries",
    "failures",
    "prompt_tokens",
    "completion_tokens",
    "latency_s",
    "cached",
)
STATS_KEYS: tuple[str, ...] = USAGE_KEYS[:-1]


class CountedResponse(Protocol):
    """What `Usage.add_response` reads of an `LLMResponse`."""

    cached: bool
    retries: int
    prompt_tokens: int
    completion_tokens: int
    latency_s: float


class Usage(Record):
    """What model calls cost: calls, re-prompts, failures, tokens, latency and cache hits (the
    `llm` object of every run file and `--json` output)."""

    calls: int = Field(default=0, ge=0)
    """Requests for an answer (a re-prompt is a retry, not a call; cache hits count)."""
    retries: int = Field(default=0, ge=0)
    """Re-prompts after an answer that did not validate."""
    failures: int = Field(default=0, ge=0)
    """Calls that ended without a valid answer."""
    prompt_tokens: int = Field(default=0, ge=0)
    """Prompt tokens spent (cache hits spend none)."""
    completion_tokens: int = Field(default=0, ge=0)
    """Completion tokens spent (cache hits spend none)."""
    latency_s: float = Field(default=0.0, ge=0)
    """Wall-clock seconds spent waiting for answers."""
    cached: int = Field(default=0, ge=0)
    """Calls answered from the cache (absent in records older than the cache count)."""

    def add_response(self, response: CountedResponse) -> None:
        """Count one answered call (a cache hit spends no tokens)."""
        self.calls += 1
        self.retries += int(response.retries)
        if response.cached:
            self.cached += 1
        else:
            self.prompt_tokens += int(response.prompt_tokens)
            self.completion_tokens += int(response.completion_tokens)
        self.latency_s += float(response.latency_s)

    def add(self, other: Usage | Mapping[str, Any]) -> None:
        """Add another usage (or its `as_dict()`) to this one."""
        values = other.as_dict() if isinstance(other, Usage) else other
        for key in USAGE_KEYS:
            setattr(self, key, getattr(self, key) + (values.get(key) or 0))

    def as_dict(self) -> dict[str, Any]:
        """The accounting keys every `--json` output carries under "llm" (plus "cached")."""
        out: dict[str, Any] = {key: getattr(self, key) for key in USAGE_KEYS}
        out["latency_s"] = round(float(out["latency_s"]), 6)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> Usage:
        """Add up an `as_dict()` (missing keys count zero; older records lack "cached"); see
        `Usage.model_validate` for a checked read."""
        usage = cls()
        if data:
            usage.add(data)
        return usage

    @classmethod
    def total(cls, items: Iterable[Usage | Mapping[str, Any] | None]) -> Usage:
        """The sum of several usages (None and empty entries count zero)."""
        out = cls()
        for item in items:
            if item:
                out.add(item)
        return out


class LLMStats(Usage):
    """A client's running totals; safe to update from several threads."""

    _lock: threading.Lock = PrivateAttr(default_factory=threading.Lock)

    def count(self, **amounts: float) -> None:
        """Add amounts to the named counters, atomically."""
        with self._lock:
            for name, amount in amounts.items():
                setattr(self, name, getattr(self, name) + amount)

    def as_dict(self) -> dict[str, Any]:
        with self._lock:
            return super().as_dict()

    def snapshot(self) -> Usage:
        """A copy of the totals now (for differences around a piece of work)."""
        with self._lock:
            return Usage(**{key: getattr(self, key) for key in USAGE_KEYS})
