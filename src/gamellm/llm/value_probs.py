"""The model's probability of every allowed value at the leaves of a structured answer.

A score table answered greedily is one integer per cell, and a small model ties almost
everywhere; the probabilities the model gives each allowed score carry more (an expected score
per cell). Backends return them as `ValueProbs`: for each leaf of the answer that is a bounded
integer with few values or a string enum, identified by its path of keys and indices, the
probability of each allowed value. This module finds those leaves in a schema and an answer,
builds the distributions the null models give, reads them from an OpenAI-style `logprobs`
listing, and writes them to and from JSON.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

from gamellm.llm.types import ValueProbs

Path = tuple[str | int, ...]
MAX_INTEGER_VALUES = 64  # an integer leaf with more allowed values gets no distribution


def _resolve(schema: Any, root: Mapping[str, Any]) -> Any:
    while isinstance(schema, Mapping) and isinstance(schema.get("$ref"), str):
        ref = str(schema["$ref"])
        for prefix in ("#/$defs/", "#/definitions/"):
            if ref.startswith(prefix):
                schema = root.get(prefix[2:-1], {}).get(ref[len(prefix) :], {})
                break
        else:
            return {}
    return schema


def allowed_values(schema: Mapping[str, Any]) -> list[Any] | None:
    """The values a leaf may take, when they are few: a string enum or a small integer range."""
    if "enum" in schema:
        values = schema["enum"]
        return list(values) if isinstance(values, list) and values else None
    if schema.get("type") != "integer":
        return None
    low, high = schema.get("minimum"), schema.get("maximum")
    if not isinstance(low, int | float) or not isinstance(high, int | float):
        return None
    lo, hi = math.ceil(low), math.floor(high)
    if not 0 <= hi - lo < MAX_INTEGER_VALUES:
        return None
    return list(range(lo, hi + 1))


def leaves(
    schema: Any, data: Any, root: Mapping[str, Any] | None = None, path: Path = ()
) -> Iterator[tuple[Path, list[Any], Any]]:
    """Every leaf of `data` that has a distribution: (path, allowed values, the value given)."""
    root = schema if root is None else root
    node = _resolve(schema, root)
    if not isinstance(node, Mapping):
        return
    values = allowed_values(node)
    if values is not None:
        yield path, values, data
        return
    if isinstance(data, Mapping):
        props = node.get("properties", {})
        for key, value in data.items():
            if key in props:
                yield from leaves(props[key], value, root, (*path, key))
    elif isinstance(data, list) and isinstance(node.get("items"), Mapping):
        for i, value in enumerate(data):
            yield from leaves(node["items"], value, root, (*path, i))


def one_hot(schema: Any, data: Any) -> ValueProbs:
    """Certainty on the value given at every leaf (what a model that never hesitates gives)."""
    return {path: {value: 1.0} for path, _, value in leaves(schema, data)}


def uniform(schema: Any, data: Any) -> ValueProbs:
    """The same probability for every allowed value at every leaf."""
    return {
        path: dict.fromkeys(values, 1.0 / len(values)) for path, values, _ in leaves(schema, data)
    }


def expected_value(probs: Mapping[Any, float]) -> float:
    """Σ v·p(v) over numeric values (the distribution is renormalised)."""
    total = sum(probs.values())
    if total <= 0:
        raise ValueError("an empty distribution has no expected value")
    return sum(float(v) * p for v, p in probs.items()) / total


def to_json(probs: ValueProbs | None) -> list[Any] | None:
    """A JSON-friendly form: [[path, [[value, probability], ...]], ...]."""
    if probs is None:
        return None
    return [[list(path), [[v, p] for v, p in dist.items()]] for path, dist in probs.items()]


def from_json(data: Any) -> ValueProbs | None:
    """The inverse of `to_json` (None stays None)."""
    if data is None:
        return None
    return {tuple(path): {v: float(p) for v, p in pairs} for path, pairs in data}


# --------------------------------------------------------------------------- OpenAI logprobs


def _scalar_spans(text: str) -> dict[Path, tuple[int, int]]:
    """Character span of every scalar of a JSON text, by path (strings: without the quotes)."""
    spans: dict[Path, tuple[int, int]] = {}
    decoder = json.JSONDecoder()

    def skip(i: int) -> int:
        while i < len(text) and text[i] in " \t\r\n":
            i += 1
        return i

    def value(i: int, path: Path) -> int:
        i = skip(i)
        if text[i] == "{":
            i = skip(i + 1)
            if text[i] == "}":
                return i + 1
            while True:
                key, i = decoder.raw_decode(text, skip(i))
                i = skip(i)
                i = value(i + 1, (*path, str(key)))  # after the colon
                i = skip(i)
                if text[i] == "}":
                    return i + 1
                i += 1  # the comma
        if text[i] == "[":
            i = skip(i + 1)
            if text[i] == "]":
                return i + 1
            k = 0
            while True:
                i = skip(value(i, (*path, k)))
                k += 1
                if text[i] == "]":
                    return i + 1
                i += 1
        _, end = decoder.raw_decode(text, i)
        if text[i] == '"':
            spans[path] = (i + 1, end - 1)
        else:
            spans[path] = (i, end)
        return end

    start = text.find("{")
    start = start if start >= 0 else text.find("[")
    if start < 0:
        return spans
    value(start, ())
    return spans


def from_logprobs(
    text: str, tokens: Sequence[tuple[str, Sequence[tuple[str, float]]]], schema: Any
) -> ValueProbs:
    """Distributions read off an OpenAI-style token listing: for each leaf, the alternatives the
    server reports for the token where the value starts (values spelled by one token).

    `tokens` are (token text, [(alternative text, logprob), ...]) in order; their texts must
    add up to `text`. Raises ValueError if they do not, or if the answer is not JSON.
    """
    if "".join(t for t, _ in tokens) != text:
        raise ValueError("the token listing does not spell the answer")
    data = json.loads(text[text.find("{") if "{" in text else 0 :])
    spans = _scalar_spans(text)
    starts = []
    offset = 0
    for token, _ in tokens:
        starts.append(offset)
        offset += len(token)
    out: ValueProbs = {}
    for path, values, given in leaves(schema, data):
        span = spans.get(path)
        if span is None:
            continue
        a = span[0]
        k = max(i for i, s in enumerate(starts) if s <= a)
        prefix = text[starts[k] : a]
        weights: dict[Any, float] = {}
        wanted = {str(v): v for v in values}
        for alt, logprob in tokens[k][1]:
            if not alt.startswith(prefix):
                continue
            rest = alt[len(prefix) :]
            word = _leading_value(rest, isinstance(given, str))
            if word in wanted:
                weights[wanted[word]] = weights.get(wanted[word], 0.0) + math.exp(logprob)
        if not weights:
            weights = {given: 1.0}
        total = sum(weights.values())
        out[path] = {v: w / total for v, w in weights.items()}
    return out


def _leading_value(rest: str, string: bool) -> str:
    if string:
        return rest.split('"')[0]
    digits = ""
    for ch in rest:
        if ch.isdigit() or (ch == "-" and not digits):
            digits += ch
        else:
            break
    return digits
