"""Game-LLM (paper §3.1.1, §4.2): the LLM scores every joint action, a solver picks one.

Per decision: (optional `prune=K` call keeping the K most sensible options per agent) -> one call
for the score table -> `NormalFormGame` -> `gamellm.games.solve(game, concept)` -> the selected
equilibrium's joint action. Task-neutral: a prompt adapter turns the task's observation and
legal actions into a `DecisionPrompt`.
"""

from __future__ import annotations

from typing import Any

from gamellm.design import design_game, prune_options
from gamellm.errors import RunError
from gamellm.games import NormalFormGame, solve
from gamellm.llm import Usage
from gamellm.planners.base import JointAction, LegalActions, PromptAdapter
from gamellm.planners.options import DesignOptions


class GameLLMPlanner:
    """LLM-designed normal-form game per decision, solved for the design's concept."""

    name = "game-llm"

    def __init__(
        self, client: Any, adapter: PromptAdapter, design: DesignOptions | None = None
    ) -> None:
        self.client = client
        self.adapter = adapter
        self.design = design or DesignOptions()
        self.usage = Usage()
        self.last_game: NormalFormGame | None = None

    def reset(self, seed: int) -> None:
        self.usage = Usage()
        self.last_game = None

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        prompt = self.adapter(observation, legal_actions)
        if self.design.prune is not None:
            prompt = prune_options(prompt, self.client, self.design.prune, usage=self.usage)
        game = design_game(prompt, self.client, scores=self.design.scores, usage=self.usage)
        self.last_game = game
        result = solve(game, concept=self.design.concept)
        joint = result.joint_action()
        if not result.success or joint is None:
            raise RunError(
                f"game-llm: no {self.design.concept} solution of the designed game "
                f"({result.message})"
            )
        return dict(joint)
