"""gamellm.planners: per-decision policies sharing `planners.base.Planner`.

Generic: `RandomPlanner`, `DirectLLMPlanner`, `GameLLMPlanner` (they take a prompt adapter, so any
task with discrete joint actions reuses them). Stop-the-Poacher specific: `HeuristicPlanner`
(paper §4.2.3) and `RolloutPlanner` (`game-rollout`, simulated payoffs).
"""

from __future__ import annotations

from gamellm.planners.base import JointAction, Planner
from gamellm.planners.direct_llm import DirectLLMPlanner
from gamellm.planners.game_llm import GameLLMPlanner
from gamellm.planners.random_planner import RandomPlanner

__all__ = ["DirectLLMPlanner", "GameLLMPlanner", "JointAction", "Planner", "RandomPlanner"]
