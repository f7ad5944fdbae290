"""Trajectory games: dynamics, KKT derivatives, equilibrium correctness, feasibility, MPC."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
from scipy.optimize import minimize

from gamellm.games.trajectory import (
    SolverOptions,
    TrajectoryGame,
    load_scenario,
    shift_warm_start,
    simulate_mpc,
    solve_game,
    summarize_behaviour,
)
from gamellm.games.trajectory.dynamics import Dynamics, Unicycle
from gamellm.games.trajectory.generate import highway_scenario
from gamellm.games.trajectory.loading import scenario_from_dict
from gamellm.games.trajectory.solver import cold_start
from gamellm.games.trajectory.validate import check_between_knots

TOL = 1e-3
OVERTAKE_RIGHT = {"Green": {"target_lane": "right", "w_lane": 0.5}, "Red": {"w_lane": 5.0}}


@pytest.fixture(scope="module")
def highway():
    sc = load_scenario("highway")
    return sc, TrajectoryGame(sc)


# ----------------------------------------------------------------------------------- dynamics
def test_unicycle_closed_form_equals_classical_rk4():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(7, 4))
    u = rng.normal(size=(7, 2))
    closed = Unicycle().step(x, u, 0.1)
    generic = Dynamics.step(Unicycle(), x, u, 0.1)  # the base class's four-stage RK4
    assert np.allclose(closed, generic, atol=1e-13)


def test_unicycle_derivatives_match_finite_differences():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(5, 4))
    u = rng.normal(size=(5, 2))
    nu = rng.normal(size=(5, 4))
    dyn = Unicycle()
    _, a, b = dyn.jacobians(x, u, 0.1)
    _, a_fd, b_fd = Dynamics.jacobians(dyn, x, u, 0.1)
    assert np.allclose(a, a_fd, atol=1e-7) and np.allclose(b, b_fd, atol=1e-7)
    h = dyn.weighted_hessian(x, u, nu, 0.1)
    h_fd = Dynamics.weighted_hessian(dyn, x, u, nu, 0.1)
    assert np.allclose(h, h_fd, atol=1e-5)


def test_kkt_jacobian_matches_finite_differences():
    sc = load_scenario("b1")
    game = TrajectoryGame(sc)
    rng = np.random.default_rng(0)
    w = cold_start(game, game.x0) + 0.01 * rng.standard_normal(game.n)
    costs = game.cost_arrays(None)
    lam = np.abs(rng.standard_normal(game.n_con))
    pat = game.pattern
    ev = pat.evaluate(w, game.x0, costs, lam, 3.0)
    jac = pat.jacobian_matrix(ev, costs, 3.0, 0.0, 0.0).toarray()
    cols = rng.choice(game.n, size=60, replace=False)
    eps = 1e-6
    for k in cols:
        wp, wm = w.copy(), w.copy()
        wp[k] += eps
        wm[k] -= eps
        fd = (
            pat.evaluate(wp, game.x0, costs, lam, 3.0).residual
            - pat.evaluate(wm, game.x0, costs, lam, 3.0).residual
        ) / (2 * eps)
        assert np.allclose(jac[:, k], fd, atol=1e-4 * max(1.0, np.abs(fd).max()))


# ------------------------------------------------------------------------- solutions are right
def _check_feasible(game: TrajectoryGame, res) -> None:
    X = np.stack([res.states[p] for p in game.players])
    U = np.stack([res.controls[p] for p in game.players])
    assert np.allclose(X[:, 0], game.x0)
    for t in range(game.T):  # dynamics, re-integrated independently of the solver
        assert np.abs(X[:, t + 1] - game.dynamics.step(X[:, t], U[:, t], game.dt)).max() < TOL
    assert (game.constraint_values(X, U) < TOL).all()
    for i, j in combinations(range(game.M), 2):
        d = np.hypot(*(X[i, 1:, :2] - X[j, 1:, :2]).T)
        assert (d >= game.radii[i] + game.radii[j] - TOL).all()


def _single_player_cost(game, res, params, i: int, start_u: np.ndarray) -> float:
    """Player i's own problem with the others' trajectories fixed, solved by SLSQP (shooting).
    Player i's cost and constraints depend on its own controls only, so the perturbed
    trajectories of a central-difference gradient are rolled out together, as one batch."""
    full = game.resolve_params(params)
    costs = game.cost_arrays(full)
    sc = game.scenario
    X_eq = np.stack([res.states[p] for p in game.players])
    others = [j for j in range(game.M) if j != i]
    vlo, vhi = sc.road.speed_limits
    (slo, shi), (alo, ahi) = sc.control_bounds["steer"], sc.control_bounds["accel"]
    lo_x, lo_y = game.edge_profile("lower")
    hi_x, hi_y = game.edge_profile("upper")
    goal, q, qf, r = costs.x_goal[i], costs.q[i], costs.qf[i], costs.r[i]
    n = 2 * game.T
    step = 1e-7

    def rollout(zs):  # (B, 2T) controls -> (B, N, 4) states, (B, T, 2) controls
        u = zs.reshape(len(zs), game.T, 2)
        x = np.empty((len(zs), game.N, 4))
        x[:, 0] = game.x0[i]
        for t in range(game.T):
            x[:, t + 1] = game.dynamics.step(x[:, t], u[:, t], game.dt)
        return x, u

    def costs_of(zs):
        x, u = rollout(zs)
        e = x[:, 1:] - goal
        e[:, :, 0] = 0.0
        stage = 0.5 * (e[:, :-1] ** 2 * q).sum((1, 2))
        final = 0.5 * (e[:, -1] ** 2 * qf).sum(1)
        return stage + final + 0.5 * (u**2 * r).sum((1, 2))

    def constraints_of(zs):  # (B, n_constraints), all >= 0 when feasible
        x, _ = rollout(zs)
        p = x[:, 1:, :2]
        out = [
            ((p - X_eq[j, 1:, :2]) ** 2).sum(2) - (game.radii[i] + game.radii[j]) ** 2
            for j in others
        ]
        rad = game.radii[i]
        ylo = np.interp(p[..., 0], lo_x, lo_y) if lo_x.size > 1 else np.full(p.shape[:2], lo_y[0])
        yhi = np.interp(p[..., 0], hi_x, hi_y) if hi_x.size > 1 else np.full(p.shape[:2], hi_y[0])
        out += [p[..., 1] - ylo - rad, yhi - rad - p[..., 1], x[:, 1:, 3] - vlo, vhi - x[:, 1:, 3]]
        for o in sc.obstacles:
            out.append(((p - [o.x, o.y]) ** 2).sum(2) - (rad + o.radius) ** 2)
        return np.concatenate(out, axis=1)

    def central(f, z):  # d f / d z, one batched evaluation of the 2n perturbed points
        shifts = step * np.eye(n)
        values = f(np.concatenate([z + shifts, z - shifts]))
        return (values[:n] - values[n:]).T / (2 * step)

    bounds = [(slo, shi), (alo, ahi)] * game.T
    sol = minimize(
        lambda z: float(costs_of(z[None])[0]),
        start_u.ravel(),
        jac=lambda z: central(costs_of, z),
        method="SLSQP",
        bounds=bounds,
        constraints=[
            {
                "type": "ineq",
                "fun": lambda z: constraints_of(z[None])[0],
                "jac": lambda z: central(constraints_of, z),
            }
        ],
        options={"maxiter": 300, "ftol": 1e-10},
    )
    feasible = constraints_of(sol.x[None])[0].min() > -1e-6
    return sol.fun if feasible else np.inf


@pytest.mark.parametrize(
    "name,params",
    [
        ("highway", None),
        pytest.param("highway", OVERTAKE_RIGHT, marks=pytest.mark.slow),
        pytest.param("b1", None, marks=pytest.mark.slow),
        pytest.param("b3", None, marks=pytest.mark.slow),
    ],
)
def test_each_player_is_optimal_with_the_others_fixed(name, params):
    sc = load_scenario(name)
    game = TrajectoryGame(sc)
    res = solve_game(game, params)
    assert res.success, res.message
    _check_feasible(game, res)
    for i, player in enumerate(game.players):
        best = min(
            _single_player_cost(game, res, params, i, res.controls[player]),
            _single_player_cost(game, res, params, i, np.zeros((game.T, 2))),
        )
        eq = res.costs[player]
        # no unilateral deviation does noticeably better (constraints hold to 1e-3 at the GNE)
        assert best >= eq - 2e-3 - 0.02 * eq, (player, best, eq)


def test_highway_no_overtake_green_stays_behind_without_collision(highway):
    sc, game = highway
    res = solve_game(game)
    assert res.success and res.status == "converged"
    assert res.max_violation < TOL
    assert res.between_knots["collisions"] == []
    summary = summarize_behaviour(res, sc)
    assert summary.ahead_at_end == "Red" and summary.overtakes == []
    assert summary.collisions == [] and summary.wall_violations == []
    assert summary.min_distance >= 0.16 - 5e-3
    # Green slows down rather than tunnelling through Red
    assert res.states["Green"][:, 3].min() < 0.9 - 0.02
    assert (res.states["Green"][:, 0] < res.states["Red"][:, 0]).all()


def test_highway_pass_on_the_right_is_not_yet_an_overtake(highway):
    """In the 2 s highway game Green draws level on the right but ends only 7 cm ahead: by the
    one definition of overtaking (ends ahead by more than both radii) that is no overtake."""
    sc, game = highway
    res = solve_game(game, OVERTAKE_RIGHT)
    assert res.success, res.message
    _check_feasible(game, res)
    summary = summarize_behaviour(res, sc)
    assert res.between_knots["collisions"] == []
    assert summary.overtakes == []
    assert [(o["who"], o["whom"], o["side"]) for o in summary.draws_level] == [
        ("Green", "Red", "right")
    ]
    assert summary.lanes_at_end == {"Red": "left", "Green": "right"}
    assert any(c["who"] == "Green" and c["side"] == "right" for c in summary.lane_changes)
    assert "Green draws level with Red on the right" in summary.text()


def test_overtake_in_a_longer_game_agrees_with_the_expectation_check():
    sc = load_scenario("tune_force_overtake")
    res = solve_game(TrajectoryGame(sc), OVERTAKE_RIGHT)
    assert res.success, res.message
    summary = summarize_behaviour(res, sc)
    assert [(o["who"], o["whom"], o["side"]) for o in summary.overtakes] == [
        ("Green", "Red", "right")
    ]
    assert "Green overtakes Red on the right" in summary.text()
    from gamellm.design.tuning.expectations import check_expectation, parse_expectation
    from gamellm.design.tuning.scene import motion_of

    conditions = parse_expectation(
        {"overtake": {"who": "Green", "whom": "Red", "side": "right"}}, sc.players, sc.road.lanes
    )
    assert check_expectation(conditions, motion_of(res, sc)).ok


def test_b3_merge_solves():
    sc = load_scenario("b3")
    game = TrajectoryGame(sc)
    res = solve_game(game)
    assert res.success, res.message
    _check_feasible(game, res)
    assert summarize_behaviour(res, sc).lanes_at_end["Merge"] == "right"


def test_params_enter_without_rebuilding(highway):
    _, game = highway
    pattern = game.pattern
    a = solve_game(game)
    b = solve_game(game, {"Green": {"target_speed": 0.5}})
    assert game.pattern is pattern
    assert a.success and b.success
    assert b.states["Green"][-1, 3] < a.states["Green"][-1, 3] - 0.2


def test_warm_start_from_previous_solution_is_cheaper(highway):
    _, game = highway
    cold = solve_game(game)
    warm = solve_game(game, warm_start=cold)
    assert warm.success
    assert warm.inner_iterations < cold.inner_iterations
    shifted = shift_warm_start(game, cold.warm, 1)
    assert shifted.w.shape == cold.warm.w.shape and shifted.lam.shape == cold.warm.lam.shape


def test_mpc_closed_loop(highway):
    sc, game = highway
    mpc = simulate_mpc(game, None, 6)
    assert mpc.success and mpc.steps == 6
    X = np.stack([mpc.states[p] for p in game.players])
    U = np.stack([mpc.controls[p] for p in game.players])
    for t in range(6):
        assert np.allclose(X[:, t + 1], game.dynamics.step(X[:, t], U[:, t], game.dt))
    assert summarize_behaviour(mpc.as_trajectory_result(), sc).collisions == []


def test_the_mpc_loop_sets_its_game_up_before_the_first_step():
    game = TrajectoryGame(load_scenario("highway"))
    assert "pattern" not in game.__dict__  # a new game has built nothing yet
    mpc = simulate_mpc(game, None, 2)
    assert mpc.success and "pattern" in game.__dict__
    # the set-up is in the loop's wall time, not in its first step's solve time
    assert mpc.wall_s * 1000.0 >= sum(mpc.solve_ms)
    many = TrajectoryGame(scenario_from_dict(highway_scenario(6, seed=1)))
    many.prepare(SolverOptions())  # six cars: pruned sub-games, not this game's own pattern
    assert "pattern" not in many.__dict__


# ------------------------------------------------------------------------------- infeasibility
def _highway_dict(**changes):
    sc = load_scenario("highway")
    data = {k: v for k, v in sc.raw.items()}
    data["players"] = [dict(p) for p in sc.raw["players"]]
    data["road"] = dict(sc.raw["road"])
    data.update(changes)
    return data


def test_car_wider_than_the_road_is_reported_not_raised():
    data = _highway_dict()
    data["players"][0]["radius"] = 0.25
    game = TrajectoryGame(scenario_from_dict(data))
    res = solve_game(game)
    assert not res.success and res.status == "infeasible_start"
    assert "Red" in res.message and "road edges" in res.message


@pytest.mark.slow
def test_road_blocked_by_obstacle_returns_failure_with_reason():
    data = _highway_dict(obstacles=[{"x": 1.3, "y": 0.0, "radius": 0.35}])
    data["road"]["speed_limits"] = [0.5, 1.5]  # nobody may stop in front of it
    game = TrajectoryGame(scenario_from_dict(data))
    res = solve_game(game)
    assert not res.success
    assert res.status in {"max_iterations", "numerical_failure"}
    assert res.message


def test_between_knot_check_catches_tunnelling(highway):
    _, game = highway
    X = np.zeros((2, game.N, 4))
    U = np.zeros((2, game.T, 2))
    X[0, :, 0] = 1.0  # Red parked at x = 1
    X[0, :, 1] = X[1, :, 1] = 0.1
    X[1, :, 0] = np.where(np.arange(game.N) < 10, 0.8, 1.2)  # Green jumps through
    X[1, :, 3] = 0.0
    U[1, 9, 1] = 0.0
    X[1, 9, 3] = 4.0  # the speed that would carry it 0.4 m in one step
    res = check_between_knots(game, X, U, substeps=10)
    assert res["collisions"] and res["collisions"][0]["players"] == ["Red", "Green"]


def test_mpc_continues_from_a_state_touching_a_constraint():
    # the merge ends with Merge and Right in contact (to tolerance); the next receding-horizon
    # step starts there and must not be refused as an infeasible start
    sc = load_scenario("b3")
    game = TrajectoryGame(sc)
    mpc = simulate_mpc(game, None, 15)
    assert mpc.success, mpc.message
    assert summarize_behaviour(mpc.as_trajectory_result(), sc).collisions == []


class _GenericUnicycle(Dynamics):
    """The unicycle written as a plain continuous model: generic RK4, numerical derivatives."""

    n_x = 4
    n_u = 2
    state_names = Unicycle.state_names
    control_names = Unicycle.control_names

    def rhs(self, x, u):
        return Unicycle().rhs(x, u)


def test_a_new_dynamics_model_only_needs_its_right_hand_side(monkeypatch):
    from gamellm.games.trajectory import dynamics as dyn_module

    monkeypatch.setitem(dyn_module.DYNAMICS, "generic_unicycle", _GenericUnicycle)
    data = _highway_dict(dynamics="generic_unicycle")
    game = TrajectoryGame(scenario_from_dict(data))
    res = solve_game(game)
    ref = solve_game(TrajectoryGame(load_scenario("highway")))
    assert res.success, res.message
    for p in game.players:
        assert np.allclose(res.states[p], ref.states[p], atol=1e-3)


def test_behaviour_summary_on_a_constructed_motion(highway):
    from gamellm.games.trajectory import TrajectoryResult

    sc, game = highway
    N, dt = game.N, game.dt
    t = np.arange(N) * dt
    red = np.zeros((N, 4))
    red[:, 0] = 0.5 + 0.6 * t
    red[:, 1] = 0.1
    red[:, 3] = 0.6
    green = np.zeros((N, 4))
    green[:, 0] = 0.0 + 1.2 * t  # passes Red at t = 0.83 s
    green[:, 1] = np.where(t < 0.4, 0.1, -0.1)  # moves to the right lane first
    green[:, 1] = np.where(t > 1.6, 0.19, green[:, 1])  # then back left, over the edge
    green[:, 3] = 1.2
    res = TrajectoryResult(
        success=True,
        status="converged",
        message="",
        outer_iterations=0,
        inner_iterations=0,
        dynamics_violation=0.0,
        constraint_violation=0.0,
        optimality_violation=0.0,
        solve_ms=0.0,
        players=["Red", "Green"],
        dt=dt,
        states={"Red": red, "Green": green},
        controls={"Red": np.zeros((N - 1, 2)), "Green": np.zeros((N - 1, 2))},
        costs={},
        params={"Red": {"target_speed": 0.6}, "Green": {"target_speed": 0.9}},
    )
    s = summarize_behaviour(res, sc)
    assert s.ahead_at_end == "Green" and s.order_at_end == ["Green", "Red"]
    changes = [(c["who"], c["from"], c["to"], c["side"]) for c in s.lane_changes]
    assert changes == [("Green", "left", "right", "right"), ("Green", "right", "left", "left")]
    assert [(o["who"], o["whom"], o["side"]) for o in s.overtakes] == [("Green", "Red", "right")]
    assert s.speeds["Green"]["final"] == pytest.approx(1.2)
    assert s.speeds["Green"]["target"] == 0.9
    assert s.wall_violations and s.wall_violations[0]["who"] == "Green"
    assert s.wall_violations[0]["edge"] == "left"
    assert "OFF ROAD: Green" in s.text()


def test_side_by_side_cars_do_not_flicker_overtakes_or_lanes(highway):
    from gamellm.games.trajectory import TrajectoryResult

    sc, game = highway
    N, dt = game.N, game.dt
    t = np.arange(N) * dt
    a = np.zeros((N, 4))
    a[:, 0] = 0.6 * t
    a[:, 1] = 0.1
    a[:, 3] = 0.6
    b = a.copy()
    b[:, 0] += 0.005 * np.sin(7 * t)  # jitters around level with `a`
    b[:, 1] = 0.002 * np.sin(9 * t)  # on the line between the lanes
    zeros = np.zeros((N - 1, 2))
    res = TrajectoryResult(
        success=True,
        status="converged",
        message="",
        outer_iterations=0,
        inner_iterations=0,
        dynamics_violation=0.0,
        constraint_violation=0.0,
        optimality_violation=0.0,
        solve_ms=0.0,
        players=["Red", "Green"],
        dt=dt,
        states={"Red": a, "Green": b},
        controls={"Red": zeros, "Green": zeros},
        costs={},
    )
    s = summarize_behaviour(res, sc)
    assert s.overtakes == []
    assert len(s.lane_changes) <= 1
