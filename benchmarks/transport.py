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
"""

from __future__ import annotations

import json
import time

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


def main() -> None:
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


if __name__ == "__main__":
    main()
