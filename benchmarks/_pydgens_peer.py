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


def build():  # type: ignore[no-untyped-def]
    def dyn(t, x, u):  # type: ignore[no-untyped-def]
        out = []
        for i in range(2):
            th, v = x[4 * i + 2], x[4 * i + 3]
            out += [v * jnp.cos(th), v * jnp.sin(th), u[2 * i], u[2 * i + 1]]
        return jnp.array(out)

    def hinge2(z):  # type: ignore[no-untyped-def]
        return jnp.maximum(z, 0.0) ** 2

    def make_cost(i: int):  # type: ignore[no-untyped-def]
        y_goal, v_goal = GOALS[i]

        def state_cost(x, scale):  # type: ignore[no-untyped-def]
            _px, py, th, v = x[4 * i : 4 * i + 4]
            return 0.5 * scale * (10 * (py - y_goal) ** 2 + th**2 + (v - v_goal) ** 2)

        def penalties(x):  # type: ignore[no-untyped-def]
            px, py = x[4 * i], x[4 * i + 1]
            ox, oy = x[4 * (1 - i)], x[4 * (1 - i) + 1]
            d_other = jnp.sqrt((px - ox) ** 2 + (py - oy) ** 2 + 1e-12)
            d_obs = jnp.sqrt((px - OBS[0]) ** 2 + (py - OBS[1]) ** 2 + 1e-12)
            return PENALTY * (
                hinge2(2 * R_CAR - d_other)
                + hinge2(R_CAR + R_OBS - d_obs)
                + hinge2(py + R_CAR - WALL)
                + hinge2(-WALL + R_CAR - py)
            )

        def running(t, x, u):  # type: ignore[no-untyped-def]
            ui = u[2 * i : 2 * i + 2]
            stage = state_cost(x, 0.1) + 0.5 * 0.1 * jnp.sum(ui**2) + penalties(x)
            return stage / DT  # pydgens integrates running costs over time

        def terminal(t, x):  # type: ignore[no-untyped-def]
            return state_cost(x, 1.0)

        return pdg.player_cost(running=running, terminal=terminal)

    players = [
        pdg.player(name=f"P{i + 1}", cost=make_cost(i), joint_ctrl_slice=slice(2 * i, 2 * i + 2))
        for i in range(2)
    ]
    game = pdg.game(
        tg=pdg.time_grid(nt=NT, dt=DT),
        dynamics=pdg.nonlinear_dynamics(nx=8, nu=4, dynamics=dyn),
        players=players,
    )
    x0 = jnp.array([-1.0, 0.10, 0.0, 0.60, -1.0, -0.10, 0.0, 0.60])
    return game, x0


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
    args = ap.parse_args()
    if args.method == "al":
        print(json.dumps(run_al(args.runs)))
        return
    game, x0 = build()
    sol = pdg.solve(game, x0=x0, method="ilq")
    jax.block_until_ready(sol.states)
    first = time.perf_counter() - T0
    times = []
    for _ in range(args.runs):
        t = time.perf_counter()
        sol = pdg.solve(game, x0=x0, method="ilq")
        jax.block_until_ready(sol.states)
        times.append((time.perf_counter() - t) * 1000.0)
    states = jnp.asarray(sol.states)
    d = jnp.sqrt(jnp.sum((states[:, 0:2] - states[:, 4:6]) ** 2, axis=1))
    print(
        json.dumps(
            {
                "problem": "B1",
                "solver": "pydgens",
                "method": "ilq (penalty constraints)",
                "version": getattr(pdg, "__version__", "unknown"),
                "first_solve_s": first,
                "warm_median_ms": statistics.median(times),
                "warm_min_ms": min(times),
                "warm_max_ms": max(times),
                "runs": args.runs,
                "converged": bool(getattr(sol, "converged", False)),
                "min_distance": float(d.min()),
                "final_y": [float(states[-1, 1]), float(states[-1, 5])],
            }
        )
    )


if __name__ == "__main__":
    main()
