"""Reference values of a decision: what each joint action is worth to an ideal observer.

A task that can simulate its own beliefs (`Task.reference_table`) scores every joint action of
a decision by the mean outcome, on the task's 0–1 scale (success, or the transport rate), of
rollouts from belief samples of the observation: the joint action now, then the task's
continuation policy. No action gets a bonus and nothing ties the values to any planner's
choice. The decision banks (`gamellm.harness.bank`) store these tables, the probe scores
designed tables against them, and the graded designer (`game-noisy`) plays from them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

#: the largest standard error a reference value may have (the task's outcome scale is 0..1)
MAX_STDERR = 0.02


@dataclass(frozen=True, eq=False)
class ReferenceTable:
    """Every joint action's reference value at one decision, in the task's order of options.

    `value[i, j, ...]` is the mean outcome of agent 0's option i, agent 1's option j, ...;
    `stderr` its standard error over the `samples` rollouts (0 where the rollouts are exact).
    """

    agents: tuple[str, ...]
    options: Mapping[str, Sequence[str]]
    value: np.ndarray
    stderr: np.ndarray
    samples: int

    def __post_init__(self) -> None:
        shape = tuple(len(self.options[a]) for a in self.agents)
        if self.value.shape != shape or self.stderr.shape != shape:
            raise ValueError(
                f"reference table: values of shape {self.value.shape} and errors of shape "
                f"{self.stderr.shape} for options of sizes {shape}"
            )

    def index(self, joint: Mapping[str, str]) -> tuple[int, ...]:
        """The cell of a joint action given by its labels."""
        return tuple(list(self.options[a]).index(joint[a]) for a in self.agents)

    def value_of(self, joint: Mapping[str, str]) -> float:
        """The reference value of a joint action given by its labels."""
        return float(self.value[self.index(joint)])

    @property
    def spread(self) -> float:
        """Best minus mean value: 0 when every joint action is worth the same."""
        return float(self.value.max() - self.value.mean())


def regret(table: ReferenceTable, joint: Mapping[str, str]) -> float | None:
    """(best − value of `joint`) / (best − mean): 0 for a best joint action, 1 for one worth
    the mean; None where every joint action is worth the same (no choice can be wrong)."""
    spread = table.spread
    if spread <= 1e-12:
        return None
    return (float(table.value.max()) - table.value_of(joint)) / spread


def mean_and_stderr(outcomes: np.ndarray, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error of the mean of rollout outcomes along `axis` (0 for one)."""
    n = outcomes.shape[axis]
    mean = outcomes.mean(axis=axis)
    if n < 2:
        return mean, np.zeros_like(mean)
    return mean, outcomes.std(axis=axis, ddof=1) / np.sqrt(n)
