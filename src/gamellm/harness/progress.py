"""Progress on stderr: a rich bar on a terminal, a few plain lines in a log.

Never on stdout, so `--json` output stays one object. One bar serves a run (episodes, with the
last outcome beside it) and a whole sweep (episodes and tuning runs, with the model calls made).
The bar redraws in place at most once a second. A log gets a line at the start, then one per
tenth of the work but at most one every `min_interval_s` (5 s), with `heartbeat_s` also one at
least that often, and one at the end; each line says the time elapsed and about how much is
left. The Python API asks for none unless told (`progress=True`); the commands ask. Safe to
advance from several threads.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from types import TracebackType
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

#: the shortest time between two plain progress lines (the first and the last excepted)
MIN_INTERVAL_S = 5.0


def duration(seconds: float) -> str:
    """A duration for people: seconds, minutes or hours, whichever reads best."""
    seconds = max(0, round(seconds))
    if seconds < 120:
        return f"{seconds} s"
    if seconds < 7200:
        return f"{seconds // 60} min"
    return f"{seconds / 3600:.1f} h"


class ProgressBar:
    """`advance()` once per finished item; use as a context manager or call `close()`.

    `counter` names a second count shown beside the items ("model calls"), advanced with
    `advance(count=...)`."""

    def __init__(
        self,
        label: str,
        total: int,
        done: int = 0,
        stream: TextIO | None = None,
        enabled: bool = True,
        unit: str = "episodes",
        counter: str | None = None,
        heartbeat_s: float | None = None,
        min_interval_s: float = MIN_INTERVAL_S,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.label, self.total, self.done, self.unit = label, total, done, unit
        self.counter, self.count = counter, 0
        self.heartbeat_s = heartbeat_s
        self.min_interval_s = min_interval_s
        self._clock = clock
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and total > 0
        self.started = clock()
        self.start_done = done
        self.note = ""
        self._lock = threading.Lock()
        self._last_tenth = -1
        self._last_line = 0.0
        self._written = -1  # the count the last plain line showed
        self._rich: Progress | None = None
        self._task: TaskID | None = None
        if not self.enabled:
            return
        if bool(getattr(self.stream, "isatty", lambda: False)()):
            columns = [TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn()]
            columns.append(TextColumn(unit))
            if counter:
                columns.append(TextColumn("{task.fields[count]} " + counter))
            columns += [TimeElapsedColumn(), TimeRemainingColumn()]
            columns.append(TextColumn("{task.fields[note]}"))
            self._rich = Progress(
                *columns,
                console=Console(file=self.stream),
                transient=False,
                refresh_per_second=1,
            )
            self._rich.start()
            self._task = self._rich.add_task(label, total=total, completed=done, note="", count=0)
        else:
            self._log(force=True)

    def remaining_s(self) -> float | None:
        """Seconds left at this session's rate (None before anything finished)."""
        ran = self.done - self.start_done
        if ran <= 0:
            return None
        return (self._clock() - self.started) / ran * max(0, self.total - self.done)

    def line(self) -> str:
        """The plain progress line."""
        text = f"{self.label}: {self.done}/{self.total} {self.unit}"
        if self.counter:
            text += f", {self.count} {self.counter}"
        text += f", {duration(self._clock() - self.started)} elapsed"
        left = self.remaining_s()
        if left is not None and self.done < self.total:
            text += f", about {duration(left)} left"
        if self.note:
            text += f" ({self.note})"
        return text

    def advance(self, note: str = "", amount: int = 1, count: int = 0) -> None:
        """Count finished items (and `count` of the counter); `note` is shown beside the bar
        (e.g. the last outcome)."""
        with self._lock:
            self.done += amount
            self.count += count
            self.note = note
            if not self.enabled:
                return
            if self._rich is not None and self._task is not None:
                self._rich.update(self._task, completed=self.done, note=note, count=self.count)
            else:
                self._log()

    def _log(self, force: bool = False) -> None:
        tenth = (10 * self.done) // max(self.total, 1)
        now = self._clock()
        since = now - self._last_line
        due = self.heartbeat_s is not None and since >= self.heartbeat_s
        if not force and ((tenth == self._last_tenth and not due) or since < self.min_interval_s):
            return
        self._last_tenth, self._last_line = tenth, now
        self._written = self.done
        self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar (idempotent); a log whose last line is behind says where the work is."""
        with self._lock:
            if self._rich is not None:
                self._rich.stop()
                self._rich = None
            elif self.enabled and self._written != self.done:
                self._last_tenth, self._written = 10, self.done
                self.stream.write(self.line() + "\n")
                self.stream.flush()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
