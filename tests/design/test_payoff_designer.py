"""Payoff designer: score tables are validated and re-asked, never filled in; pruning; direct."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gamellm.design import DecisionPrompt, choose_directly, design_game, parse_scores, prune_options
from gamellm.design.scores import check_table, table_schema
from gamellm.llm import LLMOutputError, Usage, make_client

PROMPT = DecisionPrompt(
    scene="Two agents, three doors.",
    objective="Open the right door together.",
    options={"Responder": ["left", "right"], "Drone": ["up", "down", "stay"]},
)
GOOD = json.dumps({"scores": [[1, 2, 3], [4, 5, 6]]})


def scripted(*replies):
    return make_client("scripted", replies=list(replies))


def last_user_message(client, call: int) -> str:
    return client.backend.received[call][-1]["content"]


# ----------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("table", "problem"),
    [
        ([[1, 2, 3]], "missing"),  # a row missing
        ([[1, 2, 3], [4, 5, 6], [4, 5, 6]], "extra"),  # a row duplicated
        ([[1, 2, 3], [4, 5]], "missing"),  # an entry missing
        ([[1, 2, 3, 9], [4, 5, 6]], "extra"),  # an extra entry
        ([[1, 2, "high"], [4, 5, 6]], "not a number"),
        ([[1, 2, None], [4, 5, 6]], "not a number"),
        ([[1, 2, True], [4, 5, 6]], "not a number"),
        ([[1, 2, 11], [4, 5, 6]], "outside"),
        ("1 2 3", "must be a list"),
    ],
)
def test_check_table_names_the_problem(table, problem):
    with pytest.raises(ValueError, match=problem):
        check_table(table, [2, 3], ["Responder", "Drone"])


def test_parse_scores_rejects_extra_keys_and_builds_team_payoffs():
    with pytest.raises(ValueError, match="unexpected key"):
        parse_scores({"scores": [[1, 2, 3], [4, 5, 6]], "note": "x"}, [2, 3], ["R", "D"])
    payoffs = parse_scores({"scores": [[1, 2, 3], [4, 5, 6]]}, [2, 3], ["R", "D"])
    assert payoffs.shape == (2, 2, 3) and np.array_equal(payoffs[0], payoffs[1])


def test_schema_fixes_the_shape_and_range():
    schema = table_schema([2, 3], ["R", "D"])
    rows = schema["properties"]["scores"]
    assert rows["minItems"] == rows["maxItems"] == 2
    assert rows["items"]["minItems"] == rows["items"]["maxItems"] == 3
    assert rows["items"]["items"] == {"type": "integer", "minimum": 0, "maximum": 10}


# ----------------------------------------------------------------------------- re-asking


@pytest.mark.parametrize(
    "bad",
    [
        json.dumps({"scores": [[1, 2, 3]]}),  # missing row
        json.dumps({"scores": [[1, 2, 3], [1, 2, 3], [4, 5, 6]]}),  # duplicated row
        json.dumps({"scores": [[1, 2, 3, 4], [4, 5, 6]]}),  # extra entry
        json.dumps({"scores": [[1, 2, "x"], [4, 5, 6]]}),  # non-numeric
        "the best pair is right/down",  # no JSON at all
    ],
)
def test_bad_table_is_reasked_and_the_good_answer_used(bad):
    client = scripted(bad, GOOD)
    record = Usage()
    game = design_game(PROMPT, client, usage=record)
    assert game.payoffs[0].tolist() == [[1, 2, 3], [4, 5, 6]]
    assert record.calls == 1 and record.retries == 1
    assert client.stats.as_dict()["calls"] == 1
    assert len(client.backend.received) == 2
    assert "could not be used" in last_user_message(client, 1)


def test_never_valid_table_raises_and_is_not_filled():
    bad = json.dumps({"scores": [[1, 2], [3, 4]]})
    client = scripted(bad, bad, bad)
    with pytest.raises(LLMOutputError):
        design_game(PROMPT, client, retries=2)
    assert client.stats.as_dict()["failures"] == 1


def test_prompt_lists_lettered_options_and_the_table_order():
    client = scripted(GOOD)
    design_game(PROMPT, client)
    text = last_user_message(client, 0)
    assert "A) left" in text and "B) right" in text and "C) stay" in text
    assert "2 rows, one per Responder option A..B" in text
    assert "3 integers per row, one per Drone option A..C" in text


def test_per_player_scores():
    reply = json.dumps(
        {"scores": {"Responder": [[1, 2, 3], [4, 5, 6]], "Drone": [[6, 5, 4], [3, 2, 1]]}}
    )
    game = design_game(PROMPT, scripted(reply), scores="per-player")
    assert game.payoffs[1].tolist() == [[6, 5, 4], [3, 2, 1]]
    missing = json.dumps({"scores": {"Responder": [[1, 2, 3], [4, 5, 6]]}})
    client = scripted(missing, reply)
    design_game(PROMPT, client, scores="per-player")
    assert client.stats.as_dict()["retries"] == 1


def test_eleven_by_eleven_answer_is_compact():
    options = {"Responder": [f"a{i}" for i in range(11)], "Drone": [f"b{i}" for i in range(11)]}
    answer = json.dumps({"scores": [[10] * 11] * 11}, separators=(",", ":"))
    game = design_game(DecisionPrompt("s", "o", options), scripted(answer))
    assert game.shape == (11, 11)
    # about 2-4 tokens per number: ~250-500 tokens, well inside the paper's 1024
    assert len(answer) < 600


# ----------------------------------------------------------------------------- pruning, direct


def test_prune_keeps_the_k_best_rated_options_in_order():
    options = {"Responder": ["a", "b", "c", "d"], "Drone": ["w", "x", "y", "z"]}
    prompt = DecisionPrompt("s", "o", options)
    client = scripted(json.dumps({"Responder": [1, 9, 9, 5], "Drone": [7, 0, 7, 7]}))
    pruned = prune_options(prompt, client, keep=2)
    assert pruned.options == {"Responder": ["b", "c"], "Drone": ["w", "y"]}


def test_direct_choice_maps_letters_and_reasks_unknown_letters():
    client = scripted(
        json.dumps({"Responder": "Q", "Drone": "A"}), json.dumps({"Responder": "B", "Drone": "C"})
    )
    assert choose_directly(PROMPT, client) == {"Responder": "right", "Drone": "stay"}
    assert client.stats.as_dict()["retries"] == 1
