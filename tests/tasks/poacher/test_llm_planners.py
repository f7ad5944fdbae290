"""Stop-the-Poacher with the real embedded model (SmolLM2-135M via llama.cpp): slow tests.

The tiny model's scores are poor; what is checked is that the whole loop works with a real
model: schema-constrained tables parse, games are solved, actions are executed, the episode ends.
"""

from __future__ import annotations

import json
import math

import pytest

from gamellm.llm import make_client
from gamellm.llm.backends.local import LocalBackend
from gamellm.planners import DesignOptions, DirectLLMPlanner, GameLLMPlanner
from gamellm.tasks.poacher.config import PoacherConfig
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.task import TASK

poacher_prompt = TASK.prompt

pytestmark = pytest.mark.slow

# A short episode: the Poacher starts 8 m from the Rhino, far from the team (one decision).
SHORT = {"rhino": (150.0, 30.0), "poacher": (150.0, 22.0)}
# Whatever the model picks, the team (at the centre, 120 m away, 4 m a tick) cannot get there
# first: the Poacher, walking straight at the Rhino, poaches it after this many ticks.
CFG = PoacherConfig()
SHORT_TICKS = math.ceil((8.0 - CFG.capture_radius) / CFG.poacher_speed)


def run(planner, env: PoacherEnv, seed: int = 0, **where) -> int:
    observations, infos = env.reset(seed=seed, options=where)
    planner.reset(seed)
    decisions = 0
    while env.agents:
        legal = {a: infos[a]["legal_actions"] for a in env.agents}
        joint = planner.act(observations["Responder"], legal)
        assert all(joint[a] in legal[a] for a in joint)
        observations, _, _, _, infos = env.step(joint)
        decisions += 1
    return decisions


def test_game_llm_episode_completes_with_the_embedded_model():
    client = make_client("local", cache=False)
    env = PoacherEnv()
    planner = GameLLMPlanner(client, poacher_prompt)
    decisions = run(planner, env, **SHORT)
    assert not env.agents and env.outcome == "poached" and env.tick_count == SHORT_TICKS
    assert len(env.history) == decisions
    stats = client.stats.as_dict()
    assert decisions >= 1 and stats["calls"] == decisions and stats["failures"] == 0
    game = planner.last_game
    assert game is not None and game.shape == (9, 9)
    assert ((game.payoffs >= 0) & (game.payoffs <= 10)).all()


def test_direct_llm_and_pruned_game_llm_with_the_embedded_model():
    client = make_client("local", cache=False)
    env = PoacherEnv()
    decisions = run(DirectLLMPlanner(client, poacher_prompt), env, **SHORT)
    assert client.stats.as_dict()["calls"] == decisions
    pruned = GameLLMPlanner(client, poacher_prompt, DesignOptions(prune=2))
    before = client.stats.as_dict()["calls"]
    decisions = run(pruned, env, **SHORT)
    assert client.stats.as_dict()["calls"] - before == 2 * decisions
    assert pruned.last_game is not None and pruned.last_game.shape == (2, 2)


def test_an_eleven_by_eleven_table_fits_the_token_budget():
    model = LocalBackend().load()
    worst = json.dumps({"scores": [[10] * 11] * 11})  # the longest answer the schema allows
    tokens = len(model.tokenize(worst.encode(), add_bos=False))
    assert tokens < 700, tokens  # well inside the paper's 1024-token budget
