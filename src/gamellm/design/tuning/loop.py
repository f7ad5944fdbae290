"""The cost-tuning loop for driving games (paper §3.1.1, §4.1), closed by a person or a checker.

Each round: a tuner proposes every player's parameters (the two-stage LLM tuner, or the non-LLM
baseline), the game is solved with them, the behaviour is summarised and checked against the
scenario's `expect:` block, the round's files are written, and feedback is obtained — from a
person (`HumanFeedback`-like callables) or automatically from the check. The loop ends when the
feedback accepts, says stop, or the round cap is reached. A model that never gives valid output
stops the run with a clear message (status "failed"); everything written so far stays on disk and
`resume=True` continues from the last finished round. Each step is `TuningSession`'s (`session`),
so a run played step by step (the studio) writes the same folder as this loop.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from gamellm.design.tuning.result import ACCEPT, RETRY, STOP, Feedback, TuneResult
from gamellm.design.tuning.rundir import RoundRecord
from gamellm.design.tuning.session import SOLVE_KEYS, Tuner, TuningSession, scenario_expectation
from gamellm.errors import GameLLMError, InputError
from gamellm.runfolder import INTERRUPTED

FeedbackFn = Callable[[RoundRecord], Feedback]


def scenario_goal(scenario: Any, goal: str | None) -> str:
    """The goal text: the one given, else the scenario's `goal`; InputError if neither."""
    text = goal if goal is not None else scenario.raw.get("goal")
    if not isinstance(text, str) or not text.strip():
        raise InputError("--goal: missing, and the scenario has no `goal` text")
    return " ".join(text.split())


def auto_feedback(record: RoundRecord) -> Feedback:
    """Automatic feedback: accept when the expectation holds, else say what went wrong."""
    if record.check is None:
        raise InputError("--feedback auto: the scenario has no `expect:` block to check against")
    if record.check.get("ok"):
        return Feedback(ACCEPT, str(record.check.get("feedback", "")))
    return Feedback(RETRY, str(record.check.get("feedback", "")))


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
    plots: bool = True,
) -> TuneResult:
    """Run the tuning loop up to `rounds` rounds, writing every round to `out_dir`.

    `settings` (model spec, seed, temperature) join the scenario, goal and tuner in the run's
    fingerprint: a resume with other values is refused. The loop is `TuningSession`'s steps:
    propose, play, feedback, until the feedback ends the run or the rounds run out.
    `plots=False` leaves out the PNG files.
    """
    session = TuningSession(
        scenario,
        tuner,
        out_dir,
        goal=goal,
        rounds=rounds,
        feedback_mode=feedback_mode,
        resume=resume,
        settings=settings,
        plots=plots,
    )
    if session.result is not None:  # a resumed run that had already ended
        return session.result
    try:
        return _play(session, feedback, on_round)
    except GameLLMError as exc:  # e.g. a server that cannot be reached: resumable
        if session.result is None:
            session.run.update_run(status="failed", message=str(exc))
        raise
    except BaseException as exc:  # Ctrl-C, SIGTERM (as the CLI raises it), or a bug
        if session.result is None:
            what = str(exc) if isinstance(exc, KeyboardInterrupt) else type(exc).__name__
            session.run.update_run(
                status=INTERRUPTED,
                message=f"{what or 'interrupted (Ctrl-C)'}; --resume continues",
            )
        raise


def _play(
    session: TuningSession,
    feedback: FeedbackFn,
    on_round: Callable[[RoundRecord], None] | None,
) -> TuneResult:
    """The rounds of an open session, until the feedback ends the run or the rounds run out."""
    # A round written but interrupted before its feedback: obtain the feedback now.
    pending = session.pending
    if pending is not None:
        ended = session.give_feedback(feedback(pending))
        if ended is not None:
            return ended
    while session.can_propose:
        proposal = session.propose()
        if proposal is None:  # the model never answered validly: the run failed
            assert session.result is not None
            return session.result
        record = session.play(proposal)
        if on_round is not None:
            on_round(record)
        ended = session.give_feedback(feedback(record))
        if ended is not None:
            return ended
    return session.exhaust()


__all__ = [
    "ACCEPT",
    "RETRY",
    "SOLVE_KEYS",
    "STOP",
    "Feedback",
    "FeedbackFn",
    "TuneResult",
    "auto_feedback",
    "scenario_expectation",
    "scenario_goal",
    "tune",
]
