"""NormalFormGame: construction, validation errors that name the field, conversions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gamellm import InputError, NormalFormGame
from gamellm.games import pygambit_available

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"

PD = {
    "players": ["Row", "Col"],
    "actions": [["A", "B"], ["X", "Y"]],
    "payoffs": {"Row": [[3, 0], [5, 1]], "Col": [[3, 5], [0, 1]]},
}


def test_from_dict_matches_issue_example():
    game = NormalFormGame.from_dict(PD)
    assert game.players == ("Row", "Col")
    assert game.actions == (("A", "B"), ("X", "Y"))
    assert game.payoffs.shape == (2, 2, 2)
    assert game.payoff({"Row": "B", "Col": "X"}) == {"Row": 5.0, "Col": 0.0}
    assert not game.payoffs.flags.writeable


def test_payoffs_as_list_in_player_order_and_yaml(tmp_path):
    as_list = dict(PD, payoffs=[PD["payoffs"]["Row"], PD["payoffs"]["Col"]])
    assert np.array_equal(
        NormalFormGame.from_dict(as_list).payoffs, NormalFormGame.from_dict(PD).payoffs
    )
    path = tmp_path / "g.yaml"
    path.write_text(
        "players: [Row, Col]\nactions: [[A, B], [X, Y]]\n"
        "payoffs:\n  Row: [[3, 0], [5, 1]]\n  Col: [[3, 5], [0, 1]]\n"
    )
    game = NormalFormGame.from_file(path)
    assert game.name == "g"
    assert game.payoffs[1, 0, 1] == 5


def test_every_example_file_loads():
    files = sorted(EXAMPLES.glob("*.json")) + sorted(EXAMPLES.glob("*.yaml"))
    files = [p for p in files if not p.name.startswith("sweep_")]  # sweep files are not games
    assert len(files) >= 6
    for path in files:
        game = NormalFormGame.from_file(path)
        assert game.n_players >= 2
    assert NormalFormGame.from_file(EXAMPLES / "volunteers_dilemma.json").n_players == 3


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        (
            {"payoffs": {"Row": [[3, 0], [5, 1]], "Col": [[3, 5, 1], [0, 1, 1]]}},
            "payoffs.Col: expected shape (2, 2)",
        ),
        (
            {"payoffs": {"Row": [[3, 0], [5, float("nan")]], "Col": [[3, 5], [0, 1]]}},
            "payoffs.Row[1][1]: not a finite number",
        ),
        (
            {"payoffs": {"Row": [[3, 0], [5, 1]], "Col": [[3, 5], [0, 1]], "Eve": [[0]]}},
            "payoffs.Eve: unknown player",
        ),
        ({"payoffs": {"Row": [[3, 0], [5, 1]]}}, "payoffs: no payoff array for player 'Col'"),
        ({"actions": [["A", "B"], []]}, "actions[1]: expected at least 1 item, got 0"),
        ({"actions": [["A", "A"], ["X", "Y"]]}, "duplicate label 'A'"),
        ({"players": ["Row", "Row"]}, "players[1]: duplicate label 'Row'"),
        ({"players": ["Solo"], "actions": [["A"]]}, "players: expected at least 2 items, got 1"),
        ({"payoffs": {"Row": [[3, "x"], [5, 1]], "Col": [[3, 5], [0, 1]]}}, "payoffs.Row"),
        ({"actions": [["A", "B"]]}, "actions: expected at least 2 items, got 1"),
    ],
)
def test_validation_errors_name_the_field(change, fragment):
    with pytest.raises(InputError) as err:
        NormalFormGame.from_dict({**PD, **change})
    assert fragment in str(err.value)
    assert "\n" not in str(err.value)


def test_missing_field_and_bad_files(tmp_path):
    with pytest.raises(InputError, match="missing key 'payoffs'"):
        NormalFormGame.from_dict({"players": ["a", "b"], "actions": [["x"], ["y"]]})
    bad = tmp_path / "bad.json"
    bad.write_text('{"players": ["a", "b"],')
    with pytest.raises(InputError, match=r"not valid JSON .* at line 1"):
        NormalFormGame.from_file(bad)
    with pytest.raises(InputError, match="cannot read"):
        NormalFormGame.from_file(tmp_path / "missing.json")
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("players: [a, b\n")
    with pytest.raises(InputError, match="not valid YAML"):
        NormalFormGame.from_file(bad_yaml)


def test_constructor_checks_shape_and_finiteness():
    with pytest.raises(InputError, match=r"expected shape \(2, 2, 3\)"):
        NormalFormGame(["a", "b"], [["x", "y"], ["u", "v", "w"]], np.zeros((2, 2, 2)))
    values = np.zeros((2, 2, 2))
    values[1, 0, 1] = np.inf
    with pytest.raises(InputError, match=r"payoffs\[b\]\[0\]\[1\]: not a finite number"):
        NormalFormGame(["a", "b"], [["x", "y"], ["u", "v"]], values)


def test_from_arrays_defaults_and_profiles():
    game = NormalFormGame.from_arrays([[1, 2], [3, 4]], [[0, 0], [1, 1]])
    assert game.players == ("P1", "P2")
    assert game.actions == (("a1", "a2"), ("a1", "a2"))
    profile = (np.array([0.5, 0.5]), np.array([1.0, 0.0]))
    assert np.allclose(game.expected_payoffs(profile), [2.0, 0.5])
    assert np.allclose(game.regrets(profile), [1.0, 0.0])
    with pytest.raises(InputError, match="differ in shape"):
        NormalFormGame.from_arrays([[1, 2]], [[1, 2, 3]])


def test_from_table_rows_like_an_llm_returns():
    rows = [
        {"actions": {"Row": "A", "Col": "X"}, "payoffs": {"Row": 3, "Col": 3}},
        {"actions": {"Row": "A", "Col": "Y"}, "payoffs": {"Row": 0, "Col": 5}},
        {"actions": ["B", "X"], "payoffs": [5, 0]},
        {"actions": {"Row": "B", "Col": "Y"}, "payoffs": {"Row": 1, "Col": 1}},
    ]
    game = NormalFormGame.from_table(["Row", "Col"], {"Row": ["A", "B"], "Col": ["X", "Y"]}, rows)
    assert np.array_equal(game.payoffs, NormalFormGame.from_dict(PD).payoffs)
    assert NormalFormGame.from_table(game.players, game.actions, game.to_table()).payoff(
        ["B", "Y"]
    ) == {
        "Row": 1.0,
        "Col": 1.0,
    }


@pytest.mark.parametrize(
    ("rows", "fragment"),
    [
        ([], "rows: no row for joint action {'Row': 'A', 'Col': 'X'} (4 of 4 missing)"),
        (
            [{"actions": {"Row": "A", "Col": "Z"}, "payoffs": [1, 1]}],
            "rows[0].actions: action of Col: unknown action 'Z'",
        ),
        (
            [{"actions": {"Row": "A", "Col": "X"}, "payoffs": {"Row": "high", "Col": 1}}],
            "rows[0].payoffs.Row: expected a number",
        ),
        (
            [{"actions": {"Row": "A", "Col": "X"}, "payoffs": {"Row": 1}}],
            "rows[0].payoffs: no payoff for player 'Col'",
        ),
        ([{"actions": {"Row": "A", "Col": "X"}}], "rows[0].payoffs: missing field"),
        (
            [
                {"actions": ["A", "X"], "payoffs": [1, 1]},
                {"actions": ["A", "X"], "payoffs": [2, 2]},
            ],
            "rows[1].actions: joint action {'Row': 'A', 'Col': 'X'} appears twice",
        ),
    ],
)
def test_from_table_rejects_incomplete_or_bad_rows(rows, fragment):
    with pytest.raises(InputError) as err:
        NormalFormGame.from_table(["Row", "Col"], [["A", "B"], ["X", "Y"]], rows)
    assert fragment in str(err.value)


def test_to_dict_round_trip(tmp_path):
    game = NormalFormGame.from_file(EXAMPLES / "volunteers_dilemma.json")
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(game.to_dict()))
    again = NormalFormGame.from_file(path)
    assert again.players == game.players and np.array_equal(again.payoffs, game.payoffs)


def test_constant_sum_detection():
    assert NormalFormGame.from_file(EXAMPLES / "matching_pennies.json").is_constant_sum()
    assert not NormalFormGame.from_dict(PD).is_constant_sum()


@pytest.mark.skipif(not pygambit_available(), reason="pygambit (gamellm[gambit]) not installed")
def test_pygambit_round_trip_keeps_labels_and_payoffs():
    rng = np.random.default_rng(3)
    game = NormalFormGame(
        ["Ann", "Ben", "Cai"],
        [["a", "b"], ["c", "d", "e"], ["f", "g"]],
        rng.normal(size=(3, 2, 3, 2)),
    )
    for exact in (False, True):
        back = NormalFormGame.from_pygambit(game.to_pygambit(exact=exact))
        assert back.players == game.players and back.actions == game.actions
        assert np.allclose(back.payoffs, game.payoffs, rtol=0, atol=1e-9)


def test_nashpy_round_trip_or_clear_error():
    game = NormalFormGame.from_dict(PD)
    try:
        import nashpy  # noqa: F401
    except ImportError:
        with pytest.raises(InputError, match="nashpy is not installed"):
            game.to_nashpy()
        return
    back = NormalFormGame.from_nashpy(game.to_nashpy(), players=game.players, actions=game.actions)
    assert np.array_equal(back.payoffs, game.payoffs)


def test_fraction_payoffs_stay_exact_and_floats_read_as_written():
    from fractions import Fraction

    third = Fraction(1, 3)
    game = NormalFormGame(["a", "b"], [["x", "y"], ["u"]], [[[third], [2]], [[Fraction(-1)], [0]]])
    assert game.exact_payoffs[0, 0, 0] == third and game.payoffs[0, 0, 0] == pytest.approx(1 / 3)
    assert game.exact_payoffs[0, 1, 0] == 2 and isinstance(game.exact_payoffs[0, 1, 0], Fraction)
    assert not game.exact_payoffs.flags.writeable
    floats = NormalFormGame.from_arrays([[0.1, 2.5]], [[1e-3, -7.0]])
    assert floats.exact_payoffs.tolist() == [
        [[Fraction(1, 10), Fraction(5, 2)]],
        [[Fraction(1, 1000), Fraction(-7)]],
    ]
    doubled = game.with_payoffs(game.exact_payoffs * 2)
    assert doubled.exact_payoffs[0, 0, 0] == Fraction(2, 3)
    with pytest.raises(InputError, match=r"payoffs\[0\]\[0\]\[1\]: not an exact number"):
        NormalFormGame(["a", "b"], [["x"], ["u", "v"]], [[[third, "high"]], [[1, 1]]])


def test_payoff_ranges_and_relative_regret_tolerance():
    game = NormalFormGame.from_arrays([[0, 4], [2, 1]], [[1e6, 1e6 + 2], [1e6, 1e6]])
    assert game.payoff_ranges.tolist() == [4.0, 2.0]
    tol = game.regret_tolerance(1e-6)
    assert tol[0] == pytest.approx(4e-6 + 1e-13 * game.payoff_scale)
    assert tol[1] == pytest.approx(2e-6 + 1e-13 * game.payoff_scale)
