"""Votes, expected scores and seeded tie-breaks in the payoff designer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gamellm.design import (
    CallLog,
    CallPlan,
    DecisionPrompt,
    choose_directly,
    design_game,
    prune_options,
)
from gamellm.llm import make_client
from gamellm.llm.types import BackendReply

PROMPT = DecisionPrompt(
    scene="Two agents.",
    objective="Do well.",
    options={"R": ["a", "b"], "D": ["x", "y", "z"]},
)


def scripted(*replies):
    return make_client("scripted", cache=False, replies=list(replies))


def table(rows):
    return json.dumps({"scores": rows})


def test_votes_average_the_tables_before_solving():
    client = scripted(table([[0, 2, 4], [6, 8, 10]]), table([[10, 8, 6], [4, 2, 0]]))
    plan, log = CallPlan(votes=2, temperature=0.7, seed=11), CallLog()
    game = design_game(PROMPT, client, plan=plan, log=log)
    assert game.payoffs[0].tolist() == [[5, 5, 5], [5, 5, 5]]
    assert len(log.answers) == 2 and log.usage.calls == 2
    assert client.stats.as_dict()["calls"] == 2


def test_expected_scoring_uses_the_model_probabilities_of_each_cell():
    probs = {("scores", 0, 0): {2: 0.5, 4: 0.5}, ("scores", 1, 2): {9: 0.25, 10: 0.75}}
    reply = BackendReply(table([[3, 3, 3], [3, 3, 10]]), value_probs=probs)
    game = design_game(PROMPT, scripted(reply), plan=CallPlan(scoring="expected"))
    assert game.payoffs[0][0][0] == pytest.approx(3.0)  # E = 0.5·2 + 0.5·4
    assert game.payoffs[0][1][2] == pytest.approx(9.75)
    assert game.payoffs[0][0][1] == 3.0  # no distribution for that cell: its answer stands


def test_direct_choice_by_majority_and_ties_by_the_seeded_order():
    votes = ['{"R": "B", "D": "A"}', '{"R": "B", "D": "C"}', '{"R": "A", "D": "B"}']
    joint = choose_directly(
        PROMPT, scripted(*votes), plan=CallPlan(votes=3, temperature=1.0, seed=1)
    )
    assert joint["R"] == "b"  # two votes of three
    # D is a three-way tie: the generator decides, and a fixed one decides the same way
    again = choose_directly(
        PROMPT,
        scripted(*votes),
        plan=CallPlan(votes=3, temperature=1.0, seed=1, rng=np.random.default_rng(5)),
    )
    picks = {
        choose_directly(
            PROMPT,
            scripted(*votes),
            plan=CallPlan(votes=3, temperature=1.0, seed=1, rng=np.random.default_rng(s)),
        )["D"]
        for s in range(12)
    }
    assert joint["D"] == "x" and again["D"] in {"x", "y", "z"} and len(picks) > 1


def test_direct_choice_with_expected_scoring_takes_the_most_probable_letter():
    probs = {("R",): {"A": 0.4, "B": 0.6}, ("D",): {"A": 0.1, "B": 0.2, "C": 0.7}}
    reply = BackendReply('{"R": "A", "D": "A"}', value_probs=probs)
    joint = choose_directly(PROMPT, scripted(reply), plan=CallPlan(scoring="expected"))
    assert joint == {"R": "b", "D": "z"}


def test_pruning_ties_go_to_the_seeded_order_or_the_earlier_option():
    wide = DecisionPrompt("s", "o", {"R": ["a", "b", "c", "d"], "D": ["w", "x", "y", "z"]})
    flat = json.dumps({"R": [5, 5, 5, 5], "D": [5, 5, 5, 5]})
    kept = prune_options(wide, scripted(flat), 2)
    assert kept.options == {"R": ["a", "b"], "D": ["w", "x"]}
    seen = set()
    for s in range(10):
        plan = CallPlan(rng=np.random.default_rng(s))
        seen.add(tuple(prune_options(wide, scripted(flat), 2, plan=plan).options["R"]))
    assert len(seen) > 1
