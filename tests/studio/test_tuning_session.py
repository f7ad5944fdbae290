"""The step API the studio drives (`gamellm.design.tuning.session`), and `tune()` built on it."""

from __future__ import annotations

import json

import pytest
from studio_helpers import SCENARIO, round_replies, strip_volatile

from gamellm.design.tuning import BaselineTuner, LLMTuner, TuningSession, tune
from gamellm.design.tuning.result import ACCEPT, RETRY, Feedback
from gamellm.errors import InputError
from gamellm.games.trajectory import load_scenario
from gamellm.llm import make_client


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(SCENARIO)


def goal_of(scenario):
    return " ".join(scenario.raw["goal"].split())


def llm_session(scenario, folder, replies, **options):
    client = make_client("scripted", replies=replies)
    tuner = LLMTuner(client, scenario, goal_of(scenario))
    options.setdefault("rounds", 4)
    options.setdefault("feedback_mode", "human")
    return TuningSession(scenario, tuner, folder, goal=goal_of(scenario), **options), client


@pytest.mark.slow
def test_steps_played_one_by_one_write_what_tune_writes(scenario, tmp_path):
    verdicts = iter([Feedback(RETRY, "pass on the right"), Feedback(ACCEPT, "")])
    client = make_client("scripted", replies=round_replies("left", "right"))
    looped = tune(
        scenario,
        LLMTuner(client, scenario, goal_of(scenario)),
        tmp_path / "loop",
        goal=goal_of(scenario),
        feedback=lambda record: next(verdicts),
        feedback_mode="human",
    )
    session, _ = llm_session(scenario, tmp_path / "steps", round_replies("left", "right"))
    for verdict in (Feedback(RETRY, "pass on the right"), Feedback(ACCEPT, "")):
        record = session.play(session.propose())
        assert session.pending is record and not session.can_propose
        ended = session.give_feedback(verdict)
    assert ended is not None and ended.status == looped.status == "met"
    history = [
        json.loads((f / "history.json").read_text())
        for f in (tmp_path / "loop", tmp_path / "steps")
    ]
    assert [strip_volatile(r) for r in history[0]] == [strip_volatile(r) for r in history[1]]
    for folder in (tmp_path / "loop", tmp_path / "steps"):
        assert (folder / "params_evolution.png").is_file()
        assert (folder / "round_02" / "trajectories.png").is_file()


def test_steps_out_of_order_say_why(scenario, tmp_path):
    session, _ = llm_session(scenario, tmp_path / "r", round_replies("left"), rounds=1)
    with pytest.raises(InputError, match="no round waits"):
        session.give_feedback(Feedback(RETRY, "x"))
    with pytest.raises(InputError, match="design one first"):
        session.edit({})
    proposal = session.propose()
    session.play(proposal)
    with pytest.raises(InputError, match="round 1 waits for feedback"):
        session.propose()
    with pytest.raises(InputError, match="waits for feedback"):
        session.play(proposal)
    with pytest.raises(ValueError, match="accept, retry or stop"):
        session.give_feedback(Feedback("maybe"))
    assert session.give_feedback(Feedback(RETRY, "again")) is None
    assert not session.can_propose and "round cap (1)" in session.why_not()
    result = session.exhaust()
    assert result.status == "exhausted"
    with pytest.raises(InputError, match="has ended"):
        session.propose()


def test_a_persons_edit_is_checked_replayed_and_recorded(scenario, tmp_path):
    session, _ = llm_session(scenario, tmp_path / "r", round_replies("left"))
    first = session.play(session.propose())
    with pytest.raises(
        ValueError, match=r"Green\.w_lane: Input should be greater than or equal to 0\.001, got -1"
    ):
        session.edit({**first.params, "Green": {**first.params["Green"], "w_lane": -1}})
    with pytest.raises(ValueError, match="unknown key 'w_fun' in Red"):
        session.edit({**first.params, "Red": {**first.params["Red"], "w_fun": 1}})
    assert session.edit(first.params) is first  # nothing changed: nothing replayed
    changed = {**first.params, "Green": {**first.params["Green"], "target_lane": "right"}}
    replay = session.edit(changed)
    assert replay.round == 1 and session.records == [replay] and session.pending is replay
    assert replay.description == first.description and replay.llm == first.llm
    assert replay.edit == {
        "by": "person",
        "proposed": first.params,
        "changes": [{"player": "Green", "field": "target_lane", "from": "left", "to": "right"}],
    }
    again = session.edit({**changed, "Red": {**changed["Red"], "w_lane": 2.0}})
    assert again.edit["proposed"] == first.params and len(again.edit["changes"]) == 2
    stored = json.loads((tmp_path / "r" / "history.json").read_text())
    assert {c["field"] for c in stored[0]["edit"]["changes"]} == {"w_lane", "target_lane"}
    assert json.loads((tmp_path / "r" / "round_01" / "params.json").read_text()) == again.params
    # an edited round is still a valid round record of the documented format
    from jsonschema import Draft202012Validator

    from gamellm.design.tuning.rundir import RoundRecord
    from gamellm.schemas import schema

    Draft202012Validator(schema("tuning-round")).validate(stored[0])
    assert RoundRecord.from_dict(stored[0]).edit == stored[0]["edit"]


def test_drawing_can_wait_until_the_round_is_shown(scenario, tmp_path):
    session = TuningSession(
        scenario, BaselineTuner(scenario), tmp_path / "r", goal="g", feedback_mode="human"
    )
    record = session.play(session.propose(), draw=False)
    png = tmp_path / "r" / "round_01" / "trajectories.png"
    assert (tmp_path / "r" / "round_01" / "result.json").is_file() and not png.exists()
    session.draw()
    assert png.is_file() and record.timing["solve_and_write_s"] > 0
    session.give_feedback(Feedback(RETRY, "more"), draw=False)
    assert not (tmp_path / "r" / "params_evolution.png").exists()
    session.play(session.propose(), draw=False)
    session.draw()  # the evolution plot shows the judged round only, as tune() draws it
    assert (tmp_path / "r" / "params_evolution.png").is_file()


@pytest.mark.slow
def test_raising_the_cap_reopens_an_exhausted_run_but_not_an_ended_one(scenario, tmp_path):
    session = TuningSession(
        scenario, BaselineTuner(scenario), tmp_path / "r", goal="g", rounds=1, feedback_mode="human"
    )
    session.play(session.propose())
    session.give_feedback(Feedback(RETRY, "more"))
    assert session.exhaust().status == "exhausted"
    session.set_rounds(2)
    assert session.result is None and session.can_propose
    assert json.loads((tmp_path / "r" / "run.json").read_text())["status"] == "running"
    session.play(session.propose())
    session.give_feedback(Feedback(ACCEPT, ""))
    with pytest.raises(InputError, match="has ended"):
        session.set_rounds(5)


def test_a_failed_proposal_ends_the_run_failed_and_keeps_rounds(scenario, tmp_path):
    session, _ = llm_session(scenario, tmp_path / "r", [*round_replies("left"), "x", "y", "z"])
    session.play(session.propose())
    session.give_feedback(Feedback(RETRY, "again"))
    assert session.propose() is None
    assert session.result.status == "failed" and "round 2" in session.result.message
    assert len(session.records) == 1
