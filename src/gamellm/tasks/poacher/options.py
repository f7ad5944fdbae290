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
