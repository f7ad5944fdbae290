"""The schema filler: whatever the model's logits say, the answer matches the schema's shape and
bounds; unsupported schemas are refused (so the backend falls back to llama.cpp's grammar)."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gamellm.llm.decoding.schema_fill import (
    NumberRule,
    SchemaNotSupported,
    Vocabulary,
    check_supported,
    fill_schema,
)

# A small byte-level vocabulary: every printable ASCII character plus merged pieces like a real
# BPE has (punctuation runs, words, a space-prefixed word, digits), and an end token.
MERGED = [
    b'{"',
    b'":',
    b'","',
    b'":"',
    b'},"',
    b"}}",
    b',"',
    b"very",
    b" reluctant",
    b"right",
    b"left",
    b"true",
    b"false",
    b"--",
    b"..",
    b"10",
    b"caf",
    "é".encode(),
    b"ab",
    b"abc",
]
PIECES = [b""] + [bytes([c]) for c in range(0x20, 0x7F)] + MERGED
END = 0


class FakeModel:
    """Logits drawn from a seeded generator; tokenizes by longest match."""

    def __init__(self, seed: int, bias: dict[bytes, float] | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.fed: list[int] = []
        self.bias = np.zeros(len(PIECES))
        for piece, value in (bias or {}).items():
            self.bias[PIECES.index(piece)] = value

    def pieces(self) -> list[bytes]:
        return PIECES

    def end_token(self) -> int:
        return END

    def tokenize(self, text: bytes) -> list[int]:
        out, i = [], 0
        while i < len(text):
            best = max(
                (t for t, p in enumerate(PIECES) if p and text.startswith(p, i)),
                key=lambda t: len(PIECES[t]),
            )
            out.append(best)
            i += len(PIECES[best])
        return out

    def feed(self, tokens: list[int]) -> np.ndarray:
        self.fed.extend(tokens)
        return self.rng.normal(0.0, 3.0, len(PIECES)) + self.bias


VOCAB = Vocabulary.build(PIECES)


def fill(schema, seed=0, temperature=0.0, bias=None):
    model = FakeModel(seed, bias)
    text, chosen = fill_schema(model, VOCAB, model.feed([]), schema, temperature, 0.9, seed)
    return text, chosen, model


def bounded_number(draw_kind, low, high):
    schema = {"type": draw_kind}
    if low is not None:
        schema["minimum"] = low
    if high is not None:
        schema["maximum"] = high
    return schema


@st.composite
def leaf_schemas(draw):
    kind = draw(st.sampled_from(["number", "integer", "enum", "boolean", "string", "null"]))
    if kind in ("number", "integer"):
        low = draw(st.one_of(st.none(), st.integers(-1000, 1000)))
        width = draw(st.sampled_from([0, 1, 5, 999, 10**6]))
        high = None if low is None and draw(st.booleans()) else (low or 0) + width
        if kind == "number" and low is not None and draw(st.booleans()):
            low = low + 0.001
            high = max(high, low) if high is not None else None
        return bounded_number(kind, low, high)
    if kind == "enum":
        words = draw(
            st.lists(
                st.sampled_from(
                    ["a", "ab", "abc", "right", "left", "very reluctant", "café", 'q"']
                ),
                min_size=1,
                max_size=5,
                unique=True,
            )
        )
        return {"type": "string", "enum": words}
    if kind == "string":
        return {"type": "string", "maxLength": draw(st.integers(1, 12))}
    return {"type": kind}


def schemas():
    return st.recursive(
        leaf_schemas(),
        lambda inner: st.one_of(
            st.builds(
                lambda items, n: {"type": "array", "items": items, "minItems": n, "maxItems": n},
                inner,
                st.integers(0, 3),
            ),
            st.builds(
                lambda props, req: {
                    "type": "object",
                    "properties": props,
                    "required": [k for k in props if req.get(k, True)],
                    "additionalProperties": False,
                },
                st.dictionaries(
                    st.sampled_from(["Red", "Green", "w_lane", "x", "xy"]), inner, max_size=4
                ),
                st.dictionaries(
                    st.sampled_from(["Red", "Green", "w_lane", "x", "xy"]), st.booleans()
                ),
            ),
        ),
        max_leaves=8,
    )


@settings(max_examples=150, deadline=None)
@given(schema=schemas(), seed=st.integers(0, 10**6), temperature=st.sampled_from([0.0, 1.0]))
@pytest.mark.slow
def test_every_answer_validates_whatever_the_logits(schema, seed, temperature):
    text, _chosen, _model = fill(schema, seed, temperature)
    jsonschema.validate(json.loads(text), schema)


def test_known_text_is_forced_and_only_values_are_chosen():
    schema = {
        "type": "object",
        "properties": {
            car: {
                "type": "object",
                "properties": {
                    "target_speed": {"type": "number", "minimum": 0, "maximum": 1.5},
                    "target_lane": {"type": "string", "enum": ["left", "right"]},
                },
                "required": ["target_speed", "target_lane"],
                "additionalProperties": False,
            }
            for car in ("Red", "Green")
        },
        "required": ["Red", "Green"],
        "additionalProperties": False,
    }
    text, chosen, model = fill(schema, seed=3)
    data = json.loads(text)
    assert set(data) == {"Red", "Green"}
    # keys, braces and quotes are never chosen: at most a few digits and one lane token a car
    assert chosen <= 2 * (8 + 1)
    assert len(model.tokenize(text.encode())) > chosen


def test_enum_words_sharing_a_prefix_are_told_apart_by_what_follows():
    schema = {"type": "string", "enum": ["a", "ab", "abc"]}
    seen = {json.loads(fill(schema, seed=s)[0]) for s in range(40)}
    assert seen <= {"a", "ab", "abc"} and len(seen) >= 2


def test_a_model_that_wants_to_stop_early_still_meets_the_lower_bound():
    # the closing brace and comma are what the model wants most; 0.001 still has to be reached
    text, _c, _m = fill(
        {"type": "number", "minimum": 0.001, "maximum": 1000}, bias={b"}": 50.0, b",": 50.0}
    )
    assert 0.001 <= float(text) <= 1000


def test_digits_stop_at_the_upper_bound():
    for seed in range(30):
        value = json.loads(fill({"type": "integer", "minimum": 0, "maximum": 100}, seed)[0])
        assert isinstance(value, int) and 0 <= value <= 100


def test_optional_keys_come_only_when_the_model_picks_them():
    schema = {
        "type": "object",
        "properties": {"a": {"type": "boolean"}, "b": {"type": "boolean"}},
        "required": [],
        "additionalProperties": False,
    }
    keys = {tuple(json.loads(fill(schema, seed=s)[0])) for s in range(40)}
    assert () in keys and any(keys)


def test_number_rule_prefixes():
    rule = NumberRule(0.001, 1000.0, integer=False)
    assert rule.prefix_ok("0.00") and rule.prefix_ok("999") and rule.prefix_ok("1000")
    assert not rule.prefix_ok("1001") and not rule.prefix_ok("0.0001") and not rule.prefix_ok("-")
    assert not rule.prefix_ok("01") and not rule.complete("0.000") and rule.complete("0.001")
    ints = NumberRule(-5, 5, integer=True)
    assert ints.prefix_ok("-") and ints.complete("-5") and not ints.prefix_ok("-6")
    assert not ints.prefix_ok("1.")


def test_a_prefix_whose_range_only_touches_a_bound_is_refused():
    """Found by the property test: in floats 4.998 + 0.001 lies above 4.999, which let "-4.998"
    pass as a prefix of a number in [-4.999, -4.999] and left the filler with no digit to add."""
    point = NumberRule(-4.999, -4.999, integer=False)
    assert not point.prefix_ok("-4.998") and point.prefix_ok("-4.999") and point.complete("-4.999")
    assert not NumberRule(4.999, 4.999, integer=False).prefix_ok("4.998")
    assert NumberRule(0.3, 0.3, integer=False).prefix_ok("0.3")  # 0.1 + 0.2 > 0.3 in floats
    for seed in range(20):
        schema = {
            "type": "object",
            "properties": {"w": {"type": "number", "minimum": -4.999, "maximum": -4.999}},
            "required": ["w"],
        }
        text, _, _ = fill(schema, seed, 1.0)
        assert json.loads(text) == {"w": -4.999}


@pytest.mark.parametrize(
    "schema",
    [
        {"anyOf": [{"type": "integer"}, {"type": "null"}]},
        {"type": ["integer", "null"]},
        {"type": "string", "pattern": "^a+$"},
        {"type": "array", "items": {"type": "integer"}},  # may be empty, length free
        {"type": "object", "properties": {}, "required": ["x"]},
        {"$ref": "#/$defs/missing"},
        {"type": "object"},
    ],
)
def test_schemas_the_filler_cannot_write_are_refused(schema):
    with pytest.raises(SchemaNotSupported):
        check_supported(schema)


def test_local_refs_are_followed():
    schema = {
        "$defs": {"Lane": {"type": "string", "enum": ["left", "right"]}},
        "type": "object",
        "properties": {"lane": {"$ref": "#/$defs/Lane"}},
        "required": ["lane"],
    }
    assert json.loads(fill(schema)[0])["lane"] in ("left", "right")
