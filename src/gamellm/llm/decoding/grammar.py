"""Rewrite a JSON Schema into the form a decoding grammar can enforce fully.

llama-cpp-python's schema-to-grammar converter ignores integer bounds (minimum/maximum), so a
bounded integer is rewritten as an enum of its values (small ranges only). The original schema is
still what answers are validated against; this copy only steers decoding.
"""

from __future__ import annotations

import math
from typing import Any

MAX_ENUMERATED_INTEGERS = 256
_SUBSCHEMA_LISTS = ("anyOf", "oneOf", "allOf", "prefixItems")
_SUBSCHEMA_MAPS = ("properties", "$defs", "definitions", "patternProperties")
_SUBSCHEMA_SINGLE = ("items", "additionalProperties", "not", "contains")


def _integer_bounds(schema: dict[str, Any]) -> tuple[int, int] | None:
    low, high = schema.get("minimum"), schema.get("maximum")
    ex_low, ex_high = schema.get("exclusiveMinimum"), schema.get("exclusiveMaximum")
    lows = [math.ceil(low)] if isinstance(low, int | float) else []
    if isinstance(ex_low, int | float) and not isinstance(ex_low, bool):
        lows.append(math.floor(ex_low) + 1)
    highs = [math.floor(high)] if isinstance(high, int | float) else []
    if isinstance(ex_high, int | float) and not isinstance(ex_high, bool):
        highs.append(math.ceil(ex_high) - 1)
    if not lows or not highs:
        return None
    return max(lows), min(highs)


def grammar_friendly(schema: Any) -> Any:
    """A copy of `schema` with small bounded integer ranges turned into enums."""
    if not isinstance(schema, dict):
        return schema
    out = dict(schema)
    if out.get("type") == "integer" and "enum" not in out and "multipleOf" not in out:
        bounds = _integer_bounds(out)
        if bounds is not None and 0 <= bounds[1] - bounds[0] < MAX_ENUMERATED_INTEGERS:
            rest = {
                k: v
                for k, v in out.items()
                if k not in ("type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")
            }
            return {**rest, "enum": list(range(bounds[0], bounds[1] + 1))}
    for key in _SUBSCHEMA_LISTS:
        if isinstance(out.get(key), list):
            out[key] = [grammar_friendly(s) for s in out[key]]
    for key in _SUBSCHEMA_MAPS:
        if isinstance(out.get(key), dict):
            out[key] = {name: grammar_friendly(s) for name, s in out[key].items()}
    for key in _SUBSCHEMA_SINGLE:
        if isinstance(out.get(key), dict):
            out[key] = grammar_friendly(out[key])
    return out
