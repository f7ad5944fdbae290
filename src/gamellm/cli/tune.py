"""`gamellm tune SCENARIO`: an LLM designs every car's cost parameters, round after round.

Feedback comes from a person at the terminal (`--feedback human`, the default: an empty line or
`ok` accepts, `quit` stops, anything else goes to the model) or from the scenario's `expect:`
block (`--feedback auto`); without a terminal nobody can answer, so `--feedback human` is
refused there. Every round is written to the run folder (`--out`) as it finishes, and its line
on stderr names the conditions that failed; `--resume` continues an interrupted run. `--json`
prints one object on stdout. Exit 1 when the goal was not met within the rounds.

`gamellm tune --suite SUITE` tunes every scenario of a suite with automatic feedback and
reports success with its interval, and where an LLM's answers fail (`tune_suite`); `--compare
DIR_A DIR_B` pairs two finished suite runs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from gamellm.argtypes import int_at_least, int_between, temperature
from gamellm.cli._llm_args import add_llm_arguments, client_from_args, llm_totals, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.cli.tune_suite import handle_compare, handle_suite
from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import (
    ACCEPT,
    RETRY,
    STOP,
    Feedback,
    TuneResult,
    auto_feedback,
    scenario_expectation,
    scenario_goal,
    tune,
)
from gamellm.design.tuning.rundir import RoundRecord
from gamellm.errors import InputError
from gamellm.games.trajectory import load_scenario
from gamellm.llm import resolve_spec
from gamellm.runfolder import make_folder

DESCRIPTION = """\
An LLM designs every car's cost parameters, round after round.

Feedback comes from a person at the terminal (--feedback human, the default: an empty line or
"ok" accepts, "quit" stops, anything else goes to the model) or from the scenario's expect:
block (--feedback auto); without a terminal no person can answer, so use --feedback auto there.
Every round is written to the run folder (--out) as it finishes; --resume continues an
interrupted run (with a higher --rounds, one that ran out of rounds). Exit 1 when the goal was
not met within the rounds.

--suite SUITE tunes every scenario of a suite (drive-suite, drive-suite:heldout,
drive-suite:tuning, or a suite file) with automatic feedback, into one run folder, and reports
the success rate with its Wilson interval, rounds to success, calls and tokens per scenario,
and for an LLM the stage-1 accuracy, stage-2 consistency and stage-2-alone success; --tuner
graded --corrupt K is the reference row. --compare DIR_A DIR_B pairs two finished suite runs
(McNemar)."""


def register(subparsers: Any) -> None:
    """Add the `tune` sub-command."""
    parser = subparsers.add_parser(
        "tune",
        help="let an LLM tune the cost parameters of a driving game, with feedback rounds",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs="?",
        default=None,
        help="shipped scenario name or YAML path (or --suite, or --compare)",
    )
    parser.add_argument(
        "--suite",
        metavar="SUITE",
        default=None,
        help="tune every scenario of a suite with automatic feedback: drive-suite, "
        "drive-suite:heldout, drive-suite:tuning, or a suite file's path (PATH[:PART])",
    )
    parser.add_argument(
        "--compare",
        nargs=2,
        metavar=("DIR_A", "DIR_B"),
        default=None,
        help="compare two finished suite runs paired on their scenarios (McNemar)",
    )
    parser.add_argument(
        "--goal",
        metavar="TEXT",
        default=None,
        help="the wanted behaviour (default: the scenario's goal)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="run folder (default: runs/tune-SCENARIO-TIME)",
    )
    parser.add_argument(
        "--rounds",
        type=int_between(1, 100, "rounds"),
        default=8,
        metavar="N",
        help="round cap (default 8)",
    )
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="sampling seed")
    parser.add_argument(
        "--temperature",
        type=temperature,
        default=0.0,
        metavar="T",
        help="sampling temperature (default 0: deterministic)",
    )
    parser.add_argument("--resume", action="store_true", help="continue the run in --out")
    parser.add_argument(
        "--feedback",
        choices=("human", "auto"),
        default=None,
        help="who judges each round: a person (default) or the scenario's expect block "
        "(always, with --suite)",
    )
    parser.add_argument(
        "--tuner",
        choices=("llm", "baseline", "graded"),
        default="llm",
        help="the LLM two-stage tuner (default), the non-LLM coordinate search, or (with "
        "--suite) the graded reference row: ground truth and the template's parameters with "
        "--corrupt K fields spoiled",
    )
    parser.add_argument(
        "--corrupt",
        type=int_between(0, 8, "corrupt"),
        default=None,
        metavar="K",
        help="--tuner graded: how many fields of the template's parameters to spoil (default 0)",
    )
    parser.add_argument(
        "--workers",
        type=int_at_least(1, "workers"),
        default=1,
        metavar="K",
        help="--suite: scenarios tuned at once (threads sharing the model client; default 1)",
    )
    parser.add_argument(
        "--no-stage2-alone",
        action="store_true",
        help="--suite --tuner llm: skip the second pass that hands stage 2 the ground truth",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_llm_arguments(parser)
    parser.set_defaults(func=handle)


def human_feedback(stdin: TextIO = sys.stdin, stderr: TextIO = sys.stderr) -> Any:
    """Feedback from a person: the round is shown on stderr, one line is read from stdin."""

    def ask(record: RoundRecord) -> Feedback:
        print(f"\n--- round {record.round} ---", file=stderr)
        print(record.summary_text, file=stderr)
        if record.check is not None:
            print("check: " + str(record.check.get("feedback", "")), file=stderr)
        print(
            "Feedback (empty line or 'ok' accepts, 'quit' stops, anything else is sent to the "
            "model): ",
            end="",
            file=stderr,
            flush=True,
        )
        try:
            line = stdin.readline()
        except (OSError, ValueError):  # no usable input stream: nobody is there to judge
            line = ""
        if line == "":  # end of input: nobody is there to judge further rounds
            return Feedback(STOP, "end of input")
        text = line.strip()
        if text.lower() in ("", "ok"):
            return Feedback(ACCEPT, text)
        if text.lower() in ("quit", "q", "exit", "stop"):
            return Feedback(STOP, text)
        return Feedback(RETRY, text)

    return ask


NO_PERSON = (
    "--feedback human: no person can answer here (standard input is not a terminal); run it "
    "automatically with --feedback auto (the scenario's expect: block judges each round)"
)


def failed_conditions(record: RoundRecord) -> list[str]:
    """The names of the conditions of the scenario's expectation that `record` missed."""
    conditions = (record.check or {}).get("conditions") or []
    return [str(c.get("name")) for c in conditions if not c.get("ok")]


def round_line(record: RoundRecord) -> str:
    """One round for people: solved or not, and which conditions failed."""
    if record.expectation_met:
        state = "goal met"
    else:
        state = "solved" if record.solve.get("success") else "not solved"
        failed = failed_conditions(record)
        if failed:
            state += "; failed: " + ", ".join(failed)
    return f"round {record.round}: {state}"


def _default_out(scenario_name: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return Path("runs") / f"tune-{scenario_name}-{stamp}"


def handle(args: argparse.Namespace) -> int:
    """Run the tuning loop as the flags say: exit 0 when the goal was met or a person accepted
    a round (or stopped the run), 1 when the model failed or the rounds ran out first."""
    given = [name for name in ("scenario", "suite", "compare") if getattr(args, name)]
    if len(given) != 1:
        raise InputError(
            "tune: give exactly one of SCENARIO, --suite SUITE or --compare DIR_A DIR_B"
            + (f" (got {', '.join(given)})" if given else "")
        )
    if args.compare is not None:
        return handle_compare(args)
    if args.suite is not None:
        return handle_suite(args)
    if args.tuner == "graded":
        raise InputError("--tuner graded: needs a suite's ground truth; use it with --suite")
    only_suite = (
        ("--corrupt", args.corrupt is not None),
        ("--workers", args.workers != 1),
        ("--no-stage2-alone", args.no_stage2_alone),
    )
    for flag, value in only_suite:
        if value:
            raise InputError(f"{flag}: only with --suite")
    if args.feedback is None:
        args.feedback = "human"
    if args.resume and args.out is None:
        raise InputError("--resume: needs --out DIR naming the run to continue")
    scenario = load_scenario(args.scenario)
    goal = scenario_goal(scenario, args.goal)
    out = Path(args.out) if args.out is not None else _default_out(scenario.name)
    client = None
    if args.tuner != "llm" and args.temperature != 0.0:
        raise InputError("--temperature: the baseline tuner does not sample; it is for --tuner llm")
    if args.feedback == "human" and not person_can_answer(sys.stdin):
        scenario_expectation(scenario)  # a mistake in the file is named first
        raise InputError(NO_PERSON)
    if args.tuner == "llm":
        make_folder(out, "--out")
        client = client_from_args(args, run_dir=out)
        tuner: Any = LLMTuner(client, scenario, goal, temperature=args.temperature, seed=args.seed)
    else:
        tuner = BaselineTuner(scenario, seed=0 if args.seed is None else args.seed)
    feedback = auto_feedback if args.feedback == "auto" else human_feedback()

    def progress(record: RoundRecord) -> None:
        note(f"{round_line(record)}; files in {out / f'round_{record.round:02d}'}")

    settings = {
        "model": resolve_spec(args.model) if client is not None else None,
        "seed": args.seed,
        "temperature": args.temperature,
    }
    result = tune(
        scenario,
        tuner,
        out,
        goal=goal,
        rounds=args.rounds,
        feedback=feedback,
        feedback_mode=args.feedback,
        resume=args.resume,
        settings=settings,
        on_round=progress,
    )
    if client is not None:
        report_llm(client)
    note(
        f"tune {scenario.name}: {result.status} after {result.rounds} round(s); "
        + _outcome(result, out)
    )
    if args.json:
        payload = result.as_dict()
        payload["llm"] = llm_totals(client) if client is not None else None
        emit_json(payload)
    return 1 if result.status in ("failed", "exhausted") else 0


def _outcome(result: TuneResult, out: Path) -> str:
    """How the run ended, for the last line; a run out of rounds says what failed and how to go
    on."""
    if result.status != "exhausted" or not result.records:
        return f"success={result.success}; {result.message}"
    last = result.records[-1]
    failed = ", ".join(failed_conditions(last)) or "the game did not solve"
    return (
        f"the goal was not met (round {last.round} failed: {failed}); "
        f"--resume --out {out} --rounds N with N above {result.rounds} goes on"
    )


def person_can_answer(stream: TextIO) -> bool:
    """Whether `stream` is a terminal a person types into (a closed or missing stream: no)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


__all__ = [
    "ACCEPT",
    "RETRY",
    "STOP",
    "failed_conditions",
    "handle",
    "human_feedback",
    "person_can_answer",
    "register",
    "round_line",
]
