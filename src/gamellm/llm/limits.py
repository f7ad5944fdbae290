"""Per-model call limits: calls in flight, calls per minute, and a budget of calls.

`CallLimiter` is the hook `LLMClient` consults before every request it sends to its backend
(every attempt, re-asks included; a cache hit sends nothing and passes freely): `acquire()`
blocks until the request may start and returns a ticket, `release(ticket)` hands the slot back
when the request is over. Once the budget is spent, `acquire()` raises `CallBudgetExceeded`.

`LimitState` is the bookkeeping alone (no waiting, no locks), so the same rules serve
`LocalLimiter` (the threads of one process) and the sweep's cluster-wide limiter (one actor per
model in `gamellm.sweep`): at most `concurrency` tickets out at once, at most
`calls_per_minute` tickets granted in any window of `period_s` seconds, and at most `budget`
tickets in all (counting `spent`, the calls a resumed run had already made).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Protocol

from gamellm.llm.errors import CallBudgetExceeded


@dataclass(frozen=True)
class Limits:
    """What one model may be asked: None means no limit of that kind."""

    concurrency: int | None = None
    calls_per_minute: float | None = None
    budget: int | None = None
    #: the window `calls_per_minute` counts in (60 s; shorter in tests)
    period_s: float = 60.0

    def __post_init__(self) -> None:
        if self.concurrency is not None and self.concurrency < 1:
            raise ValueError(f"concurrency must be at least 1, got {self.concurrency}")
        if self.calls_per_minute is not None and not self.calls_per_minute > 0:
            raise ValueError(f"calls_per_minute must be positive, got {self.calls_per_minute}")
        if self.budget is not None and self.budget < 0:
            raise ValueError(f"budget must be at least 0, got {self.budget}")
        if not self.period_s > 0:
            raise ValueError(f"period_s must be positive, got {self.period_s}")

    @property
    def limited(self) -> bool:
        """True when any limit is set."""
        return (self.concurrency, self.calls_per_minute, self.budget) != (None, None, None)


class CallLimiter(Protocol):
    """What `LLMClient` asks before each backend request (see the module docstring)."""

    def acquire(self) -> int:
        """Block until a request may start; its ticket. Raises CallBudgetExceeded."""
        ...

    def release(self, ticket: int) -> None:
        """The request of `ticket` is over."""
        ...


class LimitState:
    """The limits' bookkeeping: tickets out, recent grants, calls spent (not thread-safe)."""

    def __init__(self, name: str, limits: Limits, spent: int = 0) -> None:
        self.name = name
        self.limits = limits
        self.spent = int(spent)
        self.out: dict[int, float] = {}  # ticket -> when it was granted
        self.max_out = 0
        self._grants: deque[float] = deque()
        self._next = 0

    def try_acquire(self, now: float) -> tuple[int | None, float]:
        """(ticket, 0.0) when a request may start now, else (None, seconds to wait at most
        before asking again; inf: until a ticket comes back). CallBudgetExceeded once the
        budget is spent."""
        limits = self.limits
        if limits.budget is not None and self.spent >= limits.budget:
            raise CallBudgetExceeded(
                f"model {self.name}: its budget of {limits.budget} call(s) is spent"
            )
        if limits.concurrency is not None and len(self.out) >= limits.concurrency:
            return None, math.inf  # a release wakes the waiters
        if limits.calls_per_minute is not None:
            while self._grants and self._grants[0] <= now - limits.period_s:
                self._grants.popleft()
            allowed = max(1, math.floor(limits.calls_per_minute * limits.period_s / 60.0))
            if len(self._grants) >= allowed:
                return None, max(self._grants[0] + limits.period_s - now, 1e-3)
        self._next += 1
        self.out[self._next] = now
        self.max_out = max(self.max_out, len(self.out))
        self.spent += 1
        if limits.calls_per_minute is not None:
            self._grants.append(now)
        return self._next, 0.0

    def release(self, ticket: int) -> None:
        """Give a ticket back (an unknown or expired ticket is ignored)."""
        self.out.pop(ticket, None)

    def expire(self, now: float, lease_s: float) -> int:
        """Drop tickets held longer than `lease_s` (their holder died); how many."""
        stale = [t for t, since in self.out.items() if now - since > lease_s]
        for ticket in stale:
            del self.out[ticket]
        return len(stale)

    @property
    def exhausted(self) -> bool:
        """True once the budget is spent."""
        return self.limits.budget is not None and self.spent >= self.limits.budget

    def snapshot(self) -> dict[str, Any]:
        """Calls spent, tickets out now and the most ever out at once."""
        return {"spent": self.spent, "in_flight": len(self.out), "max_in_flight": self.max_out}


class LocalLimiter:
    """A `CallLimiter` for the threads of one process (one per model)."""

    def __init__(self, name: str, limits: Limits, spent: int = 0) -> None:
        self.state = LimitState(name, limits, spent)
        self._cond = threading.Condition()

    def acquire(self) -> int:
        with self._cond:
            while True:
                ticket, wait = self.state.try_acquire(time.monotonic())
                if ticket is not None:
                    return ticket
                self._cond.wait(None if math.isinf(wait) else wait)

    def release(self, ticket: int) -> None:
        with self._cond:
            self.state.release(ticket)
            self._cond.notify_all()

    @property
    def exhausted(self) -> bool:
        """True once the budget is spent."""
        with self._cond:
            return self.state.exhausted

    def snapshot(self) -> dict[str, Any]:
        """See `LimitState.snapshot`."""
        with self._cond:
            return self.state.snapshot()
