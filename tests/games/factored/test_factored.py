"""Factored team games: validation and JSON, variable elimination against brute force, pure
equilibria, conversions to and from joint tables, and the least-squares fit against lstsq."""

from __future__ import annotations

import itertools
import json
import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gamellm import InputError, NormalFormGame
from gamellm.games import factored_pure_equilibria, factored_team_optimum, pure_nash
from gamellm.games.factored import (
    FactoredGame,
    deviation_gains,
    elimination_order,
    factor_normal_form,
    factoring_regret,
    fit_factored,
    is_pure_equilibrium,
    pure_equilibria,
    team_optimum,
    to_normal_form,
)

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def make_game(sizes, edges, rng, low=-2, high=2, name=""):
    """A game with integer scores in [low, high] (coarse, so ties are common)."""
    n = len(sizes)
    return FactoredGame(
        [f"p{i}" for i in range(n)],
        [[f"a{k}" for k in range(m)] for m in sizes],
        [rng.integers(low, high + 1, m).astype(float) for m in sizes],
        {(i, j): rng.integers(low, high + 1, (sizes[i], sizes[j])).astype(float) for i, j in edges},
        name=name,
    )


def graph(kind: str, n: int, draw_bits) -> list[tuple[int, int]]:
    if kind == "empty":
        return []
    if kind == "chain":
        return [(i, i + 1) for i in range(n - 1)]
    if kind == "cycle":
        return sorted({tuple(sorted((i, (i + 1) % n))) for i in range(n)})
    pairs = list(itertools.combinations(range(n), 2))
    if kind == "complete":
        return pairs
    return [e for e, keep in zip(pairs, draw_bits, strict=False) if keep]


@st.composite
def factored_games(draw, max_players: int = 4, max_actions: int = 4, values=None):
    n = draw(st.integers(2, max_players))
    sizes = draw(st.lists(st.integers(1, max_actions), min_size=n, max_size=n))
    kind = draw(st.sampled_from(["empty", "chain", "cycle", "complete", "subset"]))
    bits = draw(st.lists(st.booleans(), min_size=6, max_size=6))
    edges = graph(kind, n, bits)
    values = st.integers(-2, 2) if values is None else values

    def arr(shape):
        flat = draw(st.lists(values, min_size=math.prod(shape), max_size=math.prod(shape)))
        return np.array(flat, dtype=float).reshape(shape)

    return FactoredGame(
        [f"p{i}" for i in range(n)],
        [[f"a{k}" for k in range(m)] for m in sizes],
        [arr((m,)) for m in sizes],
        {(i, j): arr((sizes[i], sizes[j])) for i, j in edges},
    )


# ------------------------------------------------------------------------------ the game type
def test_values_shape_and_counts():
    rng = np.random.default_rng(1)
    game = make_game([2, 3, 4], [(0, 1), (1, 2)], rng)
    assert game.sizes == (2, 3, 4)
    assert game.edges == [(0, 1), (1, 2)]
    assert game.cells == 24
    assert game.n_scores == 2 + 3 + 4 + 6 + 12
    profiles = np.array(list(itertools.product(range(2), range(3), range(4))))
    values = game.values(profiles)
    assert values.tolist() == [game.value(p) for p in profiles.tolist()]
    assert np.array_equal(game.table().ravel(), values)
    u, p = game.unary, game.pairwise
    assert game.value((1, 2, 3)) == u[0][1] + u[1][2] + u[2][3] + p[(0, 1)][1, 2] + p[(1, 2)][2, 3]
    assert game.joint_labels((1, 0, 3)) == {"p0": "a1", "p1": "a0", "p2": "a3"}
    with pytest.raises(InputError, match="out of range"):
        game.value((0, 3, 0))
    with pytest.raises(InputError, match=r"profiles\[1\]\[p2\]"):
        game.values(np.array([[0, 0, 0], [0, 0, 4]]))


OK_ACTIONS = [["x", "y"], ["x", "y", "z"]]
BAD_GAMES = {
    "one-player": (["A"], [["x"]], [[0.0]], {}, "at least 2 players"),
    "duplicate-player": (["A", "A"], OK_ACTIONS, [[0, 0], [0, 0, 0]], {}, "duplicate label 'A'"),
    "unary-count": (["A", "B"], OK_ACTIONS, [[0, 0]], {}, "expected 2 score vectors"),
    "unary-shape": (["A", "B"], OK_ACTIONS, [[0, 0], [0, 0]], {}, r"unary\[1\] \(B\): expected"),
    "unary-nan": (["A", "B"], OK_ACTIONS, [[0, math.nan], [0, 0, 0]], {}, "not a finite number"),
    "pair-reversed": (
        ["A", "B"],
        OK_ACTIONS,
        [[0, 0], [0, 0, 0]],
        {(1, 0): np.zeros((3, 2))},
        "expected i < j",
    ),
    "pair-self": (["A", "B"], OK_ACTIONS, [[0, 0], [0, 0, 0]], {(1, 1): np.zeros((3, 3))}, "two"),
    "pair-range": (["A", "B"], OK_ACTIONS, [[0, 0], [0, 0, 0]], {(0, 2): [[0]]}, "out of range"),
    "pair-key": (["A", "B"], OK_ACTIONS, [[0, 0], [0, 0, 0]], {0: [[0]]}, "not a pair"),
    "pair-shape": (
        ["A", "B"],
        OK_ACTIONS,
        [[0, 0], [0, 0, 0]],
        {(0, 1): np.zeros((3, 2))},
        r"expected shape \(2, 3\)",
    ),
    "pair-inf": (
        ["A", "B"],
        OK_ACTIONS,
        [[0, 0], [0, 0, 0]],
        {(0, 1): [[0, 0, 0], [0, math.inf, 0]]},
        r"\[1\]\[1\]: not a finite number",
    ),
    "empty-actions": (["A", "B"], [["x"], []], [[0], []], {}, "empty action list"),
}


@pytest.mark.parametrize("case", list(BAD_GAMES), ids=list(BAD_GAMES))
def test_invalid_games_name_the_problem(case):
    players, actions, unary, pairwise, message = BAD_GAMES[case]
    with pytest.raises(InputError, match=message):
        FactoredGame(players, actions, unary, pairwise)


def test_json_round_trip_and_reversed_pair():
    rng = np.random.default_rng(2)
    game = make_game([2, 3, 2], [(0, 2), (1, 2)], rng, name="g")
    data = json.loads(json.dumps(game.to_json()))
    assert data["pairs"][0]["players"] == ["p0", "p2"]
    back = FactoredGame.from_json(data)
    assert back.to_json() == game.to_json()
    # A pair named in the other order is read transposed.
    data["pairs"][1] = {"players": ["p2", "p1"], "scores": game.pairwise[(1, 2)].T.tolist()}
    assert np.array_equal(FactoredGame.from_json(data).table(), game.table())


STRICT_JSON = {
    "unknown-key": (lambda d: d.update(scores=[]), "unknown key 'scores'"),
    "missing-unary": (lambda d: d.pop("unary"), r"missing key 'unary'"),
    "pair-unknown-key": (lambda d: d["pairs"][0].update(weight=1), "unknown key 'weight'"),
    "pair-missing-scores": (
        lambda d: d["pairs"][0].pop("scores"),
        r"missing key 'scores' in pairs\[0\]",
    ),
    "pair-unknown-player": (
        lambda d: d["pairs"][0].update(players=["p0", "zz"]),
        "unknown player 'zz'",
    ),
    "pair-twice": (lambda d: d["pairs"].append(dict(d["pairs"][0])), "appears twice"),
    "pair-self": (lambda d: d["pairs"][0].update(players=["p0", "p0"]), "two different"),
    "name-type": (lambda d: d.update(name=3), "name: Input should be a valid string"),
}


@pytest.mark.parametrize("case", list(STRICT_JSON), ids=list(STRICT_JSON))
def test_from_json_is_strict(case):
    edit, message = STRICT_JSON[case]
    data = make_game([2, 2], [(0, 1)], np.random.default_rng(3)).to_json()
    edit(data)
    with pytest.raises(InputError, match=message):
        FactoredGame.from_json(data)


# ------------------------------------------------------------------------------ team optimum
@SETTINGS
@given(factored_games())
def test_property_team_optimum_is_the_brute_force_maximum(game):
    table = to_normal_form(game).payoffs[0]
    sol = team_optimum(game)
    assert sol.value == pytest.approx(table.max(), abs=1e-12)
    assert game.value(sol.profile) == sol.value
    assert sol.tied == int(np.sum(table >= table.max() - 1e-9))
    assert sol.joint == game.joint_labels(sol.profile)
    assert sol.method == "variable-elimination"
    assert team_optimum(game).profile == sol.profile  # deterministic without an rng
    drawn = team_optimum(game, rng=np.random.default_rng(0))
    assert drawn.value == pytest.approx(table.max(), abs=1e-12)


def test_induced_width_by_graph():
    rng = np.random.default_rng(4)
    n = 6
    chain = make_game([3] * n, graph("chain", n, []), rng)
    star = make_game([3] * n, [(0, k) for k in range(1, n)], rng)
    cycle = make_game([3] * n, graph("cycle", n, []), rng)
    complete = make_game([3] * n, graph("complete", n, []), rng)
    assert [team_optimum(g).induced_width for g in (chain, star, cycle, complete)] == [1, 1, 2, 5]
    assert elimination_order(chain).order == (0, 1, 2, 3, 4, 5)  # leaves first, lowest index
    # Leaves first; once the hub has one neighbour left it ties with that leaf and goes first.
    assert elimination_order(star).order == (1, 2, 3, 4, 0, 5)
    assert elimination_order(complete).largest_factor == 3**6
    assert elimination_order(chain).largest_factor == 9


def test_max_factor_cells_error_names_width_and_size():
    game = make_game([4] * 4, graph("complete", 4, []), np.random.default_rng(5))
    with pytest.raises(InputError, match=r"induced width 3 .* table of 256 cells"):
        team_optimum(game, max_factor_cells=255)
    assert team_optimum(game, max_factor_cells=256).value == game.table().max()


def test_large_tree_is_cheap_and_exact():
    # 40 players x 5 actions: 5^40 joint actions, but a chain costs 25-cell tables.
    rng = np.random.default_rng(6)
    n = 40
    game = make_game([5] * n, graph("chain", n, []), rng, low=-9, high=9)
    sol = team_optimum(game)
    assert sol.induced_width == 1 and sol.largest_factor == 25
    # Dynamic programming along the chain, written out, agrees.
    best = np.array(game.unary[0])
    for i in range(1, n):
        best = (best[:, None] + game.pairwise[(i - 1, i)]).max(axis=0) + game.unary[i]
    assert sol.value == best.max()
    assert is_pure_equilibrium(game, sol.profile)
    with pytest.raises(InputError, match="exceeds max_cells"):
        to_normal_form(game)


def test_random_tie_breaks_are_optimal_vary_and_are_uniform():
    # Optima: (0, 0, c) for c in 0..2 and (1, 1, 0): four. A uniform choice at each step would
    # give (1, 1, 0) one half; weighting each tie by its optimal completions gives a quarter.
    game = FactoredGame(
        ["A", "B", "C"],
        [["0", "1"], ["0", "1"], ["0", "1", "2"]],
        [[0, 0], [0, 0], [0, 0, 0]],
        {(0, 1): [[1, 0], [0, 1]], (1, 2): [[0, 0, 0], [0, -1, -1]]},
    )
    optima = {(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 1, 0)}
    assert team_optimum(game).tied == 4
    assert team_optimum(game).profile == (0, 0, 0)
    rng = np.random.default_rng(7)
    counts = Counter(team_optimum(game, rng=rng).profile for _ in range(200))
    assert set(counts) == optima
    assert all(30 <= c <= 70 for c in counts.values()), counts


# ------------------------------------------------------------------------------ equilibria
@SETTINGS
@given(factored_games())
def test_property_pure_equilibria_match_brute_force(game):
    nfg = to_normal_form(game)
    found = pure_equilibria(game)
    assert found == sorted(tuple(e.action_indices) for e in pure_nash(nfg))
    assert team_optimum(game).profile in found
    for idx in itertools.product(*(range(m) for m in game.sizes)):
        gains = deviation_gains(game, idx)
        regrets = nfg.regrets(nfg.pure_profile(idx))
        assert list(gains.values()) == pytest.approx(regrets.tolist(), abs=1e-12)
        assert is_pure_equilibrium(game, idx) == (idx in found)


def test_pure_equilibria_coordination_trap_and_limit():
    # Two players who must match: both matches are equilibria, only one is optimal.
    game = FactoredGame(["A", "B"], [["l", "r"]] * 2, [[0, 0], [0, 0]], {(0, 1): [[2, 0], [0, 1]]})
    assert pure_equilibria(game) == [(0, 0), (1, 1)]
    assert factored_pure_equilibria is pure_equilibria
    assert deviation_gains(game, (0, 1)) == {"A": 1.0, "B": 2.0}
    with pytest.raises(InputError, match=r"2x2 = 4 joint actions exceeds max_cells=3"):
        pure_equilibria(game, max_cells=3)


# ------------------------------------------------------------------------------ conversions
@SETTINGS
@given(factored_games())
def test_property_factor_normal_form_reproduces_the_game(game):
    nfg = to_normal_form(game)
    assert nfg.payoffs.shape == (game.n_players, *game.sizes)
    assert np.all(nfg.payoffs == nfg.payoffs[0])
    back = factor_normal_form(nfg)
    assert np.allclose(back.table(), game.table(), atol=1e-9)
    assert set(back.edges) <= set(game.edges)  # pairs without interaction are left out
    kept = factor_normal_form(nfg, game.edges)
    assert kept.edges == game.edges


def test_factor_normal_form_rejects_higher_order_and_differing_payoffs():
    three_way = np.zeros((2, 2, 2))
    three_way[1, 1, 1] = 1.0
    nfg = NormalFormGame.from_arrays(three_way, three_way, three_way)
    with pytest.raises(InputError, match=r"largest residual 0\.125.*higher-order interactions"):
        factor_normal_form(nfg)
    pairwise_only = NormalFormGame.from_arrays(*[np.add.outer(np.eye(2), np.ones(2))] * 3)
    with pytest.raises(InputError, match="higher-order interactions"):
        factor_normal_form(pairwise_only, [(0, 2)])  # the (0, 1) interaction is left out
    assert factor_normal_form(pairwise_only).edges == [(0, 1)]
    a = np.array([[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(
        InputError, match="players' payoffs differ: a factored team game has one common value"
    ):
        factor_normal_form(NormalFormGame.from_arrays(a, -a))
    with pytest.raises(InputError, match="exceeds max_cells=7"):
        to_normal_form(FactoredGame.from_json(json.loads(json.dumps(_tiny_json()))), max_cells=7)


def _tiny_json():
    return {
        "players": ["A", "B", "C"],
        "actions": [["x", "y"]] * 3,
        "unary": [[0, 1], [0, 1], [0, 1]],
        "pairs": [],
    }


def design_matrix(shape, edges):
    """One-hot columns: constant, each player's actions, each pair's action pairs."""
    rows = list(itertools.product(*(range(m) for m in shape)))
    cols = [np.ones(len(rows))]
    for i, m in enumerate(shape):
        cols += [np.array([r[i] == a for r in rows], dtype=float) for a in range(m)]
    for i, j in edges:
        cols += [
            np.array([(r[i], r[j]) == (a, b) for r in rows], dtype=float)
            for a in range(shape[i])
            for b in range(shape[j])
        ]
    return np.column_stack(cols)


FIT_CASES = {
    "2x3-all": ((2, 3), None),
    "3x2x4-chain": ((3, 2, 4), [(0, 1), (1, 2)]),
    "2x3x2x2-cycle-reversed": ((2, 3, 2, 2), [(1, 0), (1, 2), (2, 3), (0, 3)]),
    "3x3x3-none": ((3, 3, 3), []),
    "2x2x3-all": ((2, 2, 3), None),
}


@pytest.mark.parametrize("case", list(FIT_CASES), ids=list(FIT_CASES))
def test_fit_factored_is_the_least_squares_projection(case):
    shape, edges = FIT_CASES[case]
    rng = np.random.default_rng(sum(shape))
    table = rng.normal(size=shape)
    fit = fit_factored(table, edges)
    used = list(itertools.combinations(range(len(shape)), 2)) if edges is None else edges
    x = design_matrix(shape, [tuple(sorted(e)) for e in used])
    coef, *_ = np.linalg.lstsq(x, table.ravel(), rcond=None)
    projection = x @ coef
    assert np.allclose(fit.game.table().ravel(), projection, atol=1e-10)
    residual = table.ravel() - projection
    assert fit.residual_rms == pytest.approx(np.sqrt(np.mean(residual**2)))
    assert fit.residual_max == pytest.approx(np.abs(residual).max())
    total = np.sum((table - table.mean()) ** 2)
    assert fit.r2 == pytest.approx(1 - np.sum(residual**2) / total)
    best = table.max() - table[team_optimum(fit.game).profile]
    assert factoring_regret(table, fit) == pytest.approx(best) and best >= 0


@SETTINGS
@given(factored_games(values=st.floats(-5, 5, allow_nan=False)))
def test_property_fit_is_exact_on_factored_tables(game):
    table = game.table()
    fit = fit_factored(table, game.edges, game.players, game.actions)
    assert fit.residual_max <= 1e-9
    assert fit.r2 == pytest.approx(1.0)
    assert factoring_regret(table, fit) <= 1e-9
    assert np.allclose(fit.game.table(), table, atol=1e-9)


def test_factoring_regret_of_a_three_way_table():
    # The team is best off when all three pick 1 together, which no pairwise fit sees when
    # the pairs alone favour (0, 0, 0).
    table = np.zeros((2, 2, 2))
    table[0, 0, 0] = 1.0
    table[1, 1, 1] = 1.5
    table[1, 1, 0] = table[0, 1, 1] = table[1, 0, 1] = -2.0
    fit = fit_factored(table)
    assert fit.residual_max > 0.1 and fit.r2 < 1
    opt = team_optimum(fit.game).profile
    assert factoring_regret(table, fit) == pytest.approx(1.5 - table[opt])
    assert factoring_regret(table, fit.game) == factoring_regret(table, fit)
    assert factored_team_optimum is team_optimum


def test_fit_factored_input_errors():
    with pytest.raises(InputError, match="at least 2"):
        fit_factored(np.zeros(3))
    with pytest.raises(InputError, match="given twice"):
        fit_factored(np.zeros((2, 2)), [(0, 1), (1, 0)])
    with pytest.raises(InputError, match="out of range"):
        fit_factored(np.zeros((2, 2)), [(0, 2)])
    with pytest.raises(InputError, match="not a finite number"):
        fit_factored(np.array([[0.0, math.nan], [0.0, 0.0]]))
    with pytest.raises(InputError, match="action lists of lengths"):
        fit_factored(np.zeros((2, 2)), actions=[["a", "b"], ["c"]])
    with pytest.raises(InputError, match="differs from the fitted game"):
        factoring_regret(np.zeros((2, 3)), fit_factored(np.zeros((2, 2))))


def test_normal_form_games_convert_to_and_from_the_factored_form():
    game = FactoredGame(
        ["a", "b", "c"],
        [["x", "y"], ["x", "y"], ["x", "y"]],
        [[1, 2], [0, 3], [2, 2]],
        {(0, 1): [[0, 4], [1, 0]], (1, 2): [[2, 0], [0, 2]]},
    )
    table = NormalFormGame.from_factored(game)
    back = table.to_factored()
    profiles = np.indices(game.sizes).reshape(3, -1).T
    assert np.allclose(back.values(profiles), game.values(profiles))
    three_way = table.with_payoffs(table.payoffs + np.eye(2)[:, :, None] * [[0, 1]])
    with pytest.raises(InputError, match=r"higher-order|residual"):
        three_way.to_factored()
