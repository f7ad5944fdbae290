"""The run knobs (`RunOptions`) and the model knobs (`ModelOptions`) are the one definition of
their flags: the episodes command's `--episodes/--seed/--workers/--max-decisions` and every
model command's `--model/--no-cache/--cache-dir/--max-calls` come from their fields, the
library's errors name the fields and the command words the same error with the flags."""

from __future__ import annotations

import argparse

import pytest
from tests.cli_run import run_cli

from gamellm.harness import RunOptions, run_experiment
from gamellm.knobs import KnobError, add_flags, flag_names, from_flags
from gamellm.llm import ModelOptions


def test_every_run_and_model_field_is_a_flag_of_the_episodes_command(capsys):
    shown = run_cli(["poacher", "--help"], capsys).stdout
    for model in (RunOptions, ModelOptions):
        for flag in flag_names(model).values():
            assert f"{flag} " in shown or f"{flag}," in shown, flag
    assert "--no-cache" in shown and "number of episodes (default 64)" in shown


def test_model_flags_give_the_client_they_describe(tmp_path):
    parser = argparse.ArgumentParser()
    add_flags(parser, ModelOptions())
    args = parser.parse_args(
        ["--model", "null:random", "--no-cache", "--cache-dir", str(tmp_path), "--max-calls", "3"]
    )
    options = from_flags(ModelOptions(), args)
    assert options == ModelOptions(
        model="null:random", cache=False, cache_dir=str(tmp_path), max_calls=3
    )
    client = options.client()
    assert client.spec == "null:random" and client.max_calls == 3
    assert from_flags(ModelOptions(), parser.parse_args([])).cache is True


@pytest.mark.parametrize(
    ("values", "field_message", "flag_message"),
    [
        ({"workers": 0}, "workers: expected at least 1, got 0", "--workers: expected at least 1"),
        ({"seed": -1}, "seed: expected at least 0, got -1", "--seed: expected at least 0"),
        (
            {"max_decisions": 0},
            "max_decisions: expected at least 1, got 0",
            "--max-decisions: expected at least 1",
        ),
    ],
    ids=["workers", "seed", "max-decisions"],
)
def test_the_library_names_fields_and_the_error_knows_its_flags(
    values, field_message, flag_message
):
    with pytest.raises(KnobError) as refused:
        run_experiment("poacher", ["random"], **values)
    assert str(refused.value) == field_message
    assert refused.value.with_flags().startswith(flag_message)


def test_a_task_rule_on_a_run_field_is_worded_with_the_flag_on_the_command(capsys):
    with pytest.raises(KnobError, match=r"^episodes: expected 1\.\.24, got 30$"):
        run_experiment("transport", ["random"], episodes=30)
    done = run_cli(["transport", "--planner", "random", "--episodes", "30"], capsys)
    assert done.returncode == 2
    assert done.stderr.strip() == "gamellm transport: error: --episodes: expected 1..24, got 30"


def test_a_model_flag_out_of_range_is_one_line_naming_the_flag(capsys):
    done = run_cli(["poacher", "--planner", "game-llm", "--max-calls", "0"], capsys)
    assert done.returncode == 2
    assert "--max-calls: must be at least 1, got 0" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
