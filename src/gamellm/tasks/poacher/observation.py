"""What the Stop-the-Poacher team knows at a decision: the one observation type of every planner."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gamellm.tasks.poacher.config import PoacherConfig


@dataclass(frozen=True, eq=False)
class PoacherObservation:
    """What the team knows at a decision; nothing here reveals an unperceived animal."""

    tick: int
    config: PoacherConfig
    team: np.ndarray  # (N, 2): the members' positions, in team order
    covered: np.ndarray  # (n_cells,) bool
    searched: tuple[str, ...]  # completely searched regions
    rhino: np.ndarray | None  # known position or None
    poacher: np.ndarray | None
    rhino_seen_tick: int | None
    poacher_seen_tick: int | None
    team_track: np.ndarray  # (tick + 1, N, 2) team positions since the start
    history: tuple[dict[str, Any], ...]  # past decisions: {"tick", "actions": {agent: label}}
    full_information: bool = False  # True only for `PoacherEnv.state()`
    # (N, 2) bool: [agent, (rhino, poacher)] perceived by that agent itself (the team knows which
    # of its members has seen what; decisions come at each member's first sight of an animal)
    perceived_by: np.ndarray | None = None
