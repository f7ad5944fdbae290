"""Null models: answers written from the JSON schema alone, with no judgement (controls).

`null:first` gives the first enum value, the lowest allowed number, the shortest allowed list and
no optional property, everywhere; `null:random` draws uniformly within the schema (each optional
property with probability one half), from a generator seeded by the request and the call's seed,
so a run stays reproducible. They go through the whole prompt → schema → game → solver pipeline,
so a planner's rows with them show what the pipeline does with no judgement at all. Asked for
value probabilities, `null:first` is certain of its value and `null:random` spreads them evenly.
"""

from __future__ import annotations

import hashlib
import json
import math
import string
from typing import Any

import numpy as np

from gamellm.llm import value_probs
from gamellm.llm.errors import LLMConfigError
from gamellm.llm.types import BackendReply, Message, SamplingParams

MODES = ("first", "random")
_UNBOUNDED = 10.0  # the span drawn from when a number has no bounds


class NullBackend:
    """Writes an answer valid for the schema without reading the prompt (see the module)."""

    name = "null"

    def __init__(self, mode: str) -> None:
        if mode not in MODES:
            raise LLMConfigError(
                f"--model null:{mode}: unknown null model (choose null:first or null:random)"
            )
        self.model = mode

    def cache_identity(self) -> str:
        return f"null:{self.model}"

    def generate(
        self, messages: list[Message], schema: dict[str, Any] | None, params: SamplingParams
    ) -> BackendReply:
        if schema is None:
            return BackendReply(text="", finish_reason="stop")
        blob = json.dumps([messages, schema, params.seed], sort_keys=True, default=str)
        digest = int.from_bytes(hashlib.sha256(blob.encode()).digest()[:8], "little")
        rng = np.random.default_rng(digest) if self.model == "random" else None
        data = _value(schema, schema, rng)
        text = json.dumps(data, separators=(",", ":"))
        probs = None
        if params.value_probs:
            probs = (
                value_probs.one_hot(schema, data)
                if rng is None
                else value_probs.uniform(schema, data)
            )
        return BackendReply(text=text, finish_reason="stop", value_probs=probs)


def _resolve(node: Any, root: dict[str, Any]) -> dict[str, Any]:
    ref = node.get("$ref") if isinstance(node, dict) else None
    if isinstance(ref, str):
        for prefix in ("#/$defs/", "#/definitions/"):
            if ref.startswith(prefix):
                return _resolve(root.get(prefix[2:-1], {}).get(ref[len(prefix) :], {}), root)
    return node if isinstance(node, dict) else {}


def _bounds(node: dict[str, Any]) -> tuple[float, float]:
    low = node.get("minimum", node.get("exclusiveMinimum"))
    high = node.get("maximum", node.get("exclusiveMaximum"))
    lo = float(low) if isinstance(low, int | float) else None
    hi = float(high) if isinstance(high, int | float) else None
    if lo is None and hi is None:
        return 0.0, _UNBOUNDED
    if lo is None:
        return float(hi) - _UNBOUNDED, float(hi)  # type: ignore[arg-type]
    if hi is None:
        return lo, lo + _UNBOUNDED
    return lo, hi


def _value(schema: Any, root: dict[str, Any], rng: np.random.Generator | None) -> Any:
    node = _resolve(schema, root)
    for key in ("anyOf", "oneOf"):
        if isinstance(node.get(key), list) and node[key]:
            options = node[key]
            pick = 0 if rng is None else int(rng.integers(len(options)))
            return _value(options[pick], root, rng)
    if "const" in node:
        return node["const"]
    if "enum" in node:
        values = node["enum"]
        return values[0] if rng is None else values[int(rng.integers(len(values)))]
    kind = node.get("type")
    if isinstance(kind, list):
        kind = kind[0] if rng is None else kind[int(rng.integers(len(kind)))]
    if kind == "object":
        props: dict[str, Any] = node.get("properties", {})
        required = set(node.get("required", []))
        out = {}
        for name, sub in props.items():
            if name in required or (rng is not None and rng.random() < 0.5):
                out[name] = _value(sub, root, rng)
        return out
    if kind == "array":
        low = int(node.get("minItems", 0))
        high = int(node.get("maxItems", low + 3))
        count = low if rng is None else int(rng.integers(low, max(low, high) + 1))
        return [_value(node.get("items", {}), root, rng) for _ in range(count)]
    if kind == "integer":
        lo, hi = _bounds(node)
        first, last = math.ceil(lo), math.floor(hi)
        if node.get("exclusiveMinimum") is not None and first == lo:
            first += 1
        if node.get("exclusiveMaximum") is not None and last == hi:
            last -= 1
        return first if rng is None else int(rng.integers(first, last + 1))
    if kind == "number":
        lo, hi = _bounds(node)
        if rng is None:
            return lo if node.get("exclusiveMinimum") is None else lo + (hi - lo) * 1e-6
        return round(float(rng.uniform(lo, hi)), 6)
    if kind == "string":
        low = int(node.get("minLength", 0))
        if rng is None:
            return "a" * low
        high = int(node.get("maxLength", max(low, 8)))
        n = int(rng.integers(low, max(low, high) + 1))
        return "".join(rng.choice(list(string.ascii_lowercase), size=n))
    if kind == "boolean":
        return False if rng is None else bool(rng.integers(2))
    return None
