"""The pieces of a tuning round's record (see `rundir.RoundRecord`), one model each: how the
solve went, the expectation's check (also each round's check.json), what the model calls cost,
a person's edit and the flags. The round record keeps each as a plain dict (`Shaped`), which
these models validate and publish.

The parameters and the behaviour summary are the trajectory package's models
(`PlayerParamsFile`, `BehaviourSummary`).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field

from gamellm.games.trajectory.behaviour import BehaviourSummary
from gamellm.games.trajectory.params import PlayerParamsFile
from gamellm.llm import Usage
from gamellm.typed import Record, Shaped

PlayerParams = Annotated[dict[str, Any], Shaped(PlayerParamsFile)]
"""One car's cost parameters {field: value} (the parameter file's model)."""
NoBehaviour = Annotated[
    dict[str, Any],
    Field(max_length=0, title="no behaviour", description="No trajectories to describe."),
]
Behaviour = Annotated[dict[str, Any], Shaped(BehaviourSummary)] | NoBehaviour
"""What happened in a solution (`BehaviourSummary`), or {} when there were no trajectories."""


class SolveRecord(Record):
    """How the solve of a round went."""

    success: bool
    """Whether the solver converged."""
    status: str
    """The solver's status word (converged, ...)."""
    message: str
    """The solver's message."""
    outer_iterations: int | None
    """Outer iterations it ran."""
    inner_iterations: int | None
    """Newton steps it ran in all."""
    solve_ms: float | None
    """Milliseconds the solve took."""
    max_violation: float | None
    """The largest constraint violation of the solution."""
    warm_started: bool
    """Whether the solution came from a retry warm-started at the last solved round."""


class ConditionVerdict(Record):
    """One condition's verdict on a solution."""

    name: str
    """The condition (solved and no_collision are implicit in every check)."""
    ok: bool
    """Whether it holds."""
    margin: float | None
    """By how much, signed: positive iff it holds (m or m/s; null: infinite)."""
    text: str
    """The condition's verdict in a sentence (the automatic feedback)."""


class CheckRecord(Record):
    """A check of the scenario's expectation on a round's solution (a round's check.json)."""

    ok: bool
    """Whether every condition holds."""
    margin: float | None
    """The smallest margin of the wanted conditions: positive iff all hold."""
    conditions: list[ConditionVerdict]
    """Each condition's verdict, the implicit ones first."""
    feedback: str
    """What was wanted and what happened, in words."""


class RoundUsage(Usage):
    """What a round's model calls cost (empty for the baseline tuner), and whether the model
    repeated an earlier round."""

    repeat_reask: int | None = Field(default=None, ge=1)
    """The earlier round the model first repeated (it was asked again)."""
    repeat: bool | None = None
    """The model insisted on an earlier round, which was played."""


class ParamChange(Record):
    """One (player, field) a person's edit changed."""

    model_config = ConfigDict(populate_by_name=True)

    player: str
    """The player."""
    field: str
    """The parameter."""
    before: Any = Field(alias="from", title="from")
    """The proposed value."""
    to: Any
    """The value after the edit."""


class Edit(Record):
    """A person's correction of the values a tuner proposed."""

    by: str
    """Who edited (a person, in the studio)."""
    proposed: dict[str, PlayerParams]
    """The values the tuner proposed, before the edit."""
    changes: list[ParamChange]
    """Every (player, field) the edit changed, with its value before and after."""


class Flag(Record):
    """Something in the tuner's answer that does not hold together."""

    kind: Literal["contradiction", "unchanged"]
    """contradiction: the parameters do not match a lane or speed the motion description
    stated, or weigh the lane of a car it called more reluctant to leave it less than another's
    (who yields); unchanged: the previous round's parameters again although its feedback asked
    for a change."""
    player: str | None
    """The car (null: the whole round)."""
    field: str | None
    """The parameter (null: all of them)."""
    text: str
    """The flag in a sentence."""
