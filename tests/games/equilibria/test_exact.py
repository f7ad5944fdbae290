"""Exact and scale-free two-player equilibria: von Stengel's 6x6 game, degenerate games, solve().

Von Stengel's game (B. von Stengel, "New maximal numbers of equilibria in bimatrix games",
Discrete & Computational Geometry 21 (1999) 557-568) has 75 equilibria, more than the 2^6 - 1
once conjectured. Its original payoffs reach about 1.8 million; Savani and von Stengel (2006)
give a copy with small payoffs. Both are written out below from the published matrices.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from gamellm import InputError, NormalFormGame, solve
from gamellm.games import (
    lemke_howson,
    pygambit_available,
    support_enumeration,
    vertex_enumeration,
)
from gamellm.games.equilibria import bimatrix

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
needs_gambit = pytest.mark.skipif(not pygambit_available(), reason="pygambit not installed")

VON_STENGEL_A = [
    [9504, -660, 19976, -20526, 1776, -8976],
    [-111771, 31680, -130944, 168124, -8514, 52764],
    [397584, -113850, 451176, -586476, 29216, -178761],
    [171204, -45936, 208626, -263076, 14124, -84436],
    [1303104, -453420, 1227336, -1718376, 72336, -461736],
    [737154, -227040, 774576, -1039236, 48081, -300036],
]
VON_STENGEL_B = [
    [72336, 48081, 29216, 14124, 1776, -8514],
    [-461736, -300036, -178761, -84436, -8976, 52764],
    [1227336, 774576, 451176, 208626, 19976, -130944],
    [-1718376, -1039236, -586476, -263076, -20526, 168124],
    [1303104, 737154, 397584, 171204, 9504, -111771],
    [-453420, -227040, -113850, -45936, -660, 31680],
]
SMALL_A = [
    [-81, 36, -126, 126, -36, 90],
    [-180, 72, -333, 297, -153, 270],
    [20, -3, 42, -33, 17, -30],
    [-30, 17, -33, 42, -3, 20],
    [270, -153, 297, -333, 72, -180],
    [90, -36, 126, -126, 36, -81],
]
SMALL_B = [
    [72, 36, 17, -3, -36, -153],
    [-180, -81, -30, 20, 90, 270],
    [297, 126, 42, -33, -126, -333],
    [-333, -126, -33, 42, 126, 297],
    [270, 90, 20, -30, -81, -180],
    [-153, -36, -3, 17, 36, 72],
]
VERSIONS = {"original": (VON_STENGEL_A, VON_STENGEL_B), "small": (SMALL_A, SMALL_B)}


def von_stengel(version: str) -> NormalFormGame:
    a, b = VERSIONS[version]
    return NormalFormGame.from_arrays(a, b, name=f"von Stengel 6x6 ({version})")


def exact_set(equilibria) -> set[tuple[Fraction, ...]]:
    return {tuple(itertools.chain(*e.exact_strategies)) for e in equilibria}


def same_floats(first, second, atol: float = 1e-9) -> bool:
    """The same equilibria (as float strategies), in any order."""
    left = [np.concatenate(e.strategies) for e in first]
    right = [np.concatenate(e.strategies) for e in second]
    return len(left) == len(right) and all(
        any(np.abs(x - y).max() <= atol for y in right) for x in left
    )


def transformed(game: NormalFormGame, scale: int, shift: int) -> NormalFormGame:
    """Exact copy with every payoff times `scale` plus `shift` (the equilibria stay)."""
    return game.with_payoffs(game.exact_payoffs * scale + shift)


def check_exact(game: NormalFormGame, eq) -> None:
    """An equilibrium is exact: fractions that sum to 1, no profitable pure deviation."""
    a, b = game.exact_payoffs
    x, y = eq.exact_strategies
    assert sum(x) == 1 and sum(y) == 1 and min(x) >= 0 and min(y) >= 0
    rows = [sum(a[i][j] * y[j] for j in range(len(y))) for i in range(len(x))]
    cols = [sum(b[i][j] * x[i] for i in range(len(x))) for j in range(len(y))]
    assert max(rows) == sum(p * v for p, v in zip(x, rows, strict=True))
    assert max(cols) == sum(p * v for p, v in zip(y, cols, strict=True))
    assert eq.max_regret == 0.0


# ------------------------------------------------------------------------ von Stengel's game
@pytest.mark.parametrize("version", ["original", "small"])
def test_von_stengel_has_75_equilibria_in_both_modes(version):
    game = von_stengel(version)
    exact = vertex_enumeration(game, exact=True)
    assert len(exact) == 75
    for eq in exact:
        check_exact(game, eq)
    floats = vertex_enumeration(game)
    assert len(floats) == 75 and same_floats(floats, exact)
    assert all(e.exact_strategies is None for e in floats)
    result = solve(game)  # auto: exact by default on a 6x6 game
    assert result.complete and result.exact and len(result.equilibria) == 75


@pytest.mark.parametrize("version", ["original", "small"])
@pytest.mark.parametrize(("scale", "shift"), [(10**6, 0), (1, 10**6), (1, -3 * 10**5), (7, 11)])
@pytest.mark.slow
def test_von_stengel_is_scale_and_shift_free(version, scale, shift):
    game = von_stengel(version)
    moved = transformed(game, scale, shift)
    assert exact_set(vertex_enumeration(moved, exact=True)) == exact_set(
        vertex_enumeration(game, exact=True)
    )
    floats, moved_floats = vertex_enumeration(game), vertex_enumeration(moved)
    assert len(moved_floats) == 75 and same_floats(moved_floats, floats)
    assert len(support_enumeration(moved)) == 75  # a nondegenerate game: all of them


def test_both_copies_have_equilibria_of_the_same_shape():
    supports = {}
    for version in VERSIONS:
        eqs = vertex_enumeration(von_stengel(version), exact=True)
        supports[version] = sorted(
            (sum(p > 0 for p in x), sum(q > 0 for q in y))
            for x, y in (e.exact_strategies for e in eqs)
        )
    assert supports["original"] == supports["small"]


@pytest.mark.parametrize(
    ("version", "file"),
    [("original", "von_stengel_6x6.nfg"), ("small", "von_stengel_6x6_small.nfg")],
)
def test_example_files_hold_the_published_matrices(version, file):
    game = NormalFormGame.from_file(EXAMPLES / file)
    a, b = VERSIONS[version]
    assert game.exact_payoffs[0].tolist() == a and game.exact_payoffs[1].tolist() == b


@needs_gambit
@pytest.mark.parametrize("version", ["original", "small"])
@pytest.mark.slow
def test_von_stengel_matches_pygambit_enummixed_exactly(version):
    import pygambit as gbt

    game = von_stengel(version)
    gbt_game = game.to_pygambit(exact=True)
    theirs = {
        tuple(
            Fraction(str(p[pl][s])) for pl in gbt_game.players for s in gbt_game.get_strategies(pl)
        )
        for p in gbt.nash.enummixed_solve(gbt_game, rational=True).equilibria
    }
    assert len(theirs) == 75
    assert exact_set(vertex_enumeration(game, exact=True)) == theirs


def test_exact_lemke_howson_and_support_enumeration_on_von_stengel():
    game = von_stengel("original")
    every = exact_set(vertex_enumeration(game, exact=True))
    for k in range(12):
        eq = lemke_howson(game, initial_label=k, exact=True)
        check_exact(game, eq)
        assert exact_set([eq]) <= every
    assert exact_set(support_enumeration(game, exact=True)) == every


# ------------------------------------------------------------------------ degenerate games
def degenerate_games(count: int, max_actions: int = 5, seed: int = 11):
    """Random games with payoffs 0..3: ties everywhere (degenerate), sizes 1..max_actions."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        m, n = rng.integers(1, max_actions + 1, size=2)
        if m == n == 1:
            n = 2
        yield NormalFormGame.from_arrays(rng.integers(0, 4, size=(2, m, n)))


@pytest.mark.slow
def test_degenerate_games_scale_and_shift_free_in_both_modes():
    for game in degenerate_games(40):
        exact = vertex_enumeration(game, exact=True)
        floats = vertex_enumeration(game)
        assert same_floats(floats, exact), game.payoffs.tolist()
        for eq in exact:
            check_exact(game, eq)
        for scale, shift in [(10**6, 0), (1, 10**6), (10**6, -(10**6))]:
            moved = transformed(game, scale, shift)
            assert exact_set(vertex_enumeration(moved, exact=True)) == exact_set(exact)
            assert same_floats(vertex_enumeration(moved), floats)
            floats_moved = game.with_payoffs(np.asarray(game.payoffs) * scale + shift)
            assert same_floats(vertex_enumeration(floats_moved), floats)


def test_exact_lemke_howson_on_degenerate_games():
    for game in degenerate_games(25, seed=3):
        every = exact_set(vertex_enumeration(game, exact=True))
        m, n = game.shape
        for k in range(m + n):
            eq = lemke_howson(game, initial_label=k, exact=True)
            check_exact(game, eq)
            assert exact_set([eq]) <= every


def test_exact_support_enumeration_misses_what_vertex_enumeration_finds():
    # Top against an even column mix: an extreme equilibrium with supports of sizes 1 and 2.
    game = NormalFormGame.from_arrays([[1, 0], [0, 1], [0, 0]], [[1, 1], [0, 0], [0, 0]])
    target = (1, 0, 0, Fraction(1, 2), Fraction(1, 2))
    assert target in exact_set(vertex_enumeration(game, exact=True))
    assert target not in exact_set(support_enumeration(game, exact=True))


def test_rational_payoffs_give_exact_fractions():
    third = Fraction(1, 3)
    # A 2x2 game without pure equilibria: the mixes solve small rational equations.
    game = NormalFormGame(
        ["R", "C"],
        [["u", "d"], ["l", "r"]],
        [[[third, 0], [0, 2 * third]], [[0, Fraction(1, 7)], [Fraction(2, 7), 0]]],
    )
    (eq,) = vertex_enumeration(game, exact=True)
    # C mixes so that R is indifferent: y/3 = 2(1-y)/3, y = 2/3; R: 2(1-x)/7 = x/7, x = 2/3.
    assert eq.exact_strategies == (
        (Fraction(2, 3), Fraction(1, 3)),
        (Fraction(2, 3), Fraction(1, 3)),
    )
    assert eq.exact_payoffs == (Fraction(2, 9), Fraction(2, 21))
    check_exact(game, eq)


@needs_gambit
def test_exact_vertex_enumeration_matches_pygambit_on_degenerate_games():
    import pygambit as gbt

    for game in degenerate_games(30, seed=23):
        gbt_game = game.to_pygambit(exact=True)
        theirs = {
            tuple(
                Fraction(str(p[pl][s]))
                for pl in gbt_game.players
                for s in gbt_game.get_strategies(pl)
            )
            for p in gbt.nash.enummixed_solve(gbt_game, rational=True).equilibria
        }
        assert exact_set(vertex_enumeration(game, exact=True)) == theirs


def test_all_ties_and_identity_games():
    ties = NormalFormGame.from_arrays(np.full((3, 4), 2), np.full((3, 4), 2))
    assert len(vertex_enumeration(ties, exact=True)) == 12
    ident = NormalFormGame.from_arrays(np.eye(6), np.eye(6))
    assert len(vertex_enumeration(ident, exact=True)) == 2**6 - 1


@pytest.mark.slow
def test_exact_and_float_agree_on_larger_degenerate_games():
    rng = np.random.default_rng(8)
    for n in (8, 9, 10):
        game = NormalFormGame.from_arrays(rng.integers(0, 10, size=(2, n, n)))
        assert same_floats(vertex_enumeration(game), vertex_enumeration(game, exact=True))


# ------------------------------------------------------------------------ solve and defaults
def test_solve_defaults_to_exact_where_cheap():
    small = von_stengel("small")
    result = solve(small)
    assert result.method == "vertex-enumeration" and result.exact and result.complete
    floats = solve(small, exact=False)
    assert not floats.exact and floats.complete and len(floats.equilibria) == 75
    assert solve(small, method="lemke-howson").exact  # cheap: exact by default
    assert not solve(small, method="support-enumeration").exact  # exact only on request
    assert solve(small, method="support-enumeration", exact=True).exact
    rng = np.random.default_rng(0)
    big = NormalFormGame.from_arrays(rng.integers(0, 10, size=(2, 9, 9)))
    assert not bimatrix.exact_by_default(big)
    one = solve(big)
    assert one.method == "lemke-howson" and not one.exact and not one.complete
    assert "finds one equilibrium, not all" in one.note
    every = solve(big, enumerate_all=True)
    assert every.method == "vertex-enumeration" and every.complete and every.exact
    assert every.note == "" and len(every.equilibria) >= 1


def test_exact_threshold_is_eight_by_eight():
    zeros = np.zeros
    assert bimatrix.exact_by_default(NormalFormGame.from_arrays(zeros((2, 8, 8))))
    assert not bimatrix.exact_by_default(NormalFormGame.from_arrays(zeros((2, 8, 9))))
    assert bimatrix.exact_by_default(NormalFormGame.from_arrays(zeros((2, 3, 40))))


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"concept": "pure", "exact": True}, "exact: exact arithmetic is for mixed Nash"),
        ({"method": "gambit-lcp", "exact": True}, "exact: method gambit-lcp has no exact mode"),
    ],
)
def test_exact_where_it_does_not_apply_is_an_input_error(kwargs, fragment):
    with pytest.raises(InputError, match=fragment):
        solve(von_stengel("small"), **kwargs)


def test_exact_on_three_players_is_an_input_error():
    game = NormalFormGame.from_arrays(np.zeros((3, 2, 2, 2)))
    with pytest.raises(InputError, match="exact: needs a 2-player game, this one has 3 players"):
        solve(game, exact=True)


@needs_gambit
def test_three_player_results_say_they_are_not_complete():
    game = NormalFormGame.from_file(EXAMPLES / "volunteers_dilemma.json")
    result = solve(game, enumerate_all=True)
    assert not result.complete and not result.exact
    assert "some equilibria, not all" in result.note
    assert result.to_dict()["complete"] is False


def test_regret_checks_are_relative_to_each_players_range(monkeypatch):
    # Player 2's payoffs sit on a huge offset; an answer off by 1e-4 in probability must fail
    # the check against player 2's own payoff range (2), whatever the offset.
    from gamellm.games.equilibria.result import INACCURATE, make_equilibrium

    game = NormalFormGame.from_arrays([[1, 0], [0, 1]], [[1e9, 1e9 + 2], [1e9 + 2, 1e9]])
    (eq,) = solve(game, exact=False).equilibria
    assert np.allclose(eq.strategies[0], [0.5, 0.5]) and np.allclose(eq.strategies[1], [0.5, 0.5])
    off = make_equilibrium(game, ([0.5 + 1e-4, 0.5 - 1e-4], [0.5, 0.5]))
    assert 1e-5 < off.regrets[1] < 1e-3 < 1e-6 * game.payoff_scale
    monkeypatch.setattr(bimatrix, "vertex_enumeration", lambda game, **kw: [off])
    monkeypatch.setattr(bimatrix, "lemke_howson_robust", lambda game, **kw: ([off], False, ""))
    result = solve(game)
    assert result.status == INACCURATE and not result.success
