"""The tuning run folder's schemas against a real run of `gamellm tune` (baseline tuner, auto
feedback: no model), and the LLM tuner's round records through the scripted model."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from gamellm.cli import main
from gamellm.design.tuning.formats import check_schema, round_record_schema, run_part
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import tune
from gamellm.design.tuning.rundir import RUN_KIND, RoundRecord
from gamellm.games.trajectory import load_scenario
from gamellm.games.trajectory.schema import behaviour_summary_schema
from gamellm.llm import make_client
from gamellm.runfolder import run_file_schema
from gamellm.schema_parts import DRAFT
from gamellm.typed import schema_of
from tuning_replies import motion_reply, params_reply

ROUND = Draft202012Validator(round_record_schema())
RUN = Draft202012Validator(run_file_schema({RUN_KIND: run_part()}))
PARAMS = Draft202012Validator(schema_of("params"))
CHECK = Draft202012Validator({"$schema": DRAFT, **check_schema()})
BEHAVIOUR = Draft202012Validator({"$schema": DRAFT, **behaviour_summary_schema()})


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


def test_the_schema_is_a_valid_draft_2020_12_schema():
    Draft202012Validator.check_schema(round_record_schema())


def test_every_file_of_a_real_tuning_run_passes(baseline_run):
    history = read(baseline_run / "history.json")
    assert len(history) == 2
    for record in history:
        assert not errors(ROUND, record)
    assert not errors(RUN, read(baseline_run / "run.json"))
    for folder in sorted(baseline_run.glob("round_*")):
        assert not errors(PARAMS, read(folder / "params.json"))
        assert not errors(CHECK, read(folder / "check.json"))
        assert not errors(BEHAVIOUR, read(folder / "summary.json"))


def test_the_llm_tuners_round_records_pass(tmp_path):
    goal = "Green overtakes Red via the right lane"
    scenario = load_scenario("tune_force_overtake")
    client = make_client("scripted", replies=[motion_reply("right"), params_reply("right")])
    tune(scenario, LLMTuner(client, scenario, goal), tmp_path / "run", goal=goal, rounds=1)
    (record,) = read(tmp_path / "run" / "history.json")
    assert record["description"] and record["llm"]["calls"] == 2
    assert not errors(ROUND, record)


def test_the_schema_follows_round_record_and_refuses_what_it_never_writes(baseline_run):
    schema = round_record_schema()
    assert list(schema["properties"]) == list(RoundRecord.__dataclass_fields__)
    # every field is written, except a person's edit, which only edited rounds carry
    assert schema["required"] == [f for f in RoundRecord.__dataclass_fields__ if f != "edit"]
    record = read(baseline_run / "history.json")[0]
    assert errors(ROUND, {**record, "verdict": "ok"})
    assert errors(ROUND, {**record, "decision": "maybe"})
    assert errors(ROUND, {k: v for k, v in record.items() if k != "solve"})
    with pytest.raises(TypeError):
        RoundRecord.from_dict({k: v for k, v in record.items() if k != "solve"})
    run = read(baseline_run / "run.json")
    assert errors(RUN, {**run, "arguments": {**run["arguments"], "tuner": "grid"}})
