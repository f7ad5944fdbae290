"""Uniformly random joint actions: the lower baseline of every task."""

from __future__ import annotations

from typing import Any

import numpy as np

from gamellm.planners.base import JointAction, LegalActions


class RandomPlanner:
    """Each agent picks uniformly among its legal actions; seeded per episode."""

    name = "random"

    def __init__(self) -> None:
        self._rng = np.random.default_rng(0)

    def reset(self, seed: int) -> None:
        self._rng = np.random.default_rng([seed, 0x5EED])

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        return {
            agent: str(options[int(self._rng.integers(len(options)))])
            for agent, options in legal_actions.items()
        }
