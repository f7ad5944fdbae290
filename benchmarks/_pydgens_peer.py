"""Peer side of benchmarks/trajectory.py: B1 solved by pydgens (JAX), run in its own Python.

pydgens needs Python >= 3.12 and JAX, so it lives in a separate environment (the `bench`
extra documents the version); benchmarks/trajectory.py calls this script with that Python and
reads the last JSON line. pydgens's frontend expresses only bound constraints, so collision,
road edges and the obstacle enter its iLQ solver as quadratic penalties (the penalty-iLQGames
set-up ALGAMES compares against). Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

T0 = time.perf_counter()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp  # noqa: E402
import pydgens as pdg  # noqa: E402

DT, NT = 0.075, 41
R_CAR, WALL, OBS, R_OBS = 0.08, 0.185, (0.50, -0.17), 0.06
GOALS = ((0.10, 0.60), (-0.05, 0.80))  # (y, speed) per player; Q ignores px
PENALTY = 200.0

# The same problems as the gamellm scenarios b1 and highway (B2), costs of paper eq. (6):
# stage ½(w_lane Δy² + w_heading θ² + w_speed Δv²) + ½ r |u|², terminal = w_terminal × stage.
PROBLEMS = {
    "B1": {
        "dt": 0.075,
        "nt": 41,
        "wall": 0.185,
        "obstacle": (0.50, -0.17, 0.06),
        "goals": ((0.10, 0.60), (-0.05, 0.80)),
        "weights": (1.0, 0.1, 0.1),
        "r": 0.1,
        "terminal": 10.0,
        "x0": (-1.0, 0.10, 0.0, 0.60, -1.0, -0.10, 0.0, 0.60),
    },
    "B2": {
        "dt": 0.1,
        "nt": 20,
        "wall": 0.2,
        "obstacle": None,
        "goals": ((0.10, 0.60), (0.10, 0.90)),
        "weights": (1.0, 0.5, 1.0),
        "r": 0.1,
        "terminal": 10.0,
        "x0": (0.5, 0.1, 0.0, 0.6, 0.0, 0.1, 0.0, 0.9),
    },
}


def build(spec: dict):  # type: ignore[no-untyped-def]
    """pydgens frontend game for one problem; constraints as quadratic penalties (iLQ)."""
    dt, wall, obstacle = spec["dt"], spec["wall"], spec["obstacle"]
    w_lane, w_heading, w_speed = spec["weights"]

    def dyn(t, x, u):  # type: ignore[no-untyped-def]
        out = []
        for i in range(2):
            th, v = x[4 * i + 2], x[4 * i + 3]
            out += [v * jnp.cos(th), v * jnp.sin(th), u[2 * i], u[2 * i + 1]]
        return jnp.array(out)

    def hinge2(z):  # type: ignore[no-untyped-def]
        return jnp.maximum(z, 0.0) ** 2

    def make_cost(i: int):  # type: ignore[no-untyped-def]
        y_goal, v_goal = spec["goals"][i]

        def state_cost(x, scale):  # type: ignore[no-untyped-def]
            _px, py, th, v = x[4 * i : 4 * i + 4]
            return (
                0.5
                * scale
                * (w_lane * (py - y_goal) ** 2 + w_heading * th**2 + w_speed * (v - v_goal) ** 2)
            )

        def penalties(x):  # type: ignore[no-untyped-def]
            px, py = x[4 * i], x[4 * i + 1]
            ox, oy = x[4 * (1 - i)], x[4 * (1 - i) + 1]
            d_other = jnp.sqrt((px - ox) ** 2 + (py - oy) ** 2 + 1e-12)
            out = hinge2(2 * R_CAR - d_other) + hinge2(py + R_CAR - wall)
            out = out + hinge2(-wall + R_CAR - py)
            if obstacle is not None:
                d_obs = jnp.sqrt((px - obstacle[0]) ** 2 + (py - obstacle[1]) ** 2 + 1e-12)
                out = out + hinge2(R_CAR + obstacle[2] - d_obs)
            return PENALTY * out

        def running(t, x, u):  # type: ignore[no-untyped-def]
            ui = u[2 * i : 2 * i + 2]
            stage = state_cost(x, 1.0) + 0.5 * spec["r"] * jnp.sum(ui**2) + penalties(x)
            return stage / dt  # pydgens integrates running costs over time

        def terminal(t, x):  # type: ignore[no-untyped-def]
            return state_cost(x, spec["terminal"])

        return pdg.player_cost(running=running, terminal=terminal)

    players = [
        pdg.player(name=f"P{i + 1}", cost=make_cost(i), joint_ctrl_slice=slice(2 * i, 2 * i + 2))
        for i in range(2)
    ]
    game = pdg.game(
        tg=pdg.time_grid(nt=spec["nt"], dt=dt),
        dynamics=pdg.nonlinear_dynamics(nx=8, nu=4, dynamics=dyn),
        players=players,
    )
    return game, jnp.array(spec["x0"])


def check_motion(states, controls) -> dict:  # type: ignore[no-untyped-def]
    """Closest approach at knots, pass-throughs (order flips while overlapping laterally)."""
    dx = states[:, 0] - states[:, 4]
    dy = jnp.abs(states[:, 1] - states[:, 5])
    d = jnp.sqrt(dx**2 + dy**2)
    flips = (dx[:-1] * dx[1:] < 0) & (dy[:-1] < 2 * R_CAR) & (dy[1:] < 2 * R_CAR)
    return {
        "min_distance_at_knots": float(d.min()),
        "passes_through_between_knots": bool(flips.any()),
        "max_abs_accel": float(jnp.abs(controls[:, 1::2]).max()),
    }


def build_al():  # type: ignore[no-untyped-def]
    """B1 for pydgens's augmented-Lagrangian (ALGAMES port) solver, with real constraints."""
    import pydgens.ir.altypes as altypes
    import pydgens.ir.constrainttypes as contypes
    import pydgens.ir.costtypes as costtypes
    import pydgens.ir.gametypes as gametypes
    import pydgens.ir.systemtypes as systypes
    import pydgens.ir.trajectorytypes as trajtypes

    tg = systypes.TimeGrid(nt=NT, dt=DT, t0=0.0)
    K = NT - 1

    def f_cont(t, x, u):  # type: ignore[no-untyped-def]
        out = []
        for i in range(2):
            th, v = x[4 * i + 2], x[4 * i + 3]
            out += [v * jnp.cos(th), v * jnp.sin(th), u[2 * i], u[2 * i + 1]]
        return jnp.array(out)

    cs = systypes.SampledContinuousSystemType1(tg=tg, dynamics=f_cont, nx=8, nu=4)

    def make_cost(i: int):  # type: ignore[no-untyped-def]
        y_goal, v_goal = GOALS[i]

        def state_cost(x, scale):  # type: ignore[no-untyped-def]
            py, th, v = x[4 * i + 1], x[4 * i + 2], x[4 * i + 3]
            return 0.5 * scale * (10 * (py - y_goal) ** 2 + th**2 + (v - v_goal) ** 2)

        def running(t, x, u_local):  # type: ignore[no-untyped-def]
            return (state_cost(x, 0.1) + 0.5 * 0.1 * jnp.sum(u_local**2)) / DT

        def terminal(t, x):  # type: ignore[no-untyped-def]
            return state_cost(x, 1.0)

        return costtypes.PlayerCostSpecContinuous(
            running=running,
            terminal=terminal,
            control_domain=costtypes.ControlDomain.LOCAL,
            control_coupling=costtypes.ControlStructure.LOCAL_ONLY,
        )

    def cons(t, x, u):  # type: ignore[no-untyped-def]
        d2 = (x[0] - x[4]) ** 2 + (x[1] - x[5]) ** 2
        out = [(2 * R_CAR) ** 2 - d2]
        for i in range(2):
            px, py = x[4 * i], x[4 * i + 1]
            out += [
                py + R_CAR - WALL,
                -WALL + R_CAR - py,
                (R_CAR + R_OBS) ** 2 - (px - OBS[0]) ** 2 - (py - OBS[1]) ** 2,
            ]
        out += [u[k] - 3.0 for k in range(4)] + [-u[k] - 3.0 for k in range(4)]
        return jnp.array(out)

    block = contypes.ConstraintBlockGridMap(
        tg=tg,
        func=cons,
        cdim_out_step=15,
        active_steps=tuple(range(K)),
        iseq=False,
        terminal=False,
    )
    constraints = contypes.GameConstraintGridMap(ineq_blocks=(block,), eq_blocks=())
    game = gametypes.NonlinearGameType2(
        cs=cs,
        N=2,
        costs=[make_cost(0), make_cost(1)],
        constraints=constraints,
        u_splits=jnp.array([2, 2], dtype=jnp.int32),
    )
    x0 = jnp.array([-1.0, 0.10, 0.0, 0.60, -1.0, -0.10, 0.0, 0.60])
    xs = [x0]
    for _ in range(K):  # constant-speed initial guess
        xk = xs[-1]
        xs.append(xk + DT * f_cont(0.0, xk, jnp.zeros(4)))
    op0 = trajtypes.FixedStepPrimalDualTrajectory(
        tg=tg, xs=jnp.stack(xs), us=jnp.zeros((K, 4)), ls=jnp.zeros((K, 2, 8))
    )
    al0 = altypes.JointAugmentedLagrangianState(
        lam_ineq=jnp.zeros((constraints.nc_ineq,)),
        rho_ineq=jnp.ones((constraints.nc_ineq,)),
        lam_eq=jnp.zeros((constraints.nc_eq,)),
        rho_eq=jnp.ones((constraints.nc_eq,)),
    )
    return game, op0, al0


def solve_al(game, op0, al0):  # type: ignore[no-untyped-def]
    import pydgens.solvers.alsolver as alsolver

    converged, op, _, _ = alsolver.al_solve_autodiff(
        game,
        op0,
        al0,
        discretize_method="rk2",
        ineq_activation="altro",
        max_iters=7,
        rho_increase=10.0,
        rho_max=1e7,
        opt_tol=1e-3,
        dyn_tol=1e-3,
        ineq_tol=1e-3,
        eq_tol=1e-3,
        newton_max_iters=20,
        normkind="l1_mean",
    )
    jax.block_until_ready(op.xs)
    return bool(converged), op.xs


def run_al(runs: int) -> dict:
    t0 = time.perf_counter()
    game, op0, al0 = build_al()
    converged, xs = solve_al(game, op0, al0)
    first = time.perf_counter() - t0
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        converged, xs = solve_al(game, op0, al0)
        times.append((time.perf_counter() - t) * 1000.0)
    d = jnp.sqrt(jnp.sum((xs[:, 0:2] - xs[:, 4:6]) ** 2, axis=1))
    return {
        "problem": "B1",
        "solver": "pydgens",
        "method": "al (ALGAMES port, autodiff Jacobian)",
        "first_solve_s_after_imports": first,
        "warm_median_ms": statistics.median(times),
        "warm_min_ms": min(times),
        "warm_max_ms": max(times),
        "runs": runs,
        "converged": converged,
        "min_distance": float(d.min()),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--method", choices=["ilq", "al"], default="ilq")
    ap.add_argument("--problem", choices=sorted(PROBLEMS), default="B1")
    args = ap.parse_args()
    if args.method == "al":
        print(json.dumps(run_al(args.runs)))
        return
    spec = PROBLEMS[args.problem]
    game, x0 = build(spec)
    sol = pdg.solve(game, x0=x0, method="ilq")
    jax.block_until_ready(sol.states)
    first = time.perf_counter() - T0
    times = []
    for _ in range(args.runs):
        t = time.perf_counter()
        sol = pdg.solve(game, x0=x0, method="ilq")
        jax.block_until_ready(sol.states)
        times.append((time.perf_counter() - t) * 1000.0)
    out = {
        "problem": args.problem,
        "solver": "pydgens",
        "method": "ilq (penalty constraints)",
        "version": getattr(pdg, "__version__", "unknown"),
        "jax_version": jax.__version__,
        "python": ".".join(map(str, sys.version_info[:3])),
        "first_solve_s": first,
        "warm_median_ms": statistics.median(times),
        "warm_min_ms": min(times),
        "warm_max_ms": max(times),
        "runs": args.runs,
        "converged": bool(getattr(sol, "converged", False)),
    }
    out.update(check_motion(jnp.asarray(sol.states), jnp.asarray(sol.joint_controls)))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
