"""Options of a Stop-the-Poacher run: the park's configuration and the rollout planners' samples."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from gamellm.knobs import Knob, Knobs
from gamellm.tasks.poacher.config import PoacherConfig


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
    #: Whether the environment gives everything from the first tick (an omniscient team). The
    #: harness turns it on for the episodes of a privileged planner (`oracle`, whose row is a
    #: reference); it is not part of the fingerprint, which the planner names.
    full_information: Annotated[bool, Field(exclude=True)] = False
