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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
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
