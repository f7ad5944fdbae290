"""Per-episode accounting of an LLM planner's calls, with the LLM layer's keys."""

from __future__ import annotations

from typing import Any

from gamellm.design.payoff import CallRecord


def usage_dict(record: CallRecord, failures: int = 0) -> dict[str, Any]:
    """{"calls", "retries", "failures", "prompt_tokens", "completion_tokens", "latency_s"}."""
    return {
        "calls": record.calls,
        "retries": record.retries,
        "failures": failures,
        "prompt_tokens": record.prompt_tokens,
        "completion_tokens": record.completion_tokens,
        "latency_s": round(record.latency_s, 6),
    }
