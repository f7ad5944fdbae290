"""The one record schema of every task: what an episode produced, and what a planner's run sums to.

An `EpisodeRecord` is one line of `episodes.jsonl`: the fields every task shares (planner,
episode, seed, outcome, decisions, message, llm, timings) and the task's own figures (ticks and
actions for Stop-the-Poacher; delivered, targets and frames for transport), stored flat beside
them. A `Summary` is one planner's row of the task's table and of `summary.json`.

Outcomes: each task names its own terminal outcomes (e.g. "secured", "poached", "done"); two are
shared and mean the same everywhere:

- `capped`: the run's `--max-decisions` ended the episode before its natural end;
- `error`: the planner could not reach a decision (the model never gave a valid answer, the
  designed game had no solution) or the episode crashed; `message` says why.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from gamellm.llm import Usage

ERROR = "error"
CAPPED = "capped"
SHARED_OUTCOMES = (ERROR, CAPPED)
COMMON_KEYS = (
    "planner",
    "episode",
    "seed",
    "outcome",
    "decisions",
    "message",
    "llm",
    "decision_s",
    "elapsed_s",
)


@dataclass(frozen=True)
class EpisodeJob:
    """One episode to run: which planner, its index in the run, and its seed."""

    planner: str
    episode: int
    seed: int


@dataclass
class EpisodeRecord:
    """One finished episode (see the module docstring); `figures` are the task's own fields."""

    planner: str
    episode: int
    seed: int
    outcome: str
    decisions: int = 0
    message: str = ""
    llm: Usage = field(default_factory=Usage)
    decision_s: float = 0.0
    elapsed_s: float = 0.0
    figures: dict[str, Any] = field(default_factory=dict)
    #: the LLM planner's decisions (written to decisions.jsonl, not to episodes.jsonl)
    decision_log: list[dict[str, Any]] = field(default_factory=list, repr=False)

    @property
    def key(self) -> tuple[str, int]:
        """What makes a record unique in a run, (planner, episode)."""
        return (self.planner, self.episode)

    def to_json(self) -> dict[str, Any]:
        """The flat JSON object of one `episodes.jsonl` line."""
        out: dict[str, Any] = {
            "planner": self.planner,
            "episode": self.episode,
            "seed": self.seed,
            "outcome": self.outcome,
            "decisions": self.decisions,
            "message": self.message,
            "llm": self.llm.as_dict(),
            "decision_s": round(float(self.decision_s), 6),
            "elapsed_s": round(float(self.elapsed_s), 6),
        }
        for key, value in self.figures.items():
            if key not in out:
                out[key] = value
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeRecord:
        """Read one `episodes.jsonl` line back (unknown keys become figures)."""
        return cls(
            planner=str(data["planner"]),
            episode=int(data["episode"]),
            seed=int(data["seed"]),
            outcome=str(data["outcome"]),
            decisions=int(data.get("decisions") or 0),
            message=str(data.get("message") or ""),
            llm=Usage.from_dict(data.get("llm")),
            decision_s=float(data.get("decision_s") or 0.0),
            elapsed_s=float(data.get("elapsed_s") or 0.0),
            figures={k: v for k, v in data.items() if k not in COMMON_KEYS},
        )

    def get(self, key: str, default: Any = None) -> Any:
        """A task figure (or a common field) by name."""
        if key in COMMON_KEYS:
            value = getattr(self, key)
            return value.as_dict() if isinstance(value, Usage) else value
        return self.figures.get(key, default)

    def __getitem__(self, key: str) -> Any:
        if key in COMMON_KEYS:
            return self.get(key)
        return self.figures[key]


def error_record(job: EpisodeJob, message: str, **figures: Any) -> EpisodeRecord:
    """The record of an episode that could not reach its end (counted, never hidden)."""
    return EpisodeRecord(
        job.planner, job.episode, job.seed, ERROR, message=message, figures=figures
    )


@dataclass
class Summary:
    """One planner's figures over its episodes: the shared counts and the task's own figures.

    `to_json` lays the keys out in the task's order (`order`), then anything else.
    """

    planner: str
    episodes: int
    errors: int
    capped: int
    llm: Usage
    figures: dict[str, Any] = field(default_factory=dict)
    order: Sequence[str] = ()

    def to_json(self) -> dict[str, Any]:
        """The JSON object of one planner (`--json`, `summary.json`)."""
        values: dict[str, Any] = {
            "planner": self.planner,
            "episodes": self.episodes,
            **self.figures,
            "errors": self.errors,
            "capped": self.capped,
            "llm": self.llm.as_dict(),
        }
        ordered = {key: values[key] for key in self.order if key in values}
        ordered.update({k: v for k, v in values.items() if k not in ordered})
        return ordered

    def __getitem__(self, key: str) -> Any:
        return self.to_json()[key]
