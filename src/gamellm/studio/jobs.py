"""The tuning page's three actions as jobs on a `LiveRun`: design, a person's edit, feedback.

Each checks what it can at once (422 naming the field, 409 when the run is busy or in the
wrong state), then runs its steps of the `TuningSession` in the run's job thread, publishing
the rounds as soon as a round is solved and drawing its PNG afterwards, so the page can draw the
round before matplotlib has finished. A failed model call ends the run "failed" with the
model's error as the message (the run can be designed again, as `--resume` would continue it);
an infeasible solve is a round like any other, with its solver status.
"""

from __future__ import annotations

from typing import Any

from gamellm.design.tuning.result import ACCEPT, RETRY, STOP, Feedback
from gamellm.design.tuning.schema import check_params
from gamellm.errors import InputError
from gamellm.studio.errors import StudioError, field_of
from gamellm.studio.live import LiveRun
from gamellm.studio.progress import Progress

DECISIONS = (ACCEPT, RETRY, STOP)


def _reopen(live: LiveRun, rounds: int | None) -> None:
    """Apply a new round cap; a failed or exhausted run opens again for one more round."""
    session = live.session
    result = session.result
    try:
        if rounds is not None and rounds != session.rounds:
            session.set_rounds(rounds)
        elif result is not None and result.status == "failed":
            session.set_rounds(session.rounds)
    except InputError as exc:
        raise StudioError(422, str(exc), "rounds") from None
    if not session.can_propose:
        raise StudioError(409, session.why_not())


def design(live: LiveRun, rounds: int | None = None) -> None:
    """Start a job that plays the next round: the tuner's proposal, then the solve."""
    with live.lock:
        if live.busy:
            raise StudioError(409, "busy: wait for the current step to finish")
        _reopen(live, rounds)
        live.publish()
        live.start("design", _first_stage(live), lambda progress: _design(live, progress))


def _first_stage(live: LiveRun) -> str:
    if live.client is None:
        return "the baseline picks the next parameters"
    return "stage 1 of 2: the model describes the motion"


def _design(live: LiveRun, progress: Progress) -> None:
    session = live.session
    proposal = session.propose()
    if proposal is None:  # the model gave no usable answer: the run ended "failed"
        assert session.result is not None
        live.error = session.result.message
        session.draw()  # an evolution plot left from the feedback before
        return
    progress.set("solving the game")
    session.play(proposal, draw=False)
    live.publish()  # the page draws the round now
    live.await_delivery()
    progress.set("drawing the round's figure")
    session.draw()
    session.run.write_history(session.records)


def edit(live: LiveRun, params: Any) -> None:
    """Check a person's parameters at once (422 naming the field), then replay the round."""
    with live.lock:
        if live.busy:
            raise StudioError(409, "busy: wait for the current step to finish")
        if live.session.pending is None or live.session.result is not None:
            raise StudioError(409, "edit: no round waits for feedback; design one first")
        try:
            checked = check_params(params, live.scenario)
        except ValueError as exc:
            message = " ".join(str(exc).split())
            raise StudioError(422, message, field_of(message)) from None
        live.start("edit", "solving with your values", lambda p: _edit(live, checked, p))


def _edit(live: LiveRun, params: dict[str, Any], progress: Progress) -> None:
    session = live.session
    session.edit(params, by="person", draw=False)
    live.publish()
    live.await_delivery()
    progress.set("drawing the round's figure")
    session.draw()
    session.run.write_history(session.records)


def feedback(live: LiveRun, decision: str, text: str, design_next: bool) -> None:
    """Record the verdict on the waiting round; a retry may go straight on to the next round."""
    if decision not in DECISIONS:
        raise StudioError(422, f"decision: must be one of {', '.join(DECISIONS)}", "decision")
    text = " ".join(text.split())
    if decision == RETRY and not text:
        raise StudioError(422, "text: say what should change for the next round", "text")
    with live.lock:
        if live.busy:
            raise StudioError(409, "busy: wait for the current step to finish")
        if live.session.pending is None or live.session.result is not None:
            raise StudioError(409, "feedback: no round waits for feedback")
        live.start(
            "feedback",
            "recording the feedback",
            lambda p: _feedback(live, Feedback(decision, text), design_next, p),
        )


def _feedback(live: LiveRun, verdict: Feedback, design_next: bool, progress: Progress) -> None:
    session = live.session
    ended = session.give_feedback(verdict, draw=False)  # the evolution plot waits (`draw`)
    live.publish()
    if ended is None and not session.can_propose:  # the round cap is reached
        session.exhaust()
        live.publish()
    elif ended is None and design_next:
        progress.set(_first_stage(live))
        _design(live, progress)  # draws the evolution plot once the new round is shown
        return
    progress.set("drawing the parameter evolution")
    session.draw()
