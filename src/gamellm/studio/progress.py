"""What a tuning job is doing, for the page's progress line: stage, model calls, tokens, time.

`Progress` is written by the job's thread and read by request handlers (under its lock);
`ProgressClient` wraps the run's LLM client so that each model call marks the stage (stage 1,
the motion description, or stage 2, the parameters, told apart by the schema asked for) and
adds its tokens when it returns. The client's behaviour is otherwise unchanged.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any


class Progress:
    """One job's progress: kind, stage, start time, model calls and tokens so far."""

    def __init__(self, job: str, stage: str, on_change: Callable[[], None]) -> None:
        self.job, self.stage = job, stage
        self.started = time.time()
        self.calls = 0
        self.tokens = 0
        self._on_change = on_change
        self._lock = threading.Lock()

    def set(self, stage: str) -> None:
        with self._lock:
            self.stage = stage
        self._on_change()

    def add_call(self, tokens: int) -> None:
        with self._lock:
            self.calls += 1
            self.tokens += tokens
        self._on_change()

    def view(self) -> dict[str, Any]:
        with self._lock:
            return {
                "job": self.job,
                "stage": self.stage,
                "started": self.started,
                "elapsed_s": round(time.time() - self.started, 3),
                "calls": self.calls,
                "tokens": self.tokens,
            }


class ProgressClient:
    """An LLM client that reports each call's stage and tokens to the current `Progress`."""

    def __init__(self, client: Any) -> None:
        self.client = client
        self.progress: Progress | None = None
        self.motion_schema: Any = None  # the tuner's stage-1 schema, to name the stage

    def __getattr__(self, name: str) -> Any:
        return getattr(self.client, name)

    def complete(self, messages: Any, schema: Any = None, **options: Any) -> Any:
        progress = self.progress
        if progress is not None:
            first = schema is not None and schema is self.motion_schema
            progress.set(
                "stage 1 of 2: the model describes the motion"
                if first
                else "stage 2 of 2: the model sets the parameters"
            )
        stats = getattr(self.client, "stats", None)
        before = _tokens(stats)
        try:
            return self.client.complete(messages, schema=schema, **options)
        finally:
            if progress is not None:
                progress.add_call(max(0, _tokens(stats) - before))


def _tokens(stats: Any) -> int:
    if stats is None:
        return 0
    return int(getattr(stats, "prompt_tokens", 0)) + int(getattr(stats, "completion_tokens", 0))
