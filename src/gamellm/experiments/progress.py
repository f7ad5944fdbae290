"""A dependency-free progress bar on stderr: one updating line on a terminal, a few in logs."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """`advance()` once per finished episode; `close()` ends the line."""

    def __init__(
        self,
        label: str,
        total: int,
        done: int = 0,
        stream: TextIO | None = None,
        enabled: bool = True,
    ) -> None:
        self.label, self.total, self.done = label, total, done
        self.stream = stream or sys.stderr
        self.enabled = enabled and total > 0
        self.started = time.perf_counter()
        self.start_done = done
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_logged = -1
        self._show()

    def advance(self, note: str = "") -> None:
        self.done += 1
        self._show(note)

    def _show(self, note: str = "") -> None:
        if not self.enabled:
            return
        width = 24
        filled = int(width * self.done / self.total)
        ran = self.done - self.start_done
        rate = (time.perf_counter() - self.started) / ran if ran else 0.0
        line = (
            f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total}"
            f" episodes"
            + (f", {rate:.2f} s/episode" if ran else "")
            + (f" ({note})" if note else "")
        )
        if self.tty:
            self.stream.write("\r" + line.ljust(100))
            self.stream.flush()
            return
        decile = (10 * self.done) // self.total
        if decile != self._last_logged:
            self._last_logged = decile
            self.stream.write(line + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
