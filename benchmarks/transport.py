"""Transport benchmark: wall time and figures of the no-LLM planners on the 24 test episodes.

Prints JSON lines: one per planner (seconds for all 24 episodes, seconds per decision, TR, EI
against `single`; `game-rollout` is the fair default that samples unseen objects,
`game-rollout-oracle` the reference: the same rollout planner in the episode of an omniscient
pair — `--planner oracle`, every object known from the start; before the headroom work it was
the look-ahead on the true house, which is what an omniscient pair's rollout is), ratio lines
comparing the rollouts' per-decision time with the heuristic's (their peer in the same process),
and a `transport_headroom` line (how far the oracle and the fair rollout sit above the heuristic).
Run: `.venv/bin/python benchmarks/transport.py`. The calibration of the simulator on generated
houses is `benchmarks/calibrate_transport.py`.

`benchmarks/transport.py comparison` runs every planner (single, heuristic, game-rollout, the
oracle reference, direct-llm and game-llm with each --models spec, greedy and expected) on the
24 test layouts and on --generated N (default 48) houses from seed 200000, and prints a line per
row and split, the tied-cell fractions and the paired block (per split and both together).
`benchmarks/transport.py bias` does the same for null:first with fixed and shuffled options.
Flags: --models A,B,... --generated N --seed S --out DIR (one resumable run folder per row and
split) --only TEXT (only the rows whose name contains TEXT; repeat it; for parallel processes),
--skip TEXT (leave out the rows whose name contains TEXT), --partial (run nothing: every row
from the episodes its folder holds, marked "partial" where fewer than asked).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

from _comparison import (
    DEFAULT_MODELS,
    Row,
    bias_rows,
    chosen,
    llm_rows,
    paired_block,
    report,
    run_rows,
)
from gamellm.harness import play_episode
from gamellm.harness.records import EpisodeJob
from gamellm.planners import DesignOptions
from gamellm.tasks.transport.metrics import transport_summary
from gamellm.tasks.transport.task import TASK, TEST_EPISODES, TransportOptions


def run(planner: str) -> tuple[list[dict], float]:
    """All 24 test episodes of `planner` through the harness's episode loop; records, seconds."""
    t0 = time.perf_counter()
    records = [
        play_episode(TASK, TransportOptions(), DesignOptions(), EpisodeJob(planner, i, i)).to_json()
        for i in range(TEST_EPISODES)
    ]
    return records, time.perf_counter() - t0


def speed() -> None:
    results = {}
    rates = {}
    single, _ = run("single")
    # `oracle` is the look-ahead on the true house (full state): the reference row
    for name, planner in (
        ("single", "single"),
        ("heuristic", "heuristic"),
        ("game-rollout", "game-rollout"),
        ("game-rollout-oracle", "oracle"),
    ):
        records, seconds = run(planner)
        summary = transport_summary(records, None if name == "single" else single)
        decisions = sum(r["decisions"] for r in records)
        results[name] = seconds / decisions
        rates[name] = summary["transport_rate"]
        print(
            json.dumps(
                {
                    "bench": "transport_24_episodes",
                    "planner": name,
                    "seconds": round(seconds, 4),
                    "decisions": decisions,
                    "seconds_per_decision": round(seconds / decisions, 6),
                    "transport_rate": round(summary["transport_rate"], 4),
                    "ci95": [round(v, 4) for v in summary["ci95"]],
                    "ei": None if summary["ei"] is None else round(summary["ei"], 4),
                    "ei_ci95": summary["ei_ci95"] and [round(v, 4) for v in summary["ei_ci95"]],
                    "frames_mean": round(summary["frames_mean"], 1),
                }
            )
        )
    for numerator in ("game-rollout", "game-rollout-oracle"):
        print(
            json.dumps(
                {
                    "bench": "transport_decision_time_ratio",
                    "numerator": numerator,
                    "denominator": "heuristic",
                    "ratio": round(results[numerator] / results["heuristic"], 1),
                }
            )
        )
    print(
        json.dumps(
            {
                "bench": "transport_headroom",
                "episodes": TEST_EPISODES,
                "oracle_minus_heuristic": round(
                    rates["game-rollout-oracle"] - rates["heuristic"], 4
                ),
                "rollout_minus_heuristic": round(rates["game-rollout"] - rates["heuristic"], 4),
                "goal_oracle_minus_heuristic": 0.10,
            }
        )
    )


FRESH_SEED = 200000
NO_MODEL_ROWS = [Row(p, p) for p in ("single", "heuristic", "game-rollout", "oracle")]


def compare_rows(args: argparse.Namespace, rows: list[Row], label: str) -> None:
    """Every row on both splits; lines per row and split, tied cells, paired blocks."""
    rows = chosen(rows, args.skip)
    seed = FRESH_SEED if args.seed is None else args.seed
    out = Path(args.out or f"runs/bench-transport-{label}")
    splits = {
        "layouts": (TransportOptions(), TEST_EPISODES),
        "generated": (TransportOptions(generated=args.generated), args.generated),
    }
    combined: dict[str, list] = {}
    offset = 0
    for split, (options, count) in splits.items():
        results = run_rows(
            TASK,
            rows,
            episodes=count,
            seed=seed,
            out=out / split,
            options=options,
            only=args.only,
            partial=args.partial,
        )
        records = report(TASK, rows, results, split=split, episodes=count, seed=seed)
        for name, own in records.items():
            shifted = [replace(r, episode=r.episode + offset) for r in own]
            combined.setdefault(name, []).extend(shifted)
        offset += count
    paired_block(TASK, rows, combined, split="both", seed=seed)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", nargs="?", default="speed", choices=["speed", "comparison", "bias"])
    parser.add_argument("--models", type=lambda t: t.split(","), default=list(DEFAULT_MODELS))
    parser.add_argument("--generated", type=int, default=48)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--out", default=None)
    parser.add_argument("--only", action="append", default=[])
    parser.add_argument("--skip", action="append", default=[])
    parser.add_argument("--partial", action="store_true")
    args = parser.parse_args(argv)
    if args.what == "speed":
        speed()
    elif args.what == "comparison":
        compare_rows(args, NO_MODEL_ROWS + llm_rows(args.models), "comparison")
    else:
        rows = [Row("single", "single"), Row("heuristic", "heuristic"), *bias_rows("null:first")]
        compare_rows(args, rows, "bias")
    return 0


if __name__ == "__main__":
    sys.exit(main())
