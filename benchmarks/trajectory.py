"""Benchmark of the trajectory-game solver on B1, B2 (highway), B3; JSON lines on stdout.

For each problem: first solve in a fresh process including imports and setup, then warm solves
(built once, each started from the same cold initial guess) over --runs runs: median/min/max,
iterations and max violation. Plus the receding-horizon rate on B2 (warm-started from the
shifted previous solution) and the fraction of --perturbed perturbed B1 starts solved
(px, py ± 0.05, speed ± 0.1, seeded; also with y clipped into the road, since most starts of
the set-up as specified are infeasible). When a Python with pydgens is given (--peer-python,
GAMELLM_PEER_PYTHON, or pydgens importable here) the peer solves B1 and B2 with its iLQ solver
(and B1 with its ALGAMES port if --peer-methods includes al) in the same run and our/peer
ratios are printed; without it our figures are still reported.

    .venv/bin/python benchmarks/trajectory.py [--runs 30] [--perturbed 200] [--peer-python PY]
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

PROBLEMS = {"B1": "b1", "B2": "highway", "B3": "b3"}
HERE = Path(__file__).resolve().parent


def emit(obj: dict) -> None:
    print(json.dumps(obj), flush=True)


def first_solve(scenario: str) -> dict:
    """Fresh interpreter: import, load, build, solve; wall time from before the import."""
    code = (
        "import time; t0 = time.perf_counter()\n"
        "from gamellm.games.trajectory import load_scenario, TrajectoryGame, solve_game\n"
        f"r = solve_game(TrajectoryGame(load_scenario({scenario!r})))\n"
        "import json; print(json.dumps({'s': time.perf_counter() - t0, 'ok': r.success}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    data = json.loads(out.stdout.strip().splitlines()[-1])
    return {"first_solve_s": data["s"], "first_success": data["ok"]}


def warm_solves(scenario: str, runs: int) -> dict:
    from gamellm.games.trajectory import TrajectoryGame, load_scenario, solve_game

    game = TrajectoryGame(load_scenario(scenario))
    solve_game(game)
    times, iters, viol, ok = [], [], [], []
    for _ in range(runs):
        t = time.perf_counter()
        res = solve_game(game)
        times.append((time.perf_counter() - t) * 1000.0)
        iters.append(res.inner_iterations)
        viol.append(res.max_violation)
        ok.append(res.success)
    return {
        "warm_median_ms": statistics.median(times),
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
    from gamellm.games.trajectory import TrajectoryGame, load_scenario, simulate_mpc

    game = TrajectoryGame(load_scenario("highway"))
    mpc = simulate_mpc(game, None, steps)
    return {
        "problem": "B2",
        "mpc_steps": mpc.steps,
        "mpc_rate_hz": mpc.rate_hz,
        "mpc_median_ms": statistics.median(mpc.solve_ms),
        "mpc_max_ms": max(mpc.solve_ms),
        "mpc_all_success": mpc.success,
    }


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
    args = ap.parse_args()
    emit({"machine": f"{os.cpu_count()} CPUs", "load_average_1m": os.getloadavg()[0]})
    ours: dict[str, dict] = {}
    for label, scenario in PROBLEMS.items():
        row = {"problem": label, "scenario": scenario, "solver": "gamellm"}
        row.update(first_solve(scenario))
        row.update(warm_solves(scenario, args.runs))
        ours[label] = row
        emit(row)
    emit(mpc_rate(args.mpc_steps))
    emit(robustness(args.perturbed, args.seed, clip_to_road=False))
    emit(robustness(args.perturbed, args.seed, clip_to_road=True))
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
            if peer_ms:
                emit(
                    {
                        "problem": problem,
                        "ratio": "peer_ms / our_ms (warm median, same run)",
                        "peer_method": result.get("method"),
                        "speedup": peer_ms / ours[problem]["warm_median_ms"],
                        "first_solve_speedup": result.get("first_solve_s", float("nan"))
                        / ours[problem]["first_solve_s"],
                    }
                )


if __name__ == "__main__":
    main()
