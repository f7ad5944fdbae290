"""The cost-tuning loop for driving games (paper §3.1.1, §4.1), closed by a person or a checker.

Each round: a tuner proposes every player's parameters (the two-stage LLM tuner, or the non-LLM
baseline), the game is solved with them, the behaviour is summarised and checked against the
scenario's `expect:` block, the round's files are written, and feedback is obtained — from a
person (`HumanFeedback`-like callables) or automatically from the check. The loop ends when the
feedback accepts, says stop, or the round cap is reached. A model that never gives valid output
stops the run with a clear message (status "failed"); everything written so far stays on disk and
`resume=True` continues from the last finished round.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from gamellm.design.tuning.expectations import Condition, check_expectation, parse_expectation
from gamellm.design.tuning.plots import plot_param_evolution, plot_round
from gamellm.design.tuning.rundir import RoundRecord, RunDir
from gamellm.design.tuning.scene import motion_of
from gamellm.errors import InputError, RunError
from gamellm.games.trajectory import TrajectoryGame, solve_game, summarize_behaviour
from gamellm.llm import LLMOutputError

ACCEPT, RETRY, STOP = "accept", "retry", "stop"
SOLVE_KEYS = (
    "success",
    "status",
    "message",
    "outer_iterations",
    "inner_iterations",
    "solve_ms",
    "max_violation",
)


@dataclass(frozen=True)
class Feedback:
    """The verdict on a round: accept it, stop the run, or retry with this text."""

    decision: str
    text: str = ""


FeedbackFn = Callable[[RoundRecord], Feedback]


class Tuner(Protocol):
    name: str

    def propose(self, history: list[RoundRecord]) -> Any: ...

    def observe(self, record: RoundRecord) -> None: ...


@dataclass
class TuneResult:
    """The outcome of a tuning run (`as_dict` is the `--json` object without `llm`)."""

    rounds: int
    success: bool
    accepted: bool
    status: str  # "met", "accepted", "stopped", "exhausted", "failed"
    message: str
    out_dir: Path
    records: list[RoundRecord] = field(default_factory=list)

    @property
    def params(self) -> list[dict[str, Any]]:
        return [r.params for r in self.records]

    def as_dict(self) -> dict[str, Any]:
        return {
            "rounds": self.rounds,
            "success": self.success,
            "accepted": self.accepted,
            "status": self.status,
            "message": self.message,
            "out": str(self.out_dir),
            "params": self.params,
            "history": [
                {
                    "round": r.round,
                    "solved": bool(r.solve.get("success")),
                    "expectation_met": r.expectation_met,
                    "margin": (r.check or {}).get("margin"),
                    "decision": r.decision,
                    "feedback": r.feedback,
                }
                for r in self.records
            ],
        }


def scenario_goal(scenario: Any, goal: str | None) -> str:
    """The goal text: the one given, else the scenario's `goal`; InputError if neither."""
    text = goal if goal is not None else scenario.raw.get("goal")
    if not isinstance(text, str) or not text.strip():
        raise InputError("--goal: missing, and the scenario has no `goal` text")
    return " ".join(text.split())


def scenario_expectation(scenario: Any) -> list[Condition]:
    """The scenario's parsed `expect:` block (empty if it has none)."""
    return parse_expectation(scenario.raw.get("expect"), scenario.players, scenario.road.lanes)


def auto_feedback(record: RoundRecord) -> Feedback:
    """Automatic feedback: accept when the expectation holds, else say what went wrong."""
    if record.check is None:
        raise InputError("--feedback auto: the scenario has no `expect:` block to check against")
    if record.check.get("ok"):
        return Feedback(ACCEPT, str(record.check.get("feedback", "")))
    return Feedback(RETRY, str(record.check.get("feedback", "")))


def _solve_summary(result: Any) -> dict[str, Any]:
    data = result.as_dict() if hasattr(result, "as_dict") else {}
    out = {key: data.get(key, getattr(result, key, None)) for key in SOLVE_KEYS}
    out["success"] = bool(out["success"])
    return out


def _summary_of(result: Any, scenario: Any) -> tuple[dict[str, Any], str]:
    try:
        summary = summarize_behaviour(result, scenario)
    except (ValueError, KeyError, IndexError) as exc:  # no usable trajectories
        return {}, f"No behaviour summary: {exc}"
    return summary.as_dict(), summary.text()


def tune(
    scenario: Any,
    tuner: Tuner,
    out_dir: str | Path,
    *,
    goal: str,
    rounds: int = 4,
    feedback: FeedbackFn = auto_feedback,
    feedback_mode: str = "auto",
    resume: bool = False,
    settings: dict[str, Any] | None = None,
    on_round: Callable[[RoundRecord], None] | None = None,
) -> TuneResult:
    """Run the tuning loop up to `rounds` rounds, writing every round to `out_dir`.

    `settings` (model spec, seed, temperature) join the scenario, goal and tuner in the run's
    fingerprint: a resume with other values is refused.
    """
    if rounds < 1:
        raise InputError("--rounds: must be at least 1")
    conditions = scenario_expectation(scenario)
    if feedback_mode == "auto" and not conditions:
        raise InputError("--feedback auto: the scenario has no `expect:` block to check against")
    run = RunDir(out_dir)
    # What decides the results must match on --resume; how the rounds are judged and capped
    # may change (a person may take over from the automatic check, or allow more rounds).
    fingerprint = {"scenario": scenario.name, "goal": goal, "tuner": tuner.name, **(settings or {})}
    recorded = {
        "scenario_source": scenario.source,
        "feedback": feedback_mode,
        "rounds": rounds,
        "expect": [c.describe() for c in conditions],
    }
    stored = run.create(fingerprint, recorded, resume=resume)
    records = run.read_history() if resume else []
    for record in records:
        if record.decision is not None:
            tuner.observe(record)
    if resume and stored.get("status") in ("met", "accepted", "stopped"):
        return _finish(run, records, stored["status"], stored.get("message", ""), conditions)
    run.update_run(status="running", rounds=rounds, feedback=feedback_mode)
    game = TrajectoryGame(scenario)
    # A round written but interrupted before its feedback: obtain the feedback now.
    if records and records[-1].decision is None:
        verdict = _give_feedback(run, scenario, records, records[-1], feedback, tuner)
        if verdict is not None:
            return _finish(run, records, *verdict, conditions)
    warm: Any = None  # the last solved result, for warm-started retries
    while len(records) < rounds:
        number = len(records) + 1
        round_started, cpu_started = time.perf_counter(), time.process_time()
        try:
            proposal = tuner.propose(records)
        except (LLMOutputError, RunError) as exc:
            # The model never answered validly (or the call budget / server ran out): stop here,
            # keep every finished round on disk, report it as a failed run.
            what = (
                "the model gave no usable answer" if isinstance(exc, LLMOutputError) else "stopped"
            )
            message = (
                f"round {number}: {what}: {_one_line(exc)}; finished rounds are kept in {run.root}"
            )
            return _finish(run, records, "failed", message, conditions)
        record, solved = _play_round(run, scenario, game, conditions, number, proposal, warm)
        warm = solved if solved is not None else warm
        # Seconds for the whole round: proposal (model calls), solve, summary, files, plot.
        record.timing["round_s"] = round(time.perf_counter() - round_started, 4)
        # CPU seconds of this process (all threads): the work, whatever else loads the machine.
        record.timing["cpu_s"] = round(time.process_time() - cpu_started, 4)
        records.append(record)
        run.write_history(records)
        if on_round is not None:
            on_round(record)
        verdict = _give_feedback(run, scenario, records, record, feedback, tuner)
        if verdict is not None:
            return _finish(run, records, *verdict, conditions)
    met = bool(records and records[-1].expectation_met)
    status = "met" if met else "exhausted"
    return _finish(run, records, status, f"{len(records)} round(s) played", conditions)


def _play_round(
    run: RunDir,
    scenario: Any,
    game: Any,
    conditions: list[Condition],
    number: int,
    proposal: Any,
    warm: Any = None,
) -> tuple[RoundRecord, Any]:
    """Solve with the proposal, summarise, check, write the round's files and plot."""
    started = time.perf_counter()
    result = solve_game(game, params=proposal.params)
    warm_started = False
    if not getattr(result, "success", False) and warm is not None:
        # A cold start can miss an equilibrium that a nearby solution leads to: retry once from
        # the last round that solved (the solver's warm start; parameters are unchanged).
        retry = solve_game(game, params=proposal.params, warm_start=warm)
        if getattr(retry, "success", False):
            result, warm_started = retry, True
    summary, summary_text = _summary_of(result, scenario)
    solved = bool(getattr(result, "success", False))
    motion = motion_of(result, scenario) if getattr(result, "states", None) else None
    check = check_expectation(conditions, motion, solved, str(getattr(result, "message", "")))
    record = RoundRecord(
        round=number,
        params=proposal.params,
        solve={**_solve_summary(result), "warm_started": warm_started},
        summary=summary,
        summary_text=summary_text,
        check=check.as_dict() if conditions else None,
        description=proposal.description,
        description_slots=proposal.description_slots,
        llm=dict(proposal.llm),
    )
    folder = run.write_round(record, result.as_dict() if hasattr(result, "as_dict") else {})
    if motion is not None:
        title = f"{scenario.name}, round {number}: " + (
            "expectation met" if record.expectation_met else summary_text.split(".")[0]
        )
        plot_round(scenario, motion.states, folder / "trajectories.png", title[:120])
    record.timing["solve_and_write_s"] = round(time.perf_counter() - started, 4)
    return record, (result if solved else None)


def _give_feedback(
    run: RunDir,
    scenario: Any,
    records: list[RoundRecord],
    record: RoundRecord,
    feedback: FeedbackFn,
    tuner: Tuner,
) -> tuple[str, str] | None:
    """Ask for the verdict on a round, record it, redraw the evolution plot; None = go on."""
    verdict = feedback(record)
    if verdict.decision not in (ACCEPT, RETRY, STOP):
        raise ValueError(
            f"feedback decision must be accept, retry or stop, not {verdict.decision!r}"
        )
    record.decision, record.feedback = verdict.decision, verdict.text
    run.write_feedback(record)
    run.write_history(records)
    plot_param_evolution(scenario, [r.params for r in records], run.evolution_plot)
    tuner.observe(record)
    if verdict.decision == ACCEPT:
        return (
            "met" if record.expectation_met else "accepted"
        ), f"accepted at round {record.round}"
    if verdict.decision == STOP:
        return "stopped", f"stopped by feedback at round {record.round}"
    return None


def _finish(
    run: RunDir,
    records: list[RoundRecord],
    status: str,
    message: str,
    conditions: list[Condition],
) -> TuneResult:
    last = records[-1] if records else None
    met = bool(last and last.expectation_met)
    accepted = bool(last and last.decision == ACCEPT)
    success = met if conditions else accepted
    run.update_run(status=status, message=message, success=success, rounds_played=len(records))
    return TuneResult(len(records), success, accepted, status, message, run.root, records)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
