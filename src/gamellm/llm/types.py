"""Plain data passed between the client, its backends and callers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

Message = dict[str, str]
#: per JSON leaf (a path of keys and indices) the model's probability of each allowed value
ValueProbs = dict[tuple[str | int, ...], dict[Any, float]]


@dataclass(frozen=True)
class SamplingParams:
    """Sampling settings of one call; part of the cache key."""

    temperature: float = 0.0
    top_p: float = 1.0
    max_tokens: int = 1024
    seed: int | None = None
    #: also return the probability of every allowed value at the bounded integer and enum
    #: leaves of the answer (`BackendReply.value_probs`)
    value_probs: bool = False


@dataclass(frozen=True)
class BackendReply:
    """One raw answer of a backend: the text, what it cost, and why it stopped ("length" =
    cut off at max_tokens)."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    finish_reason: str | None = None
    value_probs: ValueProbs | None = None


@dataclass
class LLMResponse:
    """What `LLMClient.complete` returns.

    `data` is the parsed, schema-valid JSON (the return value of `validate` if one was given,
    an instance of the class when the schema was a pydantic model); None when no schema.
    Token counts of a cached response are those of the original call. `value_probs` holds
    the model's probabilities of the allowed values at the answer's leaves when asked for.
    """

    text: str
    data: Any
    model: str
    cached: bool
    latency_s: float
    prompt_tokens: int
    completion_tokens: int
    retries: int
    value_probs: ValueProbs | None = None


class Backend(Protocol):
    """What a model backend provides. `generate` raises LLMConfigError, LLMUnavailableError or
    returns one reply; it enforces `schema` at decoding where it can."""

    name: str
    model: str

    def cache_identity(self) -> str:
        """A string that distinguishes this backend/model/server in the cache key."""
        ...

    def generate(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> BackendReply:
        """One answer to `messages`."""
        ...
