"""The null models answer from the schema alone: always valid, reproducible, judgement-free."""

from __future__ import annotations

import jsonschema
import pytest

from gamellm.design.scores import table_schema
from gamellm.llm import LLMConfigError, make_client
from gamellm.llm.value_probs import leaves

ASK = [{"role": "user", "content": "anything"}]
SCHEMAS = [
    table_schema([3, 4], ["A", "B"]),
    table_schema([2, 2], ["A", "B"], scores="per-player"),
    {
        "type": "object",
        "properties": {
            "Alice": {"type": "string", "enum": ["A", "B", "C"]},
            "speed": {"type": "number", "minimum": 0.2, "maximum": 1.5},
            "note": {"type": "string", "maxLength": 5},
            "flag": {"type": "boolean"},
            "extra": {"type": "integer", "minimum": -3, "maximum": 3},
        },
        "required": ["Alice", "speed", "note"],
        "additionalProperties": False,
    },
    {"type": "array", "items": {"type": "integer", "exclusiveMinimum": 0}, "minItems": 1},
    {
        "$defs": {"cell": {"type": "integer", "minimum": 5, "maximum": 6}},
        "type": "object",
        "properties": {"x": {"$ref": "#/$defs/cell"}, "y": {"anyOf": [{"type": "null"}]}},
        "required": ["x", "y"],
    },
]


@pytest.mark.parametrize("mode", ["first", "random"])
@pytest.mark.parametrize("schema", SCHEMAS)
def test_every_answer_is_valid_for_its_schema(mode, schema):
    client = make_client(f"null:{mode}")
    for k in range(5):
        resp = client.complete([{"role": "user", "content": f"ask {k}"}], schema=schema)
        jsonschema.validate(resp.data, schema)


def test_null_first_takes_the_first_value_everywhere():
    client = make_client("null:first")
    data = client.complete(ASK, schema=SCHEMAS[2]).data
    assert data == {"Alice": "A", "speed": 0.2, "note": ""}  # no optional property
    table = client.complete(ASK, schema=SCHEMAS[0]).data["scores"]
    assert table == [[0] * 4] * 3


def test_null_random_is_seeded_by_the_request():
    client = make_client("null:random")
    one = client.complete(ASK, schema=SCHEMAS[0]).data
    assert client.complete(ASK, schema=SCHEMAS[0]).data == one  # same request, same draw
    other = client.complete([{"role": "user", "content": "else"}], schema=SCHEMAS[0]).data
    assert other != one
    seeded = client.complete(ASK, schema=SCHEMAS[0], seed=7, temperature=0.5).data
    assert seeded != one
    cells = {v for row in one["scores"] for v in row}
    assert len(cells) > 1 and cells <= set(range(11))


def test_value_probabilities_are_certain_for_first_and_uniform_for_random():
    schema = SCHEMAS[0]
    first = make_client("null:first").complete(ASK, schema=schema, value_probs=True)
    assert all(p == {0: 1.0} for p in first.value_probs.values())
    rand = make_client("null:random").complete(ASK, schema=schema, value_probs=True)
    assert len(rand.value_probs) == 12
    assert all(
        p == pytest.approx(dict.fromkeys(range(11), 1 / 11)) for p in rand.value_probs.values()
    )
    assert [path for path, _, _ in leaves(schema, rand.data)] == list(rand.value_probs)


def test_null_models_spend_no_tokens_and_are_not_cached(tmp_path):
    client = make_client("null:first", cache_dir=str(tmp_path))
    client.complete(ASK, schema=SCHEMAS[0])
    client.complete(ASK, schema=SCHEMAS[0])
    stats = client.stats.as_dict()
    assert stats["calls"] == 2 and stats["cached"] == 0 and stats["prompt_tokens"] == 0
    assert not (tmp_path / "llm-cache.sqlite3").exists()


def test_an_unknown_null_model_is_a_one_line_configuration_error():
    with pytest.raises(LLMConfigError, match="null:first or null:random"):
        make_client("null:median")
