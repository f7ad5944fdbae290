"""Stop-the-Poacher calibration: the grid search behind `PoacherConfig`'s defaults, and its check.

The paper calibrated map size and speeds "for the success rates to be reasonable using a baseline
heuristic" (§4.2.1). Here a configuration must also leave headroom: the full-information team
(the `oracle` reference) must win clearly more often than the paper's Game LLM (85.94 %), because
that planner beat the heuristic (81.25 %) *without* full information. Targets:

- Random 14 % ± 4 points, Heuristic 81 % ± 4 points (Table 1);
- the oracle (`--planner oracle`: the rollout planner with both animals known from tick 0, so
  every rollout is exact) at least 90 %.

Seeds: the search runs on tuning seeds below 100000 only (the grid on 0..N-1, the finalists on
10000.., the real oracle on 20000..); `check` runs seeds 150000–150999, which nothing else uses.
Seeds from 200000 on are reserved for planner comparisons and are never used here.

  python benchmarks/calibrate_poacher.py grid     [--seeds 1000] [--workers 2] [--grid JSON]
      every configuration of the grid: Random, Heuristic and a cheap full-information proxy
      (the best of three fixed full-information policies, batched; within about a point of the
      real oracle), one JSON line each; the last line lists the configurations within target.
  python benchmarks/calibrate_poacher.py confirm  [--config '{"poacher_speed": 2.0, ...}']
      one configuration on fresh tuning seeds: Random and Heuristic on 3000 seeds, the proxy on
      3000, the real oracle on 1000.
  python benchmarks/calibrate_poacher.py check    [--episodes 1000]
      the shipped defaults on the check seeds 150000.. (Random, Heuristic, oracle), through the
      harness exactly as `gamellm poacher --planner P --seed 150000 --json` runs them.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from gamellm.harness import run_experiment
from gamellm.harness.records import EpisodeJob
from gamellm.harness.statistics import wilson_interval
from gamellm.tasks.poacher.batch import run_episodes
from gamellm.tasks.poacher.config import GO_POACHER, GO_RHINO, POACHED, RUNNING, PoacherConfig
from gamellm.tasks.poacher.dynamics import (
    geometry,
    initial_state,
    legal_mask,
    run_until_decision,
    spawn,
)
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.rollout import continuation_actions
from gamellm.tasks.poacher.task import TASK

TARGETS = {"random": (0.14, 0.04), "heuristic": (0.81, 0.04)}
ORACLE_FLOOR = 0.90
PAPER = {  # Table 1 (N = 64): poaches, interceptions, secured
    "random": (55, 3, 6),
    "heuristic": (12, 33, 19),
    "game-llm": (9, 30, 25),
}
CHECK_SEED = 150_000
GRID = {  # the default grid (the first round; `--grid` replaces it)
    "poacher_speed": (2.0, 2.1, 2.2, 2.3, 2.4),
    "perception_radius": (55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0),
    "capture_radius": (2.5, 4.0, 6.0),
}


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def batch_success(cfg: PoacherConfig, planner: str, seeds: Sequence[int]) -> np.ndarray:
    """(n,) bool: `planner` (random or heuristic) won each seed, through the batched runner."""
    jobs = [EpisodeJob(planner, i, s) for i, s in enumerate(seeds)]
    records = run_episodes(PoacherOptions(config=cfg), jobs)
    return np.array([r.outcome in ("intercepted", "secured") for r in records])


def full_information_proxy(cfg: PoacherConfig, seeds: Sequence[int]) -> np.ndarray:
    """(n,) bool: some fixed full-information policy wins the seed.

    The policies, batched from tick 0 with both animals known: the rollout planner's
    continuation (secure the Rhino when the Responder gets there first, else chase the
    Poacher; re-chosen at every decision), always "go to Rhino", always "go to Poacher".
    A cheap stand-in for the oracle (which searches first actions on top of the
    continuation) in the grid; the finalists are confirmed with the real oracle.
    """
    geo = geometry(cfg)
    starts = [spawn(cfg, np.random.default_rng(s)) for s in seeds]
    rhino = np.concatenate([r for r, _ in starts])
    poacher = np.concatenate([p for _, p in starts])
    won = np.zeros(len(seeds), dtype=bool)
    for mode in ("continuation", "rhino", "poacher"):
        state = initial_state(cfg, geo, rhino, poacher)
        state.detected[:] = True

        def policy(sub: Any, mode: str = mode) -> np.ndarray:
            if mode == "continuation":
                return continuation_actions(sub, legal_mask(sub, geo), geo, cfg)
            code = GO_RHINO if mode == "rhino" else GO_POACHER
            return np.full((sub.size, 2), code, dtype=np.int64)

        state.actions[:] = policy(state)
        while (state.outcome == RUNNING).any():
            due = run_until_decision(state, cfg, geo)
            if due.any():
                at = np.flatnonzero(due)
                state.actions[at] = policy(state.take(at))
        won |= state.outcome != POACHED
    return won


def _rate(won: np.ndarray) -> dict[str, Any]:
    n, k = int(won.size), int(won.sum())
    lo, hi = wilson_interval(k, n)
    return {"success_rate": round(k / n, 4), "ci95": [round(lo, 4), round(hi, 4)]}


def evaluate(cfg_fields: dict[str, float], seeds: Sequence[int]) -> dict[str, Any]:
    """Random, Heuristic and proxy success of one configuration on `seeds`."""
    cfg = dataclasses.replace(PoacherConfig(), **cfg_fields)
    out: dict[str, Any] = {"config": cfg_fields}
    for planner in ("random", "heuristic"):
        out[planner] = _rate(batch_success(cfg, planner, seeds))
    out["oracle_proxy"] = _rate(full_information_proxy(cfg, seeds))
    return out


def within(result: dict[str, Any], oracle_key: str = "oracle_proxy", margin: float = 0.0) -> bool:
    """Random and Heuristic within target, the (proxy) oracle at least 90 % (+ margin)."""
    ok = all(abs(result[p]["success_rate"] - target) <= tol for p, (target, tol) in TARGETS.items())
    return ok and result[oracle_key]["success_rate"] >= ORACLE_FLOOR + margin


def grid(args: argparse.Namespace) -> None:
    seeds = list(range(args.seeds))
    axes = json.loads(args.grid) if args.grid else GRID
    names = list(axes)
    configs = [
        dict(zip(names, values, strict=True)) for values in itertools.product(*axes.values())
    ]
    base = PoacherConfig()
    configs = [
        c
        for c in configs
        if c.get("poacher_speed", base.poacher_speed) < c.get("capture_radius", base.capture_radius)
    ]
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(evaluate, configs, itertools.repeat(seeds)))
    passing = []
    for result in results:
        result["within_targets"] = within(result)
        emit(benchmark="poacher-calibration-grid", seeds=[seeds[0], seeds[-1]], **result)
        if result["within_targets"]:
            passing.append(result)
    # closest to the centre of both bands first, then the highest ceiling
    passing.sort(
        key=lambda r: (
            sum(abs(r[p]["success_rate"] - t) for p, (t, _) in TARGETS.items()),
            -r["oracle_proxy"]["success_rate"],
        )
    )
    emit(
        benchmark="poacher-calibration-grid-summary",
        configurations=len(results),
        within_targets=[r["config"] for r in passing],
        seconds=round(time.perf_counter() - started, 1),
    )


def _cfg_from_args(args: argparse.Namespace) -> dict[str, float]:
    """The defaults, with the fields `confirm` was given (a JSON object) replaced."""
    fields = {f.name: getattr(PoacherConfig(), f.name) for f in dataclasses.fields(PoacherConfig)}
    fields.update(json.loads(args.config) if args.config else {})
    return fields


def _mix(records: Sequence[Any]) -> dict[str, int]:
    out = {"poaches": 0, "interceptions": 0, "secured": 0}
    key = {"poached": "poaches", "intercepted": "interceptions", "secured": "secured"}
    for r in records:
        if r.outcome in key:
            out[key[r.outcome]] += 1
    return out


def confirm(args: argparse.Namespace) -> None:
    fields = _cfg_from_args(args)
    cfg = dataclasses.replace(PoacherConfig(), **fields)
    result = evaluate(fields, list(range(10_000, 13_000)))
    options = PoacherOptions(config=cfg)
    started = time.perf_counter()
    oracle = run_experiment(
        TASK,
        ["oracle"],
        episodes=args.oracle_episodes,
        seed=20_000,
        options=options,
        workers=args.workers,
        progress=False,
    ).summaries[0]
    o = oracle.to_json()
    result["oracle"] = {
        "success_rate": round(o["success_rate"], 4),
        "ci95": [round(x, 4) for x in o["ci95"]],
        "episodes": o["episodes"],
        "seeds": [20_000, 20_000 + args.oracle_episodes - 1],
        "seconds": round(time.perf_counter() - started, 1),
    }
    result["within_targets"] = within(result, "oracle")
    emit(benchmark="poacher-calibration-confirm", seeds=[10_000, 12_999], **result)


def check(args: argparse.Namespace) -> None:
    """The shipped defaults on the check seeds, through the harness (as the CLI runs them)."""
    n = args.episodes
    for planner in ("random", "heuristic", "oracle"):
        started = time.perf_counter()
        result = run_experiment(
            TASK, [planner], episodes=n, seed=CHECK_SEED, workers=args.workers, progress=False
        )
        s = result.summaries[0].to_json()
        line: dict[str, Any] = {
            "benchmark": "poacher-calibration-check",
            "planner": planner,
            "episodes": n,
            "seeds": [CHECK_SEED, CHECK_SEED + n - 1],
            "success_rate": round(s["success_rate"], 4),
            "ci95": [round(x, 4) for x in s["ci95"]],
            "poaches": s["poaches"],
            "interceptions": s["interceptions"],
            "secured": s["secured"],
            "errors": s["errors"],
            "seconds": round(time.perf_counter() - started, 1),
        }
        if planner in TARGETS:
            target, tol = TARGETS[planner]
            line["target"] = target
            line["within_4_points"] = abs(s["success_rate"] - target) <= tol
        else:
            line["floor"] = ORACLE_FLOOR
            line["at_least_floor"] = s["success_rate"] >= ORACLE_FLOOR
        if planner in PAPER:
            p, i, sec = PAPER[planner]
            line["paper_n64"] = {"poaches": p, "interceptions": i, "secured": sec}
        emit(**line)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", choices=["grid", "confirm", "check"])
    parser.add_argument("--seeds", type=int, default=1000, help="grid: tuning seeds 0..N-1")
    parser.add_argument(
        "--grid",
        default=None,
        help="grid: JSON object of PoacherConfig field -> list of values",
    )
    parser.add_argument("--episodes", type=int, default=1000, help="check: seeds 150000..")
    parser.add_argument("--oracle-episodes", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--config",
        default=None,
        help="confirm: JSON object of fields, e.g. '{\"poacher_speed\": 2.0}'",
    )
    args = parser.parse_args(argv)
    {"grid": grid, "confirm": confirm, "check": check}[args.what](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
