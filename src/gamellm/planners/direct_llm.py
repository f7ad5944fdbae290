"""Direct-LLM baseline (paper §4.2.3): one call per decision picks every agent's action."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from gamellm.design.payoff import CallRecord, DecisionPrompt, choose_directly
from gamellm.planners.base import JointAction

PromptAdapter = Callable[[Any, Mapping[str, Sequence[str]]], DecisionPrompt]


class DirectLLMPlanner:
    """Zero-shot: the model sees the scene and lettered options and names one per agent."""

    name = "direct-llm"

    def __init__(self, client: Any, adapter: PromptAdapter) -> None:
        self.client = client
        self.adapter = adapter
        self.usage = CallRecord()

    def reset(self, seed: int) -> None:
        self.usage = CallRecord()

    def act(self, observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> JointAction:
        prompt = self.adapter(observation, legal_actions)
        return choose_directly(prompt, self.client, record=self.usage)
