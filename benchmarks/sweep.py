"""Sweep benchmarks; prints one JSON object per line.

  python benchmarks/sweep.py engines   the non-LLM Stop-the-Poacher planners x 1000 episodes:
                                       the task commands one after another (the peer), the
                                       sweep on the local engine, the sweep on local Ray
                                       (start-up reported apart); the records must be identical
  python benchmarks/sweep.py limiter   the cross-cluster limiter: Ray tasks with several threads
                                       each call a loopback server (the repository's
                                       devtools.loopback); its measured maximum of requests in
                                       flight, with and without a limit
  python benchmarks/sweep.py all       both

Stop-the-Poacher has four planners without a model (random, heuristic, game-rollout, oracle),
so "5 planners" is 4 here. Flags: --episodes N, --seed S, --samples K (rollout samples),
--workers W (processes for the commands and the local engine, CPUs of the Ray runtime),
--limit N, --keep DIR (keep the run folders there).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]

GAMELLM = str(Path(sys.executable).parent / "gamellm")
PLANNERS = ("random", "heuristic", "game-rollout", "oracle")


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def _env() -> dict[str, str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("GAMELLM_MODEL", None)
    return env


def _timed(argv: list[str]) -> tuple[float, str]:
    started = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, env=_env(), timeout=7200)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return time.perf_counter() - started, done.stdout


def _records(folder: Path) -> list[dict[str, Any]]:
    lines = [json.loads(x) for x in (folder / "episodes.jsonl").read_text().splitlines()]
    out = [{k: v for k, v in r.items() if k not in ("elapsed_s", "decision_s")} for r in lines]
    return sorted(out, key=lambda r: (r["planner"], r["episode"]))


def engines(args: argparse.Namespace, root: Path) -> None:
    n, seed, workers = args.episodes, args.seed, args.workers
    common = {
        "planners": list(PLANNERS),
        "episodes": n,
        "workers": workers,
        "samples": args.samples,
        "note": "Stop-the-Poacher has 4 planners without a model",
    }
    peer = 0.0
    for planner in PLANNERS:
        seconds, _ = _timed(
            [
                GAMELLM,
                "poacher",
                "--planner",
                planner,
                "--episodes",
                str(n),
                "--seed",
                str(seed),
                "--samples",
                str(args.samples),
                "--workers",
                str(workers),
                "--out",
                str(root / "commands" / planner),
            ]
        )
        peer += seconds
        emit(benchmark="sweep-peer-command", planner=planner, episodes=n, seconds=round(seconds, 2))
    emit(benchmark="sweep-engines", engine="commands", seconds=round(peer, 2), **common)
    sweep = {
        "name": "bench",
        "seed": seed,
        "tasks": {"poacher": {"episodes": n, "options": {"samples": args.samples}}},
        "grid": {"tasks": ["poacher"], "planners": list(PLANNERS)},
    }
    path = root / "sweep.yaml"
    path.write_text(yaml.safe_dump(sweep))
    local_s, _ = _timed(
        [
            GAMELLM,
            "sweep",
            str(path),
            "--out",
            str(root / "local"),
            "--workers",
            str(workers),
            "--json",
        ]
    )
    emit(
        benchmark="sweep-engines",
        engine="local",
        seconds=round(local_s, 2),
        ratio_to_commands=round(local_s / peer, 3),
        **common,
    )
    ray_s, out = _timed(
        [
            GAMELLM,
            "sweep",
            str(path),
            "--out",
            str(root / "ray"),
            "--ray",
            "--workers",
            str(workers),
            "--json",
        ]
    )
    startup = float(json.loads(out)["engine"]["startup_s"])
    identical = all(
        _records(root / "commands" / p)
        == _records(root / "local" / "cells" / f"poacher--{p}--seed-{seed}")
        == _records(root / "ray" / "cells" / f"poacher--{p}--seed-{seed}")
        for p in PLANNERS
    )
    emit(
        benchmark="sweep-engines",
        engine="ray",
        seconds=round(ray_s, 2),
        startup_s=round(startup, 2),
        seconds_without_startup=round(ray_s - startup, 2),
        ratio_to_commands=round(ray_s / peer, 3),
        overhead_vs_local=round((ray_s - startup) / local_s - 1, 3),
        goal_overhead=0.2,
        identical_records=identical,
        **common,
    )


def limiter(args: argparse.Namespace) -> None:
    import logging

    import ray

    # the loopback server is a development tool of the repository, not part of gamellm: the
    # root goes on the path here and in the Ray workers (which import `call_many` by name)
    sys.path.insert(0, str(ROOT))
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p
    )
    from devtools.loopback import LoopbackServer, call_many

    from gamellm.llm.limits import Limits
    from gamellm.sweep.ray_engine import LimiterActor, RayLimiter

    tasks, threads, calls = 8, 4, 8
    server = LoopbackServer(delay_s=0.02, max_requests=4 * tasks * threads * calls).start()
    started = time.perf_counter()
    ray.init(
        num_cpus=args.workers,
        include_dashboard=False,
        log_to_driver=False,
        logging_level=logging.ERROR,
    )
    startup = time.perf_counter() - started
    try:
        remote = ray.remote(num_cpus=0.25)(call_many)
        t0 = time.perf_counter()
        free = sum(ray.get([remote.remote(server.url, None, threads, calls) for _ in range(tasks)]))
        free_s = time.perf_counter() - t0
        unlimited = server.max_in_flight
        server.max_in_flight = 0
        actor = ray.remote(num_cpus=0)(LimiterActor).remote(
            "bench", Limits(concurrency=args.limit), 0
        )
        t0 = time.perf_counter()
        limited = sum(
            ray.get(
                [remote.remote(server.url, RayLimiter(actor), threads, calls) for _ in range(tasks)]
            )
        )
        limited_s = time.perf_counter() - t0
        stats = ray.get(actor.stats.remote())
    finally:
        ray.shutdown()
        server.close()
    emit(
        benchmark="sweep-limiter",
        limit=args.limit,
        callers=tasks * threads,
        ray_tasks=tasks,
        calls=limited,
        max_in_flight=server.max_in_flight,
        limiter_max_in_flight=stats["max_in_flight"],
        seconds=round(limited_s, 2),
        unlimited_calls=free,
        unlimited_max_in_flight=unlimited,
        unlimited_seconds=round(free_s, 2),
        ray_startup_s=round(startup, 2),
        within_limit=server.max_in_flight <= args.limit,
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", choices=("engines", "limiter", "all"), nargs="?", default="all")
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=100000)
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--limit", type=int, default=4)
    parser.add_argument("--keep", default=None, help="keep the run folders in this folder")
    args = parser.parse_args()
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="gamellm-bench-"))
    root.mkdir(parents=True, exist_ok=True)
    try:
        if args.what in ("engines", "all"):
            engines(args, root)
        if args.what in ("limiter", "all"):
            limiter(args)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
