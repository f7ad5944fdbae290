"""The schema builders: type hints to JSON types, and no field left without a description."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from gamellm.schema_parts import (
    DRAFT,
    dataclass_properties,
    document,
    json_type,
    nullable,
    required_fields,
)


@dataclass
class Example:
    name: str
    count: int = 3
    ratio: float | None = None
    tags: list[str] = field(default_factory=list)
    span: tuple[float, float] = (0.0, 1.0)
    extra: dict[str, Any] = field(default_factory=dict)


DESCRIPTIONS = {
    "name": "A name.",
    "count": "A count.",
    "ratio": "A ratio.",
    "tags": "Tags.",
    "span": "A span.",
    "extra": "More.",
}


def test_type_hints_become_json_types():
    props = dataclass_properties(Example, DESCRIPTIONS)
    assert props["name"]["type"] == "string" and "default" not in props["name"]
    assert props["count"] == {
        "title": "count",
        "description": "A count.",
        "type": "integer",
        "default": 3,
    }
    assert props["ratio"]["type"] == ["number", "null"] and props["ratio"]["default"] is None
    assert props["tags"]["items"] == {"type": "string"}
    assert props["span"]["prefixItems"] == [{"type": "number"}] * 2
    assert props["extra"]["type"] == "object"
    assert required_fields(Example) == ["name"]
    schema = document("example", "Example", "An example.", {"type": "object", "properties": props})
    assert schema["$schema"] == DRAFT and schema["$id"] == "gamellm:example"
    Draft202012Validator.check_schema(schema)
    valid = Draft202012Validator(schema)
    assert valid.is_valid({"name": "a", "count": 2, "ratio": None, "span": [0, 2]})
    assert not valid.is_valid({"name": "a", "count": 2.5})
    assert not valid.is_valid({"name": "a", "span": [0, 1, 2]})


def test_a_field_without_a_description_or_a_stale_description_fails():
    with pytest.raises(ValueError, match="without a description: \\['extra'\\]"):
        dataclass_properties(Example, {k: v for k, v in DESCRIPTIONS.items() if k != "extra"})
    with pytest.raises(ValueError, match="unknown fields: \\['gone'\\]"):
        dataclass_properties(Example, {**DESCRIPTIONS, "gone": "Removed."})


def test_unknown_types_must_be_described_explicitly():
    @dataclass
    class Nested:
        inner: Example

    with pytest.raises(TypeError, match="describe this field"):
        dataclass_properties(Nested, {"inner": "Nested."})
    props = dataclass_properties(
        Nested, {"inner": "Nested."}, schemas={"inner": {"type": "object"}}
    )
    assert props["inner"]["type"] == "object"


def test_nullable_keeps_enums_and_refs_valid():
    assert nullable({"type": "string"}) == {"type": ["string", "null"]}
    with_enum = nullable({"title": "t", "type": "string", "enum": ["a"]})
    assert with_enum["title"] == "t"
    valid = Draft202012Validator({"properties": {"x": with_enum}})
    assert valid.is_valid({"x": None}) and valid.is_valid({"x": "a"})
    assert not valid.is_valid({"x": "b"})
    assert json_type(int | None) == {"type": ["integer", "null"]}
