"""The LLM planners: options shown in a seeded order that maps back, ties, the decision log."""

from __future__ import annotations

import json

import pytest

from gamellm.design import DecisionPrompt
from gamellm.llm import LLMOutputError, make_client
from gamellm.planners import DesignOptions, DirectLLMPlanner, GameLLMPlanner

OPTIONS = {"R": [f"r{i}" for i in range(6)], "D": [f"d{i}" for i in range(6)]}


def adapter(observation, legal):
    return DecisionPrompt("scene", "objective", {a: list(o) for a, o in legal.items()})


def direct(design: DesignOptions, model: str = "null:first") -> DirectLLMPlanner:
    return DirectLLMPlanner(make_client(model), adapter, design)


def picks(planner, seed: int, decisions: int = 4) -> list[dict]:
    planner.reset(seed)
    return [planner.act(None, OPTIONS) for _ in range(decisions)]


def test_a_fixed_order_hands_position_bias_to_the_first_option():
    chosen = picks(direct(DesignOptions(option_order="fixed")), 200_000, 6)
    assert all(c == {"R": "r0", "D": "d0"} for c in chosen)  # null:first always says "A"


def test_a_shuffled_order_maps_the_letter_back_to_a_different_option_each_time():
    planner = direct(DesignOptions())
    chosen = picks(planner, 200_000, 6)
    assert len({c["R"] for c in chosen}) > 1
    for c, entry in zip(chosen, planner.trace, strict=True):
        assert c["R"] == entry.options["R"][0]  # "A" is the first option shown
        assert sorted(entry.options["R"]) == OPTIONS["R"]
        assert entry.options["R"] == [OPTIONS["R"][i] for i in entry.order["R"]]


def test_the_order_is_deterministic_under_the_episode_seed():
    assert picks(direct(DesignOptions()), 7) == picks(direct(DesignOptions()), 7)
    assert picks(direct(DesignOptions()), 7) != picks(direct(DesignOptions()), 8)


def test_game_llm_breaks_ties_of_a_flat_table_at_random_and_counts_them():
    flat = GameLLMPlanner(make_client("null:first"), adapter, DesignOptions(option_order="fixed"))
    assert picks(flat, 3, 3) == [{"R": "r0", "D": "d0"}] * 3
    assert flat.figures() == {"tables": 3, "cells": 108, "tied_cells": 108}
    shuffled = GameLLMPlanner(make_client("null:first"), adapter, DesignOptions())
    chosen = picks(shuffled, 3, 6)
    assert len({(c["R"], c["D"]) for c in chosen}) > 1
    entry = shuffled.trace[0]
    assert entry.tied_cells == 36 and entry.table is not None and len(entry.table["R"]) == 6


def test_the_decision_log_keeps_answers_cost_and_failures():
    good = json.dumps({"scores": [[1] * 6] * 6})
    client = make_client("scripted", cache=False, replies=[good, "junk", "junk", "junk"])
    planner = GameLLMPlanner(client, adapter, DesignOptions(option_order="fixed"))
    planner.reset(0)
    planner.act(None, OPTIONS)
    with pytest.raises(LLMOutputError):  # the second decision never validates
        planner.act(None, OPTIONS)
    first, second = (d.to_json() for d in planner.trace)
    assert first["answers"] == [good] and first["llm"]["calls"] == 1 and "error" not in first
    assert second["chosen"] == {} and second["error"]["type"] == "LLMOutputError"
    assert second["error"]["last_answer"] == "junk" and len(second["error"]["problems"]) == 3
    assert planner.usage.calls == first["llm"]["calls"] + second["llm"]["calls"]
