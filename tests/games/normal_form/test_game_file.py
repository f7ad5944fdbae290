"""The published game-file schema (the reader's model) agrees with the reader: shipped games
pass both, bad ones fail both."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from jsonschema import Draft202012Validator

from gamellm.errors import InputError
from gamellm.games.normal_form.io import game_dict, parts_from_dict
from gamellm.games.normal_form.io import read_game_file as parts_from_path
from gamellm.typed import schema_of


def game_file_schema():
    return schema_of("game")


ROOT = Path(__file__).resolve().parents[3]
GAME_FILES = sorted(
    p
    for p in (ROOT / "examples").iterdir()
    if p.suffix in (".json", ".yaml", ".yml") and not p.name.startswith("sweep_")  # not games
)
VALIDATOR = Draft202012Validator(game_file_schema())

PD = {
    "players": ["Row", "Column"],
    "actions": [["C", "D"], ["C", "D"]],
    "payoffs": {"Row": [[3, 0], [5, 1]], "Column": [[3, 5], [0, 1]]},
}


def test_the_schema_is_a_valid_draft_2020_12_schema():
    Draft202012Validator.check_schema(game_file_schema())


def test_there_are_example_game_files():
    assert {p.suffix for p in GAME_FILES} >= {".json", ".yaml"}
    assert len(GAME_FILES) >= 5


@pytest.mark.parametrize("path", GAME_FILES, ids=lambda p: p.name)
def test_every_example_game_file_passes_the_schema_and_the_reader(path):
    data = yaml.safe_load(path.read_text(encoding="utf-8"))  # YAML reads JSON too
    errors = [f"{list(e.path)}: {e.message}" for e in VALIDATOR.iter_errors(data)]
    assert not errors
    parts_from_dict(data)


def test_what_the_writer_writes_passes_and_names_every_field():
    parts = parts_from_dict(PD)
    written = game_dict(parts.players, parts.actions, parts.payoffs, "pd", "a comment")
    assert VALIDATOR.is_valid(written)
    assert set(written) == set(game_file_schema()["properties"])


@pytest.mark.parametrize(
    "change",
    [
        {"actions": {"Column": ["C", "D"], "Row": ["C", "D"]}},  # keyed by player
        {"payoffs": [[[3, 0], [5, 1]], [[3, 5], [0, 1]]]},  # in player order
        {"players": [1, 2], "payoffs": [[[3, 0], [5, 1]], [[3, 5], [0, 1]]]},  # number labels
        {"name": None, "comment": "text"},
    ],
)
def test_accepted_variants_pass_both(change):
    data = {**PD, **change}
    parts_from_dict(data)
    assert VALIDATOR.is_valid(data)


@pytest.mark.parametrize(
    "change",
    [
        {"players": None},  # missing (removed below)
        {"actions": None},
        {"payoffs": None},
        {"players": "Row,Column"},
        {"players": ["Row"]},
        {"players": ["Row", "Row"]},
        {"players": ["Row", " "]},
        {"players": ["Row", True]},
        {"actions": [["C", "D"], []]},
        {"actions": [["C", "D"], [["C"], "D"]]},
        {"actions": "C,D"},
        {"payoffs": "none"},
        {"payoffs": {"Row": [[3, 0], [5, "x"]], "Column": [[3, 5], [0, 1]]}},
        {"payoffs": [[[3, 0], [5, 1]]]},
        {"something": "else"},  # an unknown key
    ],
)
def test_structurally_bad_games_fail_both(change):
    data = {**PD, **change}
    data = {k: v for k, v in data.items() if v is not None}
    with pytest.raises(InputError):
        parts_from_dict(data)
    assert not VALIDATOR.is_valid(data)


@pytest.mark.slow
def test_a_scenario_read_as_a_game_is_named_as_such_from_python(tmp_path):
    # a fresh interpreter: the driving formats are not imported by a game alone
    scenario = ROOT / "src" / "gamellm" / "games" / "trajectory" / "scenarios" / "highway.yaml"
    code = (
        "import sys\nfrom gamellm import InputError, NormalFormGame\n"
        "try:\n    NormalFormGame.from_file(sys.argv[1])\n"
        "except InputError as exc:\n    print(exc)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(scenario)], capture_output=True, text=True, check=True
    )
    assert done.stdout.strip() == "highway.yaml: this is a scenario, not a game file"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "players: [A, B]\nactoins: [[x], [y]]\npayoffs: [[[1]], [[1]]]\n",
            "g.yaml: unknown key 'actoins' (did you mean 'actions'?) (line 2, column 1); "
            "and 1 more problem",
        ),
        (
            "players: [A, B]\nactions: {A: [x], C: [y]}\npayoffs: [[[1]], [[1]]]\n",
            "g.yaml: actions.C: unknown player (players: A, B) (line 2, column 19)",
        ),
    ],
)
def test_a_game_file_mistake_is_named_where_it_is(tmp_path, text, message):
    path = tmp_path / "g.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        parts_from_path(path)
    assert str(err.value) == message
