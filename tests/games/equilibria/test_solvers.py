"""Solution concepts on known games, degenerate games, properties, and pygambit cross-checks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gamellm import InputError, NormalFormGame, solve
from gamellm.games import (
    correlated_equilibrium,
    lemke_howson,
    methods,
    pure_nash,
    pygambit_available,
    support_enumeration,
    team_optimum,
    vertex_enumeration,
    zero_sum,
)
from gamellm.games.equilibria.result import NONE_EXISTS, NOT_FOUND

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
needs_gambit = pytest.mark.skipif(not pygambit_available(), reason="pygambit not installed")


def example(name: str) -> NormalFormGame:
    path = EXAMPLES / f"{name}.json"
    return NormalFormGame.from_file(path if path.exists() else EXAMPLES / f"{name}.yaml")


def profiles(result) -> list[list[list[float]]]:
    return [[[round(float(p), 6) for p in s] for s in e.strategies] for e in result.equilibria]


# ------------------------------------------------------------------------------ known games
def test_prisoners_dilemma():
    game = example("prisoners_dilemma")
    for method in ("auto", "lemke-howson", "vertex-enumeration", "support-enumeration"):
        result = solve(game, "nash", method)
        assert result.success and profiles(result) == [[[0, 1], [0, 1]]], method
        assert result.selected.max_regret == 0.0
    assert profiles(solve(game, "pure")) == [[[0, 1], [0, 1]]]
    team = solve(game, "team")
    assert team.joint_action() == {"Row": "Cooperate", "Col": "Cooperate"}
    assert list(team.selected.regrets) == [2.0, 2.0]  # cooperation is not an equilibrium
    ce = solve(game, "correlated").selected
    assert ce.distribution[1, 1] == pytest.approx(1.0)


def test_battle_of_the_sexes_has_two_pure_and_one_mixed():
    game = example("battle_of_the_sexes")
    result = solve(game, "nash", "vertex-enumeration")
    assert len(result.equilibria) == 3
    mixed = [e for e in result.equilibria if not e.is_pure]
    assert len(mixed) == 1
    assert np.allclose(mixed[0].strategies[0], [0.6, 0.4])
    assert np.allclose(mixed[0].strategies[1], [0.4, 0.6])
    assert len(solve(game, "pure").equilibria) == 2
    # Welfare ties (5 each) between the two pure equilibria; the tie-break is deterministic.
    assert solve(game).joint_action() == solve(game).joint_action()


def test_matching_pennies_mixed_only():
    game = example("matching_pennies")
    pure = solve(game, "pure")
    assert pure.success and pure.status == NONE_EXISTS and pure.equilibria == []
    for method in ("auto", "lemke-howson", "vertex-enumeration"):
        eq = solve(game, "nash", method).selected
        assert np.allclose(eq.strategies[0], [0.5, 0.5]) and np.allclose(
            eq.strategies[1], [0.5, 0.5]
        )
    zs = solve(game, "zero-sum").selected
    assert zs.value == pytest.approx(0.0, abs=1e-12)


def test_rock_paper_scissors():
    game = example("rock_paper_scissors")
    result = solve(game, "nash", "vertex-enumeration")
    assert len(result.equilibria) == 1
    assert np.allclose(result.selected.strategies[0], [1 / 3] * 3)
    value = zero_sum(game)
    assert value.value == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(value.strategies[1], [1 / 3] * 3)
    assert solve(game, "pure").equilibria == []


def test_stag_hunt_selection_rules():
    game = example("stag_hunt")
    result = solve(game, "nash")
    assert len(result.equilibria) == 3
    assert result.joint_action() == {"Hunter1": "Stag", "Hunter2": "Stag"}  # payoff dominant
    risky = solve(game, "nash", select="risk-dominance")
    assert risky.joint_action() == {"Hunter1": "Hare", "Hunter2": "Hare"}  # risk dominant
    assert solve(game, "pure", select="payoff-dominance").joint_action() == {
        "Hunter1": "Stag",
        "Hunter2": "Stag",
    }


def test_three_player_volunteers_dilemma_pure_equilibria():
    game = example("volunteers_dilemma")
    result = solve(game, "pure")
    joint = sorted(tuple(e.action_indices) for e in result.equilibria)
    assert joint == [(0, 1, 1), (1, 0, 1), (1, 1, 0)]  # exactly one volunteer
    assert all(e.max_regret == 0.0 for e in result.equilibria)
    team = solve(game, "team")
    assert sorted(tuple(e.action_indices) for e in team.equilibria) == joint  # welfare 5 each
    ce = solve(game, "correlated").selected
    assert ce.max_regret <= 1e-9
    assert sum(ce.payoffs) == pytest.approx(5.0)


@needs_gambit
def test_three_player_mixed_nash_through_pygambit():
    game = example("volunteers_dilemma")
    result = solve(game, "nash")
    assert result.success and result.method.startswith("enumeration+gambit-")
    mixed = [e for e in result.equilibria if not e.is_pure]
    assert len(result.equilibria) == 4 and len(mixed) == 1
    p = 1 - 1 / math.sqrt(2)  # symmetric equilibrium: (1-p)^2 = 1/2
    assert np.allclose([s[0] for s in mixed[0].strategies], p, atol=1e-6)
    assert mixed[0].max_regret <= 1e-6


def test_three_player_nash_without_pygambit_is_an_input_error(monkeypatch):
    import gamellm.games.equilibria.dispatch as solve_module

    monkeypatch.setattr(solve_module, "pygambit_available", lambda: False)
    with pytest.raises(
        InputError, match=r"install 'gamellm\[gambit\]' or use --concept pure\|team\|correlated"
    ):
        solve(example("volunteers_dilemma"), "nash")


def test_weighted_team_optimum():
    game = NormalFormGame.from_arrays([[4, 0], [0, 1]], [[1, 0], [0, 5]])
    assert team_optimum(game)[0].action_indices == (1, 1)  # total 6 beats 5
    assert team_optimum(game, weights=[3, 1])[0].action_indices == (0, 0)  # 13 beats 8
    with pytest.raises(InputError, match="weights"):
        solve(game, "team", weights=[1, -1])


# ------------------------------------------------------------------------------ errors
def test_unknown_concept_method_and_non_constant_sum():
    game = example("prisoners_dilemma")
    with pytest.raises(InputError, match="concept: unknown concept 'best'"):
        solve(game, "best")
    with pytest.raises(InputError, match="method: unknown method 'magic'"):
        solve(game, "nash", "magic")
    with pytest.raises(InputError, match="constant-sum"):
        solve(game, "zero-sum")
    with pytest.raises(InputError, match="vertex-enumeration"):
        solve(example("volunteers_dilemma"), "nash", "vertex-enumeration")
    assert "lemke-howson" in methods("nash", 2)


def test_failed_method_is_a_result_not_an_exception(monkeypatch):
    from gamellm.games.equilibria import bimatrix

    monkeypatch.setattr(bimatrix, "lemke_howson_robust", lambda game, **kw: ([], False, "injected"))
    result = solve(NormalFormGame.from_arrays(np.eye(30), np.eye(30)), "nash", "lemke-howson")
    assert not result.success and result.status == NOT_FOUND and result.equilibria == []
    assert "injected" in result.attempts[0]


# ------------------------------------------------------------------------------ degenerate
def test_all_ties_game():
    game = NormalFormGame.from_arrays(np.full((3, 4), 2.0), np.full((3, 4), 2.0))
    assert len(pure_nash(game)) == 12
    extreme = vertex_enumeration(game)
    assert len(extreme) == 12 and all(e.is_pure and e.max_regret == 0 for e in extreme)
    assert lemke_howson(game).max_regret == 0.0
    assert solve(game, "nash", "lemke-howson").success
    assert len(solve(game, "team").equilibria) == 12


def test_duplicated_rows_and_continuum_of_equilibria():
    # Rows 0 and 1 are identical: the column player is indifferent along a segment of row mixes.
    a = np.array([[1, 0], [1, 0], [0, 1]])
    b = np.array([[2, 2], [2, 2], [0, 3]])
    game = NormalFormGame.from_arrays(a, b)
    extreme = vertex_enumeration(game)
    for e in extreme:
        assert e.max_regret <= 1e-9
    pure = {tuple(e.action_indices) for e in pure_nash(game)}
    assert pure <= {tuple(e.action_indices) for e in extreme if e.is_pure}
    assert pure == {(0, 0), (1, 0), (2, 1)}
    for k in range(5):
        assert lemke_howson(game, initial_label=k).max_regret <= 1e-9


def test_degenerate_game_support_enumeration_misses_but_vertex_enumeration_finds():
    # x pure (Top) against a column mix: an equilibrium with supports of sizes 1 and 2.
    a = np.array([[1, 1], [0, 0]])
    b = np.array([[1, 1], [0, 0]])
    game = NormalFormGame.from_arrays(a, b)
    ve = vertex_enumeration(game)
    assert {tuple(e.action_indices) for e in ve} == {(0, 0), (0, 1)}
    assert all(e.max_regret == 0 for e in ve)
    assert all(e.max_regret <= 1e-9 for e in support_enumeration(game))


# ------------------------------------------------------------------------------ properties
def bimatrix_games(max_actions: int = 4, max_value: int = 3):
    """Small integer bimatrix games: coarse scores, so ties (degeneracy) are common."""

    @st.composite
    def build(draw):
        m = draw(st.integers(1, max_actions))
        n = draw(st.integers(2 if m == 1 else 1, max_actions))
        values = st.integers(0, max_value)
        a = draw(st.lists(st.lists(values, min_size=n, max_size=n), min_size=m, max_size=m))
        b = draw(st.lists(st.lists(values, min_size=n, max_size=n), min_size=m, max_size=m))
        return NormalFormGame.from_arrays(a, b)

    return build()


def n_player_games():
    @st.composite
    def build(draw):
        n = draw(st.integers(2, 4))
        shape = tuple(draw(st.lists(st.integers(1, 3), min_size=n, max_size=n)))
        flat = draw(
            st.lists(
                st.integers(-3, 3), min_size=n * math.prod(shape), max_size=n * math.prod(shape)
            )
        )
        return NormalFormGame.from_arrays(np.array(flat, dtype=float).reshape((n, *shape)))

    return build()


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(n_player_games())
def test_property_pure_equilibria_have_zero_regret(game):
    found = pure_nash(game)
    for eq in found:
        assert eq.max_regret == 0.0
        assert np.all(game.regrets(eq.strategies) == 0.0)
    # Brute force over every joint action agrees.
    brute = [
        idx
        for idx in np.ndindex(*game.shape)
        if np.all(game.regrets(game.pure_profile(idx)) <= 0.0)
    ]
    assert sorted(tuple(e.action_indices) for e in found) == sorted(brute)


@SETTINGS
@given(bimatrix_games())
def test_property_mixed_equilibria_regret_at_most_1e6(game):
    extreme = vertex_enumeration(game)
    assert extreme, "every finite game has an equilibrium"
    assert max(e.max_regret for e in extreme) <= 1e-6
    pure = {tuple(e.action_indices) for e in pure_nash(game)}
    assert pure <= {tuple(e.action_indices) for e in extreme if e.is_pure}
    m, n = game.shape
    for k in range(m + n):
        assert lemke_howson(game, initial_label=k).max_regret <= 1e-6
    result = solve(game, "nash", "lemke-howson")
    assert result.success and result.max_regret <= 1e-6


@SETTINGS
@given(n_player_games())
def test_property_correlated_equilibrium_is_incentive_compatible(game):
    eq = correlated_equilibrium(game)
    assert eq.max_regret <= 1e-6
    assert eq.distribution.sum() == pytest.approx(1.0)
    # It maximises welfare, so it is at least as good as any pure equilibrium.
    for pure in pure_nash(game):
        assert eq.welfare >= pure.welfare - 1e-6


@SETTINGS
@given(bimatrix_games(max_value=5))
@pytest.mark.slow
def test_property_zero_sum_value_matches_equilibria(game):
    zs = game.with_payoffs(np.stack([game.payoffs[0], -game.payoffs[0]]))
    eq = zero_sum(zs)
    assert eq.max_regret <= 1e-6
    for other in vertex_enumeration(zs):
        assert other.payoffs[0] == pytest.approx(eq.value, abs=1e-6)


def test_random_nondegenerate_50x50_lemke_howson():
    rng = np.random.default_rng(0)
    for _ in range(5):
        game = NormalFormGame.from_arrays(rng.random((50, 50)), rng.random((50, 50)))
        result = solve(game, "nash", "lemke-howson")
        assert result.success and result.max_regret <= 1e-9


# ------------------------------------------------------------------------------ pygambit
@needs_gambit
@settings(max_examples=40, deadline=None)
@given(bimatrix_games())
def test_vertex_enumeration_matches_pygambit_enummixed(game):
    import pygambit as gbt

    ours = {tuple(np.round(np.concatenate(e.strategies), 6)) for e in vertex_enumeration(game)}
    theirs = set()
    for profile in gbt.nash.enummixed_solve(game.to_pygambit(), rational=True).equilibria:
        probs = [float(profile[p][a]) for i, p in enumerate(game.players) for a in game.actions[i]]
        theirs.add(tuple(np.round(probs, 6)))
    assert ours == theirs


@needs_gambit
def test_pure_enumeration_matches_pygambit_enumpure():
    rng = np.random.default_rng(7)
    for shape in [(3, 3, 3), (2, 3, 4, 2), (4, 4)]:
        game = NormalFormGame.from_arrays(
            rng.integers(0, 3, size=(len(shape), *shape)).astype(float)
        )
        ours = sorted(tuple(e.action_indices) for e in solve(game, "pure").equilibria)
        theirs = sorted(
            tuple(e.action_indices) for e in solve(game, "pure", "gambit-enumpure").equilibria
        )
        assert ours == theirs


@needs_gambit
def test_pygambit_methods_run_through_solve():
    game = example("battle_of_the_sexes")
    assert solve(game, "nash", "gambit-lcp").success
    assert len(solve(game, "nash", "gambit-enummixed").equilibria) == 3
    assert solve(example("matching_pennies"), "zero-sum", "gambit-lp").selected.max_regret <= 1e-9
    three = example("volunteers_dilemma")
    for method in ("gambit-logit", "gambit-gnm", "gambit-simpdiv"):
        result = solve(three, "nash", method)
        assert result.success and result.max_regret <= 1e-6, (method, result)


def test_size_limits_are_input_errors(monkeypatch):
    big = NormalFormGame.from_arrays(np.zeros((4, 32, 32, 32, 32)))
    with pytest.raises(InputError, match="concept correlated: the LP of a 32x32x32x32 game"):
        solve(big, "correlated")
    with pytest.raises(InputError, match="too large to enumerate"):
        vertex_enumeration(NormalFormGame.from_arrays(np.zeros((2, 40, 40))))
    import gamellm.games.equilibria.dispatch as dispatch

    monkeypatch.setattr(dispatch, "pygambit_available", lambda: False)
    with pytest.raises(InputError, match=r"method gambit-lcp: needs pygambit"):
        solve(example("prisoners_dilemma"), "nash", "gambit-lcp")


def test_auto_falls_back_when_a_method_comes_back_empty(monkeypatch):
    from gamellm.games.equilibria import bimatrix

    monkeypatch.setattr(bimatrix, "vertex_enumeration", lambda game, **kw: [])
    result = solve(example("matching_pennies"))
    assert result.success and result.method == "lemke-howson"
    assert result.attempts[0].startswith("vertex-enumeration: 0 found")
    assert np.allclose(result.selected.strategies[0], [0.5, 0.5])


@needs_gambit
def test_n_player_chain_failing_keeps_pure_equilibria_or_fails_cleanly(monkeypatch):
    from gamellm.games.equilibria import gambit

    calls = []

    def failing(game, method):
        calls.append(method)
        return [], False, "injected failure"

    monkeypatch.setattr(gambit, "run", failing)
    result = solve(example("volunteers_dilemma"))
    assert calls == gambit.N_PLAYER_CHAIN  # every fallback was tried
    assert result.success and result.method == "enumeration" and len(result.equilibria) == 3
    # A 3-player game without pure equilibria: nothing found is a failure, not "none exists".
    pennies = np.zeros((3, 2, 2, 2))
    for idx in np.ndindex(2, 2, 2):
        pennies[0][idx] = 1.0 if idx[0] == idx[1] else -1.0
        pennies[1][idx] = -pennies[0][idx]
        pennies[2][idx] = 1.0 if idx[2] == idx[0] else 0.0
    game = NormalFormGame.from_arrays(pennies)
    assert solve(game, "pure").equilibria == []
    failed = solve(game)
    assert not failed.success and failed.status == NOT_FOUND and failed.equilibria == []


def test_a_generator_breaks_ties_between_equally_selected_team_optima():
    flat = NormalFormGame.from_arrays(np.ones((3, 3)), np.ones((3, 3)))
    assert solve(flat, "team").joint_action() == {"P1": "a1", "P2": "a1"}  # deterministic
    picked = {
        tuple(solve(flat, "team", rng=np.random.default_rng(s)).joint_action().values())
        for s in range(20)
    }
    assert len(picked) > 3
    same = [solve(flat, "team", rng=np.random.default_rng(9)).joint_action() for _ in range(2)]
    assert same[0] == same[1]
    clear = NormalFormGame.from_arrays(np.eye(3), np.eye(3))
    clear = clear.with_payoffs(clear.payoffs * np.array([1, 1, 2])[None, None, :])
    assert solve(clear, "team", rng=np.random.default_rng(1)).joint_action() == {
        "P1": "a3",
        "P2": "a3",
    }  # no tie: the generator changes nothing
