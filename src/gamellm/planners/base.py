"""The one interface every per-decision planner implements, whatever the task.

A planner sees the team's observation (what the agents may know; never the simulator) and the
legal actions of every agent that decides now, and returns one legal action per agent. Planners
that call a model count what they spent in `usage` (a `gamellm.llm.Usage`); a planner that cannot
reach a decision raises a `GameLLMError` (the harness records the episode as outcome `error`).

A planner whose `privileged` attribute is true is a *reference*, not a competitor: the harness
runs its episodes with full information (the task's `full_information` option), so that its
observation holds what the team could not know. Such planners carry names that say so (e.g.
`oracle`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

from gamellm.design import DecisionPrompt

JointAction = dict[str, str]
LegalActions = Mapping[str, Sequence[str]]
PromptAdapter = Callable[[Any, LegalActions], DecisionPrompt]


@runtime_checkable
class Planner(Protocol):
    """Chooses a joint action each decision step."""

    name: str

    def reset(self, seed: int) -> None:
        """Start a new episode; a planner with randomness reseeds itself from `seed`."""
        ...

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        """Return one legal action per agent listed in `legal_actions`."""
        ...


def is_privileged(planner: Any) -> bool:
    """True for a reference planner whose episodes give full information."""
    return bool(getattr(planner, "privileged", False))
