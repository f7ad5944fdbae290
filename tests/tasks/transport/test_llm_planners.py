"""LLM planners on the transport task: re-asking bad answers (scripted), and the real model."""

from __future__ import annotations

import json

import pytest

from gamellm.harness import build_planner
from gamellm.harness.task import Task
from gamellm.llm import make_client
from gamellm.planners import DesignOptions, GameLLMPlanner
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.houses import generate_layout
from gamellm.tasks.transport.task import TASK, TransportOptions, TransportTask
from gamellm.tasks.transport.world import CONTINUE


def small_house():
    return generate_layout(3, n_targets=2, n_containers=0, columns=2)


class SmallHouseTask(TransportTask):
    """The transport task on one small generated house (fast LLM episodes)."""

    def make_env(self, options, episode, seed, planner=""):
        return TransportEnv(small_house(), 2, options.frames)


SMALL: Task = SmallHouseTask()


def planner_for(name: str, client, prune: int | None = None):
    # a fixed option order: the scripted answers below name options by their position
    design = DesignOptions(prune=prune, option_order="fixed")
    return build_planner(TASK, name, TransportOptions(), client, design)


def start() -> tuple[TransportEnv, object, dict]:
    env = TransportEnv(small_house(), 2)
    observations, infos = env.reset(seed=0)
    return env, observations["Alice"], {a: infos[a]["legal_actions"] for a in env.agents}


def test_adapter_prompt_has_scene_objective_and_options():
    _, obs, legal = start()
    prompt = TASK.prompt(obs, legal)
    assert prompt.agents == ("Alice", "Bob")
    assert "Legal actions" not in prompt.scene  # the designer lists the options itself
    assert "bed" in prompt.objective and "3000" in prompt.objective
    assert prompt.options["Alice"] == legal["Alice"]


def test_direct_llm_reasks_illegal_and_unparseable_answers():
    _, obs, legal = start()
    assert len(legal["Bob"]) >= 2
    client = make_client(
        "scripted",
        cache=False,
        replies=[
            '{"Alice": "Z", "Bob": "A"}',  # illegal letter
            "I would go to the kitchen",  # not JSON
            '{"Alice": "B", "Bob": "B"}',
        ],
    )
    joint = planner_for("direct-llm", client).act(obs, legal)
    assert joint == {"Alice": legal["Alice"][1], "Bob": legal["Bob"][1]}
    received = client.backend.received
    assert len(received) == 3  # one decision, two re-asks
    assert "'Z' is not one of" in received[1][-1]["content"]  # the problem is quoted back
    assert "no JSON object" in received[2][-1]["content"]


def test_never_valid_answer_ends_episode_as_error_not_replaced():
    from gamellm.harness import play_episode
    from gamellm.harness.records import EpisodeJob

    client = make_client("scripted", cache=False, replies=["nonsense"] * 3)
    rec = play_episode(
        SMALL, TransportOptions(), DesignOptions(), EpisodeJob("direct-llm", 0, 0), client
    )
    assert rec.outcome == "error" and rec.decisions == 0
    assert "decision 1" in rec.message and "LLMOutputError" in rec.message
    assert rec.llm.failures == 1 and rec["delivered"] == 0


def test_game_llm_scores_pairs_prunes_and_runs_team_optimum():
    _, obs, legal = start()
    na, nb = len(legal["Alice"]), len(legal["Bob"])
    keep = 2
    prune_answer = {"Alice": [10] + [0] * (na - 1), "Bob": [0] * (nb - 1) + [10]}
    # the kept options keep their order: Alice A and her 2nd, Bob's 1st and last
    table = {"scores": [[1, 2], [3, 9]]}
    bad_table = {"scores": [[1, 2]]}
    client = make_client(
        "scripted",
        cache=False,
        replies=[json.dumps(prune_answer), json.dumps(bad_table), json.dumps(table)],
    )
    planner = planner_for("game-llm", client, prune=keep)
    joint = planner.act(obs, legal)
    assert joint == {"Alice": legal["Alice"][1], "Bob": legal["Bob"][-1]}
    assert len(client.backend.received) == 3  # prune + score + one re-ask
    feedback = client.backend.received[2][-1]["content"]
    assert "could not be used" in feedback and "scores" in feedback


def test_busy_agent_game_is_one_by_k():
    env, _, legal = start()
    observations, _, _, _, infos = env.step({"Alice": legal["Alice"][0], "Bob": legal["Bob"][-1]})
    legal = {a: infos[a]["legal_actions"] for a in env.agents}
    busy = [a for a, opts in legal.items() if opts == [CONTINUE]]
    assert len(busy) == 1
    idle = next(a for a in legal if a not in busy)
    k = len(legal[idle])
    table = [[5] * k] if busy == ["Alice"] else [[5] for _ in range(k)]
    client = make_client("scripted", cache=False, replies=[json.dumps({"scores": table})])
    planner = planner_for("game-llm", client)
    assert isinstance(planner, GameLLMPlanner)
    joint = planner.act(observations["Alice"], legal)
    assert planner.last_game is not None
    expected = (1, k) if busy == ["Alice"] else (k, 1)
    assert planner.last_game.shape == expected
    assert joint[busy[0]] == CONTINUE


@pytest.mark.slow
@pytest.mark.parametrize("name", ["direct-llm", "game-llm"])
def test_llm_planners_with_real_embedded_model(name):
    """The embedded SmolLM2 plays a small generated house for two decisions."""
    from gamellm.harness import play_episode
    from gamellm.harness.records import EpisodeJob

    client = make_client("local", cache=False)
    rec = play_episode(
        SMALL,
        TransportOptions(),
        DesignOptions(prune=3),
        EpisodeJob(name, 0, 0),
        client,
        max_decisions=2,
    )
    assert rec.outcome in ("capped", "done"), rec.message
    assert rec.decisions >= 1
    calls = client.stats.as_dict()["calls"]
    assert rec.decisions <= calls <= rec.decisions * (1 if name == "direct-llm" else 2)
    for step in rec["trace"]:
        assert set(step["joint"]) == {"Alice", "Bob"}
