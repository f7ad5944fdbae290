"""`gamellm <task>`: the one episodes command, registered once for every task.

    gamellm poacher|transport|... --planner NAME|all [--episodes N] [--seed S] [--workers K]
        [--concept C] [--scores team|per-player] [--prune K] [--max-decisions N]
        [--out DIR] [--resume] [--plot] [--json] [model flags] [the task's own flags]

Episode i uses seed S + i. The task's table, progress and model totals go to stderr; with
`--json` stdout holds exactly one object: one planner's summary, or for `--planner all`
`{"planner": "all", "episodes": N, "planners": [one summary per planner], "paired": [...],
"detectable_difference": {...}}`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gamellm.cli._llm_args import add_llm_arguments, client_from_args, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.errors import InputError, RunError
from gamellm.harness import RunOptions, Task, print_table, run_experiment
from gamellm.harness.paired import paired_footer, paired_rows
from gamellm.harness.tables import Column, percent
from gamellm.knobs import add_flags, changed_flags, from_flags, knob_fields
from gamellm.llm import parse_spec, resolve_spec
from gamellm.planners import GAME_DESIGNERS, GRADED_FIELDS, DesignOptions
from gamellm.planners.graded import GRADED
from gamellm.runfolder import make_folder


def register_task_command(subparsers: Any, task: Task) -> None:
    """Add the episodes command of `task` (named after it)."""
    parser = subparsers.add_parser(
        task.name,
        help=task.help or f"{task.title or task.name} episodes",
        description=f"{task.title or task.name}: run episodes (episode i uses seed S + i) and "
        "print the task's table with 95 % intervals and the paired comparisons.",
    )
    parser.add_argument(
        "--planner",
        required=True,
        choices=[*task.all_planners(), "all"],
        help=f"'all' runs {', '.join(task.planners)} on the same seeds"
        + (
            f"; {', '.join(task.reference_planners())} only by name (reference rows)"
            if task.reference_planners()
            else ""
        ),
    )
    add_flags(
        parser,
        RunOptions(),
        helps={"episodes": f"number of episodes (default {task.default_episodes})"},
    )
    add_flags(parser.add_argument_group("game design (LLM planners)"), task.default_design)
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="run folder: run.json, episodes.jsonl, summary.json, decisions.jsonl, "
        "transcript.jsonl, plots/",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted run in --out (same arguments; more --episodes extend "
        "it); starts it if there is none",
    )
    parser.add_argument("--plot", action="store_true", help="write figures to OUT/plots/")
    parser.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object on stdout ({planner: all, planners: [...]} with --planner all)",
    )
    task.add_arguments(parser)
    add_llm_arguments(parser)
    parser.set_defaults(func=lambda args: run_episodes_command(task, args))


def table_columns(task: Task, rows: list[dict[str, Any]]) -> list[Column]:
    """The task's columns, and "tied cells" when a row designed tables (game-llm): the share of
    cells tied with their table's best, which says how much the choice was left to tie-breaks."""
    columns = list(task.table_columns())
    if any(row.get("tied_cell_fraction") is not None for row in rows):
        columns.append(
            Column("tied cells", "tied_cell_fraction", lambda v: "" if v is None else percent(v))
        )
    return columns


def reference_label(task: Task, planner: str, design: DesignOptions) -> str:
    """A planner's name in a table: reference rows say so (and the graded designer its noise)."""
    if planner not in task.reference_planners():
        return planner
    if planner == GRADED:
        bias = f", bias {design.position_bias:g}" if design.position_bias else ""
        return f"{planner} (reference, noise {design.noise:g}{bias})"
    return f"{planner} (reference)"


def model_notes(model_spec: str | None, llm_planners: list[str]) -> list[str]:
    """What the model rows mean, under the table: the embedded model's rows are a pipeline
    check, a null model's a control with no judgement."""
    if model_spec is None or not llm_planners:
        return []
    rows = ", ".join(llm_planners)
    parsed = parse_spec(model_spec)
    if parsed.kind == "local" and not parsed.model:
        return [
            f"{rows}: the embedded SmolLM2-135M proves that the pipeline runs, not how well an "
            "LLM plans (a pipeline check); for rows that measure that, point --model at a real "
            "LLM: openai:MODEL, openai:MODEL@http://HOST:PORT/v1 or anthropic:MODEL"
        ]
    if parsed.kind == "null":
        return [
            f"{rows}: {model_spec} answers from the answer format alone, a control with no "
            "judgement"
        ]
    return []


def run_episodes_command(task: Task, args: argparse.Namespace) -> int:
    """Run the episodes the flags describe; print the table (stderr) and the JSON (stdout)."""
    planners = list(task.planners) if args.planner == "all" else [args.planner]
    if args.plot and args.out is None:
        raise InputError("--plot needs --out DIR (plots go to DIR/plots/)")
    if args.resume and args.out is None:
        raise InputError("--resume needs --out DIR (the folder of the run to continue)")
    design = from_flags(task.default_design, args)
    run = from_flags(RunOptions(), args)
    if design.hints and task.hints() is None:
        raise InputError(f"--hints: {task.name} has no strategy hints")
    graded_flags = [
        knob_fields(DesignOptions)[name][1].flag
        for name in changed_flags(task.default_design, design)
        if name in GRADED_FIELDS
    ]
    if graded_flags and GRADED not in planners:
        raise InputError(f"{graded_flags[0]}: only {GRADED} reads it ({args.planner} would not)")
    if GRADED in planners and design.noise is None:
        raise InputError(f"--planner {GRADED}: needs --noise SIGMA (0: no noise)")
    if planners == [GRADED]:  # it reads the values, the noise, the concept and the order only
        if design.scores == "per-player":
            raise InputError(f"--scores per-player: {GRADED} designs a team table (or factored)")
        model_knobs = ("prune", "scoring", "votes", "temperature", "hints")
        for name in changed_flags(task.default_design, design):
            if name in model_knobs:
                flag = knob_fields(DesignOptions)[name][1].flag
                raise InputError(f"{flag}: {GRADED} asks no model, so it would ignore it")
    if not GAME_DESIGNERS.intersection(planners):
        knobs = knob_fields(DesignOptions)
        for name in changed_flags(task.default_design, design):
            knob = knobs[name][1]
            if knob.game and not knob.solvers:  # a task's game-solving planners read the rest
                raise InputError(
                    f"{knob.flag}: only game-llm designs a game, so {args.planner} would ignore it"
                )
    options = task.options_from_args(args)
    uses_llm = any(p in task.llm_planners for p in planners)
    client = None
    model_spec = None
    if uses_llm:
        model_spec = resolve_spec(args.model)
        if args.out is not None:
            make_folder(Path(args.out), "--out")
        client = client_from_args(args, run_dir=args.out)
    try:
        result = run_experiment(
            task,
            planners,
            episodes=run.episodes,
            seed=run.seed,
            options=options,
            design=design,
            client=client,
            model_spec=model_spec,
            workers=run.workers,
            out_dir=args.out,
            resume=args.resume,
            progress=True,
            max_decisions=run.max_decisions,
            plot=args.plot,
        )
    except RunError as exc:
        kept = (
            f"the finished episodes are in {args.out}; rerun with --resume to go on"
            if args.out is not None
            else "nothing was kept: give --out DIR to keep finished episodes"
        )
        raise RunError(f"{exc} ({kept})") from None
    finally:
        if client is not None:
            report_llm(client)
    episodes = result.arguments["episodes"]
    rows = [s.to_json() for s in result.summaries]
    shown = [{**row, "planner": reference_label(task, str(row["planner"]), design)} for row in rows]
    print_table(shown, table_columns(task, rows), task.table_title(episodes, args.seed))
    for line in model_notes(model_spec, [p for p in planners if p in task.llm_planners]):
        note(line)
    if result.paired:
        pair_rows, pair_columns = paired_rows(task, result.paired)
        print_table(
            pair_rows,
            pair_columns,
            "Paired on the same seeds (A vs B)",
            footer=paired_footer(task, result.detectable_difference),
        )
    if result.resumed_episodes:
        note(f"resumed: {result.resumed_episodes} episode(s) were already in {args.out}")
    failed = [r for rs in result.records.values() for r in rs if r.outcome == "error"]
    if failed:
        first = failed[0]
        note(
            f"{len(failed)} episode(s) ended in an error (first: {first.planner} episode "
            f"{first.episode}: {first.message})"
        )
    for path in result.notes:
        note(f"plot: {path}")
    if args.out is not None:
        note(
            f"run folder: {args.out} (run.json, episodes.jsonl, summary.json"
            + (", decisions.jsonl, transcript.jsonl" if uses_llm else "")
            + (", plots/" if args.plot else "")
            + ")"
        )
    if args.json:
        emit_json(result.to_json(as_all=args.planner == "all"))
    return 0
