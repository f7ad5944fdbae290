"""The one record schema of every task: what an episode produced, and what a planner's run sums to.

An `EpisodeRecord` is one line of `episodes.jsonl`: the fields every task shares (planner,
episode, seed, outcome, decisions, message, llm, timings), the figures any planner may add
(designed tables, a plot, a traceback) and the task's own figures (ticks and actions for
Stop-the-Poacher; delivered, targets and frames for transport), stored flat beside them. A
`Summary` is one planner's row of the task's table and of `summary.json`. Both are pydantic
models: the writer dumps them, a resume parses them, and the published schemas are theirs. A
task's own figures are the open part of each (extra keys, declared by no schema).

Outcomes: each task names its own terminal outcomes (e.g. "secured", "poached", "done"); two are
shared and mean the same everywhere:

- `capped`: the run's `--max-decisions` ended the episode before its natural end;
- `error`: the planner could not reach a decision (the model never gave a valid answer, the
  designed game had no solution) or the episode crashed; `message` says why.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from pydantic import ConfigDict, Field, PrivateAttr

from gamellm.llm import Usage
from gamellm.typed import Record, register_format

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
#: figures the harness and the LLM planners add to a record, whatever the task
SHARED_FIGURES = ("tables", "cells", "tied_cells", "plot", "traceback")


@dataclass(frozen=True)
class EpisodeJob:
    """One episode to run: which planner, its index in the run, and its seed."""

    planner: str
    episode: int
    seed: int


class EpisodeRecord(Record):
    """One finished episode of one planner (a line of episodes.jsonl). The shared fields come
    first; the task's own figures follow as further keys (declared by each task, not here)."""

    model_config = ConfigDict(extra="allow", title="Episode record")

    planner: str
    """The planner that played the episode."""
    episode: int = Field(ge=0)
    """The episode's index in the run, from 0."""
    seed: int
    """The episode's seed: the run's seed plus the episode index."""
    outcome: str
    """How the episode ended: one of the task's outcomes, or error (no decision could be
    reached, see message) or capped (--max-decisions ended it)."""
    decisions: int = Field(default=0, ge=0)
    """Decisions the planner made."""
    message: str = ""
    """Why the episode ended early (empty otherwise)."""
    llm: Usage = Field(default_factory=Usage)
    """What the planner's model calls cost in this episode."""
    decision_s: float = Field(default=0.0, ge=0)
    """Mean seconds per decision."""
    elapsed_s: float = Field(default=0.0, ge=0)
    """Seconds for the whole episode."""
    tables: int | None = Field(default=None, ge=0)
    """Tables the game-llm planner designed (absent for other planners)."""
    cells: int | None = Field(default=None, ge=0)
    """Cells of those tables."""
    tied_cells: int | None = Field(default=None, ge=0)
    """Cells tied with their table's best (counted where more than one is best)."""
    plot: str | None = None
    """The episode's figure (with --plot)."""
    traceback: str | None = None
    """Where an unexpected error came from (outcome error)."""

    #: the LLM planner's decisions (written to decisions.jsonl, not to episodes.jsonl)
    _decision_log: list[Any] = PrivateAttr(default_factory=list)

    @property
    def key(self) -> tuple[str, int]:
        """What makes a record unique in a run, (planner, episode)."""
        return (self.planner, self.episode)

    @property
    def figures(self) -> dict[str, Any]:
        """The task's own figures (the keys beyond the declared ones), to read or add to."""
        if self.__pydantic_extra__ is None:  # pragma: no cover - extra="allow" always sets it
            self.__pydantic_extra__ = {}
        return self.__pydantic_extra__

    @property
    def decision_log(self) -> list[Any]:
        """The planner's decision records of this episode, in order (see `store.RunStore`)."""
        return self._decision_log

    @decision_log.setter
    def decision_log(self, decisions: Sequence[Any]) -> None:
        self._decision_log = list(decisions)

    def add_figures(self, figures: Mapping[str, Any]) -> None:
        """Add figures: the shared ones (tables, cells, ...) to their fields, the task's own as
        further keys."""
        for key, value in figures.items():
            if key in type(self).model_fields:
                setattr(self, key, value)
            else:
                self.figures[key] = value

    def to_json(self) -> dict[str, Any]:
        """The flat JSON object of one `episodes.jsonl` line (figures not given are left out)."""
        out = self.model_dump(mode="json")
        for key in SHARED_FIGURES:
            if out.get(key) is None:
                out.pop(key, None)
        out["decision_s"] = round(float(self.decision_s), 6)
        out["elapsed_s"] = round(float(self.elapsed_s), 6)
        out["llm"] = self.llm.as_dict()
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeRecord:
        """Read one `episodes.jsonl` line back (pydantic's ValidationError, a ValueError, when
        it is not one)."""
        return cls.model_validate(dict(data))

    def get(self, key: str, default: Any = None) -> Any:
        """A task figure (or a common field) by name."""
        if key in type(self).model_fields:
            value = getattr(self, key)
            if isinstance(value, Usage):
                return value.as_dict()
            return default if value is None else value
        return self.figures.get(key, default)

    def __getitem__(self, key: str) -> Any:
        if key in type(self).model_fields:
            value = self.get(key)
            if value is None:
                raise KeyError(key)
            return value
        return self.figures[key]


def error_record(job: EpisodeJob, message: str, **figures: Any) -> EpisodeRecord:
    """The record of an episode that could not reach its end (counted, never hidden)."""
    record = EpisodeRecord(
        planner=job.planner, episode=job.episode, seed=job.seed, outcome=ERROR, message=message
    )
    record.add_figures(figures)
    return record


class Summary(Record):
    """One planner's figures over its episodes (a row of summary.json and of `--json`): the
    shared counts, then the task's own figures as further keys."""

    model_config = ConfigDict(extra="allow")

    planner: str
    """The planner of this row."""
    episodes: int = Field(ge=0)
    """Episodes it played."""
    errors: int = Field(ge=0)
    """Episodes that ended in outcome error."""
    capped: int = Field(ge=0)
    """Episodes that --max-decisions ended."""
    llm: Usage
    """What its model calls cost over all episodes."""
    tables: int | None = Field(default=None, ge=0)
    """Tables game-llm designed (planners that design tables)."""
    tied_cell_fraction: float | None = Field(default=None, ge=0, le=1)
    """Share of those tables' cells tied with their table's best."""

    #: the task's order of keys in `to_json` (then anything else)
    _order: tuple[str, ...] = PrivateAttr(default=())

    @classmethod
    def laid_out(cls, order: Sequence[str], figures: Mapping[str, Any], **fields: Any) -> Summary:
        """A row of `fields` and the task's `figures`, whose `to_json` puts the keys in the
        task's `order` first."""
        row = cls(**fields, **figures)
        row._order = tuple(order)
        return row

    @property
    def figures(self) -> dict[str, Any]:
        """The task's own figures of this row."""
        return dict(self.__pydantic_extra__ or {})

    def to_json(self) -> dict[str, Any]:
        """The JSON object of one planner (`--json`, `summary.json`)."""
        values: dict[str, Any] = {"planner": self.planner, "episodes": self.episodes}
        values.update(self.figures)
        for key in ("tables", "tied_cell_fraction"):
            if getattr(self, key) is not None:
                values[key] = getattr(self, key)
        values.update(errors=self.errors, capped=self.capped, llm=self.llm.as_dict())
        ordered = {key: values[key] for key in self._order if key in values}
        ordered.update({k: v for k, v in values.items() if k not in ordered})
        return ordered

    def __getitem__(self, key: str) -> Any:
        return self.to_json()[key]


register_format("episode-record", EpisodeRecord, "an episode record", "one line of episodes.jsonl")
