"""Structured output: find the JSON in an answer, validate it, and word the errors for a re-prompt.

Nothing here fills gaps: truncated or invalid JSON is an error quoted back to the model, never
repaired by inventing values.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Callable
from typing import Any, cast

import jsonschema

SchemaLike = dict[str, Any] | type

_FENCE = re.compile(r"```[ \t]*(?:json|JSON)?[ \t]*\n?(.*?)```", re.DOTALL)
_MAX_ERRORS_QUOTED = 3


class OutputRejected(ValueError):
    """An answer failed extraction or validation; the message is quoted in the re-prompt."""


def _is_pydantic_model(schema: object) -> bool:
    return isinstance(schema, type) and hasattr(schema, "model_json_schema")


def schema_dict(schema: SchemaLike | None) -> dict[str, Any] | None:
    """The JSON Schema dict for a dict or a pydantic model class (None stays None)."""
    if schema is None:
        return None
    if _is_pydantic_model(schema):
        return cast(dict[str, Any], schema.model_json_schema())  # type: ignore[union-attr]
    if isinstance(schema, dict):
        _check_schema(schema)
        return schema
    raise TypeError(f"schema must be a JSON Schema dict or a pydantic model class, not {schema!r}")


def _check_schema(schema: dict[str, Any]) -> None:
    """Raise jsonschema's SchemaError when `schema` is not a valid JSON Schema (2020-12).

    Checking a schema against the metaschema takes milliseconds, and the planners build the same
    schema afresh for every call: a valid one is remembered by its JSON text (a schema that is
    not JSON text is checked every time; an invalid one raises every time)."""
    try:
        text = json.dumps(schema, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError):
        jsonschema.Draft202012Validator.check_schema(schema)
        return
    _check_schema_text(text)


@functools.lru_cache(maxsize=256)
def _check_schema_text(text: str) -> None:
    jsonschema.Draft202012Validator.check_schema(json.loads(text))


def extract_json(text: str, want: type | None = None) -> Any:
    """The first JSON object or array in `text`, tolerating code fences and prose around it.

    `want` (dict or list) prefers the first value of that type when both kinds appear.
    """
    stripped = text.strip()
    if not stripped:
        raise OutputRejected("the answer was empty; expected one JSON object")
    candidates = [m.group(1) for m in _FENCE.finditer(stripped)] + [stripped]
    decoder = json.JSONDecoder()
    saw_opening = False
    fallback: Any = None
    for candidate in candidates:
        for match in re.finditer(r"[\{\[]", candidate):
            saw_opening = True
            try:
                value, _ = decoder.raw_decode(candidate, match.start())
            except json.JSONDecodeError:
                continue
            if isinstance(value, dict | list):
                if want is None or isinstance(value, want):
                    return value
                if fallback is None:
                    fallback = value
    if fallback is not None:
        return fallback
    if saw_opening:
        raise OutputRejected(
            "the answer contains no complete JSON value (truncated or malformed JSON); "
            "reply with the whole JSON object and nothing else"
        )
    raise OutputRejected("the answer contains no JSON object; reply with one JSON object only")


def _path(error: jsonschema.ValidationError) -> str:
    parts = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path)
    return "$" + parts


def _short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def validate_against(data: Any, schema: SchemaLike) -> Any:
    """Check `data` against a schema dict (returns it) or a pydantic class (returns an instance)."""
    if _is_pydantic_model(schema):
        try:
            return schema.model_validate(data)  # type: ignore[union-attr]
        except ValueError as exc:  # pydantic.ValidationError is a ValueError
            errors = getattr(exc, "errors", None)
            if callable(errors):
                lines = [
                    f"at $.{'.'.join(str(p) for p in e.get('loc', ()))}: {e.get('msg')}"
                    for e in errors()[:_MAX_ERRORS_QUOTED]
                ]
                raise OutputRejected("; ".join(lines)) from exc
            raise OutputRejected(_short(str(exc))) from exc
    assert isinstance(schema, dict)
    validator = jsonschema.Draft202012Validator(schema)
    found = sorted(validator.iter_errors(data), key=lambda e: (list(e.absolute_path), e.message))
    if found:
        lines = [f"at {_path(e)}: {_short(e.message)}" for e in found[:_MAX_ERRORS_QUOTED]]
        more = len(found) - _MAX_ERRORS_QUOTED
        if more > 0:
            lines.append(f"and {more} more error(s)")
        raise OutputRejected("; ".join(lines))
    return data


def _wanted_type(schema: SchemaLike) -> type | None:
    if _is_pydantic_model(schema):
        return dict
    kind = schema.get("type") if isinstance(schema, dict) else None
    return {"object": dict, "array": list}.get(kind) if isinstance(kind, str) else None


def parse_answer(
    text: str, schema: SchemaLike, validate: Callable[[Any], Any] | None = None
) -> Any:
    """Extract, schema-check and (optionally) hook-check one answer; raise OutputRejected."""
    data = validate_against(extract_json(text, _wanted_type(schema)), schema)
    if validate is not None:
        try:
            data = validate(data)
        except OutputRejected:
            raise
        except ValueError as exc:
            raise OutputRejected(str(exc) or type(exc).__name__) from exc
    return data


def repair_prompt(error: str) -> str:
    """The follow-up user message after a rejected answer: quote the error, ask again."""
    return (
        f"Your previous answer could not be used: {error}\n"
        "Answer again with only one JSON object that follows the required schema, "
        "with every required field filled in, and no other text."
    )


def schema_instruction(schema: dict[str, Any]) -> str:
    """Text that tells a model the schema when the backend cannot enforce it at decoding."""
    return (
        "Reply with only one JSON object (no prose, no code fences) that validates against this "
        "JSON Schema:\n" + json.dumps(schema, separators=(",", ":"))
    )
