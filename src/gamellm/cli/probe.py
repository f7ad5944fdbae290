"""`gamellm probe`: how good a model is as a game designer, from a decision bank, in minutes::

    gamellm probe --task poacher|transport --model SPEC [--bank FILE] [--decisions N]
        [--scoring greedy|expected] [--votes K --temperature T] [--scores team|per-player|factored]
        [--concept C] [--json] [--out DIR] [--resume]
    gamellm probe --task T --noise SIGMA [--position-bias B] ...   (the graded designer)
    gamellm probe build --task T [--decisions N] [--seed S] [--samples R] --out BANK

The figures go to stderr as a table; with `--json` stdout holds exactly one object (the probe
summary: `task`, `decisions`, and each figure as {"value", "ci95", "n"}).
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from gamellm.argtypes import int_at_least
from gamellm.cli._llm_args import add_llm_arguments, client_from_args, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.cli._parser import Parser
from gamellm.errors import InputError
from gamellm.harness.bank import BANK_SEED, build_bank, load_bank, write_bank
from gamellm.harness.probe import ProbeSummary, run_probe
from gamellm.harness.registry import get_task, task_names
from gamellm.harness.task import Task
from gamellm.knobs import Knobs, add_flags, from_flags, knob_fields
from gamellm.llm import parse_spec, resolve_spec
from gamellm.planners import DesignOptions
from gamellm.runfolder import make_folder

#: figures of the table, in order: key, heading
FIGURES = (
    ("rank_agreement", "rank agreement (ρ)"),
    ("game_regret", "game regret"),
    ("direct_regret", "direct regret"),
    ("game_minus_direct", "game − direct"),
    ("tied_fraction", "tied cells"),
    ("position_bias", "position bias (ρ)"),
    ("invalid_fraction", "invalid answers"),
    ("scores_per_decision", "scores / decision"),
    ("calls_per_decision", "calls / decision"),
    ("tokens_per_decision", "tokens / decision"),
)


def _bank_tasks() -> list[str]:
    out = []
    for name in task_names():
        try:
            if get_task(name).has_reference:
                out.append(name)
        except InputError:
            continue
    return out


def register(subparsers: Any) -> None:
    """Add the `probe` command (and its `build` action)."""
    parser = subparsers.add_parser(
        "probe",
        help="score a model as a game designer on a decision bank (minutes, not episodes)",
        description="At each state of a decision bank, ask the model for the payoff table "
        "(game-llm) and for its direct choice (direct-llm), and score both against the "
        "state's reference values: rank agreement, regrets, ties, position bias, invalid "
        "answers and cost, each with a 95 % bootstrap interval. --noise SIGMA probes the "
        "graded designer instead of a model. 'gamellm probe build' builds a bank.",
    )
    parser.add_argument(
        "action",
        nargs="?",
        choices=["build"],
        default=None,
        help="build: build a decision bank (into --out BANK) instead of probing",
    )
    parser.add_argument(
        "--task", required=True, metavar="TASK", help="the task: poacher or transport"
    )
    parser.add_argument(
        "--bank", metavar="FILE", default=None, help="the bank (default: the task's shipped one)"
    )
    parser.add_argument(
        "--decisions",
        type=int_at_least(1, "decisions"),
        default=None,
        metavar="N",
        help="probe: the first N states of the bank (default all); build: states to keep "
        "(default 200)",
    )
    parser.add_argument(
        "--seed",
        type=int_at_least(0, "seed"),
        default=BANK_SEED,
        metavar="S",
        help=f"build: the seed of the first episode (default {BANK_SEED})",
    )
    parser.add_argument(
        "--samples",
        type=int_at_least(1, "samples"),
        default=None,
        metavar="R",
        help="build: rollouts per reference value (default: the task's R)",
    )
    parser.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="build: one of the task's own options, as its episodes command's --NAME VALUE "
        "(e.g. team=responder,responder,drone for poacher, agents=3 for transport); "
        "repeatable; the bank records them",
    )
    design = parser.add_argument_group("game design (as in the episodes commands)")
    add_flags(design, DesignOptions())
    for action in design._group_actions:  # the task's defaults apply unless a flag is given
        action.default = argparse.SUPPRESS
        action.help = (action.help or "").replace("%(default)s", "the task's")
        action.help = action.help.replace("%(default)g", "the task's")
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="probe: run folder (run.json, decisions.jsonl, answers.jsonl, summary.json, "
        "transcript.jsonl); build: the bank file to write (.json or .json.gz)",
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue the probe in --out (same arguments)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_llm_arguments(parser)
    parser.set_defaults(func=run)


def _task(name: str) -> Task:
    known = _bank_tasks()
    if name not in known:
        raise InputError(
            f"--task: {name!r} has no decision banks (choose from {', '.join(known) or 'none'})"
        )
    return get_task(name)


def _given_design(args: argparse.Namespace) -> list[str]:
    return [
        knob.flag for _, knob in knob_fields(DesignOptions).values() if hasattr(args, knob.dest)
    ]


class _OptionParser(Parser):
    """The task's own flags, parsed from `--option NAME=VALUE`: a mistake is an InputError."""

    def error(self, message: str) -> NoReturn:
        message = re.sub(r"^argument ([^:]+): ", r"\1: ", message)
        raise InputError(f"--option {message.removeprefix('--')}")


def bank_task_options(task: Task, given: Sequence[str]) -> Any:
    """The options a bank's episodes play: the task's bank options with each `NAME=VALUE` of
    `given` applied as its episodes command's flag `--NAME VALUE` would be."""
    defaults = task.bank_options()
    if not given:
        return defaults
    if not isinstance(defaults, Knobs):
        raise InputError(f"--option: the task {task.name} has no options to set")
    sub = _OptionParser(prog="--option", add_help=False)
    add_flags(sub, defaults)
    argv: list[str] = []
    for item in given:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise InputError(f"--option {item!r}: expected NAME=VALUE")
        argv += [f"--{name}", value]
    parsed, extra = sub.parse_known_args(argv)
    if extra:
        known = sorted(a.option_strings[0][2:] for a in sub._actions if a.option_strings)
        raise InputError(
            f"--option {extra[0][2:]}: not an option of the task {task.name} (choose from "
            f"{', '.join(known)})"
        )
    try:
        return from_flags(defaults, parsed)
    except InputError as exc:  # "--team: ..." as the episodes command says it
        raise InputError(f"--option {str(exc).removeprefix('--')}") from None


def run(args: argparse.Namespace) -> int:
    task = _task(args.task)
    if args.action == "build":
        return _build(task, args)
    return _probe(task, args)


def _build(task: Task, args: argparse.Namespace) -> int:
    wrong = [
        flag
        for flag, given in (
            ("--bank", args.bank is not None),
            ("--model", args.model is not None),
            ("--resume", args.resume),
            *((flag, True) for flag in _given_design(args)),
        )
        if given
    ]
    if wrong:
        raise InputError(f"{wrong[0]}: not an option of 'gamellm probe build'")
    if args.out is None:
        raise InputError("probe build: needs --out BANK (the file to write, .json or .json.gz)")
    out = Path(args.out)
    if out.exists() and out.is_dir():
        raise InputError(f"--out {out}: is a folder; give the bank's file name")
    decisions = args.decisions or 200
    samples = args.samples or task.reference_samples
    command = (
        f"gamellm probe build --task {task.name} --decisions {decisions} --seed {args.seed}"
        + (f" --samples {samples}" if args.samples else "")
        + "".join(f" --option {shlex.quote(item)}" for item in args.option)
        + f" --out {shlex.quote(out.name)}"
    )

    def progress(state: Any) -> None:
        print(
            f"probe build {task.name}: state {state.state + 1}/{decisions} "
            f"({state.planner}, seed {state.seed}, decision {state.decision})",
            file=sys.stderr,
        )

    options = bank_task_options(task, args.option)
    bank = build_bank(
        task, decisions, args.seed, samples, command=command, on_state=progress, options=options
    )
    path = write_bank(bank, out)
    size = path.stat().st_size
    note(
        f"bank: {path} ({len(bank.states)} states, R = {samples}, largest standard error "
        f"{bank.max_stderr:.4f}, {size / 1e6:.2f} MB, {bank.content_hash})"
    )
    if args.json:
        emit_json(
            {
                "bank": str(path),
                "task": task.name,
                "states": len(bank.states),
                "samples": samples,
                "max_stderr": bank.max_stderr,
                "bytes": size,
                "content_hash": bank.content_hash,
            }
        )
    return 0


def _format(value: Any) -> str:
    if value is None:
        return "–"
    v, (lo, hi) = value["value"], value["ci95"]
    return f"{v:.3f} [{lo:.3f}, {hi:.3f}]"


def print_summary(summary: ProbeSummary) -> None:
    """The probe's figures as a small table on stderr."""
    data = summary.model_dump(mode="json")
    who = summary.model or summary.designer
    note(f"probe {summary.task}: {who}, {summary.decisions} decisions of {summary.bank}")
    width = max(len(h) for _, h in FIGURES)
    for key, heading in FIGURES:
        note(f"  {heading.ljust(width)}  {_format(data[key])}")
    note(
        f"  {summary.no_spread} decision(s) without spread left out of ρ and the regrets; "
        f"invalid: {summary.invalid['game']} table(s), {summary.invalid['direct']} choice(s); "
        f"{summary.seconds:.1f} s ({summary.seconds_per_decision:.2f} s per decision)"
    )
    if summary.note:
        note(f"  {summary.note}")


def _model_note(spec: str) -> str:
    parsed = parse_spec(spec)
    if parsed.kind == "local" and not parsed.model:
        return (
            "the embedded SmolLM2-135M proves that the probe runs, not how well an LLM "
            "designs games (a pipeline check)"
        )
    if parsed.kind == "null":
        return f"{spec} answers from the answer format alone: a control with no judgement"
    return ""


def _probe(task: Task, args: argparse.Namespace) -> int:
    if args.samples is not None or args.seed != BANK_SEED or args.option:
        flag = "--samples" if args.samples is not None else "--seed"
        if args.option:
            flag = "--option"
        raise InputError(
            f"{flag}: only for 'gamellm probe build'"
            + (" (a probe plays the task options its bank records)" if args.option else "")
        )
    design = from_flags(task.default_design, args)
    if design.reference_samples is not None:
        raise InputError("--reference-samples: a probe reads the values its bank stores")
    graded = design.noise is not None
    if graded and args.model is not None:
        raise InputError("--noise: probes the graded designer; give --model or --noise, not both")
    if not graded and design.position_bias:
        raise InputError("--position-bias: only the graded designer (--noise SIGMA) reads it")
    bank, source = load_bank(task, args.bank)
    client = None
    model_spec = None
    if not graded:
        model_spec = resolve_spec(args.model)
        if args.out is not None:
            make_folder(Path(args.out), "--out")
        client = client_from_args(args, run_dir=args.out)

    def progress(answer: Any, done: int, total: int) -> None:
        if done == total or done % 10 == 0:
            print(f"probe {task.name}: {done}/{total} decisions", file=sys.stderr)

    try:
        result = run_probe(
            task,
            bank,
            bank_source=source,
            decisions=args.decisions,
            client=client,
            model_spec=model_spec,
            design=design,
            out_dir=args.out,
            resume=args.resume,
            on_answer=progress,
            note=_model_note(model_spec) if model_spec else "",
        )
    finally:  # the totals line, unless the run was refused before any call
        if client is not None and client.stats.as_dict()["calls"]:
            report_llm(client)
    print_summary(result.summary)
    if result.resumed:
        note(f"resumed: {result.resumed} decision(s) were already in {args.out}")
    if args.out is not None:
        note(f"run folder: {args.out} (run.json, decisions.jsonl, answers.jsonl, summary.json)")
    if args.json:
        emit_json(result.summary.model_dump(mode="json"))
    return 0
