"""Direct-LLM baseline (paper §4.2.3): one call per decision picks every agent's action.

The options are shown in a seeded order (or the task's); with several votes the letters go by
majority, with expected scoring by the model's letter probabilities; ties by the seeded order.
"""

from __future__ import annotations

import time
from typing import Any

from gamellm.design import choose_directly
from gamellm.errors import GameLLMError
from gamellm.llm import Usage
from gamellm.planners.base import JointAction, LegalActions
from gamellm.planners.deciding import LoggedLLMPlanner, failure


class DirectLLMPlanner(LoggedLLMPlanner):
    """Zero-shot: the model sees the scene and lettered options and names one per agent."""

    name = "direct-llm"

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        started, before = time.perf_counter(), Usage.from_dict(self.usage.as_dict())
        prompt, order = self.log.present(self.adapter(observation, legal_actions))
        plan = self.log.plan()
        try:
            joint = choose_directly(prompt, self.client, plan=plan)
        except GameLLMError as exc:
            self.log.record(prompt, order, plan, before, started, {}, error=failure(exc))
            raise
        self.log.record(prompt, order, plan, before, started, joint)
        return joint
