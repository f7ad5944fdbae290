"""`gamellm poacher`: Stop-the-Poacher episodes for one planner or all, Table 1 on stderr."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from gamellm.cli._args import int_at_least
from gamellm.cli._llm_args import add_llm_arguments, client_from_args, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.design.payoff import SCORE_MODES
from gamellm.errors import InputError
from gamellm.experiments.poacher_task import (
    LLM_PLANNERS,
    PLANNERS,
    PoacherOptions,
    run_poacher,
    table,
)
from gamellm.games import CONCEPTS

_positive = int_at_least(1, "positive integer")
_seed = int_at_least(0, "seed")


def register(subparsers: Any) -> None:
    """Add the `poacher` sub-command."""
    parser = subparsers.add_parser(
        "poacher",
        help="Stop-the-Poacher matrix-game planning (paper §4.2, Table 1)",
        description="Run Stop-the-Poacher episodes (episode i uses seed SEED+i) and print the "
        "Table-1 summary with 95%% Wilson intervals.",
    )
    parser.add_argument("--planner", required=True, choices=[*PLANNERS, "all"])
    parser.add_argument("--episodes", type=_positive, default=64)
    parser.add_argument(
        "--seed",
        type=_seed,
        default=0,
        help="seed of episode 0; seeds >= 100000 were never used for tuning",
    )
    parser.add_argument(
        "--workers",
        type=_positive,
        default=1,
        help="parallel episodes (processes; threads sharing the model for LLM planners)",
    )
    parser.add_argument(
        "--concept",
        choices=CONCEPTS,
        default="team",
        help="solution concept for game-llm / game-rollout (default team)",
    )
    parser.add_argument(
        "--scores",
        choices=SCORE_MODES,
        default="team",
        help="game-llm: one team score per pair, or one score per player",
    )
    parser.add_argument(
        "--prune",
        type=_positive,
        default=None,
        metavar="K",
        help="game-llm: a first call keeps the K most sensible actions per agent",
    )
    parser.add_argument(
        "--samples",
        type=_positive,
        default=16,
        help="game-rollout: hidden-position samples per decision (default 16)",
    )
    parser.add_argument(
        "--max-decisions",
        type=_positive,
        default=None,
        metavar="N",
        help="end an episode as 'error' after N decisions (a guard for slow models)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="run folder: episodes.jsonl, summary.json, transcript.jsonl, plots/",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted run in --out (same arguments); starts it if there is none",
    )
    parser.add_argument(
        "--plot", action="store_true", help="write a trajectory plot per episode to OUT/plots/"
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object (a list with --planner all) on stdout",
    )
    add_llm_arguments(parser)
    parser.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Run the episodes, print the table (stderr) and the JSON (stdout)."""
    planners = list(PLANNERS) if args.planner == "all" else [args.planner]
    if args.plot and args.out is None:
        raise InputError("--plot needs --out DIR (plots go to DIR/plots/)")
    if args.resume and args.out is None:
        raise InputError("--resume needs --out DIR (the folder of the run to continue)")
    options = PoacherOptions(
        concept=args.concept,
        scores=args.scores,
        prune=args.prune,
        rollout_samples=args.samples,
        max_decisions=args.max_decisions,
        plot_dir=str(Path(args.out) / "plots") if args.plot else None,
    )
    uses_llm = any(p in LLM_PLANNERS for p in planners)
    client = None
    if uses_llm:
        if args.out is not None:
            Path(args.out).mkdir(parents=True, exist_ok=True)
        client = client_from_args(args, run_dir=args.out)
    model_spec = (args.model or os.environ.get("GAMELLM_MODEL") or "local") if uses_llm else None
    try:
        result = run_poacher(
            planners,
            episodes=args.episodes,
            seed=args.seed,
            options=options,
            client=client,
            model_spec=model_spec,
            workers=args.workers,
            out_dir=args.out,
            resume=args.resume,
            progress=True,
        )
    finally:
        if client is not None:
            report_llm(client)
    title = (
        f"Stop-the-Poacher, {args.episodes} episodes, seeds {args.seed}.."
        f"{args.seed + args.episodes - 1}"
    )
    print(table(result.summaries, title), file=sys.stderr)
    if result.resumed_episodes:
        note(f"resumed: {result.resumed_episodes} episode(s) were already in {args.out}")
    errors = [r for rs in result.records.values() for r in rs if r["outcome"] == "error"]
    for record in errors[:3]:
        note(f"error in {record['planner']} episode {record['episode']}: {record.get('error')}")
    if args.out is not None:
        note(
            f"run folder: {args.out} (episodes.jsonl, summary.json"
            + (", transcript.jsonl" if uses_llm else "")
            + (", plots/" if args.plot else "")
            + ")"
        )
    if args.json:
        emit_json(result.summaries if args.planner == "all" else result.summaries[0])
    return 0
