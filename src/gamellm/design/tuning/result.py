"""What a tuning round's judge says (`Feedback`) and what a tuning run comes to (`TuneResult`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.design.tuning.rundir import RoundRecord

ACCEPT, RETRY, STOP = "accept", "retry", "stop"


@dataclass(frozen=True)
class Feedback:
    """The verdict on a round: accept it, stop the run, or retry with this text."""

    decision: str
    text: str = ""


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
