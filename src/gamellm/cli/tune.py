"""`gamellm tune SCENARIO`: an LLM designs every car's cost parameters, round after round.

Feedback comes from a person at the terminal (`--feedback human`, the default: an empty line or
`ok` accepts, `quit` stops, anything else goes to the model) or from the scenario's `expect:`
block (`--feedback auto`). Every round is written to the run folder (`--out`) as it finishes;
`--resume` continues an interrupted run. `--json` prints one object on stdout.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from gamellm.argtypes import int_between, temperature
from gamellm.cli._llm_args import add_llm_arguments, client_from_args, llm_totals, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import (
    ACCEPT,
    RETRY,
    STOP,
    Feedback,
    auto_feedback,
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
block (--feedback auto). Every round is written to the run folder (--out) as it finishes;
--resume continues an interrupted run."""


def register(subparsers: Any) -> None:
    """Add the `tune` sub-command."""
    parser = subparsers.add_parser(
        "tune",
        help="let an LLM tune the cost parameters of a driving game, with feedback rounds",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="shipped scenario name or YAML path")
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
        default="human",
        help="who judges each round: a person (default) or the scenario's expect block",
    )
    parser.add_argument(
        "--tuner",
        choices=("llm", "baseline"),
        default="llm",
        help="the LLM two-stage tuner (default) or the non-LLM coordinate search",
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


def _default_out(scenario_name: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return Path("runs") / f"tune-{scenario_name}-{stamp}"


def handle(args: argparse.Namespace) -> int:
    """Run the tuning loop as the flags say; exit 0 when it ends normally, 1 when it failed."""
    if args.resume and args.out is None:
        raise InputError("--resume: needs --out DIR naming the run to continue")
    scenario = load_scenario(args.scenario)
    goal = scenario_goal(scenario, args.goal)
    out = Path(args.out) if args.out is not None else _default_out(scenario.name)
    client = None
    if args.tuner != "llm" and args.temperature != 0.0:
        raise InputError("--temperature: the baseline tuner does not sample; it is for --tuner llm")
    if args.tuner == "llm":
        make_folder(out, "--out")
        client = client_from_args(args, run_dir=out)
        tuner: Any = LLMTuner(client, scenario, goal, temperature=args.temperature, seed=args.seed)
    else:
        tuner = BaselineTuner(scenario, seed=0 if args.seed is None else args.seed)
    feedback = auto_feedback if args.feedback == "auto" else human_feedback()

    def progress(record: RoundRecord) -> None:
        state = (
            "met"
            if record.expectation_met
            else ("solved" if record.solve.get("success") else "unsolved")
        )
        note(f"round {record.round}: {state}; files in {out / f'round_{record.round:02d}'}")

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
        f"success={result.success}; {result.message}"
    )
    if args.json:
        payload = result.as_dict()
        payload["llm"] = llm_totals(client) if client is not None else None
        emit_json(payload)
    return 1 if result.status == "failed" else 0


__all__ = ["ACCEPT", "RETRY", "STOP", "handle", "human_feedback", "register"]
