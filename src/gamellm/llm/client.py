"""LLMClient: one model behind a backend, with structured output, re-prompts, cache, transcript,
call budget and accounting. Sync `complete` and async `acomplete` (concurrency-limited).

A `CallLimiter` (`gamellm.llm.limits`) set on the client is consulted before every request
sent to the backend, so the limits of one model (calls in flight, calls per minute, a budget)
can hold across every client that shares the limiter, in one process or across a cluster.
"""

from __future__ import annotations

import asyncio
import os
import threading
import time
import weakref
from collections.abc import Callable
from typing import Any

from gamellm.llm.cache import AnswerCache, ResponseCache, cache_key
from gamellm.llm.errors import CallBudgetExceeded, LLMConfigError, LLMOutputError
from gamellm.llm.limits import CallLimiter
from gamellm.llm.structured import (
    OutputRejected,
    SchemaLike,
    parse_answer,
    repair_prompt,
    schema_dict,
)
from gamellm.llm.transcript import Transcript, TranscriptSink
from gamellm.llm.types import Backend, BackendReply, LLMResponse, Message, SamplingParams
from gamellm.llm.usage import LLMStats


def _check_messages(messages: list[Message]) -> list[Message]:
    if not isinstance(messages, list) or not messages:
        raise TypeError("messages must be a non-empty list of {'role': ..., 'content': ...}")
    checked = []
    for i, message in enumerate(messages):
        role, content = message.get("role"), message.get("content")
        if role not in ("system", "user", "assistant") or not isinstance(content, str):
            raise TypeError(f"messages[{i}] needs role system/user/assistant and string content")
        checked.append({"role": role, "content": content})
    return checked


class LLMClient:
    """Talks to one backend. Thread-safe; share one client across a run for shared accounting.

    cache: True/False, or None for "on at temperature 0" (never for the scripted double unless
    asked). max_calls bounds first attempts (cache hits included, so a rerun stops at the same
    point); the call that would exceed it raises CallBudgetExceeded before anything is sent.
    `limiter` is asked before every backend request (see the module docstring);
    `response_cache` and `transcript` replace the SQLite file and the transcript file (e.g. a
    worker's `RecordingCache` and `TranscriptBuffer`).
    """

    def __init__(
        self,
        backend: Backend,
        cache: bool | None = None,
        cache_dir: str | None = None,
        transcript_path: str | None = None,
        max_calls: int | None = None,
        max_concurrency: int = 4,
        *,
        limiter: CallLimiter | None = None,
        response_cache: AnswerCache | None = None,
        transcript: TranscriptSink | None = None,
    ) -> None:
        if max_calls is not None and max_calls < 0:
            raise ValueError("max_calls must be >= 0")
        self.backend = backend
        self.stats = LLMStats()
        self.max_calls = max_calls
        self.max_concurrency = max(1, int(max_concurrency))
        self._cache_mode = cache
        self._cache_dir = cache_dir
        self._cache: AnswerCache | None = None
        self._own_cache = response_cache is None
        if response_cache is not None:
            self._cache = response_cache
        self._cache_pid = os.getpid()
        self._cache_lock = threading.Lock()
        self.transcript: TranscriptSink | None = transcript
        if transcript is None and transcript_path:
            self.transcript = Transcript(transcript_path)
        self.limiter = limiter
        self._budget_lock = threading.Lock()
        self._semaphores: weakref.WeakKeyDictionary[Any, asyncio.Semaphore] = (
            weakref.WeakKeyDictionary()
        )

    @property
    def model(self) -> str:
        """The model name as the backend reports it."""
        return self.backend.model

    @property
    def spec(self) -> str:
        """Backend and model as one string, e.g. ``local:SmolLM2-135M-Instruct.Q4_1``."""
        return f"{self.backend.name}:{self.backend.model}"

    def _use_cache(self, params: SamplingParams) -> bool:
        if self._cache_mode is None:
            # the doubles (scripted, null) answer instantly: caching them would only hide calls
            return params.temperature == 0.0 and self.backend.name not in ("scripted", "null")
        return bool(self._cache_mode)

    def _get_cache(self) -> AnswerCache:
        with self._cache_lock:
            if not self._own_cache and self._cache is not None:
                return self._cache
            # A connection inherited through fork() must not be used: open a fresh one.
            if self._cache is None or self._cache_pid != os.getpid():
                self._cache = ResponseCache(self._cache_dir)
                self._cache_pid = os.getpid()
            return self._cache

    def _reserve_call(self) -> None:
        with self._budget_lock:
            if self.max_calls is not None and self.stats.calls >= self.max_calls:
                raise CallBudgetExceeded(
                    f"--max-calls {self.max_calls} reached: stopping before call "
                    f"{self.stats.calls + 1} (raise --max-calls to continue)"
                )
            self.stats.count(calls=1)

    def _log(self, **record: Any) -> None:
        if self.transcript is not None:
            self.transcript.write({"backend": self.backend.name, "model": self.model, **record})

    def complete(
        self,
        messages: list[Message],
        schema: SchemaLike | None = None,
        validate: Callable[[Any], Any] | None = None,
        temperature: float = 0.0,
        top_p: float = 1.0,
        max_tokens: int = 1024,
        seed: int | None = None,
        retries: int = 2,
        value_probs: bool = False,
    ) -> LLMResponse:
        """One structured (or free-text, without a schema) answer; see the module docstring.

        On a rejected answer the conversation is extended with the answer and a message quoting
        the error, up to `retries` times; then LLMOutputError with the raw text and errors.
        With `value_probs`, the response also carries the model's probability of each allowed
        value at the answer's leaves; a backend that cannot give them is an `LLMConfigError`.
        """
        conversation = _check_messages(messages)
        schema_json = schema_dict(schema)
        if validate is not None and schema is None:
            raise TypeError("validate needs a schema: it receives the parsed JSON")
        if retries < 0 or max_tokens < 1:
            raise ValueError(f"need retries >= 0 and max_tokens >= 1, got {retries}, {max_tokens}")
        if not 0.0 <= temperature <= 2.0 or not 0.0 < top_p <= 1.0:
            raise ValueError(
                f"need 0 <= temperature <= 2 and 0 < top_p <= 1, got {temperature}, {top_p}"
            )
        params = SamplingParams(
            float(temperature), float(top_p), int(max_tokens), seed, bool(value_probs)
        )
        self._reserve_call()
        started = time.perf_counter()

        use_cache = self._use_cache(params)
        first_key = None
        if use_cache:
            first_key = cache_key(self.backend.cache_identity(), conversation, schema_json, params)
            hit = self._get_cache().get(first_key)
            if hit is not None:
                response = self._from_cache(hit, conversation, schema, validate, started)
                if response is not None:
                    return response

        errors: list[str] = []
        prompt_tokens = completion_tokens = 0
        reply = BackendReply(text="")
        for attempt in range(retries + 1):
            if attempt:
                self.stats.count(retries=1)
            limiter = self.limiter
            ticket = limiter.acquire() if limiter is not None else None
            attempt_started = time.perf_counter()
            try:
                reply = self.backend.generate(conversation, schema_json, params)
            except Exception as exc:
                self.stats.count(failures=1, latency_s=time.perf_counter() - attempt_started)
                self._log(
                    messages=conversation,
                    response=None,
                    error=str(exc),
                    attempt=attempt,
                    cached=False,
                    latency_s=time.perf_counter() - attempt_started,
                )
                raise
            finally:
                if limiter is not None and ticket is not None:
                    limiter.release(ticket)
            attempt_latency = time.perf_counter() - attempt_started
            prompt_tokens += reply.prompt_tokens
            completion_tokens += reply.completion_tokens
            self.stats.count(
                prompt_tokens=reply.prompt_tokens,
                completion_tokens=reply.completion_tokens,
                latency_s=attempt_latency,
            )
            try:
                data = parse_answer(reply.text, schema, validate) if schema is not None else None
            except OutputRejected as exc:
                problem = str(exc)
                if reply.finish_reason == "length":
                    problem += f" (the answer was cut off at max_tokens={params.max_tokens})"
                errors.append(problem)
                self._log(
                    messages=conversation,
                    response=reply.text,
                    error=problem,
                    attempt=attempt,
                    cached=False,
                    latency_s=attempt_latency,
                    usage=_usage(reply),
                )
                conversation = [
                    *conversation,
                    {"role": "assistant", "content": reply.text},
                    {"role": "user", "content": repair_prompt(problem)},
                ]
                continue
            self._log(
                messages=conversation,
                response=reply.text,
                error=None,
                attempt=attempt,
                cached=False,
                latency_s=attempt_latency,
                usage=_usage(reply),
            )
            if params.value_probs and reply.value_probs is None:
                raise LLMConfigError(
                    f"{self.spec}: this model gave no token probabilities; scoring by expected "
                    "value (--scoring expected) needs the embedded model, a null model or an "
                    "OpenAI-compatible server that returns logprobs (use --scoring greedy)"
                )
            if use_cache and first_key is not None:
                self._get_cache().put(first_key, reply)
            return LLMResponse(
                text=reply.text,
                data=data,
                model=self.model,
                cached=False,
                latency_s=time.perf_counter() - started,
                prompt_tokens=prompt_tokens,
                completion_tokens=completion_tokens,
                retries=attempt,
                value_probs=reply.value_probs,
            )
        self.stats.count(failures=1)
        raise LLMOutputError(
            f"{self.model} gave no valid answer after {retries + 1} attempt(s): {errors[-1]}",
            raw_text=reply.text,
            errors=errors,
        )

    def _from_cache(
        self,
        hit: BackendReply,
        conversation: list[Message],
        schema: SchemaLike | None,
        validate: Callable[[Any], Any] | None,
        started: float,
    ) -> LLMResponse | None:
        """A response from a cached reply, or None if it no longer validates (e.g. new hook)."""
        try:
            data = parse_answer(hit.text, schema, validate) if schema is not None else None
        except OutputRejected:
            return None
        latency = time.perf_counter() - started
        self.stats.count(cached=1, latency_s=latency)
        self._log(
            messages=conversation,
            response=hit.text,
            error=None,
            attempt=0,
            cached=True,
            latency_s=latency,
            usage=_usage(hit),
        )
        return LLMResponse(
            text=hit.text,
            data=data,
            model=self.model,
            cached=True,
            latency_s=latency,
            prompt_tokens=hit.prompt_tokens,
            completion_tokens=hit.completion_tokens,
            retries=0,
            value_probs=hit.value_probs,
        )

    def _semaphore(self) -> asyncio.Semaphore:
        loop = asyncio.get_running_loop()
        semaphore = self._semaphores.get(loop)
        if semaphore is None:
            semaphore = asyncio.Semaphore(self.max_concurrency)
            self._semaphores[loop] = semaphore
        return semaphore

    async def acomplete(
        self,
        messages: list[Message],
        schema: SchemaLike | None = None,
        validate: Callable[[Any], Any] | None = None,
        temperature: float = 0.0,
        top_p: float = 1.0,
        max_tokens: int = 1024,
        seed: int | None = None,
        retries: int = 2,
        value_probs: bool = False,
    ) -> LLMResponse:
        """`complete` in a worker thread; at most `max_concurrency` in flight per event loop."""
        async with self._semaphore():
            return await asyncio.to_thread(
                self.complete,
                messages,
                schema=schema,
                validate=validate,
                temperature=temperature,
                top_p=top_p,
                max_tokens=max_tokens,
                seed=seed,
                retries=retries,
                value_probs=value_probs,
            )

    def close(self) -> None:
        """Release the cache connection (the client stays usable; it reopens on demand). A
        cache handed in as `response_cache` belongs to the caller and stays open."""
        with self._cache_lock:
            if self._cache is not None and self._own_cache:
                self._cache.close()
                self._cache = None


def _usage(reply: BackendReply) -> dict[str, Any]:
    return {
        "prompt_tokens": reply.prompt_tokens,
        "completion_tokens": reply.completion_tokens,
        "finish_reason": reply.finish_reason,
    }
