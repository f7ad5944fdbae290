"""The design options: one model whose fields say their checks, and whose fingerprint is the one
run folders already hold."""

from __future__ import annotations

import pickle

import jsonschema
import pytest

from gamellm.errors import InputError
from gamellm.knobs import KnobError, flag_names
from gamellm.planners import GAME_DESIGN_FIELDS, DesignOptions
from gamellm.planners.options import design_schema

#: `arguments.design` of a run.json written before the options were a pydantic model
RECORDED = {
    "concept": "team",
    "scores": "team",
    "prune": 5,
    "option_order": "shuffled",
    "scoring": "greedy",
    "votes": 1,
    "temperature": 0.0,
    "hints": False,
}


def test_the_fingerprint_is_the_one_recorded_before():
    assert DesignOptions(prune=5).fingerprint() == RECORDED
    assert list(DesignOptions(prune=5).fingerprint()) == list(RECORDED)
    assert DesignOptions(**RECORDED) == DesignOptions(prune=5)  # how a sweep cell is rebuilt


def test_options_are_immutable_hashable_and_picklable():
    design = DesignOptions(scoring="expected")
    with pytest.raises(ValueError, match="frozen"):
        design.votes = 3  # type: ignore[misc]
    assert hash(design) == hash(DesignOptions(scoring="expected"))
    assert pickle.loads(pickle.dumps(design)) == design
    assert design.replace(votes=2, temperature=0.5).votes == 2 and design.votes == 1


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"concept": "best"}, "concept: expected one of nash, pure, team"),
        ({"scores": "all"}, "scores: expected one of team, per-player"),
        ({"prune": 0}, "prune: expected at least 1, got 0"),
        ({"votes": "3"}, "votes: expected a whole number, got '3'"),
        ({"temperature": 2.5}, "temperature: expected at most 2.0, got 2.5"),
        ({"temperature": float("nan")}, "temperature:"),
        ({"votes": 3}, "votes above 1 needs temperature above 0"),
        ({"concept": "zero-sum"}, "concept zero-sum: a team table"),
        ({"colour": "red"}, "colour: unknown field"),
    ],
)
def test_a_bad_value_is_an_error_about_its_field_not_a_flag(values, message):
    with pytest.raises(KnobError) as caught:
        DesignOptions(**values)
    text = str(caught.value)
    assert text.startswith(message) and "--" not in text, text
    assert isinstance(caught.value, InputError)


def test_the_same_error_names_the_flags_on_a_command_line():
    with pytest.raises(KnobError) as caught:
        DesignOptions(votes=3)
    flags = flag_names(DesignOptions)
    assert caught.value.render(flags.__getitem__).startswith(
        "--votes above 1 needs --temperature above 0"
    )


def test_the_schema_accepts_what_the_options_write_and_a_plug_in_concept():
    schema = design_schema()
    validator = jsonschema.Draft202012Validator(schema)
    assert not list(validator.iter_errors(DesignOptions(prune=3).fingerprint()))
    # the concept is checked against the registry, not a list frozen into the schema
    assert not list(validator.iter_errors({**RECORDED, "concept": "egalitarian"}))
    assert list(validator.iter_errors({**RECORDED, "votes": 0}))
    assert list(validator.iter_errors({**RECORDED, "colour": 1}))
    assert schema["properties"]["votes"]["x-flag"] == "--votes"
    assert "K answers per call" in schema["properties"]["votes"]["description"]


def test_the_game_design_fields_come_from_the_field_markers():
    assert GAME_DESIGN_FIELDS == (
        "concept",
        "scores",
        "prune",
        "noise",
        "position_bias",
        "reference_samples",
    )
