"""Power of the shipped paired comparisons: the inputs of `gamellm/harness/data/power.json`, and
the detectable differences they give (`gamellm.harness.power`).

  python benchmarks/power.py measure poacher|transport [--out DIR] [--write]
      plays the task's paired episodes through the CLI (the commands in MEASURE, seeds from
      200000 on) and prints the task's entry of power.json: Stop-the-Poacher's discordant
      rate ψ between the heuristic and direct-llm with null:first and the task's fixed option
      order (two planners of different quality, 84 % and 65 % on these seeds, that need no
      language model); transport's sd of the per-episode transport-rate difference between
      the heuristic and game-rollout on the 24 test layouts and 48 generated houses. --write
      puts the entry into src/gamellm/harness/data/power.json, its commands as its source.
      Until the graded designers' calibration (issue 26) measures them, these are the
      shipped inputs.
  python benchmarks/power.py table
      one JSON line per shipped comparison: the smallest difference detected at 80 % power and
      α = 0.05 (exact and Connor's approximation for McNemar) for Stop-the-Poacher at 64 and
      200 episodes and transport at 24 and 72; the power of 64 episodes to detect the paper's
      Game − Direct gap (85.94 % vs 68.7 %, 17.24 points) at the shipped ψ and across every ψ
      that gap allows (from 17.24 % to 45.36 %), the largest ψ at which they detect it, and
      the episodes that gap needs (the exact test's first n at 80 %, and Connor's formula);
      the same for the paper's transport-rate gap (0.67 vs 0.64) at 24 and 72 episodes.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

from gamellm.cli import main as gamellm
from gamellm.harness.paired import compare
from gamellm.harness.power import (
    mcnemar_difference,
    mcnemar_difference_approx,
    mcnemar_power,
    mcnemar_power_approx,
    paired_t_difference,
    paired_t_power,
    read_inputs,
)
from gamellm.harness.registry import get_task
from gamellm.harness.runner import records_by_planner
from gamellm.harness.store import RunStore

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "src" / "gamellm" / "harness" / "data" / "power.json"

#: per task: the commands (gamellm arguments, each with its run folder's name), the pair
MEASURE: dict[str, dict[str, Any]] = {
    "poacher": {
        "runs": {
            "poacher": "poacher --planner all --model null:first --option-order fixed "
            "--episodes 200 --seed 200000 --workers 2",
        },
        "pair": ("heuristic", "direct-llm"),
        "labels": ["heuristic", "direct-llm (null:first, --option-order fixed)"],
    },
    "transport": {
        "runs": {
            "layouts": "transport --planner all --model null:random --seed 200000 --workers 2",
            "generated": "transport --planner all --model null:random --generated 48 "
            "--seed 200000 --workers 2",
        },
        "pair": ("heuristic", "game-rollout"),
        "labels": ["heuristic", "game-rollout"],
    },
}

PAPER_GAME = 0.8594  # the paper's Table 1 (GPT-4, 64 episodes): Game LLM and Direct LLM
PAPER_DIRECT = 0.687
PAPER_TRANSPORT_GAME = 0.67  # Table 2 (GPT-4, 24 episodes): transport rates
PAPER_TRANSPORT_DIRECT = 0.64


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def measure(task_name: str, out: Path, write: bool) -> dict[str, Any]:
    """Play the task's runs into `out`, and its power.json entry from the pair's episodes."""
    spec = MEASURE[task_name]
    task = get_task(task_name)
    a, b = spec["pair"]
    pairs: list[dict[str, Any]] = []
    differences: list[float] = []
    for name, command in spec["runs"].items():
        folder = out / name
        args = [*shlex.split(command), "--out", str(folder), "--resume"]
        if gamellm(args) != 0:
            raise SystemExit(f"gamellm {command} failed")
        records = records_by_planner(RunStore(folder).records())
        pair = compare(task, a, b, records[a], records[b])
        assert pair is not None
        pairs.append(pair)
        if task.paired_metric is not None:
            by_b = {r.episode: r for r in records[b]}
            differences += [
                float(r.get(task.paired_metric) or 0.0)
                - float(by_b[r.episode].get(task.paired_metric) or 0.0)
                for r in records[a]
                if r.episode in by_b
            ]
    episodes = sum(p["episodes"] for p in pairs)
    source = "; ".join(f"gamellm {c} --out {n}" for n, c in spec["runs"].items())
    entry: dict[str, Any]
    if task.paired_metric is None:
        discordant = sum(p["won_only_by_a"] + p["won_only_by_b"] for p in pairs)
        entry = {"test": "mcnemar", "discordant_rate": discordant / episodes}
        what = f"ψ: the share of its {episodes} episodes won by exactly one of {a} and {b}"
    else:
        entry = {"test": "paired-t", "difference_sd": statistics.stdev(differences)}
        what = f"σ: the sd of {a}'s {task.paired_metric} minus {b}'s over their {episodes} episodes"
    entry.update(
        pairs=episodes,
        planners=spec["labels"],
        source=f"{source}; {what} (python benchmarks/power.py measure {task_name} --write)",
    )
    if write:
        data = json.loads(DATA.read_text(encoding="utf-8"))
        data["tasks"][task_name] = entry
        DATA.write_text(json.dumps(data, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    emit(benchmark="power-input", task=task_name, **entry)
    return entry


def table() -> None:
    inputs = read_inputs()
    poacher = inputs.tasks["poacher"]
    transport = inputs.tasks["transport"]
    psi, sd = poacher.discordant_rate, transport.difference_sd
    assert psi is not None and sd is not None  # poacher: mcnemar, transport: paired-t
    for n in (64, 200):
        exact = mcnemar_difference(n, psi)
        approx = mcnemar_difference_approx(n, psi)
        emit(
            benchmark="power-detectable",
            task="poacher",
            test="mcnemar",
            episodes=n,
            input=f"discordant rate {psi:.4f} ({poacher.pairs} pairs)",
            difference=None if exact is None else round(exact, 4),
            approximate_difference=None if approx is None else round(approx, 4),
        )
    for n in (24, 72):  # the paper's 24 test layouts; those and 48 generated houses
        emit(
            benchmark="power-detectable",
            task="transport",
            test="paired-t",
            episodes=n,
            input=f"difference sd {sd:.4f} ({transport.pairs} pairs)",
            difference=round(paired_t_difference(n, sd), 4),
            approximate_difference=None,
        )
    gap = round(PAPER_TRANSPORT_GAME - PAPER_TRANSPORT_DIRECT, 4)
    emit(
        benchmark="power-paper-transport-gap",
        difference=gap,
        difference_sd=round(sd, 4),
        power_24=round(paired_t_power(24, sd, gap), 4),
        power_72=round(paired_t_power(72, sd, gap), 4),
        episodes_needed=next(n for n in range(2, 10_000) if paired_t_power(n, sd, gap) >= 0.8),
    )
    gap = round(PAPER_GAME - PAPER_DIRECT, 4)
    lowest = gap  # every discordant episode won by Game
    highest = (1 - PAPER_DIRECT) + (1 - PAPER_GAME)  # each episode won by at most one of them
    independent = PAPER_GAME * (1 - PAPER_DIRECT) + PAPER_DIRECT * (1 - PAPER_GAME)
    rates = [
        ("the shipped discordant rate", psi),
        ("the least the gap allows (Game wins every discordant episode)", lowest),
        ("0.20", 0.20),
        ("0.25", 0.25),
        ("0.30", 0.30),
        ("independent outcomes", independent),
        ("the most the gap allows", highest),
    ]
    emit(
        benchmark="power-paper-gap-limit",
        episodes=64,
        difference=gap,
        largest_discordant_rate=round(largest_rate(64, gap, highest, exact=True), 4),
        approximate_largest_discordant_rate=round(largest_rate(64, gap, highest, exact=False), 4),
    )
    for label, rate in rates:
        if rate < gap:
            emit(
                benchmark="power-paper-gap",
                discordant_rate=round(rate, 4),
                which=label,
                power_64=None,
                approximate_power_64=None,
                episodes_needed=None,
                approximate_episodes_needed=None,
                note="below the gap: these rates cannot give a 17.24-point difference",
            )
            continue
        emit(
            benchmark="power-paper-gap",
            discordant_rate=round(rate, 4),
            which=label,
            power_64=round(mcnemar_power(64, rate, gap), 4),
            approximate_power_64=round(mcnemar_power_approx(64, rate, gap), 4),
            episodes_needed=episodes_needed(rate, gap),
            approximate_episodes_needed=approximate_episodes_needed(rate, gap),
            note="",
        )


def largest_rate(episodes: int, gap: float, highest: float, exact: bool) -> float:
    """The largest discordant rate at which `episodes` still detect `gap` at 80 % power."""
    from scipy.optimize import brentq

    power = mcnemar_power if exact else mcnemar_power_approx
    return float(brentq(lambda rate: power(episodes, rate, gap) - 0.8, gap, highest))


def episodes_needed(rate: float, gap: float) -> int:
    """The fewest episodes at which the exact test's power at `gap` reaches 0.8 (the exact
    power saw-tooths in n, so a few more episodes may dip below again)."""
    n = 1
    while mcnemar_power(n, rate, gap) < 0.8:
        n += 1
    return n


def approximate_episodes_needed(rate: float, gap: float) -> int:
    """Connor's n = (z_{0.975} √ψ + z_{0.8} √(ψ − δ²))² / δ², rounded up."""
    from scipy.stats import norm

    root = norm.ppf(0.975) * math.sqrt(rate) + norm.ppf(0.8) * math.sqrt(rate - gap**2)
    return math.ceil(root**2 / gap**2)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="what", required=True)
    run = sub.add_parser("measure")
    run.add_argument("task", choices=list(MEASURE))
    run.add_argument("--out", type=Path, default=None, help="run folders (default: a temp dir)")
    run.add_argument("--write", action="store_true", help="update the shipped power.json")
    sub.add_parser("table")
    args = parser.parse_args(argv)
    if args.what == "table":
        table()
        return 0
    if args.out is not None:
        measure(args.task, args.out, args.write)
        return 0
    with tempfile.TemporaryDirectory() as folder:
        measure(args.task, Path(folder), args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
