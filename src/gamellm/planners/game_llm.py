"""Game-LLM (paper §3.1.1, §4.2): the LLM scores every joint action, a solver picks one.

Per decision: (optional `prune=K` call keeping the K most sensible options per agent) -> one call
for the score table -> `NormalFormGame` -> `gamellm.games.solve(game, concept)` -> the selected
equilibrium's joint action. Task-neutral: a prompt adapter turns the task's observation and
legal actions into a `DecisionPrompt`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from gamellm.design.payoff import CallRecord, DecisionPrompt, design_game, prune_options
from gamellm.errors import RunError
from gamellm.games import NormalFormGame, solve
from gamellm.planners.base import JointAction

PromptAdapter = Callable[[Any, Mapping[str, Sequence[str]]], DecisionPrompt]


class GameLLMPlanner:
    """LLM-designed normal-form game per decision, solved for `concept` (default team)."""

    name = "game-llm"

    def __init__(
        self,
        client: Any,
        adapter: PromptAdapter,
        concept: str = "team",
        scores: str = "team",
        prune: int | None = None,
    ) -> None:
        self.client = client
        self.adapter = adapter
        self.concept = concept
        self.scores = scores
        self.prune = prune
        self.usage = CallRecord()
        self.last_game: NormalFormGame | None = None

    def reset(self, seed: int) -> None:
        self.usage = CallRecord()
        self.last_game = None

    def act(self, observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> JointAction:
        prompt = self.adapter(observation, legal_actions)
        if self.prune is not None:
            prompt = prune_options(prompt, self.client, self.prune, record=self.usage)
        game = design_game(prompt, self.client, scores=self.scores, record=self.usage)
        self.last_game = game
        result = solve(game, concept=self.concept)
        joint = result.joint_action()
        if not result.success or joint is None:
            raise RunError(
                f"game-llm: no {self.concept} solution of the designed game ({result.message})"
            )
        return dict(joint)
