"""Anthropic's Messages API (optional extra `gamellm[anthropic]`), with the same bounded retry
policy as the OpenAI backend. A JSON Schema is enforced by forcing one tool call whose input
schema is the schema; the tool input is returned as the answer's JSON text. Temperature and
top-p are sent only if the installed SDK still accepts them (recent ones take none)."""

from __future__ import annotations

import inspect
import json
import os
import re
import time
from collections.abc import Callable
from typing import Any

from gamellm.llm.backends.retry import (
    RetryPolicy,
    connection_error,
    default_attempts,
    default_timeout,
    retry_after_seconds,
)
from gamellm.llm.errors import LLMConfigError, LLMUnavailableError, TransientBackendError
from gamellm.llm.structured import schema_instruction
from gamellm.llm.types import BackendReply, Message, SamplingParams

TOOL_NAME = "answer"
_KEYLIKE = re.compile(r"\b(sk-ant-[A-Za-z0-9_\-*]{6,}|sk-[A-Za-z0-9_\-*]{6,})")


class AnthropicBackend:
    """Claude models via the official `anthropic` SDK (its own retries off)."""

    name = "anthropic"

    def __init__(
        self,
        model: str,
        *,
        api_key: str | None = None,
        base_url: str | None = None,
        timeout: float | None = None,
        max_attempts: int | None = None,
        base_delay: float = 0.5,
        max_delay: float = 30.0,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        try:
            import anthropic
        except ImportError:
            raise LLMConfigError(
                "--model anthropic:... needs the optional extra: pip install 'gamellm[anthropic]'"
            ) from None
        self._sdk = anthropic
        self.model = model
        self.base_url = base_url or os.environ.get("ANTHROPIC_BASE_URL") or None
        self.where = f"Anthropic server {self.base_url or 'https://api.anthropic.com'}"
        key = api_key or os.environ.get("ANTHROPIC_API_KEY") or ""
        if not key:
            raise LLMConfigError("ANTHROPIC_API_KEY is not set: export it to use anthropic:MODEL")
        self._secret = key
        self.timeout = timeout or default_timeout()
        self.retry = RetryPolicy(
            max(1, int(max_attempts or default_attempts())), base_delay, max_delay, sleep
        )
        self._client = anthropic.Anthropic(
            api_key=key, base_url=self.base_url, max_retries=0, timeout=self.timeout
        )
        # Recent SDKs take no sampling parameters; send only what this SDK accepts.
        self._accepted = set(inspect.signature(self._client.messages.create).parameters)

    def cache_identity(self) -> str:
        return f"anthropic:{self.base_url or 'https://api.anthropic.com'}:{self.model}"

    def _request(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> dict[str, Any]:
        system = "\n\n".join(m["content"] for m in messages if m["role"] == "system")
        chat = [m for m in messages if m["role"] != "system"]
        request: dict[str, Any] = {
            "model": self.model,
            "messages": chat,
            "max_tokens": params.max_tokens,
            "temperature": params.temperature,
        }
        if params.top_p != 1.0:  # some Claude models refuse temperature and top_p together
            request["top_p"] = params.top_p
        if schema is not None and schema.get("type") == "object":
            request["tools"] = [
                {"name": TOOL_NAME, "description": "Give the answer.", "input_schema": schema}
            ]
            request["tool_choice"] = {"type": "tool", "name": TOOL_NAME}
        elif schema is not None:
            system = (system + "\n\n" if system else "") + schema_instruction(schema)
        if system:
            request["system"] = system
        return {k: v for k, v in request.items() if k in self._accepted}

    def generate(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> BackendReply:
        if params.value_probs:
            raise LLMConfigError(
                f"{self.where}: Anthropic's API gives no token probabilities; --scoring expected "
                "needs them (use --scoring greedy)"
            )
        request = self._request(messages, schema, params)
        return self.retry.run(lambda: self._once(request), f"{self.where}, model {self.model!r}")

    def _once(self, request: dict[str, Any]) -> BackendReply:
        sdk = self._sdk
        try:
            message = self._client.messages.create(**request)
        except sdk.AuthenticationError:
            raise LLMConfigError(
                f"{self.where} refused the API key (HTTP 401): check ANTHROPIC_API_KEY"
            ) from None
        except sdk.PermissionDeniedError:
            raise LLMConfigError(
                f"{self.where} denied access (HTTP 403): check ANTHROPIC_API_KEY and --model"
            ) from None
        except sdk.NotFoundError:
            raise LLMConfigError(
                f"{self.where}: model {self.model!r} not found (HTTP 404): check --model / "
                "GAMELLM_MODEL"
            ) from None
        except sdk.APITimeoutError:
            raise TransientBackendError(f"no answer within {self.timeout:g} s") from None
        except sdk.APIConnectionError as exc:
            raise connection_error(self.where, exc, self._scrub) from None
        except sdk.APIStatusError as exc:
            status = exc.status_code
            text = self._scrub(str(getattr(exc, "message", exc)))
            if status in (408, 409, 429) or status >= 500:
                raise TransientBackendError(
                    f"HTTP {status}: {text}",
                    retry_after_s=retry_after_seconds(getattr(exc.response, "headers", None)),
                ) from None
            raise LLMUnavailableError(f"{self.where}: HTTP {status}: {text}") from None
        except (sdk.APIResponseValidationError, ValueError, TypeError, KeyError, AttributeError):
            raise TransientBackendError("the server sent a malformed response") from None
        return self._reply_from(message)

    def _reply_from(self, message: Any) -> BackendReply:
        blocks = getattr(message, "content", None)
        if not isinstance(blocks, list):
            raise TransientBackendError("the server sent a malformed response (no content)")
        parts: list[str] = []
        for block in blocks:
            if getattr(block, "type", None) == "tool_use":
                parts = [json.dumps(getattr(block, "input", None))]
                break
            if getattr(block, "type", None) == "text":
                parts.append(str(getattr(block, "text", "")))
        usage = getattr(message, "usage", None)
        stop = getattr(message, "stop_reason", None)
        return BackendReply(
            text="".join(parts),
            prompt_tokens=int(getattr(usage, "input_tokens", 0) or 0),
            completion_tokens=int(getattr(usage, "output_tokens", 0) or 0),
            finish_reason="length" if stop == "max_tokens" else stop,
        )

    def _scrub(self, text: str) -> str:
        if self._secret and len(self._secret) >= 4:
            text = text.replace(self._secret, "[key]")
        text = " ".join(_KEYLIKE.sub("[key]", text).split())
        return text if len(text) <= 300 else text[:297] + "..."
