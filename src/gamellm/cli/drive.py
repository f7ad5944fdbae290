"""`gamellm drive SCENARIO [--params P.json] [--mpc STEPS] [--plot FILE] [--json]`.

Solves the scenario's trajectory game (or runs the receding-horizon loop) and reports the
solution and its behaviour summary. Exit 0 solved, 1 not solved (the reason is printed / in
the JSON), 2 bad scenario or parameter file (one line naming the field).
"""

from __future__ import annotations

import argparse
from typing import Any

from gamellm.cli._output import emit_json, note
from gamellm.errors import InputError


def register(subparsers: Any) -> None:
    """Add the `drive` sub-command."""
    parser = subparsers.add_parser(
        "drive",
        help="solve a driving trajectory game (generalized Nash, ALGAMES-style)",
        description="Solve a driving scenario's generalized Nash trajectory game.",
    )
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        help="shipped scenario name (e.g. highway, b1, b3) or YAML path",
    )
    parser.add_argument(
        "--params", metavar="FILE", help="JSON file {player: {parameter: value}} overriding θ"
    )
    parser.add_argument(
        "--mpc",
        type=int,
        metavar="STEPS",
        help="re-solve in a receding-horizon (MPC) loop for STEPS steps",
    )
    parser.add_argument("--plot", metavar="FILE", help="write a figure (.png) or animation (.gif)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler: load, validate, solve, summarise, plot, report."""
    from gamellm.games.trajectory import (
        TrajectoryGame,
        load_params,
        load_scenario,
        simulate_mpc,
        solve_game,
        summarize_behaviour,
    )

    scenario = load_scenario(args.scenario)
    params = load_params(args.params, scenario) if args.params else None
    if args.mpc is not None and not 1 <= args.mpc <= 1000:
        raise InputError(f"--mpc: expected a number of steps in [1, 1000], got {args.mpc}")
    if args.plot and not args.plot.lower().endswith((".png", ".gif")):
        raise InputError(f"--plot: expected a .png or .gif file name, got {args.plot!r}")
    game = TrajectoryGame(scenario)
    payload: dict[str, Any]
    if args.mpc:
        mpc = simulate_mpc(game, params, args.mpc)
        result = mpc.as_trajectory_result()
        payload = {
            "success": mpc.success,
            "status": "converged" if mpc.success else "mpc_step_failed",
            "message": mpc.message,
            "iterations": int(sum(mpc.iterations)),
            "solve_ms": float(sum(mpc.solve_ms)),
            "max_violation": mpc.max_violation,
            "mpc": {
                "steps": mpc.steps,
                "rate_hz": mpc.rate_hz,
                "solve_ms_per_step": mpc.solve_ms,
                "iterations_per_step": mpc.iterations,
                "step_success": mpc.step_success,
            },
        }
    else:
        result = solve_game(game, params)
        payload = {
            "success": result.success,
            "status": result.status,
            "message": result.message,
            "iterations": result.inner_iterations,
            "outer_iterations": result.outer_iterations,
            "solve_ms": result.solve_ms,
            "max_violation": result.max_violation,
            "dynamics_violation": result.dynamics_violation,
            "constraint_violation": result.constraint_violation,
            "optimality_violation": result.optimality_violation,
            "costs": result.costs,
            "between_knots": result.between_knots,
            # car pairs held apart by constraints (None: every pair; `solver.prune_pairs_from`)
            "pairs_kept": result.pairs_kept,
            "pairs": len(game.pairs),
        }
    behaviour = summarize_behaviour(result, scenario)
    payload["scenario"] = scenario.name
    payload["trajectories"] = result.as_dict()["trajectories"]
    payload["behaviour"] = behaviour.as_dict()
    if args.plot:
        from gamellm.games.trajectory.plot import plot_result

        try:
            payload["plot"] = str(plot_result(result, scenario, args.plot))
        except OSError as exc:  # keep the solution; say why the figure is missing
            payload["plot"] = None
            payload["plot_error"] = f"cannot write {args.plot}: {exc.strerror or exc}"
            note(f"gamellm drive: warning: {payload['plot_error']}")
    if args.json:
        emit_json(payload)
    else:
        state = "solved" if payload["success"] else "NOT solved"
        note(f"{scenario.name}: {state} — {payload['message']}")
        note(
            f"iterations {payload['iterations']}, {payload['solve_ms']:.1f} ms, "
            f"max violation {payload['max_violation']:.2e}"
        )
        note(behaviour.text())
        if payload.get("plot"):
            note(f"figure written to {payload['plot']}")
    return 0 if payload["success"] else 1
