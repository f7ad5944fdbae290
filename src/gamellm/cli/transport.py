"""`gamellm transport`: household multi-agent transport (after TDW-MAT), Table 2 of the paper.

    gamellm transport --planner single|heuristic|direct-llm|game-llm|game-rollout|all
                      [--model SPEC] [--episodes 24] [--generated N --seed S] [--workers K]
                      [--prune K] [--out DIR] [--resume] [--plot] [--json]

With `--json` stdout holds exactly one object: for one planner
`{"planner", "episodes", "transport_rate", "ci95", "ei", "ei_excluded", "frames_mean", "errors",
"llm"}`; for `--planner all` `{"planner": "all", "episodes", "planners": [one such object per
planner]}`. The table, progress and model totals go to stderr.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gamellm.cli._args import int_at_least
from gamellm.cli._llm_args import add_llm_arguments, client_from_args, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.errors import InputError
from gamellm.experiments.transport_task import TEST_EPISODES, TransportTask
from gamellm.planners.transport_adapter import DEFAULT_PRUNE, LLM_PLANNERS, PLANNERS

JSON_KEYS = (
    "planner", "episodes", "transport_rate", "ci95", "ei", "ei_excluded", "frames_mean",
    "errors", "llm",
)




def register(subparsers: Any) -> None:
    """Add the `transport` sub-command."""
    p = subparsers.add_parser(
        "transport",
        help="household multi-agent transport on the TDW-MAT test layouts (paper Table 2)",
        description="Two agents carry target objects to the bed using containers; transport "
        "rate and efficiency improvement over one agent, with 95%% intervals.",
    )
    p.add_argument("--planner", required=True, choices=[*PLANNERS, "all"])
    add_llm_arguments(p)
    p.add_argument(
        "--episodes", type=int_at_least(1, "episodes"), default=TEST_EPISODES,
        help=f"run the first N of the {TEST_EPISODES} test episodes (default {TEST_EPISODES})",
    )
    p.add_argument(
        "--generated", type=int_at_least(1, "generated"), metavar="N", default=None,
        help="run N generated houses instead (house i from seed S + i)",
    )
    p.add_argument(
        "--seed", type=int_at_least(0, "seed"), default=0,
        help="episode i uses seed S + i (default 0)",
    )
    p.add_argument(
        "--workers", type=int_at_least(1, "workers"), default=1, help="episodes in parallel"
    )
    p.add_argument(
        "--prune", type=int_at_least(0, "prune"), default=DEFAULT_PRUNE, metavar="K",
        help=f"game-llm: keep the K most sensible options per agent first (default "
        f"{DEFAULT_PRUNE}, so at most {DEFAULT_PRUNE * DEFAULT_PRUNE} pairs are scored; 0 = off)",
    )
    p.add_argument(
        "--max-decisions", type=int_at_least(1, "max-decisions"), default=None, metavar="N",
        help="end each episode after N decisions (short LLM smoke runs)",
    )
    p.add_argument("--out", metavar="DIR", default=None, help="write episodes/summaries here")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    p.add_argument("--plot", action="store_true", help="per-episode plots under OUT/plots/")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=handle)


def _fmt(value: float | None, pct: bool = False) -> str:
    if value is None:
        return "-"
    return f"{100 * value:.1f}%" if pct else f"{value:.3f}"


def _interval(ci: Any, pct: bool = False) -> str:
    if not ci:
        return "-"
    return f"[{_fmt(ci[0], pct)}, {_fmt(ci[1], pct)}]"


def print_table(rows: list[dict[str, Any]]) -> None:
    """Table 2 on stderr: TR and EI with intervals, exclusions, frames, errors."""
    note(
        f"{'planner':<13} {'TR':>6} {'TR 95% CI':>16} {'EI':>7} {'EI 95% CI':>18} "
        f"{'EI excl':>7} {'frames':>7} {'errors':>6}"
    )
    for r in rows:
        note(
            f"{r['planner']:<13} {_fmt(r['transport_rate']):>6} {_interval(r['ci95']):>16} "
            f"{_fmt(r['ei'], True):>7} {_interval(r['ei_ci95'], True):>18} "
            f"{r['ei_excluded']:>7} {r['frames_mean']:>7.0f} {r['errors']:>6}"
        )


def handle(args: argparse.Namespace) -> int:
    """Run the experiment the flags describe; exit 0 when every episode has a record."""
    if args.resume and not args.out:
        raise InputError("--resume: needs --out DIR (the run to continue)")
    if args.plot and not args.out:
        raise InputError("--plot: needs --out DIR (where the plots go)")
    task = TransportTask(
        episodes=args.episodes,
        generated=args.generated,
        seed=args.seed,
        prune=args.prune or None,
        max_decisions=args.max_decisions,
    )
    planners = list(PLANNERS) if args.planner == "all" else [args.planner]
    if "game-llm" in planners and not args.prune:
        note(
            "note: --prune 0 scores every pair (up to ~20 x 20 = 400 numbers per decision); "
            "answers that do not fit the 1024-token budget are re-asked and may end episodes"
        )
    out = Path(args.out) if args.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    clients: list[Any] = []

    def client_factory(planner: str) -> Any:
        client = client_from_args(args, run_dir=out / planner if out is not None else None)
        clients.append(client)
        return client

    from gamellm.experiments.transport_runner import run_experiment

    rows, records = run_experiment(
        task,
        planners,
        client_factory=client_factory if any(p in LLM_PLANNERS for p in planners) else None,
        llm_spec=args.model,
        out=out,
        resume=args.resume,
        workers=args.workers,
    )
    print_table(rows)
    for client in clients:
        report_llm(client)
    if args.plot and out is not None:
        from gamellm.experiments.transport_plots import plot_run

        for path in plot_run(records, out / "plots"):
            note(f"plot: {path}")
    errors = sum(r["errors"] for r in rows)
    if errors:
        first = next(
            rec["message"] for recs in records.values() for rec in recs if rec["outcome"] == "error"
        )
        note(f"{errors} episode(s) ended in an error (first: {first})")
    if args.json:
        objects = [{k: r[k] for k in JSON_KEYS} for r in rows]
        if args.planner == "all":
            emit_json({"planner": "all", "episodes": task.n_episodes, "planners": objects})
        else:
            emit_json(objects[0])
    return 0
