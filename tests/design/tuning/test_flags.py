"""Suspicious rounds are flagged: stage 2 contradicting stage 1 on a lane or a speed, and
parameters unchanged after feedback; the flags are in history.json and round_NN/flags.json."""

from __future__ import annotations

import json

import pytest

from gamellm.design.tuning.flags import history_flags, round_flags
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.result import RETRY, Feedback
from gamellm.design.tuning.session import TuningSession
from gamellm.games.trajectory import load_scenario
from gamellm.llm import make_client
from tuning_replies import SCENARIO, motion_reply, params_reply

SLOTS = {"Green": {"speed": 0.9, "lane": "right"}, "Red": {"speed": 0.6, "lane": "left"}}
PARAMS = {
    "Green": {"target_speed": 0.9, "target_lane": "right"},
    "Red": {"target_speed": 0.6, "target_lane": "left"},
}


def test_a_round_whose_parameters_match_its_description_has_no_flag():
    assert round_flags({"params": PARAMS, "description_slots": SLOTS}) == []
    close = json.loads(json.dumps(PARAMS))
    close["Green"]["target_speed"] = 0.905  # within rounding of the stated 0.9 m/s
    assert round_flags({"params": close, "description_slots": SLOTS}) == []


def test_stage_two_contradicting_stage_one_is_flagged_per_car_and_field():
    wrong = json.loads(json.dumps(PARAMS))
    wrong["Green"].update(target_lane="left", target_speed=0.5)
    flags = round_flags({"params": wrong, "description_slots": SLOTS})
    assert [(f["kind"], f["player"], f["field"]) for f in flags] == [
        ("contradiction", "Green", "target_lane"),
        ("contradiction", "Green", "target_speed"),
    ]
    assert flags[0]["text"] == (
        "stage 1 says Green drives in the right lane; stage 2 set target_lane left"
    )


def test_a_persons_edit_is_not_the_models_answer():
    edited = json.loads(json.dumps(PARAMS))
    edited["Green"]["target_lane"] = "left"  # the person's value; the model proposed "right"
    record = {"params": edited, "description_slots": SLOTS, "edit": {"proposed": PARAMS}}
    assert round_flags(record) == []


@pytest.mark.parametrize(
    ("decision", "feedback", "flagged"),
    [("retry", "Green should pass on the right", True), ("retry", "", False), (None, None, False)],
)
def test_unchanged_parameters_after_feedback_are_flagged(decision, feedback, flagged):
    previous = {"round": 1, "params": PARAMS, "decision": decision, "feedback": feedback}
    flags = round_flags({"round": 2, "params": PARAMS}, previous)
    assert [f["kind"] for f in flags] == (["unchanged"] if flagged else [])
    changed = json.loads(json.dumps(PARAMS))
    changed["Red"]["target_speed"] = 0.5
    assert round_flags({"round": 2, "params": changed}, previous) == []


def test_a_history_written_before_flags_is_flagged_when_read():
    old = [{"round": 1, "params": PARAMS, "decision": "retry", "feedback": "faster"}]
    old.append({"round": 2, "params": PARAMS})
    assert [[f["kind"] for f in flags] for flags in history_flags(old)] == [[], ["unchanged"]]
    stored = [{**old[0], "flags": []}, {**old[1], "flags": []}]
    assert history_flags(stored) == [[], []]  # what a round recorded is kept


def test_the_session_writes_the_flags_with_the_round(tmp_path):
    scenario = load_scenario(SCENARIO)
    # round 1: the description says Green goes right, the parameters keep it left;
    # round 2: after feedback, the same parameters again (twice: the re-ask gets them too)
    replies = [
        motion_reply("right"),
        params_reply("left"),
        motion_reply("right"),
        params_reply("left"),
        params_reply("left"),
    ]
    client = make_client("scripted", replies=replies)
    tuner = LLMTuner(client, scenario, "Green overtakes Red on the right")
    session = TuningSession(
        scenario, tuner, tmp_path / "run", goal="Green overtakes", rounds=3, feedback_mode="human"
    )
    first = session.play(session.propose(), draw=False)
    assert [(f["kind"], f["field"]) for f in first.flags] == [("contradiction", "target_lane")]
    session.give_feedback(Feedback(RETRY, "Green must change to the right lane"), draw=False)
    second = session.play(session.propose(), draw=False)
    kinds = [f["kind"] for f in second.flags]
    assert kinds == ["contradiction", "unchanged"]
    history = json.loads((tmp_path / "run" / "history.json").read_text())
    assert [[f["kind"] for f in r["flags"]] for r in history] == [["contradiction"], kinds]
    on_disk = json.loads((tmp_path / "run" / "round_02" / "flags.json").read_text())
    assert on_disk == second.flags
    # a person's correction is not the model's answer: the replayed round keeps its flags
    fixed = json.loads(json.dumps(second.params))
    fixed["Green"]["target_lane"] = "right"
    replay = session.edit(fixed, draw=False)
    assert [f["kind"] for f in replay.flags] == ["contradiction", "unchanged"]
    assert (tmp_path / "run" / "round_02" / "flags.json").is_file()


def test_who_yields_stage_two_against_stage_one_is_flagged():
    slots = {
        "Red": {**SLOTS["Red"], "lane_keeping": "very reluctant"},
        "Green": {**SLOTS["Green"], "lane_keeping": "willing"},
    }
    agree = json.loads(json.dumps(PARAMS))
    agree["Red"]["w_lane"], agree["Green"]["w_lane"] = 10.0, 1.0
    assert round_flags({"params": agree, "description_slots": slots}) == []
    equal = json.loads(json.dumps(agree))
    equal["Red"]["w_lane"] = 1.0  # equal weights do not contradict an order
    assert round_flags({"params": equal, "description_slots": slots}) == []
    swapped = json.loads(json.dumps(agree))
    swapped["Red"]["w_lane"], swapped["Green"]["w_lane"] = 1.0, 10.0
    flags = round_flags({"params": swapped, "description_slots": slots})
    assert [(f["kind"], f["player"], f["field"]) for f in flags] == [
        ("contradiction", "Red", "w_lane")
    ]
    assert "Red is very reluctant to leave its lane and Green willing" in flags[0]["text"]
