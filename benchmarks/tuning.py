"""Benchmark of the cost tuner: rounds-to-success and success rate per scenario; JSON lines.

For every shipped tuning scenario (`tune_*`) and tuner — the configured LLM (two-stage tuner,
automatic feedback from the scenario's `expect:` block) and the non-LLM baseline (coordinate
search over the same bounds, rows tagged "tuner": "baseline") — runs the loop up to --cap rounds
(8) for each seed and prints one line: rounds to success per seed (null where the cap was
reached), success rate, mean rounds over successes, and seconds per round, wall-clock and CPU
of this process (the LLM's include both model calls, the solve, the summary, the files and the
plot; on a shared machine the CPU figure does not depend on the neighbours). A seed varies the
LLM's sampling at temperature > 0 and the baseline's move order; at temperature 0 (the default)
one LLM run per scenario is the figure. The model cache is off so that round times are real.

    .venv/bin/python benchmarks/tuning.py [--baseline-only] [--model SPEC] [--seeds 3]
        [--temperature 0] [--cap 8] [--scenarios tune_merge ...] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import scenario_goal, tune
from gamellm.games.trajectory import list_scenarios, load_scenario

ROUND_GOAL_S = 10.0  # issue goal: one tuning round with the embedded model


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


def _row(scenario: str, tuner: str, runs: list[dict[str, Any]], cap: int) -> dict[str, Any]:
    rounds = [r["rounds_to_success"] for r in runs]
    wins = [n for n in rounds if n is not None]
    times = [t for r in runs for t in r["round_s"]]
    cpu = [t for r in runs for t in r["cpu_s"]]
    return {
        "benchmark": "tuning",
        "scenario": scenario,
        "tuner": tuner,
        "cap": cap,
        "runs": len(runs),
        "seeds": [r["seed"] for r in runs],
        "rounds_to_success": rounds,
        "success_rate": round(len(wins) / len(runs), 3) if runs else None,
        "mean_rounds": round(statistics.fmean(wins), 3) if wins else None,
        "round_s_mean": round(statistics.fmean(times), 3) if times else None,
        "round_s_max": round(max(times), 3) if times else None,
        "round_cpu_s_mean": round(statistics.fmean(cpu), 3) if cpu else None,
        "first_round_s": [r["round_s"][0] for r in runs if r["round_s"]],
        "statuses": [r["status"] for r in runs],
    }


def run_once(scenario: Any, tuner: Any, out: Path, cap: int, seed: int) -> dict[str, Any]:
    """One tuning run with automatic feedback; what the row needs from it."""
    result = tune(scenario, tuner, out, goal=scenario_goal(scenario, None), rounds=cap)
    return {
        "seed": seed,
        "rounds_to_success": result.rounds if result.success else None,
        "status": result.status,
        "round_s": [r.timing.get("round_s", 0.0) for r in result.records],
        "cpu_s": [r.timing.get("cpu_s", 0.0) for r in result.records],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline-only", action="store_true", help="run only the baseline rows")
    parser.add_argument("--model", default=None, help="model spec (default: the embedded model)")
    parser.add_argument("--seeds", type=int, default=3, help="seeds per scenario and tuner")
    parser.add_argument("--temperature", type=float, default=0.0)
    parser.add_argument("--cap", type=int, default=8, help="round cap (default 8)")
    parser.add_argument("--scenarios", nargs="*", default=None, help="default: every tune_*")
    parser.add_argument("--out", default=None, help="folder for the run directories")
    args = parser.parse_args(argv)
    names = args.scenarios or [n for n in list_scenarios() if n.startswith("tune_")]
    root = Path(args.out or tempfile.mkdtemp(prefix="gamellm-tuning-bench-"))
    client = None
    if not args.baseline_only:
        from gamellm.llm import make_client

        client = make_client(args.model, cache=False)
    llm_seeds = list(range(args.seeds)) if args.temperature > 0 else [0]
    for name in names:
        scenario = load_scenario(name)
        runs = [
            run_once(
                scenario,
                BaselineTuner(scenario, seed=s),
                root / f"{name}-baseline-{s}",
                args.cap,
                s,
            )
            for s in range(args.seeds)
        ]
        emit(_row(name, "baseline", runs, args.cap))
        if client is None:
            continue
        before = client.stats.as_dict()
        runs = []
        for s in llm_seeds:
            tuner = LLMTuner(
                client,
                scenario,
                scenario_goal(scenario, None),
                temperature=args.temperature,
                seed=s,
            )
            runs.append(run_once(scenario, tuner, root / f"{name}-llm-{s}", args.cap, s))
        after = client.stats.as_dict()
        row = _row(name, "llm", runs, args.cap)
        row.update(
            model=f"{client.backend.name}:{client.model}",
            temperature=args.temperature,
            llm_calls=after["calls"] - before["calls"],
            llm_retries=after["retries"] - before["retries"],
            llm_failures=after["failures"] - before["failures"],
            llm_latency_s=round(after["latency_s"] - before["latency_s"], 3),
            round_goal_s=ROUND_GOAL_S,
            round_goal_met=row["round_s_max"] is not None and row["round_s_max"] <= ROUND_GOAL_S,
        )
        for attribute in ("n_threads", "decoder"):  # the embedded model's settings
            if hasattr(client.backend, attribute):
                row[attribute] = getattr(client.backend, attribute)
        emit(row)
    print(f"run directories: {root}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
