"""One progress bar over a whole sweep, on stderr: items done / total (episodes, and one per
tuning run), model calls, elapsed time and the estimated time left.

On a terminal it is a rich bar; in a log it is one plain line per tenth of the work (and at
most one a minute between them). Safe to advance from several threads.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    if seconds < 120:
        return f"{seconds} s"
    if seconds < 7200:
        return f"{seconds // 60} min"
    return f"{seconds / 3600:.1f} h"


class SweepProgress:
    """`advance(items, calls)` as work finishes; `close()` at the end."""

    def __init__(
        self, total: int, done: int = 0, enabled: bool = True, stream: TextIO | None = None
    ) -> None:
        self.total, self.done, self.calls = total, done, 0
        self.start_done = done
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and total > 0
        self.started = time.perf_counter()
        self._lock = threading.Lock()
        self._last_tenth = -1
        self._last_line = 0.0
        self._rich: Progress | None = None
        self._task: TaskID | None = None
        if not self.enabled:
            return
        if bool(getattr(self.stream, "isatty", lambda: False)()):
            self._rich = Progress(
                TextColumn("sweep"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("episodes"),
                TextColumn("{task.fields[calls]} model calls"),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                console=Console(file=self.stream),
            )
            self._rich.start()
            self._task = self._rich.add_task("sweep", total=total, completed=done, calls=0)
        else:
            self._log(force=True)

    def remaining_s(self) -> float | None:
        """Seconds left at this session's rate (None before anything finished)."""
        ran = self.done - self.start_done
        if ran <= 0:
            return None
        return (time.perf_counter() - self.started) / ran * max(0, self.total - self.done)

    def line(self) -> str:
        """The plain progress line."""
        elapsed = time.perf_counter() - self.started
        text = f"sweep: {self.done}/{self.total} episodes, {self.calls} model calls, "
        text += f"{_duration(elapsed)} elapsed"
        left = self.remaining_s()
        if left is not None and self.done < self.total:
            text += f", about {_duration(left)} left"
        return text

    def advance(self, items: int = 1, calls: int = 0) -> None:
        """Count finished items and the model calls they made."""
        with self._lock:
            self.done += items
            self.calls += calls
            if not self.enabled:
                return
            if self._rich is not None and self._task is not None:
                self._rich.update(self._task, completed=self.done, calls=self.calls)
            else:
                self._log()

    def _log(self, force: bool = False) -> None:
        tenth = (10 * self.done) // max(self.total, 1)
        now = time.perf_counter()
        if not force and tenth == self._last_tenth and now - self._last_line < 60:
            return
        self._last_tenth, self._last_line = tenth, now
        self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar (idempotent); a log gets a last line."""
        with self._lock:
            if self._rich is not None:
                self._rich.stop()
                self._rich = None
            elif self.enabled and self._last_tenth != 10:
                self._last_tenth = 10
                self.stream.write(self.line() + "\n")
                self.stream.flush()
