"""Bounded retry policy shared by the HTTP backends: exponential backoff with jitter, honouring a
server's Retry-After, a fixed number of attempts, then one clear error. A host name that does not
resolve is not a transient failure (`unresolved_host`): the backends report it at once."""

from __future__ import annotations

import email.utils
import os
import random
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

from gamellm.llm.errors import LLMConfigError, LLMUnavailableError, TransientBackendError

T = TypeVar("T")
DEFAULT_TIMEOUT_S = 120.0
DEFAULT_MAX_ATTEMPTS = 5


def env_float(name: str, default: float) -> float:
    """A positive number from the environment, or `default`; LLMConfigError if malformed."""
    raw = os.environ.get(name)
    if not raw:
        return default
    try:
        value = float(raw)
    except ValueError:
        raise LLMConfigError(f"{name} must be a number, got {raw!r}") from None
    if value <= 0:
        raise LLMConfigError(f"{name} must be positive, got {raw!r}")
    return value


def default_timeout() -> float:
    """Seconds per request: GAMELLM_LLM_TIMEOUT or 120."""
    return env_float("GAMELLM_LLM_TIMEOUT", DEFAULT_TIMEOUT_S)


def default_attempts() -> int:
    """Attempts per call: GAMELLM_LLM_MAX_ATTEMPTS or 5."""
    return max(1, int(env_float("GAMELLM_LLM_MAX_ATTEMPTS", DEFAULT_MAX_ATTEMPTS)))


def retry_after_seconds(headers: Any) -> float | None:
    """Seconds from Retry-After-Ms / Retry-After (number or HTTP date), or None."""
    if headers is None:
        return None
    raw_ms = headers.get("retry-after-ms")
    if raw_ms:
        try:
            return max(0.0, float(raw_ms) / 1000.0)
        except ValueError:
            pass
    raw = headers.get("retry-after")
    if not raw:
        return None
    try:
        return max(0.0, float(raw))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(raw)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


#: getaddrinfo's answers that mean "no such host" (retrying cannot help), as opposed to
#: EAI_AGAIN, a resolver that may answer later
_NO_SUCH_HOST = frozenset(
    code
    for code in (getattr(socket, "EAI_NONAME", None), getattr(socket, "EAI_NODATA", None))
    if code is not None
)


def unresolved_host(exc: BaseException) -> socket.gaierror | None:
    """The "no such host" resolver error behind a connection failure, if that is its cause.

    The SDKs wrap it (httpx, httpcore) in their own connection errors; walk the chain."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        seen.add(id(current))
        if isinstance(current, socket.gaierror) and current.errno in _NO_SUCH_HOST:
            return current
        current = current.__cause__ or current.__context__
    return None


def connection_error(
    where: str, exc: BaseException, scrub: Callable[[str], str]
) -> LLMUnavailableError | TransientBackendError:
    """What a failed connection to `where` is: final when its host name does not resolve
    (asking again cannot help), transient otherwise; `scrub` removes secrets from the text."""
    unresolved = unresolved_host(exc)
    if unresolved is not None:
        return LLMUnavailableError(
            f"{where}: the host name does not resolve ({unresolved.strerror}): "
            "check the address in --model / GAMELLM_MODEL"
        )
    return TransientBackendError(f"cannot connect ({scrub(str(exc.__cause__ or exc))})")


@dataclass
class RetryPolicy:
    """How often and how patiently to retry transient failures."""

    max_attempts: int = DEFAULT_MAX_ATTEMPTS
    base_delay: float = 0.5
    max_delay: float = 30.0
    sleep: Callable[[float], None] = field(default=time.sleep)

    def delay(self, attempt: int, retry_after: float | None) -> float:
        """Pause before `attempt` (1-based retries): Retry-After if given, else 2^k with jitter."""
        if retry_after is not None:
            return float(min(retry_after, self.max_delay))
        ceiling = min(self.max_delay, self.base_delay * 2 ** (attempt - 1))
        return float(ceiling * (0.5 + 0.5 * random.random()))

    def run(self, attempt_once: Callable[[], T], where: str) -> T:
        """Call `attempt_once` until it stops raising TransientBackendError, at most
        `max_attempts` times; then LLMUnavailableError naming `where` and the last problem."""
        last: TransientBackendError | None = None
        for attempt in range(self.max_attempts):
            if last is not None:
                self.sleep(self.delay(attempt, last.retry_after_s))
            try:
                return attempt_once()
            except TransientBackendError as exc:
                last = exc
        tries = "once" if self.max_attempts == 1 else f"{self.max_attempts} times"
        raise LLMUnavailableError(
            f"{where}: {last} (sent the request {tries}; "
            "GAMELLM_LLM_MAX_ATTEMPTS / GAMELLM_LLM_TIMEOUT adjust this)"
        )
