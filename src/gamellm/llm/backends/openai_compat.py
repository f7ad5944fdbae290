"""Any OpenAI-compatible server (OpenAI, vLLM, Ollama, llama.cpp server, LM Studio) through the
official `openai` SDK, with our own bounded retry policy (the SDK's is switched off).

Schema enforcement dialects (GAMELLM_OPENAI_DIALECT or the `dialect` option)::

  json_schema  OpenAI / vLLM / Ollama: response_format={"type": "json_schema", ...}
  json_object  llama.cpp server: response_format={"type": "json_object", "schema": S}
  text         no enforcement: the schema goes into the prompt; validation + re-prompts remain
  auto         (default) try json_schema, fall back to json_object, then text, when the server
               rejects the request with HTTP 400/422; the working dialect is remembered.
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from gamellm.llm import value_probs
from gamellm.llm.backends.retry import (
    RetryPolicy,
    connection_error,
    default_attempts,
    default_timeout,
    retry_after_seconds,
)
from gamellm.llm.decoding.grammar import grammar_friendly
from gamellm.llm.errors import LLMConfigError, LLMUnavailableError, TransientBackendError
from gamellm.llm.structured import schema_instruction
from gamellm.llm.types import BackendReply, Message, SamplingParams

DIALECTS = ("auto", "json_schema", "json_object", "text")
LOGPROB_ALTERNATIVES = 20  # top_logprobs per token: OpenAI's maximum
OPENAI_DEFAULT_URL = "https://api.openai.com/v1"
RETRYABLE_STATUS = {408, 409, 425, 429}
_FORMAT_WORDS = ("response_format", "json_schema", "json_object", "schema")
_KEYLIKE = re.compile(r"\b(sk-[A-Za-z0-9_\-*]{6,}|Bearer\s+\S+)")


class _DialectRejected(Exception):
    """The server refused the response_format of this dialect (HTTP 400/422)."""


class OpenAIBackend:
    """Chat completions against one model at one base URL; see the module docstring."""

    name = "openai"

    def __init__(
        self,
        model: str,
        base_url: str | None = None,
        *,
        api_key: str | None = None,
        dialect: str | None = None,
        timeout: float | None = None,
        max_attempts: int | None = None,
        base_delay: float = 0.5,
        max_delay: float = 30.0,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        try:
            import openai
        except ImportError as exc:  # pragma: no cover - openai is a runtime dependency
            raise LLMConfigError("the openai backend needs the 'openai' package") from exc
        self._openai = openai
        self.model = model
        self.base_url = (base_url or os.environ.get("OPENAI_BASE_URL") or "").strip() or None
        self.where = f"server {self.base_url or OPENAI_DEFAULT_URL}"
        key = api_key or os.environ.get("OPENAI_API_KEY") or ""
        if not key:
            if self.base_url is None or "api.openai.com" in self.base_url:
                raise LLMConfigError(
                    "OPENAI_API_KEY is not set: export it for OpenAI, or give a local server as "
                    "--model openai:MODEL@http://HOST:PORT/v1 (any dummy key works there)"
                )
            key = "not-needed"
        self._secret = key
        chosen = (dialect or os.environ.get("GAMELLM_OPENAI_DIALECT") or "auto").strip().lower()
        if chosen not in DIALECTS:
            raise LLMConfigError(
                f"GAMELLM_OPENAI_DIALECT={chosen!r}: expected one of {', '.join(DIALECTS)}"
            )
        self.dialect_option = chosen
        self.dialect: str | None = None if chosen == "auto" else chosen
        self.timeout = timeout or default_timeout()
        self.retry = RetryPolicy(
            max_attempts=max(1, int(max_attempts or default_attempts())),
            base_delay=base_delay,
            max_delay=max_delay,
            sleep=sleep,
        )
        self._token_param = "max_tokens"
        self._send_sampling = True
        self._last_logprobs: list[tuple[str, list[tuple[str, float]]]] | None = None
        self._client = openai.OpenAI(
            api_key=key, base_url=self.base_url, max_retries=0, timeout=self.timeout
        )

    def cache_identity(self) -> str:
        return f"openai:{self.base_url or OPENAI_DEFAULT_URL}:{self.model}"

    # -- one structured call, trying dialects in auto mode ---------------------------------

    def generate(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> BackendReply:
        if schema is None:
            return self._with_backoff(messages, None, params, "text")
        order = [self.dialect] if self.dialect else ["json_schema", "json_object", "text"]
        for dialect in order:
            try:
                reply = self._with_backoff(messages, schema, params, dialect)
            except _DialectRejected as exc:
                if self.dialect_option != "auto" or dialect == "text":
                    raise LLMConfigError(
                        f"{self.where} rejected response_format {dialect!r} ({exc}); set "
                        "GAMELLM_OPENAI_DIALECT to json_schema, json_object or text"
                    ) from None
                continue
            self.dialect = dialect
            return reply
        raise AssertionError("unreachable: the text dialect never raises _DialectRejected")

    def _request(
        self,
        messages: list[Message],
        schema: dict[str, Any] | None,
        params: SamplingParams,
        dialect: str,
    ) -> dict[str, Any]:
        request: dict[str, Any] = {
            "model": self.model,
            "messages": messages,
            self._token_param: params.max_tokens,
        }
        if self._send_sampling:
            request.update(temperature=params.temperature, top_p=params.top_p)
        if params.seed is not None:
            request["seed"] = params.seed
        if params.value_probs:
            request.update(logprobs=True, top_logprobs=LOGPROB_ALTERNATIVES)
        if schema is None:
            return request
        if dialect == "json_schema":
            request["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "answer", "schema": schema, "strict": False},
            }
        elif dialect == "json_object":
            # llama-cpp-python's server ignores integer bounds in its grammar: enumerate them.
            request["response_format"] = {"type": "json_object", "schema": grammar_friendly(schema)}
        else:
            request["messages"] = _with_schema_instruction(messages, schema)
        return request

    def _with_backoff(
        self,
        messages: list[Message],
        schema: dict[str, Any] | None,
        params: SamplingParams,
        dialect: str,
    ) -> BackendReply:
        reply = self.retry.run(
            lambda: self._once(self._request(messages, schema, params, dialect), dialect),
            f"{self.where}, model {self.model!r}",
        )
        if not params.value_probs or schema is None:
            return reply
        tokens = self._last_logprobs
        if tokens is None:
            return reply  # the client reports that no probabilities came back
        try:
            probs = value_probs.from_logprobs(reply.text, tokens, schema)
        except (ValueError, IndexError):
            return reply
        return replace(reply, value_probs=probs)

    def _once(self, request: dict[str, Any], dialect: str) -> BackendReply:
        oa = self._openai
        try:
            completion = self._client.chat.completions.create(**request)
        except oa.AuthenticationError:
            raise LLMConfigError(
                f"{self.where} refused the API key (HTTP 401): check OPENAI_API_KEY"
            ) from None
        except oa.PermissionDeniedError:
            raise LLMConfigError(
                f"{self.where} denied access to model {self.model!r} (HTTP 403): check "
                "OPENAI_API_KEY and --model / GAMELLM_MODEL"
            ) from None
        except oa.NotFoundError:
            raise LLMConfigError(
                f"{self.where}: model {self.model!r} not found (HTTP 404): check --model / "
                "GAMELLM_MODEL and the base URL (OPENAI_BASE_URL or the part after '@')"
            ) from None
        except (oa.BadRequestError, oa.UnprocessableEntityError) as exc:
            message = self._scrub(_status_message(exc))
            lowered = message.lower()
            if "max_completion_tokens" in message and self._token_param == "max_tokens":
                self._token_param = "max_completion_tokens"
                raise TransientBackendError("retrying with max_completion_tokens") from None
            if (
                self._send_sampling
                and ("temperature" in lowered or "top_p" in lowered)
                and ("unsupported" in lowered or "not support" in lowered)
            ):
                # Reasoning models take no sampling parameters: send none from now on.
                self._send_sampling = False
                raise TransientBackendError("retrying without temperature/top_p") from None
            if "logprobs" in request and "logprob" in lowered:
                raise LLMConfigError(
                    f"{self.where} does not give token probabilities ({message}); "
                    "--scoring expected needs them (use --scoring greedy)"
                ) from None
            if "response_format" in request and any(w in lowered for w in _FORMAT_WORDS):
                raise _DialectRejected(message) from None
            if "model" in message.lower() and ("not found" in message or "exist" in message):
                raise LLMConfigError(
                    f"{self.where}: {message}: check --model / GAMELLM_MODEL"
                ) from None
            raise LLMUnavailableError(f"{self.where} rejected the request: {message}") from None
        except oa.APITimeoutError:
            raise TransientBackendError(f"no answer within {self.timeout:g} s") from None
        except oa.APIConnectionError as exc:
            raise connection_error(self.where, exc, self._scrub) from None
        except oa.APIStatusError as exc:
            status = exc.status_code
            message = self._scrub(_status_message(exc))
            if "response_format" in request and "response_format" in message:
                # llama.cpp's server answers an unknown response_format with HTTP 500.
                raise _DialectRejected(f"HTTP {status}: {message}") from None
            if status == 429 and "insufficient_quota" in message:
                raise LLMUnavailableError(f"{self.where}: quota exhausted: {message}") from None
            if status in RETRYABLE_STATUS or status >= 500:
                raise TransientBackendError(
                    f"HTTP {status}: {message}",
                    retry_after_s=retry_after_seconds(getattr(exc.response, "headers", None)),
                ) from None
            raise LLMUnavailableError(f"{self.where}: HTTP {status}: {message}") from None
        except oa.APIResponseValidationError:
            raise TransientBackendError("the server sent a malformed response") from None
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            raise TransientBackendError(
                f"the server sent a malformed response ({type(exc).__name__})"
            ) from None
        return self._reply_from(completion)

    def _reply_from(self, completion: Any) -> BackendReply:
        choices = getattr(completion, "choices", None)
        if not choices:
            raise TransientBackendError("the server sent a malformed response (no choices)")
        self._last_logprobs = _token_logprobs(getattr(choices[0], "logprobs", None))
        message = getattr(choices[0], "message", None)
        text = getattr(message, "content", None)
        if not isinstance(text, str):
            refusal = getattr(message, "refusal", None)
            if refusal:
                return BackendReply(text=str(refusal))
            raise TransientBackendError("the server sent a response without message content")
        usage = getattr(completion, "usage", None)
        return BackendReply(
            text=text,
            prompt_tokens=int(getattr(usage, "prompt_tokens", 0) or 0),
            completion_tokens=int(getattr(usage, "completion_tokens", 0) or 0),
            finish_reason=getattr(choices[0], "finish_reason", None),
        )

    def _scrub(self, text: str) -> str:
        """Remove anything key-like from a server message before it reaches a log or screen."""
        if self._secret and len(self._secret) >= 4:
            text = text.replace(self._secret, "[key]")
        text = " ".join(_KEYLIKE.sub("[key]", text).split())
        return text if len(text) <= 300 else text[:297] + "..."


def _token_logprobs(logprobs: Any) -> list[tuple[str, list[tuple[str, float]]]] | None:
    """(token, [(alternative, logprob), ...]) per answer token, or None when there are none."""
    content = getattr(logprobs, "content", None)
    if not content:
        return None
    out = []
    for item in content:
        token = getattr(item, "token", None)
        if not isinstance(token, str):
            return None
        alternatives = [
            (str(getattr(alt, "token", "")), float(getattr(alt, "logprob", -math.inf)))
            for alt in (getattr(item, "top_logprobs", None) or [])
        ]
        if not alternatives:
            alternatives = [(token, float(getattr(item, "logprob", 0.0)))]
        out.append((token, alternatives))
    return out


def _status_message(exc: Any) -> str:
    body = getattr(exc, "body", None)
    if isinstance(body, dict):
        inner = body.get("error", body)
        if isinstance(inner, dict) and inner.get("message"):
            return str(inner["message"])
        if isinstance(inner, str):
            return inner
        if body.get("detail"):
            return str(body["detail"])
    return str(getattr(exc, "message", "") or exc)


def _with_schema_instruction(messages: list[Message], schema: dict[str, Any]) -> list[Message]:
    instruction = schema_instruction(schema)
    if messages and messages[0]["role"] == "system":
        first = {"role": "system", "content": messages[0]["content"] + "\n\n" + instruction}
        return [first, *messages[1:]]
    return [{"role": "system", "content": instruction}, *messages]
