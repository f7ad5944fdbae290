"""gamellm.planners: task-neutral per-decision policies sharing `planners.base.Planner`.

`RandomPlanner`, `DirectLLMPlanner` and `GameLLMPlanner` take a task's prompt adapter, so any
task with discrete joint actions reuses them; task-specific planners (heuristics, rollouts)
live in their task's package.
"""

from __future__ import annotations

from gamellm.planners.base import (
    JointAction,
    LegalActions,
    Planner,
    PromptAdapter,
    is_privileged,
)
from gamellm.planners.deciding import Decision, DecisionTrace, LLMPlanner
from gamellm.planners.direct_llm import DirectLLMPlanner
from gamellm.planners.factory import LLM_PLANNERS, make_generic_planner
from gamellm.planners.game_llm import GameLLMPlanner
from gamellm.planners.options import (
    GAME_DESIGN_FIELDS,
    GAME_DESIGNERS,
    GRADED_FIELDS,
    OPTION_ORDERS,
    DesignOptions,
)
from gamellm.planners.random_planner import RandomPlanner

__all__ = [
    "GAME_DESIGNERS",
    "GAME_DESIGN_FIELDS",
    "GRADED_FIELDS",
    "LLM_PLANNERS",
    "OPTION_ORDERS",
    "Decision",
    "DecisionTrace",
    "DesignOptions",
    "DirectLLMPlanner",
    "GameLLMPlanner",
    "JointAction",
    "LLMPlanner",
    "LegalActions",
    "Planner",
    "PromptAdapter",
    "RandomPlanner",
    "is_privileged",
    "make_generic_planner",
]
