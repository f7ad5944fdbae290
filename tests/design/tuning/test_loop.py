"""The cost-tuning loop: scripted model double, real solver, files, feedback, rejection, resume."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import jsonschema
import pytest

from gamellm.cli import main
from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import RETRY, STOP, Feedback, auto_feedback, tune
from gamellm.design.tuning.schema import check_params, params_schema
from gamellm.errors import InputError
from gamellm.games.trajectory import load_scenario
from gamellm.llm import make_client
from tuning_replies import SCENARIO, motion_reply, params_reply

GOAL_WORDS = "Green overtakes Red via the right lane"


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(SCENARIO)


def _tuner(scenario, replies, retries=2):
    client = make_client("scripted", replies=replies)
    return client, LLMTuner(client, scenario, GOAL_WORDS, retries=retries)


@pytest.mark.slow
def test_loop_with_feedback_reaching_the_prompt_and_files_written(scenario, tmp_path):
    replies = [
        motion_reply("left"),
        params_reply("left"),
        motion_reply("right"),
        params_reply("right"),
    ]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=4)
    assert result.success and result.status == "met" and result.rounds == 2
    first, _second = result.records
    assert not first.expectation_met and first.decision == RETRY
    assert "should overtake Red on the right" in first.feedback
    # Round 2's prompts carry round 1's parameters, outcome and feedback (both stages).
    received = client.backend.received
    assert len(received) == 4
    for messages in received[2:]:
        text = "\n".join(m["content"] for m in messages)
        assert first.feedback in text
        assert first.summary_text.split(".")[0] in text
    # Every call: the run's system message and one user message (history, then the request).
    assert all([m["role"] for m in messages] == ["system", "user"] for messages in received)
    assert len({messages[0]["content"] for messages in received}) == 1
    # Stage 2's schema is built from the scenario and was sent to the backend.
    schema = client.backend.schemas[1]
    assert schema["required"] == ["Red", "Green"] and schema["additionalProperties"] is False
    assert schema["properties"]["Green"]["properties"]["target_lane"]["enum"] == ["left", "right"]
    # Files, written per round.
    run = tmp_path / "run"
    for name in ("run.json", "history.json", "params_evolution.png"):
        assert (run / name).is_file()
    for n in (1, 2):
        folder = run / f"round_{n:02d}"
        for name in (
            "params.json",
            "description.txt",
            "result.json",
            "summary.json",
            "summary.txt",
            "check.json",
            "feedback.txt",
            "trajectories.png",
        ):
            assert (folder / name).is_file(), f"{folder}/{name}"
    params = json.loads((run / "round_02" / "params.json").read_text())
    assert params["Green"]["target_lane"] == "right"
    assert (
        "Green aims to drive in the right lane."
        in (run / "round_02" / "description.txt").read_text()
    )
    stored = json.loads((run / "run.json").read_text())
    assert stored["status"] == "met" and stored["success"] is True


BAD_PARAMS = {
    "negative weight": (params_reply("right", w_lane=-1.0), "Green.w_lane"),
    "NaN weight": (params_reply("right", w_speed=float("nan")), "Green.w_speed"),
    "unknown lane": (params_reply("middle"), "middle"),
    "unknown player": (json.dumps({**json.loads(params_reply()), "Blue": {}}), "Blue"),
    "extra field": (params_reply("right", w_fun=1.0), "w_fun"),
    "code instead of JSON": ("import os\nos.system('rm -rf /')\n", "no JSON object"),
    "missing player": (json.dumps({"Green": json.loads(params_reply())["Green"]}), "Red"),
}


@pytest.mark.parametrize("kind", list(BAD_PARAMS))
@pytest.mark.slow
def test_bad_parameters_are_rejected_and_re_asked_never_used(scenario, tmp_path, kind):
    bad, quoted = BAD_PARAMS[kind]
    replies = [motion_reply("right"), bad, params_reply("right")]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=1)
    received = client.backend.received
    assert len(received) == 3  # the bad answer was re-asked
    assert quoted in received[2][-1]["content"]  # ... quoting the error
    (record,) = result.records
    assert record.params == check_params(json.loads(params_reply("right")), scenario)
    assert result.success
    assert client.stats.as_dict()["retries"] == 1


def test_unfilled_motion_slots_are_re_asked(scenario, tmp_path):
    unfilled = json.loads(motion_reply())
    unfilled["Green"]["lane"] = "{CHOICE: [left, right]}"
    replies = [json.dumps(unfilled), motion_reply("right"), params_reply("right")]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=1)
    assert result.success
    assert "Green.lane" in client.backend.received[1][-1]["content"]


def test_after_the_retries_the_run_stops_with_a_message_and_files_intact(scenario, tmp_path):
    bad = params_reply("right", w_lane=float("nan"))
    replies = [motion_reply("left"), params_reply("left"), motion_reply("right"), bad, bad, bad]
    _client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=4)
    assert result.status == "failed" and not result.success
    assert "round 2" in result.message and "no usable answer" in result.message
    assert result.rounds == 1
    run = tmp_path / "run"
    stored = json.loads((run / "run.json").read_text())
    assert stored["status"] == "failed" and "round 2" in stored["message"]
    assert len(json.loads((run / "history.json").read_text())) == 1
    assert (run / "round_01" / "params.json").is_file()
    assert not (run / "round_02" / "params.json").exists()


def test_cli_json_reports_a_failed_run_with_exit_1(scenario, tmp_path, monkeypatch, capsys):
    replies = [motion_reply(), "no json here", "still none", "never"]
    client = make_client("scripted", replies=replies)
    monkeypatch.setattr("gamellm.cli.tune.client_from_args", lambda args, run_dir=None: client)
    out = tmp_path / "run"
    code = main(["tune", SCENARIO, "--feedback", "auto", "--out", str(out), "--json"])
    assert code == 1
    payload = json.loads(capsys.readouterr().out)
    assert payload["success"] is False and payload["status"] == "failed"
    assert payload["rounds"] == 0 and payload["params"] == []
    assert payload["llm"]["calls"] == 2 and payload["llm"]["failures"] == 1
    assert (out / "run.json").is_file()


def test_cli_json_with_the_scripted_model(tmp_path, monkeypatch, capsys):
    client = make_client("scripted", replies=[motion_reply("right"), params_reply("right")])
    monkeypatch.setattr("gamellm.cli.tune.client_from_args", lambda args, run_dir=None: client)
    code = main(
        [
            "tune",
            SCENARIO,
            "--feedback",
            "auto",
            "--out",
            str(tmp_path / "r"),
            "--json",
            "--rounds",
            "3",
        ]
    )
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    assert set(payload) >= {"rounds", "success", "params", "llm"}
    assert payload["rounds"] == 1 and payload["success"] is True
    assert payload["params"][0]["Green"]["target_lane"] == "right"
    assert payload["llm"]["calls"] == 2


@pytest.mark.slow
def test_human_feedback_text_reaches_the_model_and_ok_accepts(scenario, tmp_path, monkeypatch):
    from gamellm.cli.tune import human_feedback

    stdin = io.StringIO("Green should pass Red in the right lane\nok\n")
    stderr = io.StringIO()
    replies = [
        motion_reply("left"),
        params_reply("left"),
        motion_reply("right"),
        params_reply("right"),
    ]
    client, tuner = _tuner(scenario, replies)
    result = tune(
        scenario,
        tuner,
        tmp_path / "run",
        goal=GOAL_WORDS,
        rounds=5,
        feedback=human_feedback(stdin, stderr),
        feedback_mode="human",
    )
    assert result.rounds == 2 and result.accepted and result.success
    assert "Green should pass Red in the right lane" in client.backend.received[2][-1]["content"]
    assert "round 1" in stderr.getvalue()


@pytest.mark.slow
def test_quit_stops_and_resume_continues(scenario, tmp_path):
    from gamellm.cli.tune import human_feedback

    run = tmp_path / "run"
    tuner = BaselineTuner(scenario, seed=0)
    first = tune(
        scenario,
        tuner,
        run,
        goal=GOAL_WORDS,
        rounds=8,
        feedback=human_feedback(io.StringIO("not yet\nquit\n"), io.StringIO()),
        feedback_mode="human",
    )
    assert first.status == "stopped" and first.rounds == 2
    # A stopped run does not resume further; an interrupted one does.
    again = tune(
        scenario,
        BaselineTuner(scenario, seed=0),
        run,
        goal=GOAL_WORDS,
        rounds=8,
        resume=True,
        feedback=auto_feedback,
    )
    assert again.status == "stopped" and again.rounds == 2


@pytest.mark.slow
def test_interrupted_run_resumes_where_it_stopped(scenario, tmp_path):
    run = tmp_path / "run"
    calls = {"n": 0}

    def flaky(record):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return auto_feedback(record)

    with pytest.raises(KeyboardInterrupt):
        tune(
            scenario,
            BaselineTuner(scenario, seed=0),
            run,
            goal=GOAL_WORDS,
            rounds=8,
            feedback=flaky,
        )
    history = json.loads((run / "history.json").read_text())
    assert len(history) == 2 and history[1]["decision"] is None
    resumed = tune(
        scenario, BaselineTuner(scenario, seed=0), run, goal=GOAL_WORDS, rounds=8, resume=True
    )
    fresh = tune(
        scenario, BaselineTuner(scenario, seed=0), tmp_path / "fresh", goal=GOAL_WORDS, rounds=8
    )
    assert resumed.success and resumed.params == fresh.params
    with pytest.raises(InputError, match="already holds a run"):
        tune(scenario, BaselineTuner(scenario), run, goal=GOAL_WORDS, rounds=8)
    with pytest.raises(InputError, match="goal: was"):
        tune(scenario, BaselineTuner(scenario), run, goal="something else", rounds=8, resume=True)


def test_schema_is_built_from_the_scenario(scenario):
    schema = params_schema(scenario)
    jsonschema.Draft202012Validator.check_schema(schema)
    green = schema["properties"]["Green"]
    assert green["additionalProperties"] is False
    assert green["properties"]["target_speed"]["minimum"] == 0.0
    assert green["properties"]["target_speed"]["maximum"] == 1.5
    assert green["properties"]["w_lane"]["minimum"] > 0
    assert math.isfinite(green["properties"]["w_lane"]["maximum"])
    assert set(green["required"]) >= {
        "target_speed",
        "target_lane",
        "w_speed",
        "w_lane",
        "w_heading",
    }
    jsonschema.validate(json.loads(params_reply("right")), schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(json.loads(params_reply("right", w_fun=1.0)), schema)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"Red": {}, "Green": {}}, "missing parameter"),
        ("[1, 2]", "JSON object"),
        ({"Red": {"target_speed": 9.0}}, "Red.target_speed: 9 is outside the road's speed"),
        ({"Red": {"w_lane": True}}, "Red.w_lane: Input should be a valid number"),
        ({"Red": {"w_lane": math.inf}}, "Red.w_lane: Input should be a finite number"),
        ({"Red": {"w_lane": 1e9}}, "Red.w_lane: Input should be less than or equal to 1000"),
        ({"Red": {"w_fun": 1.0}}, "unknown key 'w_fun' in Red"),
        ({"Red": {"target_lane": "middle"}}, "unknown lane 'middle'"),
        ({"Bob": {}}, "Bob: unknown player"),
        ({"Green": {}}, "Red: missing; give parameters for every player"),
    ],
)
def test_check_params_names_the_problem(scenario, data, message):
    with pytest.raises(ValueError, match=message):
        check_params(data, scenario)


def test_auto_feedback_needs_an_expectation(tmp_path):
    sc = load_scenario("highway")
    with pytest.raises(InputError, match="expect"):
        tune(sc, BaselineTuner(sc), tmp_path / "r", goal="anything", rounds=1)


def test_cli_bad_input_exits_2(tmp_path, capsys):
    assert (
        main(
            [
                "tune",
                "highway",
                "--feedback",
                "auto",
                "--tuner",
                "baseline",
                "--out",
                str(tmp_path / "a"),
            ]
        )
        == 2
    )
    assert "goal" in capsys.readouterr().err
    assert main(["tune", SCENARIO, "--resume", "--tuner", "baseline"]) == 2
    capsys.readouterr()
    assert main(["tune", SCENARIO, "--tuner", "baseline", "--temperature", "0.5"]) == 2
    assert "the baseline tuner does not sample" in capsys.readouterr().err
    # --resume on a folder that holds no run starts one (the rule of every run folder)
    empty = tmp_path / "none"
    args = ["tune", SCENARIO, "--resume", "--out", str(empty), "--tuner", "baseline"]
    assert main([*args, "--feedback", "auto", "--rounds", "1"]) == 1  # goal not met in 1 round
    assert (empty / "run.json").exists()


@pytest.mark.slow
def test_baseline_cli_json(tmp_path, capsys):
    code = main(
        [
            "tune",
            SCENARIO,
            "--tuner",
            "baseline",
            "--feedback",
            "auto",
            "--out",
            str(tmp_path / "b"),
            "--json",
        ]
    )
    assert code == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["success"] is True and 1 <= payload["rounds"] <= 8
    assert payload["llm"] is None
    assert len(payload["params"]) == payload["rounds"]


def test_stop_feedback_ends_the_run(scenario, tmp_path):
    result = tune(
        scenario,
        BaselineTuner(scenario),
        tmp_path / "r",
        goal=GOAL_WORDS,
        rounds=5,
        feedback=lambda record: Feedback(STOP, "enough"),
    )
    assert result.status == "stopped" and result.rounds == 1 and not result.success


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["tune_no_overtake", "tune_force_overtake", "tune_merge", "tune_yield"]
)
def test_baseline_reaches_every_shipped_expectation_within_8_rounds(name, tmp_path):
    """Each shipped tuning scenario is solvable with parameters in range (issue goal)."""
    sc = load_scenario(name)
    result = tune(sc, BaselineTuner(sc, seed=0), tmp_path / name, goal=sc.raw["goal"], rounds=8)
    assert result.success, result.records[-1].check["feedback"]


@pytest.mark.slow
def test_one_round_with_the_real_embedded_model(tmp_path):
    """The whole loop with the embedded model: valid parameters, a solve, a summary, files."""
    sc = load_scenario(SCENARIO)
    client = make_client("local", cache=False, transcript_path=str(tmp_path / "t.jsonl"))
    tuner = LLMTuner(client, sc, sc.raw["goal"], retries=3)
    result = tune(sc, tuner, tmp_path / "run", goal=sc.raw["goal"], rounds=1)
    assert result.status != "failed", result.message
    (record,) = result.records
    jsonschema.validate(record.params, params_schema(sc))
    assert check_params(record.params, sc) == record.params
    assert record.description and "[NUM" not in record.description
    assert record.summary and record.summary_text
    # --feedback auto: the decision and its text are the check's, whatever the model proposed
    assert record.check is not None
    assert record.decision == ("accept" if record.check["ok"] else "retry")
    assert record.feedback == record.check["feedback"]
    assert record.expectation_met == bool(record.check["ok"])
    assert result.status == ("met" if record.check["ok"] else "exhausted")
    folder = tmp_path / "run" / "round_01"
    for name in (
        "params.json",
        "description.txt",
        "result.json",
        "summary.json",
        "trajectories.png",
        "feedback.txt",
    ):
        assert (folder / name).is_file()
    assert (tmp_path / "run" / "params_evolution.png").is_file()
    assert client.stats.as_dict()["calls"] == 2


@pytest.mark.slow
def test_repeating_an_earlier_rounds_parameters_is_re_asked(scenario, tmp_path):
    replies = [
        motion_reply("left"),
        params_reply("left"),
        motion_reply("left"),
        params_reply("left"),
        params_reply("right"),
    ]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=2)
    assert result.rounds == 2 and result.success
    assert "exactly the parameters of round 1" in client.backend.received[4][-1]["content"]


@pytest.mark.slow
def test_a_model_that_insists_on_a_repeat_plays_it_rather_than_failing(scenario, tmp_path):
    same = params_reply("left")
    replies = [motion_reply("left"), same, motion_reply("left"), same, same]
    client, tuner = _tuner(scenario, replies)
    assert client.stats.as_dict()["calls"] == 0
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=2)
    assert result.status == "exhausted" and result.rounds == 2
    assert result.records[1].llm["repeat"] is True
    assert result.params[0] == result.params[1]
    # One re-ask for the repeat, no more: 2 calls in round 1, 3 in round 2.
    assert len(client.backend.received) == 5
    assert client.stats.as_dict()["calls"] == 5 and client.stats.as_dict()["retries"] == 0


def _history(n, start=1):
    from gamellm.design.tuning.rundir import RoundRecord

    solved = {
        "success": True,
        "status": "converged",
        "message": "",
        "outer_iterations": 3,
        "inner_iterations": 9,
        "solve_ms": 1.0,
        "max_violation": 0.0,
        "warm_started": False,
    }
    return [
        RoundRecord(
            round=k,
            params=json.loads(params_reply(w_speed=float(k))),
            solve=solved,
            summary={},
            summary_text=f"outcome {k}",
            description_slots=json.loads(motion_reply()),
            description=f"description {k}",
            feedback=f"feedback {k}",
            decision="retry",
        )
        for k in range(start, start + n)
    ]


def test_older_rounds_are_told_in_brief(scenario):
    from gamellm.design.tuning.llm_tuner import FULL_HISTORY_ROUNDS

    _, tuner = _tuner(scenario, [])
    history = _history(FULL_HISTORY_ROUNDS + 3)
    for messages in (
        tuner.motion_messages(history),
        tuner.cost_messages(json.loads(motion_reply()), history),
    ):
        assert [m["role"] for m in messages] == ["system", "user"]
        text = messages[1]["content"]
        lines = text.splitlines()
        assert "Round 1 (did not reach the goal), parameters:" in lines
        assert "Feedback: feedback 1" not in lines and "Feedback: feedback 5" in lines
        assert f"Feedback: feedback {len(history)}" in lines
        assert f"What happened: outcome {len(history)}" in lines
    # Bounded: condensing keeps at most FULL_HISTORY_ROUNDS rounds in full.
    for n in range(FULL_HISTORY_ROUNDS + 1, 4 * FULL_HISTORY_ROUNDS):
        text = tuner.history_text(_history(n))
        full = text.count("What happened:")
        assert 0 < full <= FULL_HISTORY_ROUNDS
        assert text.count("(did not reach the goal)") == n - full


def _user(messages):
    assert [m["role"] for m in messages] == ["system", "user"]
    return messages[1]["content"]


def test_both_stages_of_a_round_share_the_system_message_and_the_history(scenario):
    from gamellm.design.tuning.llm_tuner import FULL_HISTORY_ROUNDS

    _, tuner = _tuner(scenario, [])
    slots = json.loads(motion_reply("right"))
    for n in range(FULL_HISTORY_ROUNDS + 2):
        history = _history(n)
        block = tuner.history_text(history)
        motion, cost = tuner.motion_messages(history), tuner.cost_messages(slots, history)
        assert motion[0] == cost[0] == {"role": "system", "content": tuner._system}
        assert _user(motion).startswith(block) and _user(cost).startswith(block)
        assert _user(motion) != _user(cost)
        assert (n == 0) == (block == "")


def test_the_history_is_append_only_up_to_eight_rounds(scenario):
    from gamellm.design.tuning.llm_tuner import FULL_HISTORY_ROUNDS

    _, tuner = _tuner(scenario, [])
    # Eight earlier rounds are all told in full; a ninth condenses the oldest to one line each.
    for n in range(1, 9):
        text = tuner.history_text(_history(n))
        assert text.count("What happened:") == n and "(did not reach the goal)" not in text
    ninth = tuner.history_text(_history(9))
    assert ninth.count("(did not reach the goal)") > 0
    assert ninth.count("What happened:") + ninth.count("(did not reach the goal)") == 9
    history = _history(FULL_HISTORY_ROUNDS)
    for k in range(FULL_HISTORY_ROUNDS):
        block = tuner.history_text(history[:k])
        nxt = tuner.motion_messages(history[: k + 1])
        # Round k+2's stage-1 prompt: round k+1's history block, one new entry, the request.
        assert _user(nxt).startswith(block)
        new = _user(nxt)[len(block) :]
        entry = tuner.history_text(history[k : k + 1])
        assert new.startswith(entry) and new.count("What happened:") == 1
        assert f"Round {k + 1} description:" in entry and f"feedback {k + 1}" in entry
        # ... and it goes on the way round k+1's stage-2 request began (its description).
        cost_request = _user(tuner.cost_messages(history[k].description_slots, history[:k]))
        head = cost_request[len(block) :].split("\nStage two")[0]
        assert head and entry.startswith(head + "\n")
    # Past FULL_HISTORY_ROUNDS the oldest rounds are condensed (the prefix may change).
    longer = _history(FULL_HISTORY_ROUNDS + 1)
    assert not tuner.history_text(longer).startswith(tuner.history_text(history))


@pytest.mark.slow
def test_prompts_of_a_scripted_run_extend_each_other(scenario, tmp_path):
    """The prompts as sent: within a round and from one round to the next, each call's user
    message shares everything with the previous one up to the end of its history block."""
    replies = []
    for k in range(3):
        replies += [motion_reply("left"), params_reply("left", w_speed=1.0 + k)]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=3)
    assert result.rounds == 3
    received = client.backend.received
    assert len(received) == 6
    for k in range(3):
        block = tuner.history_text(result.records[:k])
        stage1, stage2 = received[2 * k], received[2 * k + 1]
        assert stage1[0] == stage2[0]
        assert _user(stage1).startswith(block) and _user(stage2).startswith(block)
        if k:
            previous = tuner.history_text(result.records[: k - 1])
            assert block.startswith(previous) and len(block) > len(previous)
            # The feedback, the outcome and the parameters of the last round reach both stages.
            last = result.records[k - 1]
            for messages in (stage1, stage2):
                assert last.feedback in _user(messages)
                assert last.summary_text in _user(messages)
                assert json.dumps(last.params["Green"], separators=(",", ":")) in _user(messages)


@pytest.mark.slow
def test_a_repeat_is_re_asked_exactly_once_quoting_the_round(scenario, tmp_path):
    replies = [
        motion_reply("left"),
        params_reply("left"),
        motion_reply("left"),
        params_reply("left"),  # repeats round 1
        params_reply("right"),  # the one re-ask
    ]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=2)
    received = client.backend.received
    assert len(received) == 5 and result.success
    reask = received[4]
    # As the client re-prompts: the stage-2 prompt, the answer, a message naming the round.
    assert reask[:2] == received[3]
    assert reask[2] == {"role": "assistant", "content": params_reply("left")}
    assert reask[3]["role"] == "user"
    assert "exactly the parameters of round 1" in reask[3]["content"]
    assert "change at least one value" in reask[3]["content"]
    record = result.records[1]
    assert record.params["Green"]["target_lane"] == "right"
    assert "repeat" not in record.llm and record.llm["repeat_reask"] == 1
    assert record.llm["calls"] == 3 and record.llm["retries"] == 0
    words = sum(len(m["content"].split()) for m in reask)  # the double counts words
    assert record.llm["prompt_tokens"] >= words
    totals = client.stats.as_dict()
    assert sum(r.llm["calls"] for r in result.records) == totals["calls"] == 5
    assert sum(r.llm["prompt_tokens"] for r in result.records) == totals["prompt_tokens"]
    assert sum(r.llm["completion_tokens"] for r in result.records) == totals["completion_tokens"]


@pytest.mark.slow
def test_an_invalid_answer_to_the_repeat_re_ask_plays_the_repeat(scenario, tmp_path):
    same = params_reply("left")
    bad = params_reply("right", w_lane=-1.0)
    replies = [motion_reply("left"), same, motion_reply("left"), same, bad]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=2)
    assert result.rounds == 2 and len(client.backend.received) == 5  # no re-ask of the re-ask
    record = result.records[1]
    assert record.llm["repeat"] is True and record.params == result.records[0].params
    assert record.llm["calls"] == 3
    totals = client.stats.as_dict()
    assert sum(r.llm["prompt_tokens"] for r in result.records) == totals["prompt_tokens"]
    assert sum(r.llm["completion_tokens"] for r in result.records) == totals["completion_tokens"]


@pytest.mark.slow
def test_schema_errors_are_still_re_asked_before_the_repeat_check(scenario, tmp_path):
    same = params_reply("left")
    replies = [
        motion_reply("left"),
        same,
        motion_reply("left"),
        params_reply("left", w_lane=-1.0),  # invalid: the client re-asks (retries)
        same,  # valid, but repeats round 1: one re-ask
        params_reply("right"),
    ]
    client, tuner = _tuner(scenario, replies)
    result = tune(scenario, tuner, tmp_path / "run", goal=GOAL_WORDS, rounds=2)
    received = client.backend.received
    assert len(received) == 6 and result.success
    assert "Green.w_lane" in received[4][-1]["content"]
    assert "exactly the parameters of round 1" in received[5][-1]["content"]
    record = result.records[1]
    assert record.llm["calls"] == 3 and record.llm["retries"] == 1
    assert client.stats.as_dict()["retries"] == 1


def test_a_repeated_round_is_told_by_reference_and_the_history_stays_append_only(scenario):

    _, tuner = _tuner(scenario, [])
    first = _history(1)[0]
    again = first.model_copy(update={"round": 2})  # same parameters, outcome and feedback
    other = _history(1, start=3)[0]
    history = [first, again, other]
    text = tuner.history_text(history)
    second = text.split("Round 2 description:")[1].split("Round 3 description:")[0]
    assert second.count("the same as in round 1") == 3
    assert "w_speed" not in second and "outcome 1" not in second  # no copies
    assert text.count("feedback 3") == 1 and "the same as" not in text.split("Round 3")[1]
    for k in range(len(history)):
        assert tuner.history_text(history[: k + 1]).startswith(tuner.history_text(history[:k]))


@pytest.mark.slow
def test_a_resume_under_an_edited_scenario_is_refused_even_with_the_same_name(scenario, tmp_path):
    from dataclasses import replace

    def again(record):  # never satisfied: every round leaves the run open for another
        return Feedback(RETRY, "again")

    run = tmp_path / "run"
    first = tune(
        scenario, BaselineTuner(scenario, seed=0), run, goal=GOAL_WORDS, rounds=1, feedback=again
    )
    assert first.status == "exhausted" and first.rounds == 1
    edited = replace(scenario, horizon=scenario.horizon + 5)
    with pytest.raises(InputError, match="game: was"):
        tune(edited, BaselineTuner(edited, seed=0), run, goal=GOAL_WORDS, rounds=2, resume=True)
    assert len(json.loads((run / "history.json").read_text())) == 1  # the refusal wrote nothing
    played = []
    same = tune(
        scenario,
        BaselineTuner(scenario, seed=0),
        run,
        goal=GOAL_WORDS,
        rounds=2,
        resume=True,
        feedback=again,
        on_round=played.append,
    )
    # resumed: round 1 read back as it was, exactly one new round played up to the cap of 2
    assert same.rounds == 2 and same.status == "exhausted"
    assert [r.round for r in played] == [2]
    assert same.records[0].params == first.records[0].params
    assert [r.round for r in same.records] == [1, 2]
    assert (run / "round_02" / "params.json").is_file()


def test_the_resume_digest_ignores_what_does_not_change_the_game(scenario):
    from dataclasses import replace

    from gamellm.design.tuning.session import game_digest

    base = game_digest(scenario)
    painted = replace(
        scenario,
        player_specs=tuple(replace(p, color="#123456") for p in scenario.player_specs),
        raw={**scenario.raw, "goal": "another goal", "expect": []},
        source="elsewhere.yaml",
    )
    assert game_digest(painted) == base
    assert game_digest(replace(scenario, solver={"tol": 1})) == game_digest(
        replace(scenario, solver={"tol": 1.0})
    )
    assert game_digest(replace(scenario, dt=scenario.dt * 2)) != base


def test_cli_goal_reaches_the_run_folder_and_every_prompt(scenario, tmp_path, monkeypatch, capsys):
    goal = "Green stays behind Red in the left lane"
    assert goal != scenario.raw["goal"]
    client = make_client("scripted", replies=[motion_reply("left"), params_reply("left")])
    monkeypatch.setattr("gamellm.cli.tune.client_from_args", lambda args, run_dir=None: client)
    out = tmp_path / "run"
    argv = ["tune", SCENARIO, "--goal", goal, "--feedback", "auto", "--rounds", "1"]
    assert main([*argv, "--out", str(out), "--json"]) == 1  # the expect: block is not met
    capsys.readouterr()
    assert json.loads((out / "run.json").read_text())["arguments"]["goal"] == goal
    received = client.backend.received
    assert len(received) == 2  # both stages were told the goal given, not the scenario's
    for messages in received:
        assert goal in messages[0]["content"]
        assert scenario.raw["goal"] not in messages[0]["content"]


@pytest.mark.slow
def test_cli_goal_is_part_of_what_a_resume_must_repeat(tmp_path, capsys):
    out = str(tmp_path / "run")
    argv = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--out", out]
    assert main([*argv, "--rounds", "1", "--goal", "Green waits behind Red"]) == 1
    stored = json.loads((tmp_path / "run" / "run.json").read_text())
    assert stored["arguments"]["goal"] == "Green waits behind Red"
    capsys.readouterr()
    assert main([*argv, "--rounds", "2", "--goal", "another goal", "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "goal: was 'Green waits behind Red', now 'another goal'" in err


def test_cli_without_out_writes_a_stamped_folder_under_runs(tmp_path, monkeypatch, capsys):
    import re

    monkeypatch.chdir(tmp_path)
    argv = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main(argv) == 1  # the goal is not met in one round; the folder is written all the same
    err = capsys.readouterr().err
    (folder,) = (tmp_path / "runs").iterdir()
    assert list(tmp_path.iterdir()) == [tmp_path / "runs"]  # nothing else in the working folder
    assert re.fullmatch(rf"tune-{SCENARIO}-\d{{8}}-\d{{6}}", folder.name), folder.name
    assert (folder / "run.json").is_file() and (folder / "round_01" / "params.json").is_file()
    assert f"files in {Path('runs') / folder.name / 'round_01'}" in err
