"""Factored score answers (`--scores factored`): the shape, the validation, the re-ask, votes and
expected scores, and the planners that play them."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gamellm.design import DecisionPrompt, asked_pairs, design_factored_game, factored_count
from gamellm.design.factored import factored_schema, pair_key, parse_factored
from gamellm.errors import InputError
from gamellm.games.factored import team_optimum
from gamellm.llm import LLMOutputError, make_client
from gamellm.planners import DesignOptions, GameLLMPlanner
from gamellm.planners.deciding import score_count

AGENTS = ("Responder 1", "Responder 2", "Drone")
PROMPT = DecisionPrompt(
    scene="Three agents, a park.",
    objective="Stop the Poacher.",
    options={"Responder 1": ["N", "S"], "Responder 2": ["N", "S"], "Drone": ["E", "W", "up"]},
)
PAIRS = [(0, 1), (0, 2), (1, 2)]


def good_answer(bonus: int = 0) -> dict:
    return {
        "unary": {"Responder 1": [1, 2], "Responder 2": [3, 4], "Drone": [5, 6, 7]},
        "pairs": {
            pair_key("Responder 1", "Responder 2"): [[0, 9], [5 + bonus, 0]],
            pair_key("Responder 1", "Drone"): [[5, 5, 5], [5, 5, 5]],
            pair_key("Responder 2", "Drone"): [[5, 5, 5], [5, 5, 5]],
        },
    }


def scripted(*replies):
    return make_client("scripted", replies=[json.dumps(r) for r in replies])


def test_the_count_grows_with_the_pairs_not_the_joint_actions():
    assert factored_count([10, 10], [(0, 1)]) == 120
    assert factored_count([10, 10, 10], PAIRS) == 330
    assert factored_count([10] * 4, [(i, j) for i in range(4) for j in range(i + 1, 4)]) == 640
    assert factored_count([10, 10, 10], [(0, 1)]) == 130


def test_parse_returns_the_parts_in_agent_and_pair_order():
    unary, pairwise = parse_factored(good_answer(), PROMPT.sizes, AGENTS, PAIRS)
    assert [u.tolist() for u in unary] == [[1, 2], [3, 4], [5, 6, 7]]
    assert pairwise[0].tolist() == [[0, 9], [5, 0]]


@pytest.mark.parametrize(
    ("change", "problem"),
    [
        (lambda a: a.pop("pairs"), "missing 'pairs'"),
        (lambda a: a.update(note="x"), "unexpected key"),
        (lambda a: a["unary"].pop("Drone"), "missing 'Drone'"),
        (lambda a: a["unary"].update(Ranger=[1, 2]), "unexpected key"),
        (lambda a: a["unary"]["Drone"].append(3), "extra entries"),
        (lambda a: a["unary"]["Drone"].__setitem__(0, 11), "outside"),
        (lambda a: a["pairs"].pop(pair_key("Responder 1", "Drone")), "missing"),
        (lambda a: a["pairs"][pair_key("Responder 1", "Responder 2")].pop(), "missing entries"),
        (lambda a: a["pairs"][pair_key("Responder 2", "Drone")][0].__setitem__(1, "hi"), "not a"),
    ],
    ids=[
        "no-pairs",
        "extra-key",
        "missing-agent",
        "unknown-agent",
        "long-unary",
        "out-of-range",
        "missing-pair",
        "short-pair",
        "not-a-number",
    ],
)
def test_parse_names_the_problem(change, problem):
    answer = good_answer()
    change(answer)
    with pytest.raises(ValueError, match=problem):
        parse_factored(answer, PROMPT.sizes, AGENTS, PAIRS)


def test_the_schema_has_one_table_per_declared_pair_only():
    schema = factored_schema(PROMPT.sizes, AGENTS, [(0, 1)])
    pairs = schema["properties"]["pairs"]
    assert pairs["required"] == [pair_key("Responder 1", "Responder 2")]
    assert pairs["additionalProperties"] is False
    lone = factored_schema(PROMPT.sizes, AGENTS, [])
    assert lone["required"] == ["unary"]


def test_declared_interactions_are_checked():
    prompt = PROMPT.with_options(PROMPT.options)
    bad = DecisionPrompt(prompt.scene, prompt.objective, prompt.options, "", (("Drone", "Ranger"),))
    with pytest.raises(InputError, match="unknown agent 'Ranger'"):
        _ = bad.pairs
    twice = DecisionPrompt(
        prompt.scene, prompt.objective, prompt.options, "", (("Drone", "Drone"),)
    )
    with pytest.raises(InputError, match="paired with itself"):
        _ = twice.pairs
    one = DecisionPrompt(
        prompt.scene, prompt.objective, prompt.options, "", (("Drone", "Responder 1"),)
    )
    assert one.pairs == [(0, 2)]


def test_a_bad_answer_is_re_asked_with_the_problem_and_the_game_sums_the_parts():
    broken = good_answer()
    broken["unary"]["Drone"] = [5, 6]
    client = scripted(broken, good_answer())
    game = design_factored_game(PROMPT, client)
    assert len(client.backend.received) == 2
    assert "unary.Drone: [5, 6] is too short" in client.backend.received[1][-1]["content"]
    # unary 2 + 3 + 7, pair (N, S) of the responders 9, the drone pairs 5 + 5
    assert game.value((0, 0, 2)) == pytest.approx(1 + 3 + 7 + 0 + 5 + 5)
    best = team_optimum(game)
    assert best.joint == {"Responder 1": "N", "Responder 2": "S", "Drone": "up"}


def test_no_valid_answer_is_an_error_never_a_filled_in_game():
    broken = good_answer()
    broken["pairs"] = {}
    with pytest.raises(LLMOutputError):
        design_factored_game(PROMPT, scripted(broken, broken, broken))


def test_votes_are_averaged():
    client = make_client(
        "scripted", replies=[json.dumps(good_answer(0)), json.dumps(good_answer(4))]
    )
    from gamellm.design import CallPlan

    game = design_factored_game(PROMPT, client, plan=CallPlan(votes=2, temperature=0.5, seed=1))
    assert game.pairwise[(0, 1)][1, 0] == pytest.approx(7.0)


def test_the_planner_records_the_parts_and_the_numbers_asked():
    design = DesignOptions(scores="factored", option_order="fixed")
    planner = GameLLMPlanner(scripted(good_answer()), lambda obs, legal: PROMPT, design)
    planner.reset(200000)
    chosen = planner.act(None, PROMPT.options)
    assert chosen == {"Responder 1": "N", "Responder 2": "S", "Drone": "up"}
    record = planner.trace[-1].to_json()
    assert record["scores"] == factored_count(PROMPT.sizes, PAIRS) == 7 + 4 + 6 + 6
    assert record["factored"]["players"] == list(AGENTS)
    assert "table" not in record
    assert record["tied_cells"] == 0
    assert score_count(PROMPT, DesignOptions()) == 12
    assert score_count(PROMPT, DesignOptions(scores="per-player")) == 36


def test_another_concept_plays_the_joint_table_of_a_small_factored_game():
    design = DesignOptions(scores="factored", option_order="fixed", concept="nash")
    planner = GameLLMPlanner(scripted(good_answer()), lambda obs, legal: PROMPT, design)
    planner.reset(200000)
    assert planner.act(None, PROMPT.options) == {
        "Responder 1": "N",
        "Responder 2": "S",
        "Drone": "up",
    }


def test_zero_sum_with_factored_scores_is_refused():
    with pytest.raises(ValueError, match="factored"):
        DesignOptions(scores="factored", concept="zero-sum")


def test_the_null_model_answers_factored_schemas():
    game = design_factored_game(PROMPT, make_client("null:random", cache=False))
    assert np.isfinite(game.value((1, 1, 1)))


def test_an_agent_with_one_option_gets_no_pair_table():
    busy = DecisionPrompt(
        "s", "o", {"Alice": ["a", "b"], "Bob": ["continue"], "Carol": ["c", "d", "e"]}
    )
    assert asked_pairs(busy) == [(0, 2)]
    assert score_count(busy, DesignOptions(scores="factored")) == 2 + 1 + 3 + 2 * 3
    answer = {"unary": {"Alice": [1, 2], "Bob": [5], "Carol": [3, 4, 5]}}
    answer["pairs"] = {pair_key("Alice", "Carol"): [[5, 5, 9], [5, 5, 5]]}
    game = design_factored_game(busy, scripted(answer))
    assert team_optimum(game).joint == {"Alice": "a", "Bob": "continue", "Carol": "e"}


@pytest.mark.slow
def test_the_embedded_model_answers_in_parts_greedy_and_expected():
    """The real SmolLM2 through llama.cpp: a valid factored answer, and expected scores read
    from its value probabilities at every leaf (not integers)."""
    from gamellm.design import CallPlan
    from gamellm.llm import Usage

    client = make_client("local", cache=False)
    greedy = design_factored_game(PROMPT, client)
    assert all(float(v).is_integer() for u in greedy.unary for v in u)
    usage = Usage()
    expected = design_factored_game(PROMPT, client, usage=usage, plan=CallPlan(scoring="expected"))
    leaves = [v for u in expected.unary for v in u]
    leaves += [v for p in expected.pairwise.values() for v in p.ravel()]
    assert len(leaves) == factored_count(PROMPT.sizes, PAIRS)
    assert any(not float(v).is_integer() for v in leaves)
    assert usage.calls == 1 and usage.completion_tokens > 0
