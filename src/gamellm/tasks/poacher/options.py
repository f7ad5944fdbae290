"""Options of a Stop-the-Poacher run: the park's configuration and the rollout planners' samples."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, field_validator

from gamellm.knobs import Knob, Knobs
from gamellm.tasks.poacher.config import DEFAULT_TEAM, PoacherConfig, parse_team, team_names


class PoacherOptions(Knobs):
    """Everything task-specific that changes a run's results (part of its fingerprint)."""

    config: PoacherConfig = Field(default_factory=PoacherConfig)
    rollout_samples: Annotated[
        int,
        Field(ge=1),
        Knob(
            "--samples",
            "game-rollout / oracle: hidden-position samples per decision (default %(default)s)",
            metavar="N",
        ),
    ] = 16
    team: Annotated[
        str,
        Knob(
            "--team",
            "the team, a comma list of 2 to 4 roles responder / drone with at least one "
            "responder (default %(default)s; only responders intercept or secure)",
            metavar="ROLES",
            omit_default=True,
        ),
    ] = ",".join(DEFAULT_TEAM)
    #: Whether the environment gives everything from the first tick (an omniscient team). The
    #: harness turns it on for the episodes of a privileged planner (`oracle`, whose row is a
    #: reference); it is not part of the fingerprint, which the planner names.
    full_information: Annotated[bool, Field(exclude=True)] = False

    @field_validator("team")
    @classmethod
    def _team(cls, value: str) -> str:
        return ",".join(parse_team(value))

    @property
    def roles(self) -> tuple[str, ...]:
        """Each member's role, in team order."""
        return tuple(self.team.split(","))

    @property
    def agents(self) -> tuple[str, ...]:
        """The agents' names, in team order (`config.team_names`)."""
        return team_names(self.roles)
