"""The transport task as the generic LLM planners see it, and the planner factory for the CLI.

The generic `direct-llm` and `game-llm` planners know nothing of households: they need the scene
as text, the objective as text and each agent's legal options. `TransportTaskAdapter` supplies
those from a `TransportEnv` (the perception template lists the options itself, so the scene text
handed to the designer leaves them out and the designer's own lettered block is the one the
model answers against). A busy agent's only option is `continue`, so every decision is a
two-player game (1 × K when one agent is busy).
"""

from __future__ import annotations

import string
from collections.abc import Mapping, Sequence
from importlib import resources
from typing import TYPE_CHECKING, Any

from gamellm.envs.transport import TransportEnv
from gamellm.errors import InputError
from gamellm.planners.base import Planner
from gamellm.planners.transport_heuristic import TransportHeuristicPlanner
from gamellm.planners.transport_rollout import TransportRolloutPlanner

if TYPE_CHECKING:
    from gamellm.design.payoff import DecisionPrompt

PLANNERS = ("single", "heuristic", "direct-llm", "game-llm", "game-rollout")
LLM_PLANNERS = ("direct-llm", "game-llm")
DEFAULT_PRUNE = 5  # 5 x 5 = 25 scored pairs: the table fits well inside 1024 tokens


def objective_text(env: TransportEnv) -> str:
    """The team's goal for the prompts, from templates/transport_objective.txt."""
    text = resources.files("gamellm.envs").joinpath("templates/transport_objective.txt")
    return string.Template(text.read_text()).substitute(
        max_frames=env.frames_model.max_frames,
        frames_per_metre=f"{env.frames_model.frames_per_metre:g}",
    ).strip()


class TransportTaskAdapter:
    """Scene text, objective text and legal options of a transport decision."""

    name = "transport"

    def scene_text(self, observation: Any) -> str:
        env: TransportEnv = observation
        return env.describe(include_options=False)

    def objective_text(self, observation: Any) -> str:
        return objective_text(observation)

    def legal_actions(self, observation: Any) -> dict[str, list[str]]:
        env: TransportEnv = observation
        return env.legal_actions()

    def decision_prompt(
        self, observation: Any, legal_actions: Mapping[str, Sequence[str]] | None = None
    ) -> DecisionPrompt:
        """The task-neutral prompt the payoff designer and the direct chooser take."""
        from gamellm.design.payoff import DecisionPrompt

        options = legal_actions if legal_actions is not None else self.legal_actions(observation)
        return DecisionPrompt(
            scene=self.scene_text(observation),
            objective=self.objective_text(observation),
            options={agent: list(labels) for agent, labels in options.items()},
        )


def make_transport_planner(
    name: str, client: Any = None, prune: int | None = DEFAULT_PRUNE
) -> Planner:
    """The planner called `name` (one of PLANNERS); the LLM planners need `client`."""
    if name in ("single", "heuristic"):
        return TransportHeuristicPlanner(name)
    if name == "game-rollout":
        return TransportRolloutPlanner()
    if name in LLM_PLANNERS:
        if client is None:
            raise InputError(f"--planner {name}: needs a language model client")
        from gamellm.planners.transport_llm import make_llm_planner

        return make_llm_planner(name, client, TransportTaskAdapter(), prune=prune)
    raise InputError(f"--planner: unknown planner {name!r} (choose from {', '.join(PLANNERS)})")
