"""The graded reference tuner and the per-answer scores: exactly k fields spoiled, the same
ones for the same seed; stage-1 accuracy from the structured slots; stage-2 consistency."""

from __future__ import annotations

import pytest

from gamellm.design.tuning.graded import (
    GradedTuner,
    corrupt_params,
    stage1_accuracy,
    stage2_consistency,
    truth_slots,
)
from gamellm.design.tuning.motion import place_index, places
from gamellm.design.tuning.suite import load_suite, meets


@pytest.fixture(scope="module")
def case():
    return next(c for c in load_suite("drive-suite:tuning").cases if c.template == "yield")


@pytest.mark.parametrize("k", [0, 1, 2, 3, 4])
def test_exactly_k_fields_are_spoiled_the_same_way_for_the_same_seed(case, k):
    params, changes = corrupt_params(case.scenario, case.params, k, "s")
    assert len(changes) == k
    assert len({(c["player"], c["field"]) for c in changes}) == k
    differ = [
        (car, name)
        for car, values in params.items()
        for name, value in values.items()
        if case.params[car].get(name) != value
    ]
    assert sorted(differ) == sorted((c["player"], c["field"]) for c in changes)
    assert corrupt_params(case.scenario, case.params, k, "s") == (params, changes)
    if k:
        assert corrupt_params(case.scenario, case.params, k, "other")[1] != changes or k == 8


def test_too_many_fields_is_a_clear_error(case):
    with pytest.raises(ValueError, match="corrupt"):
        corrupt_params(case.scenario, case.params, 99, "s")


def test_at_k_zero_the_graded_answer_meets_the_scenario_and_states_the_truth(case):
    tuner = GradedTuner(case.scenario, case.truth, case.params, 0, "s")
    proposal = tuner.propose([])
    assert proposal.params == case.params and proposal.description
    assert meets(case.scenario, proposal.params)[0]
    assert stage1_accuracy(proposal.description_slots, case.truth)["accuracy"] == 1.0
    assert stage2_consistency(proposal.description_slots, proposal.params)["consistent"]


def test_stage_one_accuracy_counts_the_lane_speed_and_order_facts(case):
    slots = truth_slots(case.scenario, case.truth, case.params)
    cars = list(case.truth)
    pairs = sum(len(fact["ahead_of"]) for fact in case.truth.values())
    assert pairs >= 1  # a yield: the follower ends ahead of the lead
    facts = 2 * len(cars) + pairs
    slots[cars[0]]["lane"] = next(
        lane for lane in case.scenario.road.lanes if lane != case.truth[cars[0]]["lane"]
    )
    slots[cars[1]]["speed"] = case.truth[cars[1]]["speed"] + 0.05  # within the tolerance
    score = stage1_accuracy(slots, case.truth)
    assert score["facts"] == facts and score["wrong"] == [f"{cars[0]}.lane"]
    assert score["accuracy"] == pytest.approx(1 - 1 / facts)
    assert stage1_accuracy(None, case.truth) is None


def test_who_ends_ahead_is_read_from_the_place_slots(case):
    lead, follower = list(case.truth)[:2]
    assert case.truth[follower]["ahead_of"] == [lead]
    slots = truth_slots(case.scenario, case.truth, case.params)
    assert (slots[follower]["place"], slots[lead]["place"]) == ("first", "second")
    fact = f"{follower}.ahead_of.{lead}"
    for follower_place, lead_place in [("second", "first"), ("first", "first")]:
        slots[follower]["place"], slots[lead]["place"] = follower_place, lead_place
        assert fact in stage1_accuracy(slots, case.truth)["wrong"]
    del slots[lead]["place"]  # a place left unstated states no order
    assert fact in stage1_accuracy(slots, case.truth)["wrong"]


def test_the_place_words_go_past_the_written_ones():
    words = places(23)
    assert words[:3] == ("first", "second", "third")
    assert words[8:12] == ("9th", "10th", "11th", "12th")
    assert words[20:] == ("21st", "22nd", "23rd")
    assert [place_index(w) for w in words] == list(range(23))
    assert [place_index(w) for w in ("zeroth", "3rd", "9st")] == [None, None, None]


def test_stage_two_consistency_names_lanes_speeds_and_who_yields(case):
    slots = truth_slots(case.scenario, case.truth, case.params)
    lead, follower = list(case.truth)[:2]  # the lead yields (willing), the follower holds
    assert slots[lead]["lane_keeping"] == "willing"
    assert slots[follower]["lane_keeping"] == "reluctant"
    params = {car: dict(values) for car, values in case.params.items()}
    params[lead]["w_lane"] = 100.0  # the yielding car now holds its lane hardest
    params[follower]["target_speed"] = 0.1
    found = stage2_consistency(slots, params)
    assert not found["consistent"]
    # every reluctant car (the follower, any traffic) now weighs its lane less than the lead
    assert {f"{follower}.target_speed", f"{follower}.w_lane"} <= set(found["contradictions"])
    assert not [c for c in found["contradictions"] if c.startswith(f"{lead}.")]
