"""The compiled kernels (GAMELLM_JIT=1, numba) compute what the numpy code computes: the same
residuals, Jacobians and solutions to round-off on every kind of constraint (car-car, obstacle,
polyline road edge, bounds, the smoothed switch), the Jacobian still matches finite
differences, the equilibrium is still each player's optimum, and without the switch or without
numba the numpy code runs."""

from __future__ import annotations

import numpy as np
import pytest
from tests.games.trajectory import test_solver

from gamellm.games.trajectory import TrajectoryGame, compiled, load_scenario, solve_game
from gamellm.games.trajectory import solver as solver_module
from gamellm.games.trajectory.solver import cold_start

pytest.importorskip("numba")
# one worker runs them all: numba compiles the kernels once per machine (about 40 s from an
# empty cache), and two workers starting on an empty cache would each compile them
pytestmark = pytest.mark.xdist_group("numba")

SCENARIOS = ["b1", "b3", "tune_merge", "highway8"]  # obstacle, polyline edge, merge, 8 cars


@pytest.fixture
def jit(monkeypatch):
    monkeypatch.setenv(compiled.ENV, "1")
    assert compiled.refresh() and compiled.status() == "on"
    yield
    monkeypatch.delenv(compiled.ENV)
    compiled.refresh()


def both_ways(monkeypatch, run):
    monkeypatch.delenv(compiled.ENV, raising=False)
    assert not compiled.refresh() and compiled.status() == "off"
    plain = run()
    monkeypatch.setenv(compiled.ENV, "1")
    assert compiled.refresh()
    fast = run()
    monkeypatch.delenv(compiled.ENV)
    compiled.refresh()
    return plain, fast


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("smoothing", [0.0, 0.1])
@pytest.mark.slow
def test_residual_and_jacobian_agree_with_numpy(monkeypatch, name, smoothing):
    game = TrajectoryGame(load_scenario(name))
    rng = np.random.default_rng(5)
    w = cold_start(game, game.x0) + 0.02 * rng.standard_normal(game.n)
    lam = np.abs(rng.standard_normal(game.n_con))
    costs = game.cost_arrays(None)

    def run():
        ev = game.pattern.evaluate(w, game.x0, costs, lam, 3.0, smoothing)
        return ev, game.pattern.jacobian(ev, costs, 3.0, 1e-4)

    (ev_np, jac_np), (ev_jit, jac_jit) = both_ways(monkeypatch, run)
    assert np.allclose(ev_jit.residual, ev_np.residual, rtol=0, atol=1e-12)
    assert np.allclose(jac_jit, jac_np, rtol=0, atol=1e-12)
    for field in ("c_all", "lam_hat", "active", "shifted", "dyn"):
        assert np.allclose(getattr(ev_jit, field), getattr(ev_np, field), rtol=0, atol=1e-12)
    assert ev_jit.active.any()  # some constraint is on, so the penalty parts were exercised
    assert ev_jit.grads is not None and ev_np.grads is None  # the fused kernels ran
    for (c_np, g_np, h_np), (c_jit, g_jit, h_jit) in zip(ev_np.cons, ev_jit.cons, strict=True):
        assert np.allclose(c_jit, c_np, rtol=0, atol=1e-12)
        assert np.allclose(g_jit, g_np, rtol=0, atol=1e-12)
        assert (h_np is None) == (h_jit is None)
        assert h_np is None or np.allclose(h_jit, h_np, rtol=0, atol=1e-12)
    step = rng.standard_normal(game.n)
    (shift_np, force_np), (shift_jit, force_jit) = both_ways(
        monkeypatch,
        lambda: (
            game.pattern.linear_shift(run()[0], step, 3.0),
            game.pattern.penalty_force(run()[0], ev_np.active),
        ),
    )
    assert np.allclose(shift_jit, shift_np, rtol=0, atol=1e-12)
    assert np.allclose(force_jit, force_np, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.slow
def test_solutions_agree_with_numpy(monkeypatch, name):
    game = TrajectoryGame(load_scenario(name))
    plain, fast = both_ways(monkeypatch, lambda: solve_game(game))
    assert plain.success and fast.success
    assert fast.inner_iterations == plain.inner_iterations
    assert np.allclose(fast.warm.w, plain.warm.w, rtol=0, atol=1e-9)


def test_the_jacobian_still_matches_finite_differences(jit):
    test_solver.test_kkt_jacobian_matches_finite_differences()
    test_solver.test_unicycle_derivatives_match_finite_differences()


@pytest.mark.slow
def test_the_equilibrium_is_still_each_players_optimum(jit):
    test_solver.test_each_player_is_optimal_with_the_others_fixed("highway", None)


def test_without_numba_the_numpy_code_runs(monkeypatch):
    monkeypatch.setenv(compiled.ENV, "1")
    monkeypatch.setattr(compiled, "kernels", lambda: None)
    assert not compiled.refresh() and compiled.status() == "unavailable"
    assert solve_game(TrajectoryGame(load_scenario("b1"))).success
    monkeypatch.undo()
    assert not compiled.refresh()


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_cold_start_and_the_step_agree_with_numpy(monkeypatch, name):
    game = TrajectoryGame(load_scenario(name))
    costs = game.cost_arrays(None)
    rng = np.random.default_rng(2)
    x = rng.normal(size=(game.M, game.T, 4))
    u = rng.normal(size=(game.M, game.T, 2))

    def run():
        return cold_start(game, game.x0, costs), game.dynamics.step(x, u, game.dt)

    (guess_np, step_np), (guess_jit, step_jit) = both_ways(monkeypatch, run)
    assert np.allclose(guess_jit, guess_np, rtol=0, atol=1e-12)
    assert np.allclose(step_jit, step_np, rtol=0, atol=1e-12)


def test_the_tunnelling_check_agrees_with_numpy(monkeypatch):
    game = TrajectoryGame(load_scenario("highway"))
    X = game.rollout(game.x0, np.zeros((game.M, game.T, 2)))
    family = game.pattern.families[0]
    swapped = X.copy()
    swapped[:, 1:, 0] = X[::-1, 1:, 0]  # the cars trade places along the road, side by side
    moved = X.copy()
    moved[0, 1:, 1] += 1.0  # one car moves far aside first: no tunnel

    def run():
        return [solver_module._passes_through(family, X, other) for other in (swapped, moved, X)]

    plain, fast = both_ways(monkeypatch, run)
    assert plain == fast == [True, False, False]


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_check_between_knots_agrees_with_numpy(monkeypatch, name):
    from gamellm.games.trajectory.validate import check_between_knots, fine_positions

    game = TrajectoryGame(load_scenario(name))
    X = game.rollout(game.x0, np.zeros((game.M, game.T, 2)))
    crowded = X.copy()
    crowded[:, :, 1] = 0.0  # every car in one line across the road's centre: overlaps
    off_road = X.copy()
    off_road[0, 5:, 1] += 1.0  # the first car leaves the road over the top edge
    off_road[-1, 5:, 1] -= 1.0  # and the last over the bottom one

    def run():
        return [
            (
                fine_positions(game, x, np.zeros((game.M, game.T, 2)), 7),
                check_between_knots(game, x, np.zeros((game.M, game.T, 2)), 7, 5e-3),
            )
            for x in (X, crowded, off_road)
        ]

    def same(found, expected):
        # the same overlaps, at the same fine points, to round-off (the compiled re-integration
        # rotates its headings' cosines and sines instead of calling cos and sin anew)
        assert len(found) == len(expected)
        for got, want in zip(found, expected, strict=True):
            assert set(got) == set(want)
            for key, value in want.items():
                if isinstance(value, float):
                    assert got[key] == pytest.approx(value, rel=0, abs=1e-12), key
                else:
                    assert got[key] == value, key

    plain, fast = both_ways(monkeypatch, run)
    for (fine_np, check_np), (fine_jit, check_jit) in zip(plain, fast, strict=True):
        assert np.allclose(fine_jit, fine_np, rtol=0, atol=1e-12)
        same(check_jit["collisions"], check_np["collisions"])
        same(check_jit["wall_violations"], check_np["wall_violations"])
        assert check_jit["min_gap"] == pytest.approx(check_np["min_gap"], abs=1e-12)
    if game.M > 1:
        assert fast[1][1]["collisions"], "the crowded motion should overlap"
    assert {w["edge"] for w in fast[2][1]["wall_violations"]} == {"left", "right"}


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_costs_and_the_violations_agree_with_numpy(monkeypatch, name):
    game = TrajectoryGame(load_scenario(name))
    costs = game.cost_arrays(None)
    rng = np.random.default_rng(3)
    w = cold_start(game, game.x0, costs) + 0.05 * rng.standard_normal(game.n)
    lam = np.abs(rng.standard_normal(game.n_con))

    def run():
        ev = game.pattern.evaluate(w, game.x0, costs, lam, 2.0)
        return game.player_costs(costs, ev.X, ev.U), solver_module._violations(ev, game)

    (costs_np, viol_np), (costs_jit, viol_jit) = both_ways(monkeypatch, run)
    assert np.allclose(costs_jit, costs_np, rtol=1e-12, atol=0)
    assert viol_jit == pytest.approx(viol_np, rel=1e-12, abs=0)
    assert viol_np[1] > 0  # a constraint is violated, so its largest value was compared


def test_the_merit_is_summed_as_numpy_sums(jit):
    kernels = compiled.kernels()
    rng = np.random.default_rng(11)
    for n in [*range(1, 300), 800, 1025, 6400, 70001]:
        values = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8, n)
        assert kernels.mean_abs(values) == np.abs(values).mean()  # bit for bit


def test_a_singular_newton_system_in_the_compiled_loop_is_a_numerical_failure(monkeypatch, jit):
    import ctypes

    def singular(n, kl, ku, nrhs, ab, ldab, ipiv, b, ldb, info):
        ctypes.cast(info, ctypes.POINTER(ctypes.c_int))[0] = 3  # LAPACK: U(3, 3) is zero

    prototype = ctypes.CFUNCTYPE(None, *([ctypes.c_void_p] * 10))
    callback = prototype(singular)
    monkeypatch.setattr(compiled, "dgbsv", lambda: callback)
    game = TrajectoryGame(load_scenario("b1"))
    assert game.pattern.compiled_loop(solver_module.SolverOptions())
    res = solve_game(game)
    assert not res.success and res.status == "numerical_failure"
    assert "singular" in res.message


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_initial_state_check_agrees_with_numpy(monkeypatch, name):
    from gamellm.games.trajectory.validate import check_initial_state

    game = TrajectoryGame(load_scenario(name))
    starts = [game.x0.copy() for _ in range(5)]
    if game.M > 1:
        starts[1][1, :2] = starts[1][0, :2]  # two cars on one spot
    starts[2][0, 1] = 5.0  # off the road
    starts[3][0, 3] = 99.0  # over the speed limit
    if game.scenario.obstacles:
        o = game.scenario.obstacles[0]
        starts[4][0, :2] = (o.x, o.y)  # inside the obstacle

    def run():
        return [check_initial_state(game, x0, 1e-3) for x0 in starts]

    plain, fast = both_ways(monkeypatch, run)
    assert fast == plain
    assert plain[0] == "" and plain[2] and plain[3]
