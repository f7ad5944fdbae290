"""gamellm.llm: talking to language models, nothing game-specific.

`make_client(spec)` gives an `LLMClient` whose `complete(messages, schema=...)` returns validated
JSON from the embedded model, any OpenAI-compatible server, or a scripted double; with bounded
re-prompts, an SQLite cache, a JSONL transcript and call accounting.
"""

from __future__ import annotations

from gamellm.llm.client import LLMClient
from gamellm.llm.errors import (
    CallBudgetExceeded,
    LLMConfigError,
    LLMOutputError,
    LLMUnavailableError,
)
from gamellm.llm.options import ModelOptions
from gamellm.llm.spec import (
    DEFAULT_SPEC,
    SPEC_HELP,
    ModelSpec,
    format_spec,
    make_client,
    parse_spec,
    resolve_spec,
)
from gamellm.llm.structured import extract_json
from gamellm.llm.types import LLMResponse, Message, SamplingParams
from gamellm.llm.usage import STATS_KEYS, USAGE_KEYS, LLMStats, Usage

__all__ = [
    "DEFAULT_SPEC",
    "SPEC_HELP",
    "STATS_KEYS",
    "USAGE_KEYS",
    "CallBudgetExceeded",
    "LLMClient",
    "LLMConfigError",
    "LLMOutputError",
    "LLMResponse",
    "LLMStats",
    "LLMUnavailableError",
    "Message",
    "ModelOptions",
    "ModelSpec",
    "SamplingParams",
    "Usage",
    "extract_json",
    "format_spec",
    "make_client",
    "parse_spec",
    "resolve_spec",
]
