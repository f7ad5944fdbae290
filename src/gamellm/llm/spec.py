"""Model spec strings -> backends, and `make_client`.

Specs: "local" (embedded SmolLM2), "local:/path/model.gguf", "openai:MODEL[@BASE_URL]" (split at
the first ':' and the last '@'), "anthropic:MODEL" (optional extra; ANTHROPIC_API_KEY,
ANTHROPIC_BASE_URL), "null:first" / "null:random" (answers from the schema alone: controls with
no judgement), "scripted" (test double).
With no spec, GAMELLM_MODEL is used, else "local".
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from gamellm.llm.client import LLMClient
from gamellm.llm.errors import LLMConfigError

DEFAULT_SPEC = "local"
SPEC_HELP = (
    "model spec: local | local:/path/model.gguf | openai:MODEL[@BASE_URL] | anthropic:MODEL | "
    "null:first | null:random (default: $GAMELLM_MODEL, else local)"
)


@dataclass(frozen=True)
class ModelSpec:
    """A parsed spec: backend kind, model name/path (may be empty) and optional base URL."""

    kind: str
    model: str
    base_url: str | None = None


def parse_spec(spec: str | None) -> ModelSpec:
    """Parse a spec string (None -> $GAMELLM_MODEL -> "local"); LLMConfigError if malformed."""
    source = "--model"
    if spec is None or not spec.strip():
        env = os.environ.get("GAMELLM_MODEL", "").strip()
        spec, source = (env, "GAMELLM_MODEL") if env else (DEFAULT_SPEC, "default")
    spec = spec.strip()
    kind, sep, rest = spec.partition(":")
    kind = kind.lower()
    if kind in ("local", "scripted"):
        return ModelSpec(kind, rest.strip() if sep else "")
    if kind == "null":
        mode = rest.strip()
        if mode not in ("first", "random"):
            raise LLMConfigError(f"{source} {spec!r}: a null model is null:first or null:random")
        return ModelSpec(kind, mode)
    if kind in ("openai", "anthropic"):
        model, base_url = rest, None
        if kind == "openai" and "@" in rest:
            model, _, base_url = rest.rpartition("@")
            base_url = base_url.strip()
            if not base_url.startswith(("http://", "https://")):
                raise LLMConfigError(
                    f"{source} {spec!r}: base URL after '@' must start with http:// or https://"
                )
        model = model.strip()
        if not model:
            raise LLMConfigError(f"{source} {spec!r}: missing model name, e.g. {kind}:MODEL")
        return ModelSpec(kind, model, base_url or None)
    raise LLMConfigError(f"{source} {spec!r}: unknown backend {kind!r}; {SPEC_HELP}")


def format_spec(parsed: ModelSpec) -> str:
    """The canonical spec string of a parsed spec (what run folders record)."""
    text = parsed.kind + (f":{parsed.model}" if parsed.model else "")
    return text + (f"@{parsed.base_url}" if parsed.base_url else "")


def resolve_spec(spec: str | None) -> str:
    """The model a spec means here and now: `spec`, else $GAMELLM_MODEL, else "local".

    Run folders record this resolved form, so that a resume under another `GAMELLM_MODEL` is
    recognised as a different run. Raises LLMConfigError if the spec is malformed.
    """
    return format_spec(parse_spec(spec))


def make_backend(parsed: ModelSpec, replies: Sequence[Any] | None = None, **options: Any) -> Any:
    """Instantiate the backend for a parsed spec; options go to its constructor."""
    if parsed.kind == "scripted":
        from gamellm.llm.backends.scripted import ScriptedBackend

        return ScriptedBackend(replies, model=parsed.model or "scripted")
    if parsed.kind == "null":
        from gamellm.llm.backends.null import NullBackend

        return NullBackend(parsed.model)
    if parsed.kind == "local":
        from gamellm.llm.backends.local import LocalBackend

        return LocalBackend(parsed.model or None, **options)
    if parsed.kind == "openai":
        from gamellm.llm.backends.openai_compat import OpenAIBackend

        return OpenAIBackend(parsed.model, parsed.base_url, **options)
    if parsed.kind == "anthropic":
        from gamellm.llm.backends.anthropic_backend import AnthropicBackend

        return AnthropicBackend(parsed.model, **options)
    raise LLMConfigError(f"unknown backend {parsed.kind!r}")


def make_client(
    spec: str | None = None,
    cache: bool | None = None,
    cache_dir: str | None = None,
    transcript_path: str | None = None,
    max_calls: int | None = None,
    replies: Sequence[Any] | None = None,
    max_concurrency: int | None = None,
    **backend_options: Any,
) -> LLMClient:
    """A ready client for `spec` (see the module docstring).

    cache None = on at temperature 0 (off for "scripted"); replies feed the scripted double;
    backend_options (e.g. timeout, max_attempts, base_delay, dialect for openai) go to the
    backend. Raises LLMConfigError for a bad spec or missing model file/credentials.
    """
    parsed = parse_spec(spec)
    backend = make_backend(parsed, replies=replies, **backend_options)
    if max_concurrency is None:
        max_concurrency = 1 if parsed.kind in ("local", "scripted") else 4
    return LLMClient(
        backend,
        cache=cache,
        cache_dir=cache_dir,
        transcript_path=transcript_path,
        max_calls=max_calls,
        max_concurrency=max_concurrency,
    )
