"""Game-LLM (paper §3.1.1, §4.2): the LLM scores every joint action, a solver picks one.

Per decision: the options shown in a seeded order (or the task's) -> optional `prune=K` call
keeping the K most sensible options per agent -> the score table (one call, or several votes
averaged; greedy scores or expected ones) -> `NormalFormGame` -> `gamellm.games.solve(game,
concept)` with seeded tie-breaks -> the selected equilibrium's joint action. With `--scores
factored` the call asks for each agent's and each interacting pair's scores instead, a
`FactoredGame` whose team optimum is found on its interaction graph (`play_factored`).
Task-neutral: a prompt adapter turns the task's observation and legal actions into a
`DecisionPrompt`.
"""

from __future__ import annotations

import time
from typing import Any

from gamellm.design import FACTORED, CallLog, design_factored_game, design_game, prune_options
from gamellm.errors import GameLLMError
from gamellm.games import FactoredGame, NormalFormGame
from gamellm.planners.base import JointAction, LegalActions, PromptAdapter
from gamellm.planners.deciding import LLMPlanner, plan_calls, score_count
from gamellm.planners.options import DesignOptions


class GameLLMPlanner(LLMPlanner):
    """LLM-designed normal-form game per decision, solved for the design's concept."""

    name = "game-llm"

    def __init__(
        self, client: Any, adapter: PromptAdapter, design: DesignOptions | None = None
    ) -> None:
        super().__init__(client, adapter, design)
        self.last_game: NormalFormGame | FactoredGame | None = None

    def reset(self, seed: int) -> None:
        super().reset(seed)
        self.last_game = None

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        started = time.perf_counter()
        shown, order = self.shown(observation, legal_actions)
        plan, calls = plan_calls(self.design, self.next_seeds()), CallLog()
        prompt, kept, asked = shown, None, None
        game: NormalFormGame | None = None
        parts: FactoredGame | None = None
        try:
            if self.design.prune is not None:
                prompt = prune_options(shown, self.client, self.design.prune, plan=plan, log=calls)
                if prompt.options != shown.options:
                    kept = prompt.options
            asked = score_count(prompt, self.design)
            if self.design.scores == FACTORED:
                parts = design_factored_game(prompt, self.client, plan=plan, log=calls)
                self.last_game = parts
                chosen, tied = self.play_factored(parts, plan.rng)
            else:
                game = design_game(
                    prompt, self.client, scores=self.design.scores, plan=plan, log=calls
                )
                self.last_game = game
                chosen, tied = self.play(game, plan.rng)
        except GameLLMError as exc:
            self.decisions.add(shown, order, calls, started, {}, error=exc, kept=kept, scores=asked)
            raise
        self.decisions.add(
            shown,
            order,
            calls,
            started,
            chosen,
            kept=kept,
            table=game,
            factored=parts,
            tied_cells=tied,
            scores=asked,
        )
        return chosen
