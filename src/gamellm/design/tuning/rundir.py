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
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from gamellm.errors import InputError
from gamellm.runfolder import TRANSCRIPT_FILE, RunFolder, write_json, write_text

RUN_KIND = "tuning"
HISTORY_FILE = "history.json"
FLAGS_FILE = "flags.json"


@dataclass
class RoundRecord:
    """Everything one round produced; `feedback`/`decision` are filled once feedback is given."""

    round: int
    params: dict[str, dict[str, Any]]
    solve: dict[str, Any]  # success, status, message, iterations, solve_ms, max_violation
    summary: dict[str, Any]
    summary_text: str
    check: dict[str, Any] | None = None
    description: str | None = None
    description_slots: dict[str, Any] | None = None
    feedback: str | None = None
    decision: str | None = None  # "accept", "retry" or "stop"
    llm: dict[str, Any] = field(default_factory=dict)  # tokens, retries, latency of the calls
    timing: dict[str, Any] = field(default_factory=dict)  # seconds: whole round, solve + files
    # A person's correction of the proposed values: {by, proposed, changes}; None if unedited.
    edit: dict[str, Any] | None = None
    # What in the tuner's answer does not hold together (`flags.round_flags`); empty if nothing.
    flags: list[dict[str, Any]] = field(default_factory=list)

    @property
    def expectation_met(self) -> bool:
        return bool(self.check and self.check.get("ok"))

    def as_dict(self) -> dict[str, Any]:
        """The history.json entry (no `edit` key for a round nobody edited)."""
        data = asdict(self)
        if data["edit"] is None:
            del data["edit"]
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RoundRecord:
        names = set(cls.__dataclass_fields__)
        return cls(**{k: v for k, v in data.items() if k in names})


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
