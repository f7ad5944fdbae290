"""LLM planners on the transport task: re-asking bad answers (scripted), and the real model."""

from __future__ import annotations

import json

import pytest

from gamellm.envs.transport import CONTINUE, TransportEnv
from gamellm.envs.transport_house import generate_layout
from gamellm.experiments.transport_episode import run_transport_episode
from gamellm.llm import make_client
from gamellm.planners.transport_adapter import TransportTaskAdapter, make_transport_planner


def small_house():
    return generate_layout(3, n_targets=2, n_containers=0, columns=2)


def test_adapter_prompt_has_scene_objective_and_options():
    env = TransportEnv(small_house(), 2)
    prompt = TransportTaskAdapter().decision_prompt(env, env.legal_actions())
    assert prompt.agents == ("Alice", "Bob")
    assert "Legal actions" not in prompt.scene  # the designer lists the options itself
    assert "bed" in prompt.objective and "3000" in prompt.objective
    assert prompt.options["Alice"] == env.legal_actions()["Alice"]


def test_direct_llm_reasks_illegal_and_unparseable_answers():
    env = TransportEnv(small_house(), 2)
    n_bob = len(env.legal_actions()["Bob"])
    client = make_client(
        "scripted",
        cache=False,
        replies=[
            '{"Alice": "Z", "Bob": "A"}',  # illegal letter
            "I would go to the kitchen",  # not JSON
            '{"Alice": "B", "Bob": "A"}',
        ],
    )
    planner = make_transport_planner("direct-llm", client)
    joint = planner.act(env, env.legal_actions())
    assert joint == {"Alice": env.legal_actions()["Alice"][1], "Bob": env.legal_actions()["Bob"][0]}
    received = client.backend.received
    assert len(received) == 3  # one decision, two re-asks
    assert "'Z' is not one of" in received[1][-1]["content"]  # the problem is quoted back
    assert "no JSON object" in received[2][-1]["content"]
    assert n_bob >= 1


def test_never_valid_answer_ends_episode_as_error_not_replaced():
    client = make_client("scripted", cache=False, replies=["nonsense"] * 3)
    planner = make_transport_planner("direct-llm", client)
    rec = run_transport_episode(small_house(), planner, episode=0, seed=0)
    assert rec["outcome"] == "error" and rec["decisions"] == 0
    assert "decision 0" in rec["message"]


def test_game_llm_scores_pairs_prunes_and_runs_team_optimum():
    env = TransportEnv(small_house(), 2)
    legal = env.legal_actions()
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
    planner = make_transport_planner("game-llm", client, prune=keep)
    joint = planner.act(env, legal)
    assert joint == {"Alice": legal["Alice"][1], "Bob": legal["Bob"][-1]}
    assert len(client.backend.received) == 3  # prune + score + one re-ask
    feedback = client.backend.received[2][-1]["content"]
    assert "could not be used" in feedback and "scores" in feedback


def test_busy_agent_game_is_one_by_k():
    env = TransportEnv(small_house(), 2)
    env.step({"Alice": env.legal_actions()["Alice"][0], "Bob": env.legal_actions()["Bob"][-1]})
    legal = env.legal_actions()
    busy = [a for a, opts in legal.items() if opts == [CONTINUE]]
    assert len(busy) == 1


@pytest.mark.slow
@pytest.mark.parametrize("name", ["direct-llm", "game-llm"])
def test_llm_planners_with_real_embedded_model(name):
    """The embedded SmolLM2 plays a small generated house for two decisions."""
    client = make_client("local", cache=False)
    planner = make_transport_planner(name, client, prune=3)
    rec = run_transport_episode(small_house(), planner, episode=0, seed=0, max_decisions=2)
    assert rec["outcome"] in ("capped", "done"), rec["message"]
    assert rec["decisions"] >= 1
    calls = client.stats.as_dict()["calls"]
    assert rec["decisions"] <= calls <= rec["decisions"] * (1 if name == "direct-llm" else 2)
    for step in rec["trace"]:
        assert set(step["joint"]) == {"Alice", "Bob"}
