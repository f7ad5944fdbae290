"""The typed base of the file formats: the number types, Omitted, Problem, and the one error
line a validation failure becomes (its path in the data, its line and column)."""

from __future__ import annotations

from typing import Annotated

import pytest
from pydantic import Field, model_validator

from gamellm.errors import InputError
from gamellm.readers import positions_of
from gamellm.typed import Number, Omitted, Problem, Strict, Whole, parse


class Inner(Strict):
    """One item."""

    size: Whole
    """A whole size."""
    label: str | Omitted = None
    """A label, or none."""


class Outer(Strict):
    """Items, one way or the other."""

    items: Annotated[list[Inner], Field(min_length=1)] | dict[str, Inner]
    """The items, as a list or by name."""
    scale: Number = 1.0
    """A scale."""

    @model_validator(mode="after")
    def _sizes_increase(self) -> Outer:
        if isinstance(self.items, list):
            for k in range(1, len(self.items)):
                if self.items[k].size <= self.items[k - 1].size:
                    raise Problem(("items", k, "size"), "must be above the size before it")
        return self


def message(data: object, text: str = "") -> str:
    with pytest.raises(InputError) as err:
        parse(Outer, data, "f.yaml", positions=positions_of(text) if text else None)
    return str(err.value)


@pytest.mark.parametrize(
    ("value", "ok"), [(3, True), (3.0, True), (2.5, False), (True, False), ("3", False)]
)
def test_whole_takes_integers_and_whole_decimals_only(value, ok):
    data = {"items": [{"size": value}]}
    if ok:
        assert parse(Outer, data, "f").items[0].size == 3  # type: ignore[index, union-attr]
    else:
        assert message(data).startswith("f.yaml: items[0].size: ")


@pytest.mark.parametrize("value", [True, "1.5", float("nan"), float("inf")])
def test_number_takes_no_text_no_truth_value_and_no_infinity(value):
    assert message({"items": {"a": {"size": 1}}, "scale": value}).startswith("f.yaml: scale: ")


def test_omitted_may_be_left_out_but_not_written_null():
    assert parse(Outer, {"items": [{"size": 1}]}, "f").items[0].label is None  # type: ignore[index, union-attr]
    text = "items:\n  - {size: 1, label: null}\n"
    assert message({"items": [{"size": 1, "label": None}]}, text) == (
        "f.yaml: items[0].label: expected a value, got null (leave the key out instead) "
        "(line 2, column 15)"
    )
    label = Outer.model_json_schema()["$defs"]["Inner"]["properties"]["label"]
    assert label["type"] == "string" and "anyOf" not in label  # no null in the schema either


def test_a_problem_names_its_own_path_and_line():
    text = "items:\n  - {size: 2}\n  - {size: 1}\n"
    assert message({"items": [{"size": 2}, {"size": 1}]}, text) == (
        "f.yaml: items[1].size: must be above the size before it (line 3, column 6)"
    )


def test_the_union_branch_that_matched_is_the_one_reported():
    # a mapping: its own error, not "should be a valid list"; union branch names never show
    text = "items:\n  a: {size: x}\n"
    assert message({"items": {"a": {"size": "x"}}}, text) == (
        "f.yaml: items.a.size: Input should be a valid integer, got 'x' (line 2, column 7)"
    )
    assert message({"items": []}) == "f.yaml: items: expected at least 1 item, got 0"


def test_an_unknown_key_comes_first_with_the_closest_known_one():
    assert message({"itmes": [], "scale": 2}) == (
        "f.yaml: unknown key 'itmes' (did you mean 'items'?); and 1 more problem"
    )
