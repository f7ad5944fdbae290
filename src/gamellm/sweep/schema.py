"""The JSON Schema of a sweep file, and its structural errors as one line naming the key.

The schema is the single description of the file's shape (keys, types, ranges, enums); it
is published by `gamellm schema sweep` and checked first when a file is loaded. What needs the
registry or the other keys (known tasks, planners and concepts, model names, scenario files,
exclusions that match nothing) is checked afterwards by `gamellm.sweep.spec`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import jsonschema

from gamellm.design import SCORE_MODES, SCORINGS
from gamellm.knobs import axis_fields
from gamellm.planners import OPTION_ORDERS, DesignOptions

NAME_PATTERN = "^[A-Za-z0-9_.-]+$"
#: the design axes of LLM planners, by their sweep-file names (the knobs of `DesignOptions`);
#: each takes one value or a list of values
DESIGN_AXES: tuple[str, ...] = axis_fields(DesignOptions)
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
    # a built-in or registered concept: checked by name when the design options are built
    "concept": {"type": "string", "minLength": 1},
    "scores": {"enum": list(SCORE_MODES)},
    "prune": {"type": "integer", "minimum": 0},
    "option_order": {"enum": list(OPTION_ORDERS)},
    "scoring": {"enum": list(SCORINGS)},
    "votes": {"type": "integer", "minimum": 1},
    "temperature": {"type": "number", "minimum": 0, "maximum": 2},
    "hints": {"type": "boolean"},
}
_AXIS_MEANING: dict[str, str] = {
    "tasks": "The tasks (gamellm poacher, gamellm transport, any registered task).",
    "planners": "The planners; one a task does not have is skipped for that task.",
    "models": "The models (names from the models key) the LLM planners ask.",
    "concept": "The solution concept of the designed game (--concept).",
    "scores": "One team score per joint action, or one score per player (--scores).",
    "prune": "Keep the K most sensible options per agent first; 0 is off (--prune).",
    "option_order": "Options shown shuffled (seeded) or in the task's order (--option-order).",
    "scoring": "The model's one score per cell, or its expected score (--scoring).",
    "votes": "Answers per call, averaged or by majority (--votes).",
    "temperature": "The LLM planners' sampling temperature (--temperature).",
    "hints": "Add the task's strategy hints to the objective (--hints).",
}


def _field(title: str, description: str, schema: dict[str, Any]) -> dict[str, Any]:
    return {"title": title, "description": description, **schema}


def _axes(kind: str) -> dict[str, Any]:
    return {
        axis: _field(axis, f"{_AXIS_MEANING[axis]} {kind}", _one_or_many(item))
        for axis, item in _AXIS_ITEMS.items()
    }


_MODEL: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["spec"],
    "properties": {
        "spec": _field(
            "spec",
            "The model spec (--model): local, openai:MODEL@URL, ...",
            {"type": "string", "minLength": 1},
        ),
        "concurrency": _field(
            "concurrency",
            "At most this many calls in flight at once, over the whole sweep.",
            {"type": "integer", "minimum": 1},
        ),
        "calls_per_minute": _field(
            "calls_per_minute",
            "At most this many calls started per minute, over the whole sweep.",
            {"type": "number", "exclusiveMinimum": 0},
        ),
        "budget": _field(
            "budget",
            "At most this many model requests in all (re-asks included; across resumes).",
            {"type": "integer", "minimum": 0},
        ),
        "cache": _field(
            "cache", "Read and write the answer cache (default true).", {"type": "boolean"}
        ),
        "cache_dir": _field(
            "cache_dir", "The answer cache's folder.", {"type": "string", "minLength": 1}
        ),
    },
}

_TASK: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "episodes": _field(
            "episodes", "Episodes per cell of this task.", {"type": "integer", "minimum": 1}
        ),
        "max_decisions": _field(
            "max_decisions",
            "End an episode as capped after this many decisions (null: no cap).",
            {"type": ["integer", "null"], "minimum": 1},
        ),
        "options": _field(
            "options",
            "The task's own flags by name (e.g. generated: 48 for --generated 48).",
            {
                "type": "object",
                "additionalProperties": {"type": ["string", "number", "boolean", "null"]},
            },
        ),
    },
}

SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "$id": "gamellm:sweep",
    "title": "gamellm sweep file",
    "description": "A sweep (gamellm sweep FILE): the grid of tasks x planners x models x "
    "design options x seeds and the tuning runs to run, the models with their limits, and "
    "per-task settings; every cell becomes a normal run folder.",
    "type": "object",
    "additionalProperties": False,
    "anyOf": [{"required": ["grid"]}, {"required": ["tuning"]}],
    "properties": {
        "name": _field("name", "The sweep's name (default: the file's stem).", _NAME),
        "seed": _field(
            "seed",
            "Seed of episode 0 (episode i uses seed + i); a list is an axis.",
            _one_or_many(_SEED),
        ),
        "episodes": _field(
            "episodes",
            "Episodes per cell (default: each task's).",
            {"type": "integer", "minimum": 1},
        ),
        "max_decisions": _field(
            "max_decisions",
            "End an episode as capped after this many decisions (null: no cap).",
            {"type": ["integer", "null"], "minimum": 1},
        ),
        "models": _field(
            "models",
            "The models by name, each with its limits over the whole sweep.",
            {
                "type": "object",
                "propertyNames": {"pattern": NAME_PATTERN},
                "additionalProperties": _MODEL,
            },
        ),
        "tasks": _field(
            "tasks",
            "Per-task settings: episodes, max_decisions, the task's own flags.",
            {
                "type": "object",
                "propertyNames": {"pattern": NAME_PATTERN},
                "additionalProperties": _TASK,
            },
        ),
        "grid": _field(
            "grid",
            "The episodes cells: every combination of the axes (a value, or a list).",
            {
                "type": "object",
                "additionalProperties": False,
                "required": ["tasks", "planners"],
                "properties": _axes("An axis of the grid."),
            },
        ),
        "exclude": _field(
            "exclude",
            "Combinations to leave out: each item matches the cells that have all its values.",
            {
                "type": "array",
                "items": {
                    "type": "object",
                    "minProperties": 1,
                    "additionalProperties": False,
                    "properties": _axes("Values a left-out cell has."),
                },
            },
        ),
        "tuning": _field(
            "tuning",
            "The tuning cells: scenarios x tuners x models x seeds (gamellm tune --feedback auto).",
            {
                "type": "object",
                "additionalProperties": False,
                "required": ["scenarios"],
                "properties": {
                    "scenarios": _field(
                        "scenarios",
                        "Shipped scenario names or YAML paths.",
                        _one_or_many({"type": "string", "minLength": 1}),
                    ),
                    "tuners": _field(
                        "tuners",
                        "The LLM tuner, the baseline, or both.",
                        _one_or_many({"enum": list(TUNERS)}),
                    ),
                    "models": _field(
                        "models", "The models the LLM tuner asks.", _one_or_many(_NAME)
                    ),
                    "seeds": _field("seeds", "The sampling seeds.", _one_or_many(_SEED)),
                    "rounds": _field(
                        "rounds",
                        "The round cap.",
                        {"type": "integer", "minimum": 1, "maximum": 100},
                    ),
                    "temperature": _field(
                        "temperature",
                        "The sampling temperature.",
                        {"type": "number", "minimum": 0, "maximum": 2},
                    ),
                },
            },
        ),
    },
}


def _non_finite(value: Any, path: list[Any]) -> tuple[list[Any], float] | None:
    """The path and value of the first NaN or infinity in `value`, or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return path, value
    items = (
        value.items()
        if isinstance(value, Mapping)
        else enumerate(value)
        if isinstance(value, list)
        else ()
    )
    for key, item in items:
        found = _non_finite(item, [*path, key])
        if found is not None:
            return found
    return None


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
    odd = _non_finite(data, [])
    if odd is not None:  # JSON Schema bounds let NaN and infinity through
        return f"{key_path(odd[0])}: expected a finite number, got {odd[1]}"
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
