"""Direct-LLM baseline (paper §4.2.3): one call per decision picks every agent's action."""

from __future__ import annotations

from typing import Any

from gamellm.design import choose_directly
from gamellm.llm import Usage
from gamellm.planners.base import JointAction, LegalActions, PromptAdapter


class DirectLLMPlanner:
    """Zero-shot: the model sees the scene and lettered options and names one per agent."""

    name = "direct-llm"

    def __init__(self, client: Any, adapter: PromptAdapter) -> None:
        self.client = client
        self.adapter = adapter
        self.usage = Usage()

    def reset(self, seed: int) -> None:
        self.usage = Usage()

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        prompt = self.adapter(observation, legal_actions)
        return choose_directly(prompt, self.client, usage=self.usage)
