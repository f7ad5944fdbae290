"""Stop-the-Poacher planning benchmarks; prints one JSON object per line.

  python benchmarks/planning.py speed        1000 random / heuristic episodes (serial and --workers)
  python benchmarks/planning.py calibration  Random / Heuristic / oracle success and outcome mix
                                             on tuning seeds (0..) and check seeds (150000..)
  python benchmarks/planning.py rollout      game-rollout vs heuristic on the same seeds: success,
                                             seconds per decision
  python benchmarks/planning.py llm          tokens, calls and seconds per decision of game-llm
                                             (with and without --prune) and direct-llm
  python benchmarks/planning.py comparison   every planner on the same fresh seeds (200 episodes
                                             from 200000): random, heuristic, game-rollout, the
                                             oracle reference, direct-llm and game-llm with each
                                             --models spec, greedy and expected; paired block
                                             and tied-cell fractions
  python benchmarks/planning.py bias         position bias: null:first direct-llm and game-llm
                                             with --option-order fixed and shuffled
Common flags: --episodes N, --seed S, --workers K, --model SPEC (llm), --max-decisions N (llm).
comparison / bias: --models A,B,... --out DIR (one resumable run folder per row), --only TEXT
(run only the rows whose name contains TEXT; repeat it; for parallel processes), --skip TEXT
(leave out the rows whose name contains TEXT), --partial (run nothing: report every row from the
episodes its folder holds, marked "partial" where that is fewer than asked).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from _comparison import DEFAULT_MODELS, Row, bias_rows, chosen, emit, llm_rows, report, run_rows
from gamellm.harness import play_episode, run_experiment
from gamellm.harness.records import EpisodeJob
from gamellm.planners import DesignOptions
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.task import TASK


def run_poacher(planners: list[str], *, episodes: int, seed: int, **kwargs: Any) -> Any:
    """The harness on Stop-the-Poacher (what `gamellm poacher` runs)."""
    kwargs.setdefault("progress", False)
    return run_experiment(TASK, planners, episodes=episodes, seed=seed, **kwargs)


def _rate(result: Any) -> dict[str, Any]:
    s = result.summaries[0].to_json()
    return {
        "success_rate": s["success_rate"],
        "ci95": [round(x, 4) for x in s["ci95"]],
        "poaches": s["poaches"],
        "interceptions": s["interceptions"],
        "secured": s["secured"],
        "errors": s["errors"],
    }


def _one_at_a_time(planner: str, n: int, seed: int) -> float:
    """The same episodes through PoacherEnv one by one (the per-episode path; same records)."""
    started = time.perf_counter()
    for i in range(n):
        play_episode(TASK, PoacherOptions(), DesignOptions(), EpisodeJob(planner, i, seed + i))
    return time.perf_counter() - started


def speed(args: argparse.Namespace) -> None:
    n = args.episodes or 1000
    for planner in ("random", "heuristic"):
        timings = {}
        for workers in sorted({1, args.workers}):
            started = time.perf_counter()
            run_poacher([planner], episodes=n, seed=args.seed, workers=workers)
            timings[workers] = time.perf_counter() - started
            emit(
                benchmark="poacher-episodes",
                planner=planner,
                episodes=n,
                workers=workers,
                seconds=round(timings[workers], 3),
                episodes_per_s=round(n / timings[workers], 1),
                goal_seconds=10.0,
            )
        peer = _one_at_a_time(planner, n, args.seed)
        emit(
            benchmark="poacher-episodes-batched-vs-one-at-a-time",
            planner=planner,
            episodes=n,
            one_at_a_time_seconds=round(peer, 3),
            ratio=round(peer / timings[1], 2),
        )
        if len(timings) > 1:
            emit(
                benchmark="poacher-episodes-parallel-speedup",
                planner=planner,
                workers=args.workers,
                ratio=round(timings[1] / timings[args.workers], 2),
            )


PAPER_TABLE_1 = {  # N = 64: poaches, interceptions, secured
    "random": {"poaches": 55, "interceptions": 3, "secured": 6, "success_rate": 0.14},
    "heuristic": {"poaches": 12, "interceptions": 33, "secured": 19, "success_rate": 0.8125},
}


def calibration(args: argparse.Namespace) -> None:
    """Random / Heuristic (targets 14 % and 81 %, ± 4 points) and the full-information `oracle`
    (floor 90 %) on tuning seeds 0.. and on the check seeds 150000.. (never used for tuning;
    seeds from 200000 on are left to planner comparisons). The grid search that chose the
    configuration is `benchmarks/calibrate_poacher.py`."""
    n = args.episodes or 1000
    targets = {"random": 0.14, "heuristic": 0.81, "oracle": None}
    for split, seed in (("tuning", 0), ("check", 150_000)):
        for planner, target in targets.items():
            result = run_poacher([planner], episodes=n, seed=seed, workers=args.workers)
            rate = _rate(result)
            check = (
                {"target": target, "within_4_points": abs(rate["success_rate"] - target) <= 0.04}
                if target is not None
                else {"floor": 0.90, "at_least_floor": rate["success_rate"] >= 0.90}
            )
            emit(
                benchmark="poacher-calibration",
                split=split,
                planner=planner,
                episodes=n,
                seeds=[seed, seed + n - 1],
                **check,
                **rate,
                **({"paper_n64": PAPER_TABLE_1[planner]} if planner in PAPER_TABLE_1 else {}),
            )


def rollout(args: argparse.Namespace) -> None:
    n = args.episodes or 100
    options = PoacherOptions(rollout_samples=args.samples)
    started = time.perf_counter()
    roll = run_poacher(
        ["game-rollout"],
        episodes=n,
        seed=args.seed,
        options=options,
        workers=args.workers,
    )
    seconds = time.perf_counter() - started
    heur = run_poacher(["heuristic"], episodes=n, seed=args.seed, workers=1)
    records = roll.records["game-rollout"]
    decisions = sum(r.decisions for r in records)
    per_decision = sum(r.decision_s * r.decisions for r in records) / max(decisions, 1)
    r_rate, h_rate = _rate(roll), _rate(heur)
    won = {"intercepted", "secured"}
    heur_won = {r.seed: r.outcome in won for r in heur.records["heuristic"]}
    paired = [(r.outcome in won, heur_won[r.seed]) for r in records]
    emit(
        benchmark="poacher-rollout",
        episodes=n,
        seeds=[args.seed, args.seed + n - 1],
        samples=args.samples,
        decisions=decisions,
        seconds_per_decision=round(per_decision, 4),
        goal_seconds_per_decision=0.5,
        wall_seconds=round(seconds, 1),
        rollout=r_rate,
        heuristic=h_rate,
        success_ratio_vs_heuristic=round(r_rate["success_rate"] / h_rate["success_rate"], 3),
        # Paired on the same seeds: episodes only one of the two planners won.
        won_only_by_rollout=sum(a and not b for a, b in paired),
        won_only_by_heuristic=sum(b and not a for a, b in paired),
    )


def llm(args: argparse.Namespace) -> None:
    from gamellm.llm import make_client

    n = args.episodes or 1
    client = make_client(args.model, cache=False)
    per: dict[str, dict[str, Any]] = {}
    variants = [("game-llm", None), ("game-llm", 3), ("direct-llm", None)]
    for planner, prune in variants:
        started = time.perf_counter()
        result = run_poacher(
            [planner],
            episodes=n,
            seed=args.seed,
            design=DesignOptions(prune=prune),
            client=client,
            max_decisions=args.max_decisions,
        )
        seconds = time.perf_counter() - started
        records = result.records[planner]
        decisions = sum(r.decisions for r in records) + sum(
            1 for r in records if r.outcome == "error"
        )
        total = result.summaries[0].llm.as_dict()
        d = max(decisions, 1)
        name = planner + (f" --prune {prune}" if prune else "")
        per[name] = {
            "calls_per_decision": round(total["calls"] / d, 3),
            "retries": total["retries"],
            "prompt_tokens_per_decision": round(total["prompt_tokens"] / d, 1),
            "completion_tokens_per_decision": round(total["completion_tokens"] / d, 1),
            "seconds_per_decision": round(seconds / d, 2),
        }
        emit(
            benchmark="poacher-llm-tokens",
            planner=name,
            model=client.model,
            episodes=n,
            decisions=decisions,
            errors=result.summaries[0]["errors"],
            **per[name],
        )
    base = per["direct-llm"]
    for name in ("game-llm", "game-llm --prune 3"):
        emit(
            benchmark="poacher-llm-tokens-ratio",
            planner=name,
            peer="direct-llm",
            completion_tokens_ratio=round(
                per[name]["completion_tokens_per_decision"]
                / max(base["completion_tokens_per_decision"], 1),
                2,
            ),
            seconds_ratio=round(
                per[name]["seconds_per_decision"] / max(base["seconds_per_decision"], 1e-9), 2
            ),
        )


FRESH_SEED = 200000
NO_MODEL_ROWS = [Row(p, p) for p in ("random", "heuristic", "game-rollout", "oracle")]


def _compare_rows(args: argparse.Namespace, rows: list[Row], label: str) -> None:
    rows = chosen(rows, args.skip)
    n = args.episodes or 200
    seed = FRESH_SEED if args.seed is None else args.seed
    out = Path(args.out or f"runs/bench-poacher-{label}")
    results = run_rows(
        TASK,
        rows,
        episodes=n,
        seed=seed,
        out=out,
        workers=args.workers,
        only=args.only,
        partial=args.partial,
    )
    report(TASK, rows, results, episodes=n, seeds=[seed, seed + n - 1])


def comparison(args: argparse.Namespace) -> None:
    _compare_rows(args, NO_MODEL_ROWS + llm_rows(args.models), "comparison")


def bias(args: argparse.Namespace) -> None:
    rows = [Row("random", "random"), Row("heuristic", "heuristic"), *bias_rows("null:first")]
    _compare_rows(args, rows, "bias")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    modes = {
        "speed": speed,
        "calibration": calibration,
        "rollout": rollout,
        "llm": llm,
        "comparison": comparison,
        "bias": bias,
    }
    parser.add_argument("what", choices=list(modes))
    parser.add_argument("--episodes", type=int, default=None)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--model", default=None)
    parser.add_argument("--max-decisions", type=int, default=3)
    parser.add_argument("--models", type=lambda t: t.split(","), default=list(DEFAULT_MODELS))
    parser.add_argument("--out", default=None)
    parser.add_argument("--only", action="append", default=[])
    parser.add_argument("--skip", action="append", default=[])
    parser.add_argument("--partial", action="store_true")
    args = parser.parse_args(argv)
    if args.seed is None and args.what not in ("comparison", "bias"):
        args.seed = 0
    modes[args.what](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
