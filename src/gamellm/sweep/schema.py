"""The JSON Schema of a sweep file, and its structural errors as one line naming the key.

The schema is the single description of the file's shape (keys, types, ranges, enums); it is
printed in docs/sweeps.md and checked first when a file is loaded. What needs the registry or
the other keys (known tasks and planners, model names, scenario files, exclusions that match
nothing) is checked afterwards by `gamellm.sweep.spec`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import jsonschema

from gamellm.design import SCORE_MODES, SCORINGS
from gamellm.games import CONCEPTS
from gamellm.planners import OPTION_ORDERS

NAME_PATTERN = "^[A-Za-z0-9_.-]+$"
#: the design axes of LLM planners, by their sweep-file names (`option_order` is
#: `--option-order`); each takes one value or a list of values
DESIGN_AXES: tuple[str, ...] = (
    "concept",
    "scores",
    "prune",
    "option_order",
    "scoring",
    "votes",
    "temperature",
    "hints",
)
GRID_AXES: tuple[str, ...] = ("tasks", "planners", "models", *DESIGN_AXES)
TUNERS = ("llm", "baseline")


def _one_or_many(item: dict[str, Any]) -> dict[str, Any]:
    """A value, or a non-empty list of values (a grid axis)."""
    return {"oneOf": [item, {"type": "array", "items": item, "minItems": 1}]}


_NAME = {"type": "string", "pattern": NAME_PATTERN}
_SEED = {"type": "integer", "minimum": 0}
_AXIS_ITEMS: dict[str, dict[str, Any]] = {
    "tasks": _NAME,
    "planners": _NAME,
    "models": _NAME,
    "concept": {"enum": list(CONCEPTS)},
    "scores": {"enum": list(SCORE_MODES)},
    "prune": {"type": "integer", "minimum": 0},
    "option_order": {"enum": list(OPTION_ORDERS)},
    "scoring": {"enum": list(SCORINGS)},
    "votes": {"type": "integer", "minimum": 1},
    "temperature": {"type": "number", "minimum": 0, "maximum": 2},
    "hints": {"type": "boolean"},
}

SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "gamellm sweep file",
    "type": "object",
    "additionalProperties": False,
    "anyOf": [{"required": ["grid"]}, {"required": ["tuning"]}],
    "properties": {
        "name": {**_NAME, "description": "the sweep's name (default: the file's stem)"},
        "seed": {
            **_one_or_many(_SEED),
            "description": "seed of episode 0 (episode i uses seed + i); a list is an axis",
        },
        "episodes": {"type": "integer", "minimum": 1, "description": "episodes per cell"},
        "max_decisions": {"type": ["integer", "null"], "minimum": 1},
        "models": {
            "type": "object",
            "description": "the models by name, each with its limits over the whole sweep",
            "propertyNames": {"pattern": NAME_PATTERN},
            "additionalProperties": {
                "type": "object",
                "additionalProperties": False,
                "required": ["spec"],
                "properties": {
                    "spec": {"type": "string", "minLength": 1},
                    "concurrency": {"type": "integer", "minimum": 1},
                    "calls_per_minute": {"type": "number", "exclusiveMinimum": 0},
                    "budget": {"type": "integer", "minimum": 0},
                    "cache": {"type": "boolean"},
                    "cache_dir": {"type": "string", "minLength": 1},
                },
            },
        },
        "tasks": {
            "type": "object",
            "description": "per-task settings: episodes, max_decisions, the task's own flags",
            "propertyNames": {"pattern": NAME_PATTERN},
            "additionalProperties": {
                "type": "object",
                "additionalProperties": False,
                "properties": {
                    "episodes": {"type": "integer", "minimum": 1},
                    "max_decisions": {"type": ["integer", "null"], "minimum": 1},
                    "options": {
                        "type": "object",
                        "additionalProperties": {"type": ["string", "number", "boolean", "null"]},
                    },
                },
            },
        },
        "grid": {
            "type": "object",
            "additionalProperties": False,
            "required": ["tasks", "planners"],
            "properties": {axis: _one_or_many(item) for axis, item in _AXIS_ITEMS.items()},
        },
        "exclude": {
            "type": "array",
            "items": {
                "type": "object",
                "minProperties": 1,
                "additionalProperties": False,
                "properties": {axis: _one_or_many(item) for axis, item in _AXIS_ITEMS.items()},
            },
        },
        "tuning": {
            "type": "object",
            "additionalProperties": False,
            "required": ["scenarios"],
            "properties": {
                "scenarios": _one_or_many({"type": "string", "minLength": 1}),
                "tuners": _one_or_many({"enum": list(TUNERS)}),
                "models": _one_or_many(_NAME),
                "seeds": _one_or_many(_SEED),
                "rounds": {"type": "integer", "minimum": 1, "maximum": 100},
                "temperature": {"type": "number", "minimum": 0, "maximum": 2},
            },
        },
    },
}


def key_path(parts: Sequence[Any]) -> str:
    """`grid.planners[2]` from ("grid", "planners", 2)."""
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _describe(error: jsonschema.ValidationError) -> str:
    """One line naming the key and the problem."""
    where = key_path(list(error.absolute_path))
    prefix = f"{where}: " if where else ""
    kind, value, instance = error.validator, error.validator_value, error.instance
    shown = json.dumps(instance)[:60]
    if kind == "additionalProperties":
        known = sorted((error.schema.get("properties") or {}).keys())
        extra = sorted(set(instance) - set(known))
        name = f"{where}.{extra[0]}" if where and extra else (extra[0] if extra else where)
        return f"{name}: unknown key" + (f" (known: {', '.join(known)})" if known else "")
    if kind == "required":
        missing = [k for k in value if k not in instance]
        return f"{prefix}missing key {missing[0]!r}" if missing else f"{prefix}{error.message}"
    if kind == "anyOf" and not where:
        return "the file needs a grid: section, a tuning: section, or both"
    if kind == "type":
        wanted = value if isinstance(value, str) else " or ".join(value)
        return f"{prefix}expected {wanted}, got {shown}"
    if kind == "enum":
        return f"{prefix}expected one of {', '.join(map(str, value))}, got {shown}"
    if kind in ("minimum", "exclusiveMinimum"):
        word = "at least" if kind == "minimum" else "above"
        return f"{prefix}must be {word} {value}, got {shown}"
    if kind == "maximum":
        return f"{prefix}must be at most {value}, got {shown}"
    if kind in ("minItems", "minLength", "minProperties"):
        return f"{prefix}must not be empty"
    if kind == "pattern":
        return f"{prefix}{shown} may hold only letters, digits, '_', '.' and '-'"
    return f"{prefix}{error.message}"


def structural_error(data: Any) -> str | None:
    """The first problem with the file's shape (one line naming the key), or None."""
    validator = jsonschema.Draft202012Validator(SCHEMA)
    errors = list(validator.iter_errors(data))
    if not errors:
        return None
    error = jsonschema.exceptions.best_match(errors)
    # a value-or-list that is neither: explain the problem of the branch it was meant for
    while error.validator == "oneOf" and error.context:
        branch = 1 if isinstance(error.instance, list) else 0
        inner = [e for e in error.context if list(e.relative_schema_path)[:1] == [branch]]
        error = jsonschema.exceptions.best_match(inner or error.context)
    return _describe(error)
