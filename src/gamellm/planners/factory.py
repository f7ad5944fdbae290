"""The task-neutral planners by name: random, direct-llm and game-llm."""

from __future__ import annotations

from typing import Any

from gamellm.errors import InputError
from gamellm.planners.base import Planner, PromptAdapter
from gamellm.planners.direct_llm import DirectLLMPlanner
from gamellm.planners.game_llm import GameLLMPlanner
from gamellm.planners.options import DesignOptions
from gamellm.planners.random_planner import RandomPlanner

#: the planners that need a model client (every task offers them; `Task.llm_planners`)
LLM_PLANNERS: frozenset[str] = frozenset({"direct-llm", "game-llm"})


def make_generic_planner(
    name: str, client: Any, adapter: PromptAdapter, design: DesignOptions
) -> Planner:
    """The task-neutral planner `name`; the LLM planners need `client`."""
    if name == "random":
        return RandomPlanner()
    if name in LLM_PLANNERS and client is None:
        raise InputError(f"planner {name}: needs a language model client")
    if name == "direct-llm":
        return DirectLLMPlanner(client, adapter, design)
    if name == "game-llm":
        return GameLLMPlanner(client, adapter, design)
    raise InputError(f"planner {name!r}: not a task-neutral planner")
