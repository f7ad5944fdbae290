"""Direct-LLM baseline (paper §4.2.3): one call per decision picks every agent's action.

The options are shown in a seeded order (or the task's); with several votes the letters go by
majority, with expected scoring by the model's letter probabilities; ties by the seeded order.
"""

from __future__ import annotations

import time
from typing import Any

from gamellm.design import CallLog, choose_directly
from gamellm.errors import GameLLMError
from gamellm.planners.base import JointAction, LegalActions
from gamellm.planners.deciding import LLMPlanner, plan_calls


class DirectLLMPlanner(LLMPlanner):
    """Zero-shot: the model sees the scene and lettered options and names one per agent."""

    name = "direct-llm"

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        started = time.perf_counter()
        prompt, order = self.shown(observation, legal_actions)
        plan, calls = plan_calls(self.design, self.next_seeds()), CallLog()
        try:
            joint = choose_directly(prompt, self.client, plan=plan, log=calls)
        except GameLLMError as exc:
            self.decisions.add(prompt, order, calls, started, {}, error=exc)
            raise
        self.decisions.add(prompt, order, calls, started, joint)
        return joint
