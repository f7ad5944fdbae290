"""The tuning run folder's records against a real run of `gamellm tune` (baseline tuner, auto
feedback: no model) and their published schemas, and the LLM tuner's round records through the
scripted model."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator
from pydantic import ValidationError

from gamellm.cli import main
from gamellm.design.tuning.formats import CheckRecord, SolveRecord
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import tune
from gamellm.design.tuning.rundir import RoundRecord, TuningRun
from gamellm.design.tuning.session import SOLVE_KEYS
from gamellm.games.trajectory import load_scenario
from gamellm.llm import make_client
from gamellm.schemas import schema
from run_folders import folder_problems
from tuning_replies import motion_reply, params_reply

ROUND = Draft202012Validator(schema("tuning-round"))
RUN = Draft202012Validator(schema("run"))


def errors(validator: Draft202012Validator, data: Any) -> list[str]:
    return [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(data)]


def read(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def baseline_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tune") / "run"
    argv = ["tune", "tune_force_overtake", "--tuner", "baseline", "--feedback", "auto"]
    assert main([*argv, "--rounds", "2", "--out", str(out)]) == 1  # not met within 2 rounds
    return out


@pytest.mark.slow
def test_every_file_of_a_real_tuning_run_passes(baseline_run):
    history = read(baseline_run / "history.json")
    assert len(history) == 2
    assert folder_problems(baseline_run) == []
    TuningRun.model_validate(read(baseline_run / "run.json"))
    for folder in sorted(baseline_run.glob("round_*")):
        CheckRecord.model_validate(read(folder / "check.json"))
    assert [RoundRecord.from_dict(r).as_dict() for r in history] == history


def test_the_llm_tuners_round_records_pass(tmp_path):
    goal = "Green overtakes Red via the right lane"
    scenario = load_scenario("tune_force_overtake")
    client = make_client("scripted", replies=[motion_reply("right"), params_reply("right")])
    tune(scenario, LLMTuner(client, scenario, goal), tmp_path / "run", goal=goal, rounds=1)
    (record,) = read(tmp_path / "run" / "history.json")
    assert record["description"] and record["llm"]["calls"] == 2
    assert not errors(ROUND, record)


def test_the_solve_record_names_the_keys_a_round_keeps():
    assert list(SolveRecord.model_fields) == [*SOLVE_KEYS, "warm_started"]


@pytest.mark.slow
def test_the_schema_follows_round_record_and_refuses_what_it_never_writes(baseline_run):
    published = schema("tuning-round")
    assert list(published["properties"]) == list(RoundRecord.model_fields)
    # a fresh round has every field but its feedback; a person's edit only in edited rounds
    assert published["required"] == ["round", "params", "solve", "summary", "summary_text"]
    record = read(baseline_run / "history.json")[0]
    solve = {k: v for k, v in record["solve"].items() if k != "status"}
    for broken in (
        {**record, "verdict": "ok"},
        {**record, "decision": "maybe"},
        {k: v for k, v in record.items() if k != "solve"},
        {**record, "solve": solve},
        {**record, "flags": [{"kind": "odd", "player": None, "field": None, "text": "?"}]},
    ):
        assert errors(ROUND, broken)
        with pytest.raises(ValidationError):
            RoundRecord.from_dict(broken)
    round_record = RoundRecord.from_dict(record)
    with pytest.raises(ValidationError):  # a field set later is checked as well
        round_record.decision = "maybe"  # type: ignore[assignment]
    run = read(baseline_run / "run.json")
    assert errors(RUN, {**run, "arguments": {**run["arguments"], "tuner": "grid"}})
    assert errors(RUN, {**run, "rounds": 0})
