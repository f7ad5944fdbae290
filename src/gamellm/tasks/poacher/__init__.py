"""Stop-the-Poacher (paper §4.2): a Responder and a Drone protect a Rhino from a Poacher
(`--team` runs other teams of 2 to 4 responders and drones: `options.PoacherOptions.team`).

`env.PoacherEnv` (PettingZoo parallel API) over the batched simulator of `dynamics`; the team's
`observation.PoacherObservation`, its text (`perception`), the paper's `heuristic`, the
`belief` over unseen animals and the `rollout` planner built on it; `task.TASK` plugs it into
the harness (`gamellm poacher`).
"""

from __future__ import annotations

from gamellm.tasks.poacher.config import AGENTS, REGIONS, PoacherConfig
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.observation import PoacherObservation
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.task import TASK, PoacherTask

__all__ = [
    "AGENTS",
    "REGIONS",
    "TASK",
    "PoacherConfig",
    "PoacherEnv",
    "PoacherObservation",
    "PoacherOptions",
    "PoacherTask",
]
