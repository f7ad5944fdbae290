"""Gambit `.nfg` files: both layouts, exact payoffs, labels, errors, and pygambit round trips."""

from __future__ import annotations

import importlib.util
import io
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from gamellm import InputError, NormalFormGame
from gamellm.games import pygambit_available
from gamellm.games.normal_form.nfg import format_number, parse_nfg

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
needs_gambit = pytest.mark.skipif(not pygambit_available(), reason="pygambit not installed")

PAYOFF_LIST = r"""NFG 1 R "A \"quoted\" title" { "Row" "Col" }

{ { "Up" "Down" }
{ "Left" "Middle" "Right" }
}
"two lines
of comment"

3/4 -1 1.5e3 2 0.1 0
-7 5 .25 -2.5E-1 10 1/3
"""

OUTCOMES = """NFG 1 R "Coordination, outcome form" { "P1" "P2" } { 2 2 }

{
{ "both left" 2, 1 }
{ "both right" 1 2 }
}
1 0 0 2
"""


def frac(text: str) -> Fraction:
    return Fraction(text)


def test_payoff_list_layout_reads_labels_comment_and_exact_payoffs(tmp_path):
    path = tmp_path / "game.nfg"
    path.write_text(PAYOFF_LIST)
    game = NormalFormGame.from_file(path)
    assert game.name == 'A "quoted" title'
    assert game.comment == "two lines\nof comment"
    assert game.players == ("Row", "Col")
    assert game.actions == (("Up", "Down"), ("Left", "Middle", "Right"))
    exact = game.exact_payoffs
    # Contingencies with the first player's strategy varying fastest: (Up,Left), (Down,Left), ...
    assert exact[0].tolist() == [[frac("3/4"), frac("0.1"), frac("0.25")], [frac("1500"), -7, 10]]
    assert exact[1].tolist() == [[-1, 0, frac("-1/4")], [2, 5, frac("1/3")]]
    assert all(isinstance(v, Fraction) for v in exact.ravel())
    assert game.payoffs[1, 1, 2] == pytest.approx(1 / 3)
    assert game.payoff({"Row": "Down", "Col": "Left"}) == {"Row": 1500.0, "Col": 2.0}


def test_outcome_layout_with_optional_commas_and_null_outcome():
    game = NormalFormGame.from_parts(parse_nfg(OUTCOMES, "coord.nfg"))
    assert game.actions == (("1", "2"), ("1", "2"))  # counts give numbered labels
    assert game.payoffs[0].tolist() == [[2, 0], [0, 1]]
    assert game.payoffs[1].tolist() == [[1, 0], [0, 2]]
    assert game.comment == ""


def test_labels_follow_gambits_rule_for_empty_and_repeated_ones():
    text = 'NFG 1 R "" { "" "B" } { { "" "a" "" "a" "b" } { "x" } } ' + " ".join(["1"] * 10)
    game = NormalFormGame.from_parts(parse_nfg(text))
    assert game.players == ("_1", "B")
    assert game.actions[0] == ("_1", "a_1", "_2", "a_2", "b")


def test_three_player_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(5)
    numerators = rng.integers(-20, 20, size=(3, 2, 3, 2)).ravel().tolist()
    fractions = [Fraction(v, 1 + k % 7) for k, v in enumerate(numerators)]
    exact = np.array(fractions, dtype=object).reshape(3, 2, 3, 2)
    game = NormalFormGame(
        ["Ann", 'B "b"', "Cai"],
        [["a", "b"], ["c", "d", "e"], ["f", "g"]],
        exact,
        name="three \\ players",
        comment="made up",
    )
    path = tmp_path / "three.nfg"
    path.write_text(game.to_nfg())
    back = NormalFormGame.from_file(path)
    assert back.players == game.players and back.actions == game.actions
    assert back.name == game.name and back.comment == game.comment
    assert np.array_equal(back.exact_payoffs, game.exact_payoffs)


def test_float_games_write_their_decimals():
    game = NormalFormGame.from_arrays([[0.1, 1 / 3]], [[1e-5, 2e16]])
    body = game.to_nfg().strip().splitlines()[-2:]
    assert body == ["0.1 1e-05", "0.3333333333333333 20000000000000000"]
    assert game.exact_payoffs[0, 0, 0] == Fraction(1, 10)  # as written, not the binary double
    assert format_number(Fraction(3, 4)) == "0.75" and format_number(Fraction(1, 3)) == "1/3"
    assert format_number(Fraction(-12)) == "-12"


def test_example_nfg_files_load():
    files = sorted(EXAMPLES.glob("*.nfg"))
    assert len(files) >= 3
    for path in files:
        assert NormalFormGame.from_file(path).n_players == 2
    outcome_form = NormalFormGame.from_file(EXAMPLES / "battle_of_the_sexes.nfg")
    json_form = NormalFormGame.from_file(EXAMPLES / "battle_of_the_sexes.json")
    assert outcome_form.actions == json_form.actions
    assert np.array_equal(outcome_form.payoffs, json_form.payoffs)


def test_json_games_keep_their_comment_and_write_nfg(tmp_path):
    game = NormalFormGame.from_file(EXAMPLES / "prisoners_dilemma.json")
    back = NormalFormGame.from_parts(parse_nfg(game.to_nfg()))
    assert back.players == game.players and back.actions == game.actions
    assert np.array_equal(back.payoffs, game.payoffs)
    assert NormalFormGame.from_dict({**game.to_dict(), "comment": "c"}).comment == "c"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "bad.nfg:1:1: expected 'NFG' (the start of a Gambit strategic-form file), got end"),
        ('EFG 2 R "x"', "bad.nfg:1:1: expected 'NFG'"),
        (
            'NFG 2 R "t" { "A" "B" } { 1 1 } 1 2',
            "bad.nfg:1:5: expected version 1 after 'NFG', got '2'",
        ),
        ('NFG 1 R "t" { "A" } { 1 } 1', "bad.nfg:1:13: expected at least 2 players, got 1"),
        (
            'NFG 1 R "t" { "A" "B" } { 1 0 } 1 2',
            "bad.nfg:1:29: expected a positive strategy count for player 'B', got '0'",
        ),
        (
            'NFG 1 R "t" { "A" "B" } { 1 } 1 2',
            "bad.nfg:1:29: expected strategies for 2 players (one entry each), got 1",
        ),
        (
            'NFG 1 R "t" { "A" "B" } { 1 1 }\n  1 x',
            "bad.nfg:2:5: expected a payoff (a number such as 3, -1.5e3 or 3/4), got 'x'",
        ),
        ('NFG 1 R "t" { "A" "B" } { 1 1 }\n1', "bad.nfg:2:2: expected a payoff"),
        (
            'NFG 1 R "t" { "A" "B" } { 1 1 } 1 2 3',
            "bad.nfg:1:37: expected end of file after the payoffs of 1 contingency, got '3'",
        ),
        ('NFG 1 R "t" { "A" "B" } { 1 1 } 1/0 2', "bad.nfg:1:33: expected a nonzero denominator"),
        ('NFG 1 R "t" { "A" "B" } { 1 1 } 1.5/2 2', "got '1.5/2'"),
        ('NFG 1 R "t" { "A" "B" } { 1 1 } 1, 2', "expected a payoff (a number such as"),
        (
            'NFG 1 R "t" { "A" "B" } { 2 1 } { { "o" 1 2 } } 1 5',
            "bad.nfg:1:51: expected an outcome index 0..1, got '5'",
        ),
        ('NFG 1 R "t" { "A" "B" } { 1 1 } { { "o" 1 2 3 } } 1', "expected '}' closing an outcome"),
        ('NFG 1 R "t" { "A" "B" } { { "x" "x_1" "x" } { "y" } } 1 2 3 4 5 6', "distinct strategy"),
        (
            'NFG 1 R "t" { "A" "B" } { 1 1 } 1e400 2',
            "bad.nfg:1:33: expected a payoff within the range",
        ),
        ('NFG 1 R "unterminated { "A" "B" }', "expected a closing '\"', got end of file"),
    ],
)
def test_malformed_files_name_line_column_and_what_was_expected(tmp_path, text, message):
    path = tmp_path / "bad.nfg"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        NormalFormGame.from_file(path)
    got = str(err.value).replace(str(tmp_path) + "/", "")
    assert message in got
    assert "\n" not in got


# ------------------------------------------------------------------------------ pygambit
def catalogue_files() -> list[Path]:
    """The `.nfg` games of pygambit's bundled catalogue (papers' games), when installed.

    The package's folder is found, not imported: the parametrization below runs at collection,
    and importing pygambit (which imports scipy.stats and pandas) costs every xdist worker 2 s."""
    spec = importlib.util.find_spec("pygambit")
    if spec is None or not spec.submodule_search_locations:
        return []
    root = Path(next(iter(spec.submodule_search_locations))) / "catalog_data"
    return sorted(root.rglob("*.nfg"))


def same_game(a: NormalFormGame, b: NormalFormGame) -> bool:
    return (
        a.players == b.players
        and a.actions == b.actions
        and a.name == b.name
        and a.comment == b.comment
        and np.array_equal(a.exact_payoffs, b.exact_payoffs)
    )


HAND_WRITTEN = [PAYOFF_LIST, OUTCOMES]


@needs_gambit
@pytest.mark.parametrize("source", ["hand-0", "hand-1", *[p.name for p in catalogue_files()]])
def test_reader_and_writer_agree_with_pygambit(source, tmp_path):
    import pygambit as gbt

    if source.startswith("hand-"):
        path = tmp_path / "hand.nfg"
        path.write_text(HAND_WRITTEN[int(source[-1])])
    else:
        path = next(p for p in catalogue_files() if p.name == source)
    ours = NormalFormGame.from_file(path)
    theirs = gbt.read_nfg(str(path))
    assert same_game(ours, NormalFormGame.from_pygambit(theirs))  # our reader = pygambit's
    # pygambit's writer (outcome layout) read by ours, our writer read by pygambit.
    assert same_game(NormalFormGame.from_parts(parse_nfg(theirs.to_nfg())), ours)
    assert same_game(NormalFormGame.from_pygambit(gbt.read_nfg(io.StringIO(ours.to_nfg()))), ours)


@needs_gambit
def test_catalogue_is_found_where_pygambit_is_installed():
    names = {p.name for p in catalogue_files()}
    assert "6x6_game_with_75_eq.nfg" in names and len(names) >= 5


@needs_gambit
def test_exact_pygambit_conversion_keeps_fractions():
    game = NormalFormGame.from_parts(parse_nfg(PAYOFF_LIST))
    back = NormalFormGame.from_pygambit(game.to_pygambit(exact=True))
    assert np.array_equal(back.exact_payoffs, game.exact_payoffs)
    assert back.actions == game.actions
