"""Household-transport calibration: the grid search behind the frames and view defaults.

Targets (the issue; TDW-MAT and the paper's Table 2): one agent (`single`, the reference of EI)
transports 0.5 ± 0.1 of the targets; the two-agent `heuristic` 0.60–0.80 with EI 15–40 %
(two agents far less than twice one); the omniscient pair (`oracle`: every object known from the
start) at least 0.10 above the heuristic, so that planners have room to be ranked.

Calibration runs on generated houses only (`houses.generate_layout`, house i from seed S + i),
never on the 24 test layouts, which `report` shows afterwards without tuning on them:

- tuning houses: seeds 0–199 (`grid`, `confirm`);
- held-out houses: seeds 5000–5199 (`check`), looked at only once the defaults were fixed.

  python benchmarks/calibrate_transport.py grid    [--houses 120] [--workers 2] [--grid JSON]
      each configuration (FramesModel / ViewModel fields) on the first tuning houses: single,
      heuristic and oracle TR, EI, frames; one JSON line each, then the ones within target.
  python benchmarks/calibrate_transport.py confirm [--config JSON] [--houses 200]
      one configuration (default: the shipped defaults) on tuning houses 0..N-1, with
      `game-rollout` too.
  python benchmarks/calibrate_transport.py check   [--houses 200]
      the shipped defaults on the held-out houses 5000.. (single, heuristic, oracle, game-rollout)
  python benchmarks/calibrate_transport.py report
      the shipped defaults on the 24 TDW-MAT test layouts (reported, not tuned on)
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from gamellm.harness import run_experiment
from gamellm.tasks.transport.frames import FramesModel
from gamellm.tasks.transport.task import TASK, TransportOptions
from gamellm.tasks.transport.view import ViewModel

TUNING_SEED = 0
CHECK_SEED = 5000
TARGETS = {
    "single_tr": (0.4, 0.6),
    "heuristic_tr": (0.6, 0.8),
    "heuristic_ei": (0.15, 0.40),
}
ORACLE_MARGIN = 0.10
FRAME_FIELDS = {f.name for f in dataclasses.fields(FramesModel)}
VIEW_FIELDS = {f.name for f in dataclasses.fields(ViewModel)}
GRID = {  # the default grid (`--grid` replaces it)
    "frames_per_metre": [24.0, 27.0, 30.0, 33.0],
    "look_probability": [0.4, 0.5, 0.6],
    "door_frames": [40],
}


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def options_for(config: dict[str, float], houses: int | None) -> TransportOptions:
    """Run options with the given FramesModel / ViewModel fields replaced."""
    frames = dataclasses.replace(
        FramesModel(), **{k: v for k, v in config.items() if k in FRAME_FIELDS}
    )
    view = dataclasses.replace(ViewModel(), **{k: v for k, v in config.items() if k in VIEW_FIELDS})
    unknown = set(config) - FRAME_FIELDS - VIEW_FIELDS
    if unknown:
        raise SystemExit(f"unknown configuration fields: {sorted(unknown)}")
    return TransportOptions(generated=houses, frames=frames, view=view)


def figures(
    config: dict[str, float],
    houses: int | None,
    seed: int,
    planners: tuple[str, ...],
    workers: int = 1,
) -> dict[str, Any]:
    """TR, its interval, EI and mean frames of each planner (and `single`, the reference)."""
    options = options_for(config, houses)
    started = time.perf_counter()
    result = run_experiment(
        TASK, list(planners), options=options, seed=seed, progress=False, workers=workers
    )
    out: dict[str, Any] = {"config": config}
    rows = {s.planner: s.to_json() for s in result.summaries}
    single = [r["transport_rate"] for r in (result.reference or [])]
    if "single" not in rows and single:
        frames = [r["frames"] for r in result.reference or []]
        out["single"] = {
            "transport_rate": round(sum(single) / len(single), 4),
            "frames_mean": round(sum(frames) / len(frames), 1),
        }
    for name, row in rows.items():
        out[name] = {
            "transport_rate": round(row["transport_rate"], 4),
            "ci95": [round(x, 4) for x in row["ci95"]],
            "ei": None if row["ei"] is None else round(row["ei"], 4),
            "ei_ci95": row.get("ei_ci95") and [round(x, 4) for x in row["ei_ci95"]],
            "frames_mean": round(row["frames_mean"], 1),
        }
    out["seconds"] = round(time.perf_counter() - started, 1)
    return out


def within(result: dict[str, Any]) -> bool:
    values = {
        "single_tr": result["single"]["transport_rate"],
        "heuristic_tr": result["heuristic"]["transport_rate"],
        "heuristic_ei": result["heuristic"]["ei"] or 0.0,
    }
    ok = all(lo <= values[k] <= hi for k, (lo, hi) in TARGETS.items())
    gap = result["oracle"]["transport_rate"] - result["heuristic"]["transport_rate"]
    return ok and gap >= ORACLE_MARGIN


def _evaluate(config: dict[str, float], houses: int) -> dict[str, Any]:
    return figures(config, houses, TUNING_SEED, ("heuristic", "oracle"))


def grid(args: argparse.Namespace) -> None:
    axes = json.loads(args.grid) if args.grid else GRID
    names = list(axes)
    configs = [dict(zip(names, v, strict=True)) for v in itertools.product(*axes.values())]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(_evaluate, configs, itertools.repeat(args.houses)))
    passing = []
    for r in results:
        r["within_targets"] = within(r)
        r["oracle_minus_heuristic"] = round(
            r["oracle"]["transport_rate"] - r["heuristic"]["transport_rate"], 4
        )
        emit(benchmark="transport-calibration-grid", houses=[0, args.houses - 1], **r)
        if r["within_targets"]:
            passing.append(r)
    passing.sort(
        key=lambda r: (
            abs(r["single"]["transport_rate"] - 0.5) + abs(r["heuristic"]["transport_rate"] - 0.7)
        )
    )
    emit(
        benchmark="transport-calibration-grid-summary",
        within_targets=[r["config"] for r in passing],
    )


def confirm(args: argparse.Namespace) -> None:
    config = json.loads(args.config) if args.config else {}
    r = figures(
        config, args.houses, TUNING_SEED, ("heuristic", "oracle", "game-rollout"), args.workers
    )
    r["within_targets"] = within(r)
    emit(benchmark="transport-calibration-confirm", houses=[0, args.houses - 1], **r)


def check(args: argparse.Namespace) -> None:
    r = figures({}, args.houses, CHECK_SEED, ("heuristic", "oracle", "game-rollout"), args.workers)
    r["within_targets"] = within(r)
    emit(
        benchmark="transport-calibration-check",
        houses=[CHECK_SEED, CHECK_SEED + args.houses - 1],
        **r,
    )


def report(args: argparse.Namespace) -> None:
    r = figures({}, None, 0, ("heuristic", "oracle", "game-rollout"), args.workers)
    r["within_targets"] = within(r)
    emit(benchmark="transport-test-layouts", episodes=24, tuned_on_these=False, **r)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", choices=["grid", "confirm", "check", "report"])
    parser.add_argument("--houses", type=int, default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--grid", default=None, help="grid: JSON object of field -> values")
    parser.add_argument("--config", default=None, help="confirm: JSON object of fields")
    args = parser.parse_args(argv)
    if args.houses is None:
        args.houses = 120 if args.what == "grid" else 200
    {"grid": grid, "confirm": confirm, "check": check, "report": report}[args.what](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
