"""The one interface every per-decision planner implements, whatever the task.

A planner sees the current observation (task-specific, typically the environment state plus a
text description) and the legal actions of every agent that must decide now, and returns one
action per agent. Planners that call a model report their usage through the LLM client they were
given; planners that fail to reach a valid decision raise `gamellm.errors.RunError` (the harness
records the episode as outcome `error`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

JointAction = dict[str, str]


@runtime_checkable
class Planner(Protocol):
    """Chooses a joint action each decision step."""

    name: str

    def reset(self, seed: int) -> None:
        """Start a new episode; a planner with randomness reseeds itself from `seed`."""
        ...

    def act(self, observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> JointAction:
        """Return one legal action per agent listed in `legal_actions`."""
        ...
