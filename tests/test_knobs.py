"""`gamellm.knobs`: a model's knob fields give argparse flags, and the flags give the model back,
with one-line errors that name fields in the library and flags on the command line."""

from __future__ import annotations

import argparse
from typing import Annotated

import pytest
from pydantic import Field, model_validator

from gamellm.errors import InputError
from gamellm.knobs import (
    Knob,
    KnobError,
    Knobs,
    add_flags,
    axis_fields,
    changed_flags,
    from_flags,
)

FLAVOURS = ["plain"]


class Demo(Knobs):
    """A model with one knob of each kind."""

    level: Annotated[int, Field(ge=1), Knob("--level", "how high (default %(default)s)")] = 2
    limit: Annotated[
        int | None, Field(ge=1), Knob("--limit", "at most K (0 = none)", metavar="K", off=0)
    ] = None
    rate: Annotated[float, Field(ge=0.0, le=1.0), Knob("--rate", "a share", axis=False)] = 0.5
    flavour: Annotated[str, Knob("--flavour", "a registered flavour", choices=lambda: FLAVOURS)] = (
        "plain"
    )
    loud: Annotated[bool, Knob("--loud", "shout")] = False
    note: str = "not a knob"

    @model_validator(mode="after")
    def _consistent(self) -> Demo:
        if self.loud and self.limit is not None:
            raise KnobError("{loud} cannot go with {limit}", ("loud", "limit"))
        return self


def parse(*argv: str, defaults: Demo | None = None) -> Demo:
    parser = argparse.ArgumentParser(exit_on_error=False)
    add_flags(parser, defaults or Demo())
    return from_flags(defaults or Demo(), parser.parse_args(list(argv)))


def test_flags_give_the_model_with_off_values_and_switches():
    assert parse() == Demo()
    chosen = parse("--level", "3", "--limit", "4", "--rate", "0.25")
    assert (chosen.level, chosen.limit, chosen.rate) == (3, 4, 0.25)
    assert parse("--limit", "0").limit is None
    assert parse("--loud").loud is True
    assert list(changed_flags(Demo(), chosen)) == ["level", "limit", "rate"]
    assert parse(defaults=Demo(level=5)).level == 5  # a task's defaults are the flags'


def test_choices_are_asked_for_when_the_flags_are_built():
    FLAVOURS.append("spicy")
    try:
        assert parse("--flavour", "spicy").flavour == "spicy"
        assert Demo(flavour="spicy").flavour == "spicy"
    finally:
        FLAVOURS.remove("spicy")
    with pytest.raises(KnobError, match=r"^flavour: expected one of plain$"):
        Demo(flavour="spicy")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--level", "0"], "must be at least 1, got 0"),
        (["--level", "two"], "expected a whole number, got 'two'"),
        (["--limit", "-1"], "must be at least 0, got -1"),  # 0 is allowed: it is `off`
        (["--rate", "1.5"], "must be within [0, 1], got 1.5"),
    ],
)
def test_a_bad_flag_value_is_refused_as_it_is_parsed(argv, message):
    with pytest.raises(argparse.ArgumentError, match=message.replace("[", r"\[")):
        parse(*argv)


def test_an_error_across_fields_names_fields_in_the_library_and_flags_from_flags():
    with pytest.raises(KnobError) as caught:
        Demo(loud=True, limit=3)
    assert str(caught.value) == "loud cannot go with limit"
    assert caught.value.fields == ("loud", "limit")
    with pytest.raises(InputError) as flagged:
        parse("--loud", "--limit", "3")
    assert str(flagged.value) == "--loud cannot go with --limit"


def test_a_field_error_keeps_braces_in_values_literal():
    with pytest.raises(KnobError) as caught:
        Demo(note={"a": 1})  # type: ignore[arg-type]
    assert str(caught.value).startswith("note: ") and "{'a': 1}" in str(caught.value)


def test_axes_fingerprint_and_schema_follow_the_fields():
    assert axis_fields(Demo) == ("level", "limit", "flavour", "loud")
    assert Demo().fingerprint() == {
        "level": 2,
        "limit": None,
        "rate": 0.5,
        "flavour": "plain",
        "loud": False,
        "note": "not a knob",
    }
    schema = Demo.model_json_schema(mode="serialization")
    assert schema["properties"]["level"]["description"] == "how high (default 2)"
    assert schema["properties"]["rate"]["maximum"] == 1.0
    assert "enum" not in schema["properties"]["flavour"]  # computed choices are not frozen in
    assert schema["description"] == "A model with one knob of each kind."


def test_omit_default_leaves_a_knob_out_of_the_fingerprint_at_its_default():
    class Later(Demo):
        extra: Annotated[int, Field(ge=0), Knob("--extra", "added later", omit_default=True)] = 0

    assert Later().fingerprint() == Demo().fingerprint()
    assert Later(extra=2).fingerprint()["extra"] == 2
    assert "extra" not in Later.model_json_schema(mode="serialization")["required"]
