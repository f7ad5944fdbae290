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


def test_stage_one_accuracy_counts_the_lane_and_speed_facts(case):
    slots = truth_slots(case.scenario, case.truth, case.params)
    cars = list(case.truth)
    slots[cars[0]]["lane"] = next(
        lane for lane in case.scenario.road.lanes if lane != case.truth[cars[0]]["lane"]
    )
    slots[cars[1]]["speed"] = case.truth[cars[1]]["speed"] + 0.05  # within the tolerance
    score = stage1_accuracy(slots, case.truth)
    assert score["facts"] == 2 * len(cars) and score["wrong"] == [f"{cars[0]}.lane"]
    assert score["accuracy"] == pytest.approx(1 - 1 / (2 * len(cars)))
    assert stage1_accuracy(None, case.truth) is None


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
