"""Transcript JSONL: one line per model attempt (messages, response, usage, latency, cache hit).

`Transcript` appends to a file; `TranscriptBuffer` keeps the lines in memory, so that a worker
on another machine can send an episode's lines home, where `append_lines` writes them to the
run's file in one piece (no line lost, none interleaved with another episode's). Lines carry
the tags set with `tagged(...)` in the calling context (the harness tags each episode's calls
with its planner and episode), so a line can always be traced to its episode.
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import os
import threading
import time
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any, Protocol

_tags: contextvars.ContextVar[Mapping[str, Any] | None] = contextvars.ContextVar(
    "gamellm_transcript_tags", default=None
)
_file_locks: dict[str, threading.Lock] = {}
_file_locks_guard = threading.Lock()


class TranscriptSink(Protocol):
    """Where a client's transcript lines go."""

    def write(self, record: dict[str, Any]) -> None:
        """Record one line."""
        ...


@contextlib.contextmanager
def tagged(**tags: Any) -> Iterator[None]:
    """Add `tags` to every transcript line written in this context (threads and tasks
    started from it inherit them)."""
    merged = {**(_tags.get() or {}), **tags}
    token = _tags.set(merged)
    try:
        yield
    finally:
        _tags.reset(token)


def _line(record: Mapping[str, Any]) -> dict[str, Any]:
    """A record as it is written: UTC time, the context's tags, then the record."""
    return {
        "time": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        **(_tags.get() or {}),
        **record,
    }


def _lock_for(path: Path) -> threading.Lock:
    with _file_locks_guard:
        return _file_locks.setdefault(str(path.resolve()), threading.Lock())


def append_lines(path: Path | str, records: Iterable[Mapping[str, Any]]) -> int:
    """Append whole lines to a transcript file in one write, flushed to disk; how many."""
    lines = [json.dumps(dict(r), ensure_ascii=False, default=str) + "\n" for r in records]
    if not lines:
        return 0
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    with _lock_for(target), target.open("a", encoding="utf-8") as handle:
        handle.write("".join(lines))
        handle.flush()
        os.fsync(handle.fileno())
    return len(lines)


class Transcript:
    """Appends one JSON object per line; each line is flushed so a crash loses nothing."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = _lock_for(self.path)

    def write(self, record: dict[str, Any]) -> None:
        """Append `record` (with a UTC timestamp and the context's tags) as one line."""
        text = json.dumps(_line(record), ensure_ascii=False, default=str)
        with self._lock, self.path.open("a", encoding="utf-8") as handle:
            handle.write(text + "\n")


class TranscriptBuffer:
    """Keeps transcript lines in memory until `drain()` (a worker's lines, sent home)."""

    def __init__(self) -> None:
        self._lines: list[dict[str, Any]] = []
        self._lock = threading.Lock()

    def write(self, record: dict[str, Any]) -> None:
        """Keep `record` as a line (timestamp and tags added as in a file)."""
        line = _line(record)
        with self._lock:
            self._lines.append(line)

    def drain(self) -> list[dict[str, Any]]:
        """Every line kept so far, oldest first; the buffer is empty afterwards."""
        with self._lock:
            lines, self._lines = self._lines, []
        return lines
