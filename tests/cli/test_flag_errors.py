"""A flag mistake is one line on stderr that names it and points at `--help`, with exit status 2."""

from __future__ import annotations

import pytest

from cli_run import run_cli


@pytest.mark.parametrize(
    "argv, line",
    [
        (
            ["poacher", "--planner", "gme-llm"],
            "gamellm poacher: error: --planner: unknown value 'gme-llm' (did you mean "
            "'game-llm'?) (see gamellm poacher --help)",
        ),
        (
            ["poacher", "--planner", "random", "--episods", "3"],
            "gamellm poacher: error: unknown flag '--episods' (did you mean --episodes?) "
            "(see gamellm poacher --help)",
        ),
        (
            ["poacher", "--planner", "random", "--episodes"],
            "gamellm poacher: error: --episodes: needs a value (see gamellm poacher --help)",
        ),
        (
            ["poacher"],
            "gamellm poacher: error: the following arguments are required: --planner "
            "(see gamellm poacher --help)",
        ),
        (
            ["solvee", "game.json"],
            "gamellm: error: unknown command 'solvee' (did you mean 'solve'?) (see gamellm --help)",
        ),
        (
            ["llm", "check", "--modl", "null:first"],
            "gamellm llm check: error: unknown flag '--modl' (did you mean --model?) "
            "(see gamellm llm check --help)",
        ),
        (
            ["transport", "--planner", "heuristic", "--episodes", "0"],
            "gamellm transport: error: --episodes: must be at least 1, got 0 "
            "(see gamellm transport --help)",
        ),
    ],
)
def test_a_flag_mistake_is_one_line_naming_it(argv, line, capsys):
    done = run_cli(argv, capsys)
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.splitlines() == [line]


def test_a_value_far_from_every_choice_lists_the_choices(capsys):
    done = run_cli(["poacher", "--planner", "zzz"], capsys)
    assert done.returncode == 2
    [line] = done.stderr.splitlines()
    assert "--planner: unknown value 'zzz' (choose from random, heuristic," in line
