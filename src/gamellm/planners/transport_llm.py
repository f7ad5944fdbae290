"""`direct-llm` and `game-llm` for the transport task: the shared generic planners, unchanged,
fed by `TransportTaskAdapter`.

`direct-llm` (`planners.direct_llm`): one call, the model picks one lettered option per agent.
`game-llm` (`planners.game_llm`): with `prune=K`, a first call keeps the K most sensible options
per agent (skipped when no agent has more than K); one call scores every remaining joint action;
the team optimum of that game is executed. So a decision costs one call, or at most two. Answers
that do not validate are re-asked by the client with the problem quoted; after the retries the
decision raises `LLMOutputError` and the episode ends as an error — never a made-up action.
"""

from __future__ import annotations

from typing import Any

from gamellm.errors import InputError
from gamellm.planners.base import Planner
from gamellm.planners.direct_llm import DirectLLMPlanner
from gamellm.planners.game_llm import GameLLMPlanner


def make_llm_planner(name: str, client: Any, adapter: Any, prune: int | None) -> Planner:
    """The generic LLM planner `name` on the transport adapter (pruning: game-llm only)."""
    if prune is not None and prune < 1:
        raise InputError(f"--prune: K must be at least 1, got {prune}")
    if name == "direct-llm":
        return DirectLLMPlanner(client, adapter.decision_prompt)
    if name == "game-llm":
        return GameLLMPlanner(client, adapter.decision_prompt, concept="team", prune=prune)
    raise InputError(f"planner: {name!r} is not an LLM planner")
