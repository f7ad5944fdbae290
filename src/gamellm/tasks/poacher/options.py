"""Options of a Stop-the-Poacher run: the park's configuration and the rollout planners' samples."""

from __future__ import annotations

from dataclasses import dataclass, field

from gamellm.errors import InputError
from gamellm.tasks.poacher.config import PoacherConfig


@dataclass(frozen=True)
class PoacherOptions:
    """Everything task-specific that changes a run's results (part of its fingerprint)."""

    config: PoacherConfig = field(default_factory=PoacherConfig)
    rollout_samples: int = 16

    def __post_init__(self) -> None:
        if self.rollout_samples < 1:
            raise InputError(f"--samples: expected at least 1, got {self.rollout_samples}")
