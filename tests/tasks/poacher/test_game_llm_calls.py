"""Game-LLM on Stop-the-Poacher with a scripted model: one call per decision (two with pruning)."""

from __future__ import annotations

import json
import re

from gamellm.llm import make_client
from gamellm.planners import DesignOptions, GameLLMPlanner
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.task import TASK


def scripted(*replies):
    return make_client("scripted", cache=False, replies=list(replies))


def play(planner, seed: int = 3) -> int:
    env = PoacherEnv()
    observations, infos = env.reset(seed=seed)
    planner.reset(seed)
    decisions = 0
    while env.agents:
        legal = {a: infos[a]["legal_actions"] for a in env.agents}
        observations, _, _, _, infos = env.step(planner.act(observations["Responder"], legal))
        decisions += 1
    return decisions


def _table_reply(messages):
    """A scripted model that answers any table request with the right shape."""
    text = messages[-1]["content"]
    rows = int(re.search(r"(\d+) rows, one per", text).group(1))
    cols = int(re.search(r"(\d+) integers per row", text).group(1))
    return json.dumps({"scores": [[(r + c) % 11 for c in range(cols)] for r in range(rows)]})


def _rating_reply(messages):
    text = messages[-1]["content"]
    responder, drone = text.split("Responder options:")[1].split("Drone options:")
    count = [len(re.findall(r"^  [A-Z]+\) ", part, re.M)) for part in (responder, drone)]
    return json.dumps(
        {
            "Responder": [i % 11 for i in range(count[0])],
            "Drone": [(3 * i) % 11 for i in range(count[1])],
        }
    )


def test_game_llm_makes_exactly_one_call_per_decision():
    client = scripted(*([_table_reply] * 400))
    planner = GameLLMPlanner(client, TASK.prompt)
    decisions = play(planner)
    assert decisions > 0 and client.stats.as_dict()["calls"] == decisions
    assert planner.usage.calls == decisions


def test_game_llm_with_pruning_makes_two_calls_per_decision():
    client = scripted(*([_rating_reply, _table_reply] * 400))
    planner = GameLLMPlanner(client, TASK.prompt, DesignOptions(prune=3))
    decisions = play(planner)
    assert client.stats.as_dict()["calls"] == 2 * decisions
    assert client.stats.as_dict()["retries"] == 0
