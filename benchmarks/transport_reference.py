"""How many belief samples a transport reference value needs: the choice of `reference_samples`.

Plays episodes of the bank planners (`TransportTask.bank_planners`) on test layouts and on
generated houses, at seeds from 300000 up (no tuning has touched them), and at every K-th
decision computes the transport reference table (`TransportTask.reference_table`: every joint
action on belief samples, game-rollout's rollouts) with the largest R asked for. The tables of
the smaller R are those of the first R samples (the belief sampler draws them in order), so one
run gives every R. Prints, for each R, the distribution over decisions of the largest standard
error over the decision's joint actions (median, 95th percentile, max, the share under
`MAX_STDERR`), and the seconds per decision (measured at the largest R, scaled linearly in R).

  python benchmarks/transport_reference.py [--samples 16 32 64 128] [--every 4] [--workers 2]
      [--layouts 0 5 11 17 23] [--generated 4] [--seed 300000] [--rows FILE]
"""

from __future__ import annotations

import argparse
import json
import time
from multiprocessing import Pool
from typing import Any

import numpy as np

from gamellm.harness.episode import build_planner
from gamellm.planners import DesignOptions
from gamellm.planners.reference import MAX_STDERR, mean_and_stderr
from gamellm.tasks.transport.observation import known_world
from gamellm.tasks.transport.rollout import (
    belief_worlds,
    joint_options,
    joint_rates,
    reference_rng,
)
from gamellm.tasks.transport.task import TASK


def episode(job: tuple[str, int | None, int, int, tuple[int, ...]]) -> list[dict[str, Any]]:
    """The measured decisions of one episode (test layout `episode`, or a generated house)."""
    planner, episode_index, seed, every, sizes = job
    options = TASK.default_options()
    if episode_index is None:  # a generated house, built from the seed
        options = options.replace(generated=1)
        episode_index = 0
    chooser = build_planner(TASK, planner, options, None, DesignOptions())
    env = TASK.make_env(options, episode_index, seed, planner)
    chooser.reset(seed)
    observations, infos = env.reset(seed=seed)
    rows, decision = [], 0
    while env.agents:
        legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
        obs = observations[env.agents[0]]
        if decision % every == 0:
            started = time.perf_counter()
            worlds = belief_worlds(obs, max(sizes), reference_rng((seed, decision)))
            _, per_agent = joint_options(known_world(obs), legal)
            rates = joint_rates(worlds, per_agent)
            row: dict[str, Any] = {
                "planner": planner,
                "seed": seed,
                "decision": decision,
                "joint_actions": int(np.prod(rates.shape[:-1])),
                "samples": len(worlds),
                "seconds": time.perf_counter() - started,
            }
            for r in sizes:
                _, stderr = mean_and_stderr(rates[..., :r])
                row[f"max_stderr_{r}"] = float(stderr.max())
            rows.append(row)
        observations, _, _, _, infos = env.step(chooser.act(obs, legal))
        decision += 1
    return rows


def summary(rows: list[dict[str, Any]], sizes: tuple[int, ...]) -> dict[str, Any]:
    """Per R: the per-decision max stderr's distribution and the seconds per decision."""
    out: dict[str, Any] = {
        "decisions": len(rows),
        "exact": sum(r["samples"] == 1 for r in rows),
        "joint_actions_median": float(np.median([r["joint_actions"] for r in rows])),
    }
    for r in sizes:
        worst = np.array([row[f"max_stderr_{r}"] for row in rows])
        seconds = np.array(
            [row["seconds"] * (r / row["samples"] if row["samples"] > 1 else 1.0) for row in rows]
        )
        out[f"R={r}"] = {
            "max_stderr_median": round(float(np.median(worst)), 4),
            "max_stderr_p95": round(float(np.quantile(worst, 0.95)), 4),
            "max_stderr_max": round(float(worst.max()), 4),
            "share_under_max_stderr": round(float(np.mean(worst < MAX_STDERR)), 3),
            "seconds_median": round(float(np.median(seconds)), 2),
            "seconds_mean": round(float(seconds.mean()), 2),
            "seconds_max": round(float(seconds.max()), 2),
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[16, 32, 64, 128])
    parser.add_argument("--every", type=int, default=4, help="measure every K-th decision")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--layouts", type=int, nargs="*", default=[0, 5, 11, 17, 23])
    parser.add_argument("--generated", type=int, default=4, help="generated houses")
    parser.add_argument("--seed", type=int, default=300000)
    parser.add_argument("--rows", help="also write every measured decision (JSON lines)")
    args = parser.parse_args()
    sizes = tuple(sorted(args.samples))
    jobs = []
    for planner in TASK.bank_planners:
        for layout in args.layouts:
            jobs.append((planner, layout, args.seed + layout, args.every, sizes))
        for house in range(args.generated):
            jobs.append((planner, None, args.seed + 100 + house, args.every, sizes))
    started = time.perf_counter()
    with Pool(args.workers) as pool:
        rows = [row for chunk in pool.imap(episode, jobs) for row in chunk]
    if args.rows:
        with open(args.rows, "w", encoding="utf-8") as fh:
            fh.writelines(json.dumps(row) + "\n" for row in rows)
    result = summary(rows, sizes)
    result["wall_s"] = round(time.perf_counter() - started, 1)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
