"""Scripted test double: serves given replies in order and records what it was sent."""

from __future__ import annotations

import copy
import threading
from collections.abc import Callable, Sequence
from typing import Any

from gamellm.errors import RunError
from gamellm.llm.types import BackendReply, Message, SamplingParams

Reply = str | BackendReply | Callable[[list[Message]], str]


class ScriptedBackend:
    """Each reply is a string, a `BackendReply` (to script value probabilities too) or a
    callable(messages) -> str, used once, in order.

    `received` holds a copy of the messages of every call, so tests can check that validation
    errors reach the prompt. Running out of replies is a RunError (the test scripted too few).
    """

    name = "scripted"

    def __init__(self, replies: Sequence[Reply] | None = None, model: str = "scripted") -> None:
        self.model = model
        self._replies: list[Reply] = list(replies or [])
        self.received: list[list[Message]] = []
        self.schemas: list[dict[str, Any] | None] = []
        self._lock = threading.Lock()

    def cache_identity(self) -> str:
        return f"scripted:{self.model}"

    def generate(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> BackendReply:
        with self._lock:
            self.received.append(copy.deepcopy(messages))
            self.schemas.append(schema)
            index = len(self.received) - 1
            if index >= len(self._replies):
                raise RunError(
                    f"scripted backend has only {len(self._replies)} repl(y/ies); "
                    f"call {index + 1} has none"
                )
            reply = self._replies[index]
        if isinstance(reply, BackendReply):
            return reply
        text = reply(messages) if callable(reply) else reply
        prompt_words = sum(len(m["content"].split()) for m in messages)
        return BackendReply(text, prompt_tokens=prompt_words, completion_tokens=len(text.split()))
