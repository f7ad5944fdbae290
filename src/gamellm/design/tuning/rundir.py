"""The folder of a tuning run: one folder per round, written as each round finishes.

Layout (every JSON file is written atomically, so an interrupted run leaves whole files only;
the start and resume rules are `gamellm.runfolder.RunFolder`'s, shared with every command)::

    OUT/run.json                 what the run is (scenario, goal, tuner, model, seed ...) and status
    OUT/history.json             every round's record, oldest first (what --resume reads); a
                                 round a person corrected has `edit` {by, proposed, changes}
    OUT/params_evolution.png     the weights over rounds, log scale (paper Figure 3, right)
    OUT/transcript.jsonl         every model call (written by the LLM layer)
    OUT/round_NN/description.txt stage-1 motion description (LLM tuner)
    OUT/round_NN/params.json     the parameters solved with (a valid --params file for `drive`)
    OUT/round_NN/result.json     the solver result, trajectories included
    OUT/round_NN/summary.json    behaviour summary (+ summary.txt), check.json, feedback.txt
    OUT/round_NN/flags.json      what in the tuner's answer does not hold together (if any):
                                 stage 2 against stage 1, parameters unchanged after feedback
    OUT/round_NN/trajectories.png
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field

from gamellm.design.tuning.formats import (
    Behaviour,
    CheckRecord,
    Edit,
    Flag,
    PlayerParams,
    RoundUsage,
    SolveRecord,
)
from gamellm.errors import InputError
from gamellm.runfolder import TRANSCRIPT_FILE, RunFolder, RunRecord, write_json, write_text
from gamellm.typed import Record, Shaped, register_format

RUN_KIND = "tuning"
HISTORY_FILE = "history.json"
FLAGS_FILE = "flags.json"

Verdict = Literal["accept", "retry", "stop"]


class TuningArguments(Record):
    """What decides a tuning run's results: the scenario and its game, the goal, the tuner and
    its sampling settings; a resume must repeat them."""

    scenario: str
    """The scenario's name."""
    game: str = Field(pattern="^[0-9a-f]{16}$")
    """A digest of what decides the scenario's solved game (road, cars, horizon, solver
    options): a resume under an edited scenario is refused."""
    goal: str
    """The goal text the tuner worked towards."""
    tuner: Literal["llm", "baseline", "graded", "llm-stage2"]
    """Which tuner proposed the parameters (graded: the suite's reference row; llm-stage2: the
    LLM's stage 2 handed the ground-truth description)."""
    model: str | None = None
    """The resolved model spec (null: baseline tuner)."""
    seed: int | None = None
    """The sampling seed (null: none)."""
    temperature: float | None = None
    """The sampling temperature."""
    corrupt: int | None = Field(default=None, ge=0)
    """The graded tuner's number of spoiled fields (absent: another tuner)."""


class TuningRun(RunRecord[TuningArguments]):
    """run.json of gamellm tune."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["tuning"]
    """Which command's run this is."""
    arguments: TuningArguments
    """What decides the results: scenario and its game, goal, tuner, sampling settings."""
    scenario_source: str
    """The scenario file the run read."""
    feedback: str
    """Who judged the rounds: human or auto."""
    rounds: int = Field(ge=1)
    """The round cap."""
    expect: list[str]
    """The expectation's conditions in words."""
    success: bool | None = None
    """Whether the run reached the goal (the expectation held, or was accepted); absent while
    it runs."""
    rounds_played: int | None = Field(default=None, ge=0)
    """Rounds played so far (absent until the run ends or stops)."""


class RoundRecord(Record):
    """One round of a tuning run (gamellm tune): an item of history.json, oldest first; the
    round's folder holds the same pieces as files (params.json, summary.json, check.json,
    feedback.txt). `feedback` and `decision` are filled once feedback is given."""

    # a field set later is checked too
    model_config = ConfigDict(validate_assignment=True, title="Tuning round record")

    round: int = Field(ge=1)
    """The round's number, from 1."""
    params: dict[str, PlayerParams]
    """Every player's complete parameters the round solved with."""
    solve: Annotated[dict[str, Any], Shaped(SolveRecord)]
    """How the solve went."""
    summary: Behaviour
    """The solution's behaviour."""
    summary_text: str
    """The same in sentences."""
    check: Annotated[dict[str, Any], Shaped(CheckRecord)] | None = None
    """The scenario's expectation checked on the solution (null: no expect block)."""
    description: str | None = None
    """The LLM tuner's stage-1 motion description (null: baseline tuner)."""
    description_slots: dict[str, Any] | None = None
    """The slots of that description as the model filled them."""
    feedback: str | None = None
    """The feedback text (null until given)."""
    decision: Verdict | None = None
    """The verdict: accept, retry or stop (null until given)."""
    llm: Annotated[dict[str, Any], Shaped(RoundUsage)] = Field(default_factory=dict)
    """What the round's model calls cost (empty for the baseline tuner)."""
    timing: dict[str, float] = Field(default_factory=dict)
    """Seconds: round_s the whole round, cpu_s its CPU time, solve_and_write_s the solve and
    files."""
    edit: Annotated[dict[str, Any], Shaped(Edit)] | None = None
    """A person's correction of the proposed values (only in rounds someone edited)."""
    flags: list[Annotated[dict[str, Any], Shaped(Flag)]] = Field(default_factory=list)
    """What in the tuner's answer does not hold together (empty: nothing); also in the round's
    flags.json."""

    @property
    def expectation_met(self) -> bool:
        return bool(self.check and self.check.get("ok"))

    def as_dict(self) -> dict[str, Any]:
        """The history.json entry (no `edit` key for a round nobody edited)."""
        data = self.model_dump()
        if data["edit"] is None:
            del data["edit"]
        return data

    @classmethod
    def from_dict(cls, data: Any) -> RoundRecord:
        """A history.json entry read back (pydantic's ValidationError, a ValueError, when it is
        not one)."""
        return cls.model_validate(data)


register_format(
    "tuning-round",
    RoundRecord,
    "a tuning round record",
    "one round record of a tuning run's history.json",
)


class RunDir(RunFolder):
    """Reads and writes one tuning run's folder."""

    @property
    def history_file(self) -> Path:
        return self.root / HISTORY_FILE

    @property
    def evolution_plot(self) -> Path:
        return self.root / "params_evolution.png"

    @property
    def transcript(self) -> Path:
        return self.root / TRANSCRIPT_FILE

    def round_dir(self, number: int) -> Path:
        path = self.root / f"round_{number:02d}"
        path.mkdir(parents=True, exist_ok=True)
        return path

    def create(
        self, fingerprint: dict[str, Any], settings: dict[str, Any], resume: bool
    ) -> dict[str, Any]:
        """Start a fresh run (refusing to overwrite one) or reopen one for --resume; returns
        run.json. `fingerprint` must match on resume; `settings` are recorded beside it."""
        stored = self.open(RUN_KIND, fingerprint, resume, also=(HISTORY_FILE,), extra=settings)
        if stored is None:
            write_json(self.history_file, [])
            return self.read()
        self.parse_run(TuningRun)
        return stored

    def update_run(self, **changes: Any) -> None:
        self.update(**changes)

    def read_history(self) -> list[RoundRecord]:
        if not self.history_file.exists():
            return []
        try:
            data = json.loads(self.history_file.read_text(encoding="utf-8"))
            return [RoundRecord.from_dict(item) for item in data]
        except (OSError, ValueError, TypeError) as exc:
            raise InputError(f"--resume: cannot read {self.history_file}: {exc}") from None

    def write_round(self, record: RoundRecord, result: dict[str, Any]) -> Path:
        """Write a finished round's files (feedback may come later: see `write_feedback`)."""
        folder = self.round_dir(record.round)
        write_json(folder / "params.json", record.params)
        write_json(folder / "result.json", result)
        write_json(folder / "summary.json", record.summary)
        write_text(folder / "summary.txt", record.summary_text)
        if record.description is not None:
            write_text(folder / "description.txt", record.description)
        if record.check is not None:
            write_json(folder / "check.json", record.check)
        if record.flags:
            write_json(folder / FLAGS_FILE, record.flags)
        else:  # a replayed round whose new values hold together leaves no stale flags
            (folder / FLAGS_FILE).unlink(missing_ok=True)
        return folder

    def write_feedback(self, record: RoundRecord) -> None:
        folder = self.round_dir(record.round)
        write_text(folder / "feedback.txt", f"[{record.decision}] {record.feedback or ''}")

    def write_history(self, records: list[RoundRecord]) -> None:
        write_json(self.history_file, [r.as_dict() for r in records])
