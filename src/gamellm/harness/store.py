"""The run folder of an episodes run, the same for every task::

    OUT/run.json         what the run is (task, planners, episodes, seed, model, options) + status
    OUT/episodes.jsonl   one `EpisodeRecord` per finished episode, appended at once
    OUT/summary.json     the arguments, every planner's `Summary` (and the reference planner's)
    OUT/decisions.jsonl  every decision of the LLM planners: scene, options as shown, the
                         designed table, the choice, the raw answers and what they cost
    OUT/transcript.jsonl every model call (written by the LLM layer)
    OUT/plots/           per-episode and per-run figures, when asked for

Start and resume follow `gamellm.runfolder.RunFolder`: a resume continues without duplicates
(a line torn by a kill is dropped), extends the run when it asks for more episodes, and refuses
a run started with other arguments. A run that ends by Ctrl-C or a signal says so (`interrupted`).
Each file is one pydantic model (`EpisodesRun`, `EpisodeRecord`, `RunSummary`, `DecisionRecord`):
the store writes what the model dumps, a resume parses with it, and `gamellm schema` publishes
its schema.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

from pydantic import ConfigDict, Field, field_serializer

from gamellm.harness.paired import PairedComparison
from gamellm.harness.power import DetectableDifference
from gamellm.harness.records import EpisodeRecord, Summary
from gamellm.planners import Decision, DesignOptions
from gamellm.runfolder import RunFolder, RunRecord, append_jsonl, read_jsonl, write_json
from gamellm.typed import Record, register_format

RUN_KIND = "episodes"
EPISODES_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
DECISIONS_FILE = "decisions.jsonl"
PLOTS_DIR = "plots"


class EpisodesArguments(Record):
    """Everything that changes an episodes run's results; a resume must repeat them."""

    task: str
    """The task's name."""
    planners: list[str] = Field(min_length=1)
    """The planners asked for, in table order."""
    episodes: int = Field(ge=1)
    """Episodes per planner."""
    seed: int
    """The seed of episode 0."""
    model: str | None
    """The resolved model spec (null when no planner needs a model)."""
    max_decisions: int | None = Field(ge=1)
    """The --max-decisions cap per episode (null: none)."""
    design: DesignOptions | None
    """How the LLM planners asked and decided (null when the run has no LLM planner)."""
    options: dict[str, Any]
    """The task's own options (its fingerprint)."""

    @field_serializer("design")
    def _design_fingerprint(self, design: DesignOptions | None) -> dict[str, Any] | None:
        """The design as its fingerprint (a knob left at a default it omits stays out)."""
        return design.fingerprint() if design is not None else None


class EpisodesRun(RunRecord[EpisodesArguments]):
    """run.json of gamellm poacher, transport and every other task command."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["episodes"]
    """Which command's run this is."""
    arguments: EpisodesArguments
    """The run's fingerprint: task, planners, episodes, seed, model, cap, design and the task's
    options."""


class RunSummary(Record):
    """summary.json of an episodes run: its arguments, each planner's figures and the paired
    comparisons; rewritten when the run (or a resume of it) finishes."""

    model_config = ConfigDict(title="Run summary")

    arguments: EpisodesArguments
    """The run's arguments, as in run.json."""
    summaries: list[Summary]
    """One row per planner asked for, in table order."""
    paired: list[PairedComparison]
    """Every two planners compared, in table order."""
    detectable_difference: DetectableDifference | None = None
    """The smallest difference these paired comparisons detect at 80 % power and two-sided
    α = 0.05, for the episodes the pairs share (`gamellm.harness.power`); null for a run of one
    planner or a task without paired comparisons (written by every run since it was added)."""
    reference: str | None
    """The task's reference planner, run beside the others for the summaries (null: none)."""

    def to_json(self) -> dict[str, Any]:
        out = self.model_dump(mode="json")
        out["arguments"] = self.arguments.model_dump(mode="json")
        out["summaries"] = [row.to_json() for row in self.summaries]
        return out


class DecisionRecord(Decision):
    """One line of decisions.jsonl: one decision of an LLM planner (direct-llm, game-llm), with
    the episode it belongs to. Written with the episode's record, so an episode cut short
    leaves no decisions."""

    model_config = ConfigDict(title="Decision record")

    planner: str
    """The planner that decided."""
    episode: int = Field(ge=0)
    """The episode's index in the run."""
    seed: int
    """The episode's seed."""

    @classmethod
    def of(cls, record: EpisodeRecord, decision: Decision) -> DecisionRecord:
        """`decision` of the episode `record` as its line."""
        return cls(
            planner=record.planner,
            episode=record.episode,
            seed=record.seed,
            **dict(decision),
        )

    def to_json(self) -> dict[str, Any]:
        """The line's keys: where the decision was made, then the decision."""
        out = super().to_json()
        head = {key: out.pop(key) for key in ("planner", "episode", "seed")}
        return {**head, **out}


register_format(
    "decision-record", DecisionRecord, "a decision record", "one line of decisions.jsonl"
)
register_format("summary", RunSummary, "a run summary", "summary.json of an episodes run")


class RunStore(RunFolder):
    """Owns one output folder of episodes."""

    @property
    def episodes_path(self) -> Path:
        return self.root / EPISODES_FILE

    @property
    def plots_dir(self) -> Path:
        return self.root / PLOTS_DIR

    def start(
        self, arguments: EpisodesArguments, resume: bool, grows: Sequence[str] = ("episodes",)
    ) -> list[EpisodeRecord]:
        """Prepare the folder; the episode records already there (resume) or []. A resume may
        raise the numbers `grows` names (the episode count): the run goes on to the new count."""
        fingerprint = arguments.model_dump(mode="json")
        stored = self.open(RUN_KIND, fingerprint, resume, also=(EPISODES_FILE,), grows=grows)
        if stored is None:
            return []
        self.parse_run(EpisodesRun)
        if stored.get("status") != "running":  # e.g. "stopped" by a server that was down
            self.update(status="running", message="")
        records = self.records()
        self._drop_unfinished_decisions({r.key for r in records})
        return records

    def _drop_unfinished_decisions(self, finished: set[tuple[str, int]]) -> None:
        """Keep the decisions of finished episodes only: an episode cut short runs again and
        writes its decisions again."""
        self.keep_lines(
            DECISIONS_FILE,
            lambda d: (str(d.get("planner")), int(d.get("episode", -1))) in finished,
        )

    def records(self) -> list[EpisodeRecord]:
        """Every whole, unique record in the folder (the file is repaired if needed); a line
        that is no episode record is skipped (its episode runs again)."""
        lines = read_jsonl(self.episodes_path, key=lambda r: (str(r["planner"]), int(r["episode"])))
        out = []
        for line in lines:
            try:
                out.append(EpisodeRecord.from_json(line))
            except (KeyError, TypeError, ValueError):
                continue
        return out

    def append(self, record: EpisodeRecord) -> None:
        """Write one finished episode at once (flushed, so a kill loses nothing written): its
        decisions first, then its record (which marks the episode finished)."""
        for decision in record.decision_log:
            line = DecisionRecord.of(record, decision)
            append_jsonl(self.root / DECISIONS_FILE, line.to_json())
        append_jsonl(self.episodes_path, record.to_json())

    def write_summary(self, summary: RunSummary) -> None:
        write_json(self.root / SUMMARY_FILE, summary.to_json())
