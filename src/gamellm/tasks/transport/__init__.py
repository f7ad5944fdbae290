"""Household multi-agent transport (paper §4.3, after TDW-MAT) on the 24 test layouts.

`world.TransportWorld` is the simulator (full state), `env.TransportEnv` its PettingZoo parallel
API, `observation.TransportObservation` what the team knows; `perception` writes its text, the
`heuristic` and the `rollout` planner (over `belief` samples) act on it; `layouts`, `houses`,
`frames` (action costs), `paths` (walks along doors) and `view` (what a look around sees) hold
the data and the calibrated models; `task.TASK` plugs it into the harness (`gamellm transport`).
"""

from __future__ import annotations

from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.frames import DEFAULT_FRAMES, FramesModel
from gamellm.tasks.transport.layouts import Layout, load_layouts
from gamellm.tasks.transport.observation import TransportObservation
from gamellm.tasks.transport.task import TASK, TransportOptions, TransportTask
from gamellm.tasks.transport.view import DEFAULT_VIEW, ViewModel
from gamellm.tasks.transport.world import TransportWorld

__all__ = [
    "DEFAULT_FRAMES",
    "DEFAULT_VIEW",
    "TASK",
    "FramesModel",
    "Layout",
    "TransportEnv",
    "TransportObservation",
    "TransportOptions",
    "TransportTask",
    "TransportWorld",
    "ViewModel",
    "load_layouts",
]
