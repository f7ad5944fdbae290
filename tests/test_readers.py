"""The YAML and JSON readers behind every user file: one error naming the file, the problem and
the place; no key kept silently when written twice; no traceback for a number too long."""

from __future__ import annotations

import pytest

from gamellm.errors import InputError
from gamellm.games.normal_form.io import parse_game_text
from gamellm.readers import load_json, load_yaml


def test_yaml_syntax_errors_name_the_file_line_and_column():
    with pytest.raises(InputError, match=r"^f.yaml: not valid YAML \(.* at line 3, column 4\)"):
        load_yaml("a: 1\nb: [1, 2\n  c: 3\n", "f.yaml")


@pytest.mark.parametrize(
    "text",
    ["seed: 1\nseed: 2\n", "grid:\n  planners: [a]\n  planners: [b]\n", "{a: 1, a: 1}"],
)
def test_a_yaml_key_written_twice_is_refused_where_it_stands(text):
    with pytest.raises(InputError, match="is written twice") as err:
        load_yaml(text, "sweep.yaml")
    assert "at line" in str(err.value)


def test_json_errors_and_repeated_keys():
    with pytest.raises(InputError, match=r"g.json: not valid JSON \(.* at line 1, column 9\)"):
        load_json('{"a": 1,,}', "g.json")
    with pytest.raises(InputError, match="the key 'payoffs' is written twice"):
        load_json('{"payoffs": [1], "x": {"payoffs": 2}, "payoffs": [2]}', "g.json")
    assert load_json('{"a": {"a": 1}}', "g.json") == {"a": {"a": 1}}  # nesting is no repeat


def test_numbers_too_long_to_read_are_an_error_not_a_traceback():
    digits = "9" * 5000
    with pytest.raises(InputError, match="not valid JSON"):
        load_json(f'{{"a": {digits}}}', "g.json")
    with pytest.raises(InputError, match="not valid YAML"):
        load_yaml(f"a: {digits}\n", "g.yaml")


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_game_payoffs_too_large_or_boolean_are_refused(suffix):
    big = "9" * 400
    text = '{"players": ["A", "B"], "actions": [["x"], ["y"]], "payoffs": [[[%s]], [[1]]]}'
    with pytest.raises(InputError, match="too large for a float"):
        parse_game_text(text % big, "g" + suffix, suffix)
    with pytest.raises(InputError, match="true/false"):
        parse_game_text(text % "true", "g" + suffix, suffix)


def test_yaml_merge_keys_still_work_and_an_explicit_key_overrides_a_merged_one():
    text = "base: &b {x: 1, y: 1}\nother: {<<: *b, y: 2}\nboth: {<<: [*b], z: 3}\n"
    data = load_yaml(text, "f.yaml")
    assert data["other"] == {"x": 1, "y": 2} and data["both"] == {"x": 1, "y": 1, "z": 3}
    with pytest.raises(InputError, match="the key 'y' is written twice"):
        load_yaml("other: {<<: {x: 1}, y: 2, y: 3}\n", "f.yaml")


@pytest.mark.slow
def test_input_nested_beyond_reason_is_an_error_not_a_traceback():
    deep = "[" * 5000 + "]" * 5000
    with pytest.raises(InputError, match="nested too deeply"):
        load_json(deep, "g.json")
    with pytest.raises(InputError, match="not valid YAML"):
        load_yaml(deep, "g.yaml")
