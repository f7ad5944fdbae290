"""A model that stops answering at a point the test chooses: for the kill-and-resume tests.

`HeldModel` is the loopback chat server (`devtools.loopback`: `null:first` answers to the
request's schema, over HTTP, so a `gamellm` process of its own can use it as
`--model openai:held@URL`). Once `hold_when(condition)` is given, every request that arrives
while `condition()` is true waits, unanswered, until `release()` (or `HOLD_S`): the run calling it
cannot get past that point, however fast the machine. `holding` is set when the first request
is held: the sign that the run is in the middle of its work and blocked there, the moment to
signal or kill it. A kill test that waited for the work to be slow failed on a fast machine
("finished before it could be killed").
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from devtools.loopback import LoopbackServer

#: the longest a request is held (a test that forgets to release must not hang for ever)
HOLD_S = 120.0


class HeldModel(LoopbackServer):
    """The loopback server, withholding its answers while a condition holds (see the module)."""

    def __init__(self) -> None:
        super().__init__(delay_s=0.0, max_requests=10**9)
        self.holding = threading.Event()
        self._released = threading.Event()
        self._condition: Callable[[], bool] | None = None

    def hold_when(self, condition: Callable[[], bool]) -> None:
        """From now on, requests that arrive while `condition()` is true wait for `release()`."""
        self._released.clear()
        self.holding.clear()
        self._condition = condition

    def release(self) -> None:
        """Answer the held requests, and every later one, at once."""
        self._condition = None
        self._released.set()

    def completion(self, body: dict[str, Any]) -> dict[str, Any]:
        condition = self._condition
        if condition is not None and condition():
            self.holding.set()
            self._released.wait(HOLD_S)
        return super().completion(body)

    def close(self) -> None:
        self.release()
        super().close()
