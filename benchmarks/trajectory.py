"""Benchmark of the trajectory-game solver on B1, B2 (highway), B3, highway8, highway16; JSON lines.

For each problem: first solve in a fresh process including imports and setup, then warm solves
(built once, each started from the same cold initial guess) over --runs runs: median/min/max,
iterations and max violation. Plus the receding-horizon rate on B2 (warm-started from the
shifted previous solution) and the fraction of --perturbed perturbed B1 starts solved
(px, py ± 0.05, speed ± 0.1, seeded; also with y clipped into the road, since most starts of
the set-up as specified are infeasible). When a Python with pydgens is given (--peer-python,
GAMELLM_PEER_PYTHON, or pydgens importable here) the peer solves B1 and B2 with its iLQ solver
(and B1 with its ALGAMES port if --peer-methods includes al) in the same run and our/peer
ratios are printed; without it our figures are still reported.

Every solve is also set against its linear-algebra floor: one factorisation and solve of the
KKT matrix at the solution (median of --floor-reps), times the Newton iterations the solve took
(`floor_ms`, and `floor_ratio` = warm median / floor). The MPC line does the same per step.
`--jit` runs with the compiled kernels (GAMELLM_JIT=1); every line says which (`jit`).
`--scaling` adds the time per Newton iteration against the horizon (B1's cars, N = 21 ... 161)
and against the number of cars (generated highways, 2 ... 16), with fitted log-log exponents.

    .venv/bin/python benchmarks/trajectory.py [--runs 30] [--perturbed 200] [--peer-python PY]
        [--scaling] [--only B1,highway8,...]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

PROBLEMS = {
    "B1": "b1",
    "B2": "highway",
    "B3": "b3",
    "highway8": "highway8",
    "highway16": "highway16",
}
FLOOR_REPS = 15
HERE = Path(__file__).resolve().parent


def emit(obj: dict) -> None:
    print(json.dumps(obj), flush=True)


def first_solve(scenario: str, jit: bool | None = None) -> dict:
    """Fresh interpreter: import, load, build, solve; wall time from before the import.
    ``jit`` True/False runs it with/without the compiled kernels (None: as this process)."""
    code = (
        "import time; t0 = time.perf_counter()\n"
        "from gamellm.games.trajectory import load_scenario, TrajectoryGame, solve_game\n"
        f"r = solve_game(TrajectoryGame(load_scenario({scenario!r})))\n"
        "import json; print(json.dumps({'s': time.perf_counter() - t0, 'ok': r.success}))\n"
    )
    env = dict(os.environ)
    if jit is not None:
        env["GAMELLM_JIT"] = "1" if jit else ""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    data = json.loads(out.stdout.strip().splitlines()[-1])
    return {"first_solve_s": data["s"], "first_success": data["ok"]}


def floor_timer(game, result):
    """A function that times one factorisation and solve of the KKT matrix at `result`'s
    solution (ms), with the factorisation the solver uses for this game and the car pairs it
    constrained. The benchmarks call it between the solves they time, so that the floor and
    the solves see the same phase of the machine; each timed call follows an untimed one."""
    import numpy as np

    from gamellm.games.trajectory import SolverOptions

    opts = SolverOptions.from_mapping(game.scenario.solver)
    costs = game.cost_arrays(game.resolve_params(None))
    warm = result.warm
    pattern = game.with_pairs(warm.pairs).pattern
    ev = pattern.evaluate(warm.w, game.x0, costs, warm.lam, warm.rho)
    data = pattern.jacobian(ev, costs, warm.rho, opts.reg0)
    rhs = -ev.residual
    if pattern.method_for(opts.linear_solver) == "banded":
        # as `KKTPattern.solve`, into one band buffer kept from call to call: a fresh buffer of
        # a few hundred kB comes from the kernel as new zero pages, whose faults would be
        # timed as linear algebra (the compiled loop reuses its heap memory)
        from gamellm.games.trajectory.lapack import dgbsv

        n = game.n
        ab = np.zeros(pattern.band_rows * n)
        band = ab.reshape(n, pattern.band_rows).T

        def once() -> None:
            ab.fill(0.0)
            ab[pattern.band_flat] = data
            info = dgbsv()(pattern.kl, pattern.ku, band, rhs, overwrite_ab=1, overwrite_b=0)[3]
            assert info == 0, info
    else:

        def once() -> None:
            pattern.solve(data, rhs, opts.linear_solver)

    def timed() -> float:
        once()  # untimed: the buffers in cache again, as in the solver's consecutive iterations
        t = time.perf_counter()
        once()
        return (time.perf_counter() - t) * 1000.0

    return timed


def warm_solves(scenario: str, runs: int) -> dict:
    from gamellm.games.trajectory import TrajectoryGame, load_scenario, solve_game

    game = TrajectoryGame(load_scenario(scenario))
    factor = floor_timer(game, solve_game(game))
    times, iters, viol, ok, factors = [], [], [], [], []
    for _ in range(runs):
        t = time.perf_counter()
        res = solve_game(game)
        times.append((time.perf_counter() - t) * 1000.0)
        iters.append(res.inner_iterations)
        viol.append(res.max_violation)
        ok.append(res.success)
        factors.append(factor())
    per_factor = statistics.median(factors)
    floor = per_factor * statistics.median(iters)
    return {
        "warm_median_ms": statistics.median(times),
        "floor_ms": floor,
        "floor_ratio": statistics.median(times) / floor if floor > 0 else None,
        "factor_ms": per_factor,
        "linear_solver": game.with_pairs(res.warm.pairs).pattern.method_for("auto"),
        "cars": game.M,
        "pairs": len(game.pairs),
        "pairs_constrained": len(game.pairs) if res.pairs_kept is None else res.pairs_kept,
        "warm_min_ms": min(times),
        "warm_max_ms": max(times),
        "runs": runs,
        "iterations": int(statistics.median(iters)),
        "outer_iterations": res.outer_iterations,
        "max_violation": float(max(viol)),
        "all_success": all(ok),
        "costs": res.costs,
    }


def mpc_rate(steps: int) -> dict:
    from gamellm.games.trajectory import TrajectoryGame, load_scenario, simulate_mpc, solve_game

    timing = TrajectoryGame(load_scenario("highway"))
    factor = floor_timer(timing, solve_game(timing))
    game = TrajectoryGame(load_scenario("highway"))
    # the loop runs on a game of its own, as a fresh controller would; the factorisation is
    # timed before and after it, FLOOR_REPS times each
    factors = [factor() for _ in range(FLOOR_REPS)]
    mpc = simulate_mpc(game, None, steps)
    factors += [factor() for _ in range(FLOOR_REPS)]
    per_factor = statistics.median(factors)
    floors = [per_factor * max(k, 1) for k in mpc.iterations]
    ratios = [ms / f for ms, f in zip(mpc.solve_ms, floors, strict=True)]
    return {
        "problem": "B2-MPC",
        "mpc_steps": mpc.steps,
        "mpc_rate_hz": mpc.rate_hz,
        "mpc_median_ms": statistics.median(mpc.solve_ms),
        "mpc_max_ms": max(mpc.solve_ms),
        "mpc_first_step_ms": mpc.solve_ms[0],
        "mpc_all_success": mpc.success,
        "warm_median_ms": statistics.median(mpc.solve_ms),
        "floor_ms": statistics.median(floors),
        "floor_ratio": statistics.median(ratios),
        "factor_ms": per_factor,
        "iterations_per_step": statistics.median(mpc.iterations),
    }


def per_iteration_ms(data: dict, runs: int) -> tuple[float, int]:
    """Warm solve time per Newton iteration of a scenario mapping (median of `runs`)."""
    from gamellm.games.trajectory import TrajectoryGame, scenario_from_dict, solve_game

    game = TrajectoryGame(scenario_from_dict(data))
    first = solve_game(game)
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        res = solve_game(game)
        times.append((time.perf_counter() - t) * 1000.0 / max(res.inner_iterations, 1))
    return statistics.median(times), first.inner_iterations


def exponent(sizes: list[int], values: list[float]) -> float:
    """The slope of log(value) against log(size): value ~ size^slope."""
    return float(np.polyfit(np.log(sizes), np.log(values), 1)[0])


def scaling(runs: int) -> list[dict]:
    """Time per Newton iteration against the horizon (B1's set-up) and the number of cars."""
    import yaml

    from gamellm.games.trajectory.generate import highway_scenario
    from gamellm.games.trajectory.loading import _scenario_dir

    b1 = yaml.safe_load((_scenario_dir() / "b1.yaml").read_text(encoding="utf-8"))
    lines = []
    horizons = [21, 41, 81, 161]
    by_horizon = [per_iteration_ms({**b1, "horizon": n}, runs)[0] for n in horizons]
    lines.append(
        {
            "scaling": "horizon",
            "problem": "B1",
            "sizes": horizons,
            "ms_per_iteration": by_horizon,
            "exponent": exponent(horizons, by_horizon),
        }
    )
    cars = [2, 4, 8, 16]
    by_cars = [per_iteration_ms(highway_scenario(m), max(1, runs // m))[0] for m in cars]
    lines.append(
        {
            "scaling": "cars",
            "problem": "highway (generated, N = 41)",
            "sizes": cars,
            "ms_per_iteration": by_cars,
            "exponent": exponent(cars, by_cars),
        }
    )
    return lines


def robustness(n: int, seed: int, clip_to_road: bool) -> dict:
    """Fraction of n perturbed B1 starts solved (px, py ± 0.05, speed ± 0.1, seeded).

    With B1's geometry (edges ±0.185, radius 0.08, cars at y = ±0.10) most perturbed y put a
    car across a road edge or into the other car; such starts are reported as infeasible (not
    solved). ``clip_to_road`` clips y into the road, the closest feasible reading of the set-up.
    """
    from gamellm.games.trajectory import TrajectoryGame, load_scenario, solve_game

    game = TrajectoryGame(load_scenario("b1"))
    lo, hi = game.scenario.road.walls
    rng = np.random.default_rng(seed)
    solved = feasible = solved_feasible = 0
    times = []
    for _ in range(n):
        x0 = game.x0.copy()
        x0[:, 0] += rng.uniform(-0.05, 0.05, game.M)
        x0[:, 1] += rng.uniform(-0.05, 0.05, game.M)
        x0[:, 3] += rng.uniform(-0.1, 0.1, game.M)
        if clip_to_road:
            x0[:, 1] = np.clip(x0[:, 1], lo + game.radii, hi - game.radii)
        res = solve_game(game, x0=x0)
        start_ok = res.status != "infeasible_start"
        if start_ok:
            times.append(res.solve_ms)
        feasible += start_ok
        solved += res.success
        solved_feasible += res.success and start_ok
    return {
        "problem": "B1",
        "perturbed_starts": n,
        "seed": seed,
        "y_clipped_to_road": clip_to_road,
        "solved_fraction": solved / n,
        "feasible_starts": feasible,
        "solved_fraction_of_feasible_starts": solved_feasible / max(feasible, 1),
        "median_ms_feasible": statistics.median(times) if times else None,
        "max_ms_feasible": max(times) if times else None,
    }


def peer(python: str, runs: int, method: str, problem: str) -> dict | None:
    script = HERE / "_pydgens_peer.py"
    try:
        out = subprocess.run(
            [python, str(script), "--runs", str(runs), "--method", method, "--problem", problem],
            capture_output=True,
            text=True,
            timeout=3600,
            check=True,
        )
    except (OSError, subprocess.SubprocessError) as exc:
        emit({"peer": "pydgens", "available": False, "reason": str(exc)[:300]})
        return None
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--perturbed", type=int, default=200)
    ap.add_argument("--mpc-steps", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--peer-python", default=os.environ.get("GAMELLM_PEER_PYTHON"))
    ap.add_argument("--peer-runs", type=int, default=5)
    ap.add_argument(
        "--peer-methods",
        default="ilq",
        help="comma list of pydgens solvers: ilq (its fastest), al (its ALGAMES port; minutes)",
    )
    ap.add_argument("--scaling", action="store_true", help="add the scaling lines")
    ap.add_argument(
        "--jit",
        action="store_true",
        help="run with the compiled kernels (GAMELLM_JIT=1, numba; the first solve includes "
        "loading them)",
    )
    ap.add_argument(
        "--only",
        default=None,
        help=f"comma list of problems ({', '.join(PROBLEMS)}, B2-MPC, robustness); default all",
    )
    args = ap.parse_args()
    wanted = set(args.only.split(",")) if args.only else None

    def chosen(name: str) -> bool:
        return wanted is None or name in wanted

    if args.jit:
        os.environ["GAMELLM_JIT"] = "1"
    from gamellm.games.trajectory import compiled

    emit(
        {
            "machine": f"{os.cpu_count()} CPUs",
            "load_average_1m": os.getloadavg()[0],
            "jit": compiled.status(),
        }
    )
    ours: dict[str, dict] = {}
    for label, scenario in PROBLEMS.items():
        if not chosen(label):
            continue
        row = {
            "problem": label,
            "scenario": scenario,
            "solver": "gamellm",
            "jit": compiled.status(),
        }
        row.update(first_solve(scenario))
        if args.jit and label in ("B1", "B2"):  # a one-off solve runs the numpy code faster
            row["first_solve_numpy_s"] = first_solve(scenario, jit=False)["first_solve_s"]
        runs = args.runs if label.startswith("B") else max(3, args.runs // 6)
        row.update(warm_solves(scenario, runs))
        ours[label] = row
        emit(row)
    if chosen("B2-MPC"):
        emit(mpc_rate(args.mpc_steps))
    if chosen("robustness"):
        emit(robustness(args.perturbed, args.seed, clip_to_road=False))
        emit(robustness(args.perturbed, args.seed, clip_to_road=True))
    if args.scaling:
        for line in scaling(max(3, args.runs // 3)):
            emit(line)
    if wanted is not None and not {"B1", "B2"} & wanted:
        return
    python = args.peer_python
    if python is None and importlib.util.find_spec("pydgens") is not None:
        python = sys.executable
    if python is None:
        emit(
            {
                "peer": "pydgens",
                "available": False,
                "reason": "no Python with pydgens (pass --peer-python or GAMELLM_PEER_PYTHON)",
            }
        )
        return
    for method in args.peer_methods.split(","):
        method = method.strip()
        for problem in ("B1", "B2") if method == "ilq" else ("B1",):
            result = peer(python, args.peer_runs, method, problem)
            if result is None:
                continue
            result["peer"] = "pydgens"
            emit(result)
            peer_ms = result.get("warm_median_ms")
            if peer_ms and problem in ours:
                peer_first = result.get("first_solve_s", float("nan"))
                line = {
                    "problem": problem,
                    "ratio": "peer_ms / our_ms (warm median, same run)",
                    "peer_method": result.get("method"),
                    "jit": ours[problem]["jit"],
                    "speedup": peer_ms / ours[problem]["warm_median_ms"],
                    "first_solve_speedup": peer_first / ours[problem]["first_solve_s"],
                }
                if "first_solve_numpy_s" in ours[problem]:
                    line["first_solve_speedup_numpy"] = (
                        peer_first / ours[problem]["first_solve_numpy_s"]
                    )
                emit(line)


if __name__ == "__main__":
    main()
