"""A tuning run played one step at a time: propose, play, (a person's edit), feedback.

`TuningSession` owns one run folder and the order of its steps; `tune()` drives it in a loop
and the studio drives it from a web page, so both write the same folder and cannot drift:

    session = TuningSession(scenario, tuner, out, goal=goal, rounds=8, feedback_mode="human")
    proposal = session.propose()          # None: the model gave no usable answer (run failed)
    record = session.play(proposal)       # solve, summarise, check, write round_NN/
    record = session.edit(params)         # optional: a person corrects values; re-solved
    result = session.give_feedback(Feedback(RETRY, "Green should pass on the right"))

A person's edit is checked by `schema.check_params` (the bounds and schema the model's answer
must pass), replays the waiting round with the corrected values and is recorded in the round's
`edit` field (`by`, the model's `proposed` values, the `changes`). The session is not
thread-safe: its caller runs one step at a time.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol, cast

from gamellm.design.tuning.expectations import Condition, check_expectation, parse_expectation
from gamellm.design.tuning.flags import round_flags
from gamellm.design.tuning.llm_tuner import Proposal
from gamellm.design.tuning.plots import plot_param_evolution, plot_round
from gamellm.design.tuning.result import ACCEPT, RETRY, STOP, Feedback, TuneResult
from gamellm.design.tuning.rundir import RoundRecord, RunDir, Verdict
from gamellm.design.tuning.scene import motion_of
from gamellm.design.tuning.schema import check_params
from gamellm.errors import InputError, RunError
from gamellm.games.trajectory import TrajectoryGame, solve_game, summarize_behaviour
from gamellm.games.trajectory.scenario import Scenario
from gamellm.llm import LLMOutputError

SOLVE_KEYS = (
    "success",
    "status",
    "message",
    "outer_iterations",
    "inner_iterations",
    "solve_ms",
    "max_violation",
)
FINAL_STATUSES = ("met", "accepted", "stopped")
TRAJECTORY_PLOT = "trajectories.png"


def game_digest(scenario: Scenario) -> str:
    """A short digest of what decides the scenario's solved game: a resume under an edited
    scenario file is refused, whatever its name."""
    text = json.dumps(scenario.game_fields(), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


class Tuner(Protocol):
    name: str

    def propose(self, history: list[RoundRecord]) -> Any: ...

    def observe(self, record: RoundRecord) -> None: ...


def scenario_expectation(scenario: Any) -> list[Condition]:
    """The scenario's parsed `expect:` block (empty if it has none); an error names the file
    and, where the file was read, the line and column."""
    source = str(getattr(scenario, "source", "") or "")
    name = Path(source).name if source and source != "<dict>" else ""
    below = {
        path[1:]: at
        for path, at in (getattr(scenario, "positions", None) or {}).items()
        if path[:1] == ("expect",)
    }
    return parse_expectation(
        scenario.raw.get("expect"),
        scenario.players,
        scenario.road.lanes,
        f"{name}: expect" if name else "expect",
        positions=below,
    )


class TuningSession:
    """One tuning run's folder and state, advanced one step at a time (see the module)."""

    def __init__(
        self,
        scenario: Any,
        tuner: Tuner,
        out_dir: Any,
        *,
        goal: str,
        rounds: int = 4,
        feedback_mode: str = "auto",
        resume: bool = False,
        settings: dict[str, Any] | None = None,
        plots: bool = True,
    ) -> None:
        """Start the run in `out_dir`, or reopen it with `resume` (InputError as `tune()`).

        `settings` (model spec, seed, temperature) join the scenario, goal and tuner in the
        run's fingerprint: a resume with other values is refused. `plots=False` writes no
        PNG files (a suite of many runs: drawing costs more than solving).
        """
        if rounds < 1:
            raise InputError("--rounds: must be at least 1")
        self.scenario, self.tuner, self.goal = scenario, tuner, goal
        self.rounds = rounds
        self.plots = plots
        self.conditions = scenario_expectation(scenario)
        if feedback_mode == "auto" and not self.conditions:
            raise InputError(
                "--feedback auto: the scenario has no `expect:` block to check against"
            )
        self.run = RunDir(out_dir)
        # What decides the results must match on a resume; how the rounds are judged and
        # capped may change (a person may take over from the automatic check, or allow more).
        fingerprint = {
            "scenario": scenario.name,
            "game": game_digest(scenario),
            "goal": goal,
            "tuner": tuner.name,
        }
        recorded = {
            "scenario_source": scenario.source,
            "feedback": feedback_mode,
            "rounds": rounds,
            "expect": [c.describe() for c in self.conditions],
        }
        stored = self.run.create({**fingerprint, **(settings or {})}, recorded, resume=resume)
        self.records: list[RoundRecord] = self.run.read_history() if resume else []
        for record in self.records:
            if record.decision is not None:
                tuner.observe(record)
        self.result: TuneResult | None = None
        self._game: Any = None
        self._warm: Any = None  # the last solved result, for warm-started retries
        self._undrawn: tuple[RoundRecord, Any] | None = None
        self._evolution_due: int | None = None  # rounds params_evolution.png must show
        self._proposed_s = self._proposed_cpu = 0.0
        if resume and stored.get("status") in FINAL_STATUSES:
            self._finish(stored["status"], stored.get("message", ""))
        else:
            self.run.update_run(status="running", rounds=rounds, feedback=feedback_mode)

    # --- state -------------------------------------------------------------------------

    @property
    def pending(self) -> RoundRecord | None:
        """The last round when it waits for its feedback (played, not yet judged)."""
        if self.records and self.records[-1].decision is None:
            return self.records[-1]
        return None

    @property
    def can_propose(self) -> bool:
        """True while the run is open, no round waits for feedback and the cap allows one."""
        return self.result is None and self.pending is None and len(self.records) < self.rounds

    def set_rounds(self, rounds: int) -> None:
        """Change the round cap; a run that ran out of rounds (or failed) opens again, as a
        `--resume` with a higher `--rounds` does."""
        if rounds < 1:
            raise InputError("rounds: must be at least 1")
        if self.result is not None and self.result.status in FINAL_STATUSES:
            raise InputError(f"rounds: the run has ended ({self.result.status})")
        self.rounds = rounds
        if self.result is not None and len(self.records) < rounds:
            self.result = None
            self.run.update_run(status="running", rounds=rounds)
        else:
            self.run.update_run(rounds=rounds)

    # --- steps ---------------------------------------------------------------------------

    def propose(self) -> Proposal | None:
        """The tuner's next candidate; None when the model gave no usable answer (or the call
        budget or server ran out): the run then ends "failed" and `result` says why, every
        finished round staying on disk."""
        if not self.can_propose:
            raise InputError(self.why_not())
        number = len(self.records) + 1
        started, cpu = time.perf_counter(), time.process_time()
        try:
            proposal = self.tuner.propose(self.records)
        except (LLMOutputError, RunError) as exc:
            what = (
                "the model gave no usable answer" if isinstance(exc, LLMOutputError) else "stopped"
            )
            message = (
                f"round {number}: {what}: {_one_line(exc)}; finished rounds are kept in "
                f"{self.run.root}"
            )
            self._finish("failed", message)
            return None
        self._proposed_s = time.perf_counter() - started
        self._proposed_cpu = time.process_time() - cpu
        return proposal

    def play(self, proposal: Proposal, *, draw: bool = True) -> RoundRecord:
        """Solve with the proposal, summarise, check and write the round; `draw=False` leaves
        its trajectory plot to `draw()` (done at the latest before its feedback)."""
        if not self.can_propose:
            raise InputError(self.why_not())
        started, cpu = time.perf_counter(), time.process_time()
        record, motion = self._solve(len(self.records) + 1, proposal)
        self.records.append(record)
        self._undrawn = (record, motion)
        if draw:
            self.draw()
        # Seconds for the whole round: proposal (model calls), solve, summary, files, plot.
        record.timing["round_s"] = round(self._proposed_s + time.perf_counter() - started, 4)
        # CPU seconds of this process (all threads): the work, whatever else loads the machine.
        record.timing["cpu_s"] = round(self._proposed_cpu + time.process_time() - cpu, 4)
        self.run.write_history(self.records)
        return record

    def edit(self, params: Any, *, by: str = "person", draw: bool = True) -> RoundRecord:
        """Replay the waiting round with corrected parameters (ValueError naming the player and
        field when they fail the tuner's schema and bounds); recorded as `by`'s edit.
        `draw=False` leaves the new trajectory plot to `draw()`."""
        record = self.pending
        if record is None or self.result is not None:
            raise InputError("edit: no round waits for feedback; design one first")
        checked = check_params(params, self.scenario)
        proposed = record.edit["proposed"] if record.edit else record.params
        if checked == record.params:
            return record
        started, cpu = time.perf_counter(), time.process_time()
        proposal = Proposal(checked, record.description, record.description_slots, record.llm)
        replay, motion = self._solve(record.round, proposal, proposed=proposed)
        replay.edit = {"by": by, "proposed": proposed, "changes": _changes(proposed, checked)}
        replay.timing["round_s"] = round(time.perf_counter() - started, 4)
        replay.timing["cpu_s"] = round(time.process_time() - cpu, 4)
        self.records[-1] = replay
        self._undrawn = (replay, motion)
        if draw:
            self.draw()
        self.run.write_history(self.records)
        return replay

    def draw(self) -> None:
        """Write the plots not drawn yet: the last round's trajectories, the evolution plot."""
        if not self.plots:
            self._evolution_due, self._undrawn = None, None
            return
        if self._evolution_due is not None:
            judged = self.records[: self._evolution_due]
            self._evolution_due = None
            plot_param_evolution(self.scenario, [r.params for r in judged], self.run.evolution_plot)
        if self._undrawn is None:
            return
        record, motion = self._undrawn
        self._undrawn = None
        started = time.perf_counter()
        path = self.run.round_dir(record.round) / TRAJECTORY_PLOT
        if motion is None:
            path.unlink(missing_ok=True)  # an edit that no longer solves leaves no stale plot
        else:
            words = record.summary_text.split(".")[0]
            status = "expectation met" if record.expectation_met else words
            title = f"{self.scenario.name}, round {record.round}: {status}"
            plot_round(self.scenario, motion.states, path, title[:120])
        spent = time.perf_counter() - started
        record.timing["solve_and_write_s"] = round(
            record.timing.get("solve_and_write_s", 0.0) + spent, 4
        )

    def give_feedback(self, verdict: Feedback, *, draw: bool = True) -> TuneResult | None:
        """Record the verdict on the waiting round and redraw the evolution plot (`draw=False`
        leaves it to `draw()`); the run's result when it ends here (accepted or stopped)."""
        record = self.pending
        if record is None or self.result is not None:
            raise InputError("feedback: no round waits for feedback")
        if verdict.decision not in (ACCEPT, RETRY, STOP):
            raise ValueError(
                f"feedback decision must be accept, retry or stop, not {verdict.decision!r}"
            )
        self.draw()
        record.decision = cast(Verdict, verdict.decision)  # checked above, and on assignment
        record.feedback = verdict.text
        self.run.write_feedback(record)
        self.run.write_history(self.records)
        self._evolution_due = len(self.records)
        if draw:
            self.draw()
        self.tuner.observe(record)
        if verdict.decision == ACCEPT:
            status = "met" if record.expectation_met else "accepted"
            return self._finish(status, f"accepted at round {record.round}")
        if verdict.decision == STOP:
            return self._finish("stopped", f"stopped by feedback at round {record.round}")
        return None

    def exhaust(self) -> TuneResult:
        """End a run that used all its rounds: "met" if the last round met the expectation."""
        met = bool(self.records and self.records[-1].expectation_met)
        status = "met" if met else "exhausted"
        return self._finish(status, f"{len(self.records)} round(s) played")

    # --- internals -------------------------------------------------------------------------

    def why_not(self) -> str:
        """Why no round can be proposed now (the run ended, a round waits, the cap)."""
        if self.result is not None:
            return f"the run has ended ({self.result.status}): {self.result.message}"
        pending = self.pending
        if pending is not None:
            return f"round {pending.round} waits for feedback first"
        return f"the round cap ({self.rounds}) is reached; raise it to go on"

    def _solve(
        self, number: int, proposal: Proposal, proposed: Mapping[str, Any] | None = None
    ) -> tuple[RoundRecord, Any]:
        """Solve with the proposal, summarise, check, flag and write the round's files
        (`proposed`: what the tuner proposed, when a person's correction is solved)."""
        started = time.perf_counter()
        if self._game is None:
            self._game = TrajectoryGame(self.scenario)
        result = solve_game(self._game, params=proposal.params)
        warm_started = False
        if not getattr(result, "success", False) and self._warm is not None:
            # A cold start can miss an equilibrium that a nearby solution leads to: retry once
            # from the last round that solved (the solver's warm start; same parameters).
            retry = solve_game(self._game, params=proposal.params, warm_start=self._warm)
            if getattr(retry, "success", False):
                result, warm_started = retry, True
        summary, summary_text = _summary_of(result, self.scenario)
        solved = bool(getattr(result, "success", False))
        motion = motion_of(result, self.scenario) if getattr(result, "states", None) else None
        message = str(getattr(result, "message", ""))
        check = check_expectation(self.conditions, motion, solved, message)
        record = RoundRecord(
            round=number,
            params=proposal.params,
            solve={**_solve_summary(result), "warm_started": warm_started},
            summary=summary,
            summary_text=summary_text,
            check=check.as_dict() if self.conditions else None,
            description=proposal.description,
            description_slots=proposal.description_slots,
            llm=dict(proposal.llm),
        )
        previous = self.records[number - 2].as_dict() if number >= 2 else None
        answer = {
            "params": proposed if proposed is not None else proposal.params,
            "description_slots": proposal.description_slots,
        }
        record.flags = round_flags(answer, previous)
        self.run.write_round(record, result.as_dict() if hasattr(result, "as_dict") else {})
        record.timing["solve_and_write_s"] = round(time.perf_counter() - started, 4)
        if solved:
            self._warm = result
        return record, motion

    def _finish(self, status: str, message: str) -> TuneResult:
        last = self.records[-1] if self.records else None
        met = bool(last and last.expectation_met)
        accepted = bool(last and last.decision == ACCEPT)
        success = met if self.conditions else accepted
        self.run.update_run(
            status=status, message=message, success=success, rounds_played=len(self.records)
        )
        self.result = TuneResult(
            len(self.records), success, accepted, status, message, self.run.root, self.records
        )
        return self.result


def _changes(before: Mapping[str, Any], after: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every (player, field) whose value differs, with the old and new value."""
    out = []
    for player, values in after.items():
        old = before.get(player, {})
        for name in sorted(set(old) | set(values)):
            if old.get(name) != values.get(name):
                out.append(
                    {"player": player, "field": name, "from": old.get(name), "to": values.get(name)}
                )
    return out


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


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
