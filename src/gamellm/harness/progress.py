"""Progress on stderr: a rich bar on a terminal, a few plain lines in a log (one per tenth).

Never on stdout, so `--json` output stays one object.
"""

from __future__ import annotations

import sys
import time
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


class ProgressBar:
    """`advance()` once per finished item; use as a context manager or call `close()`."""

    def __init__(
        self,
        label: str,
        total: int,
        done: int = 0,
        stream: TextIO | None = None,
        enabled: bool = True,
        unit: str = "episodes",
    ) -> None:
        self.label, self.total, self.done, self.unit = label, total, done, unit
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and total > 0
        self.started = time.perf_counter()
        self.start_done = done
        self.note = ""
        self._last_logged = -1
        self._rich: Progress | None = None
        self._task: TaskID | None = None
        if not self.enabled:
            return
        if bool(getattr(self.stream, "isatty", lambda: False)()):
            self._rich = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn(unit),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                TextColumn("{task.fields[note]}"),
                console=Console(file=self.stream),
                transient=False,
            )
            self._rich.start()
            self._task = self._rich.add_task(label, total=total, completed=done, note="")
        else:
            self._log()

    def advance(self, note: str = "", amount: int = 1) -> None:
        """Count finished items; `note` is shown beside the bar (e.g. the last outcome)."""
        self.done += amount
        self.note = note
        if not self.enabled:
            return
        if self._rich is not None and self._task is not None:
            self._rich.update(self._task, completed=self.done, note=note)
        else:
            self._log()

    def _log(self) -> None:
        tenth = (10 * self.done) // self.total
        if tenth == self._last_logged:
            return
        self._last_logged = tenth
        ran = self.done - self.start_done
        rate = (time.perf_counter() - self.started) / ran if ran else 0.0
        line = f"{self.label}: {self.done}/{self.total} {self.unit}"
        if ran:
            line += f", {rate:.2f} s each"
        if self.note:
            line += f" ({self.note})"
        self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar (idempotent)."""
        if self._rich is not None:
            self._rich.stop()
            self._rich = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
