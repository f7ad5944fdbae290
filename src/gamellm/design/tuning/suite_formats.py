"""summary.json of a suite run (gamellm tune --suite): the report's model, field by field.

`gamellm tune --suite ... --json` prints the same object. The statistics are computed by the
command (`gamellm.cli.tune_suite`); this is only their shape, so that a reader (a paired
comparison, a check outside the tests) can rely on it.
"""

from __future__ import annotations

from typing import Any

from pydantic import ConfigDict, Field

from gamellm.llm import Usage
from gamellm.typed import Record, register_format

Interval = list[float]


class Rate(Record):
    """A proportion with its 95 % Wilson interval."""

    value: float | None
    """successes / n (null: n is 0)."""
    successes: int = Field(ge=0)
    """How many counted (scenarios met, answers consistent)."""
    n: int = Field(ge=0)
    """Out of how many."""
    ci95: Interval = Field(min_length=2, max_length=2)
    """The 95 % Wilson score interval [low, high]."""


class Mean(Record):
    """A mean over scenarios (or answers) with its Student-t interval."""

    mean: float | None
    """The mean (null: no values)."""
    total: float
    """The sum."""
    n: int = Field(ge=0)
    """How many values."""
    ci95: Interval | None = None
    """The 95 % Student-t interval of the mean (null: fewer than two values)."""


class RoundsToSuccess(Record):
    """In which round the scenarios met their expectation."""

    median: float | None
    """The median round over the scenarios met (null: none met)."""
    distribution: dict[str, int]
    """Round number -> how many scenarios were first met in it."""
    not_met: int = Field(ge=0)
    """Scenarios not met within the rounds."""


class Stage1Accuracy(Mean):
    """The fraction of ground-truth facts (each car's lane and speed, who ends ahead of whom)
    that an answer's stage-1 description states correctly, over every answer."""

    value: float
    """The mean accuracy over the answers."""
    answers: int = Field(ge=1)
    """How many answers (rounds with a description)."""


class Stage2Consistency(Rate):
    """The answers whose parameters agree with their own stage-1 description (lanes, speeds,
    who yields)."""

    answers: int = Field(ge=1)
    """How many answers."""
    contradictions: dict[str, int]
    """Field (target_lane, target_speed, w_lane) -> how many car-answers contradicted it."""


class SolverFailures(Record):
    """Rounds whose game did not solve."""

    rounds: int = Field(ge=0)
    """Rounds not solved."""
    of_rounds: int = Field(ge=0)
    """Rounds played in all."""
    scenarios: int = Field(ge=0)
    """Scenarios with at least one such round."""


class RunOutcome(Record):
    """How one tuning run of a scenario ended, and what its model calls cost."""

    success: bool
    """Whether it met the expectation within the rounds."""
    status: str
    """How the run ended (met, exhausted, failed)."""
    rounds: int = Field(ge=0)
    """Rounds played."""
    rounds_to_success: int | None
    """The round it was met in (null: not met)."""
    calls: int = Field(ge=0)
    """Model calls (0 without a model)."""
    prompt_tokens: int = Field(ge=0)
    """Prompt tokens."""
    completion_tokens: int = Field(ge=0)
    """Completion tokens."""


class StageAlone(RunOutcome):
    """A scenario's run of stage 2 alone (handed the ground-truth description)."""


class Answer(Record):
    """One answer (a round with a stage-1 description) scored."""

    round: int = Field(ge=1)
    """The round."""
    stage1: dict[str, Any]
    """facts, correct, accuracy, wrong (the facts missed, as car.lane / car.speed /
    car.ahead_of.other)."""
    stage2: dict[str, Any]
    """consistent, contradictions (car.field of each)."""


class CaseOutcome(RunOutcome):
    """One scenario of the suite run: how its tuning run ended, and what it was."""

    id: str
    """The suite entry."""
    template: str
    """Its behaviour template."""
    part: str
    """tuning or heldout."""
    players: int = Field(ge=1)
    """How many cars."""
    lanes: int = Field(ge=1)
    """How many lanes."""
    message: str
    """The run's last message."""
    solver_failures: int = Field(ge=0)
    """Rounds whose game did not solve."""
    wall_s: float = Field(ge=0)
    """Seconds of its rounds (model calls, solves, files)."""
    answers: list[Answer]
    """Each answer scored (empty: the baseline tuner)."""
    stage2_alone: StageAlone | None
    """Stage 2 alone on this scenario (null: not run)."""


class SuiteSummary(Record):
    """summary.json of a suite run (gamellm tune --suite; --json prints it): success with its
    interval, rounds, cost, and for each LLM answer stage-1 accuracy and stage-2
    consistency, beside stage 2 alone."""

    model_config = ConfigDict(title="Suite run summary")

    suite: str
    """The suite and part."""
    tuner: str
    """llm, baseline or graded."""
    model: str | None
    """The resolved model spec (null: no model)."""
    corrupt: int | None
    """The graded tuner's spoiled fields (null: another tuner)."""
    rounds: int = Field(ge=1)
    """The round cap of each scenario."""
    reference: bool
    """True for the graded tuner: a reference row, not a model."""
    note: str | None
    """What the reference row is (null: a tuner)."""
    out: str
    """The run folder."""
    scenarios: int = Field(ge=1)
    """How many scenarios were tuned."""
    success_rate: Rate
    """Scenarios met, with the Wilson interval."""
    rounds_to_success: RoundsToSuccess
    """Median and distribution of the round of success."""
    stage1_accuracy: Stage1Accuracy | None
    """Stage-1 accuracy over the answers (null: no descriptions, the baseline)."""
    stage2_consistency: Stage2Consistency | None
    """Stage-2 consistency over the answers (null: no descriptions)."""
    stage2_alone_success: Rate | None
    """Success of stage 2 handed the ground truth (null: not run)."""
    calls_per_scenario: Mean
    """Model calls per scenario."""
    tokens_per_scenario: Mean
    """Prompt plus completion tokens per scenario."""
    wall_s_per_scenario: Mean
    """Seconds per scenario."""
    solver_failures: SolverFailures
    """How often the game did not solve, in rounds and scenarios."""
    by_template: dict[str, Rate]
    """Success per behaviour template."""
    per_scenario: list[CaseOutcome]
    """Every scenario, in the suite's order."""
    llm: Usage | None = None
    """The model client's totals (absent or null: no model)."""


register_format(
    "suite-summary",
    SuiteSummary,
    "a suite run's summary",
    "summary.json of a suite run (gamellm tune --suite)",
)
