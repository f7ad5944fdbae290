"""Errors of the LLM layer, mapped onto the project's two kinds (user mistake / failed run)."""

from __future__ import annotations

from collections.abc import Sequence

from gamellm.errors import GameLLMError, InputError, RunError


class LLMOutputError(GameLLMError):
    """The model's answer never validated, even after the bounded re-prompts.

    `raw_text` is the last answer as received; `errors` lists one message per failed attempt.
    """

    def __init__(self, message: str, raw_text: str, errors: Sequence[str]) -> None:
        super().__init__(message)
        self.raw_text = raw_text
        self.errors = list(errors)


class LLMConfigError(InputError):
    """Bad model spec, missing/invalid credentials or an unknown model: fix a flag or variable."""


class CallBudgetExceeded(RunError):
    """The `--max-calls` budget is spent; raised before the call that would exceed it."""


class LLMUnavailableError(RunError):
    """The model server could not be reached or kept failing after bounded retries."""


class TransientBackendError(Exception):
    """Internal: one attempt failed for a reason worth retrying (timeout, 429, 5xx, garbage)."""

    def __init__(self, message: str, retry_after_s: float | None = None) -> None:
        super().__init__(message)
        self.retry_after_s = retry_after_s
