"""Observation spaces for typed observations, so task environments keep gymnasium's space API.

A task's observation is a frozen dataclass holding exactly what the team may know (and its text
description). `TypedSpace` is the gymnasium space of such objects: `contains` checks the type
and the task's own consistency test; sampling is not defined (there is no meaningful uniform
distribution over what a team can know).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Self

import numpy as np
from gymnasium import spaces


class TypedSpace(spaces.Space[Any]):
    """The space of observations of one dataclass type."""

    def __init__(self, kind: type, check: Callable[[Any], bool] | None = None) -> None:
        super().__init__(shape=None, dtype=None)
        self.kind = kind
        self._check = check

    def contains(self, x: Any) -> bool:
        return isinstance(x, self.kind) and (self._check is None or bool(self._check(x)))

    def sample(self, mask: Any = None, probability: Any = None) -> Any:
        raise NotImplementedError(f"observations of type {self.kind.__name__} are not sampled")

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def __repr__(self) -> str:
        return f"TypedSpace({self.kind.__name__})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, TypedSpace) and other.kind is self.kind


def action_mask(n: int, legal: list[int]) -> np.ndarray:
    """An int8 mask of length `n` with ones at the legal action indices (PettingZoo style)."""
    mask = np.zeros(n, dtype=np.int8)
    mask[legal] = 1
    return mask


class SharedSpaces:
    """PettingZoo's space accessors for an environment whose agents share one observation
    space and one action space (set as `_obs_space` and `_action_space`)."""

    _obs_space: TypedSpace
    _action_space: spaces.Discrete

    def observation_space(self, agent: str) -> TypedSpace:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_space

    @property
    def unwrapped(self) -> Self:
        return self
