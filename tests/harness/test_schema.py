"""The run-folder schemas against real run folders: every line of episodes.jsonl and
decisions.jsonl, run.json and summary.json of runs made here, and what the readers refuse."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from gamellm.cli import main
from gamellm.harness import run_experiment
from gamellm.harness.records import COMMON_KEYS, EpisodeRecord
from gamellm.harness.schema import (
    decision_record_schema,
    design_schema,
    episode_record_schema,
    run_part,
    summary_schema,
)
from gamellm.harness.store import RUN_KIND
from gamellm.llm import Usage, make_client
from gamellm.planners import DesignOptions
from gamellm.runfolder import run_file_schema
from gamellm.tasks.poacher.task import TASK as POACHER

EPISODE = Draft202012Validator(episode_record_schema())
DECISION = Draft202012Validator(decision_record_schema())
SUMMARY = Draft202012Validator(summary_schema())
RUN = Draft202012Validator(run_file_schema({RUN_KIND: run_part()}))

RUNS = {
    "poacher-heuristic": ["poacher", "--planner", "heuristic", "--episodes", "3"],
    "transport-direct": [
        "transport",
        "--planner",
        "direct-llm",
        "--model",
        "null:random",
        "--episodes",
        "1",
        "--max-decisions",
        "2",
    ],
    # every planner: game-llm's tables, paired comparisons by success and by a figure
    # (2 rollout samples: the records' shape, not the rollout rows' quality, is under test)
    "poacher-all": [
        "poacher",
        "--planner",
        "all",
        "--model",
        "null:random",
        "--episodes",
        "2",
        "--samples",
        "2",
    ],
    "transport-all": [
        "transport",
        "--planner",
        "all",
        "--model",
        "null:random",
        "--episodes",
        "2",
        "--max-decisions",
        "2",
        "--samples",
        "2",
    ],
}


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for name, argv in RUNS.items():
        folder = root / name
        assert main([*argv, "--out", str(folder)]) == 0, name
        out[name] = folder
    return out


def errors(validator: Draft202012Validator, data: Any) -> list[str]:
    return [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(data)]


def lines(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def test_the_schemas_are_valid_draft_2020_12_schemas():
    for built in (episode_record_schema(), decision_record_schema(), summary_schema()):
        Draft202012Validator.check_schema(built)


@pytest.mark.parametrize("name", list(RUNS))
def test_every_file_of_a_real_run_folder_passes(folders, name):
    folder = folders[name]
    records = lines(folder / "episodes.jsonl")
    assert records
    for record in records:
        assert not errors(EPISODE, record)
    decisions = folder / "decisions.jsonl"
    if name != "poacher-heuristic":
        assert decisions.stat().st_size > 0
    if decisions.exists():
        for decision in lines(decisions):
            assert not errors(DECISION, decision)
    assert not errors(RUN, json.loads((folder / "run.json").read_text(encoding="utf-8")))
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert not errors(SUMMARY, summary)


def test_the_runs_cover_both_kinds_of_paired_comparison_and_designed_tables(folders):
    pairs = {
        name: json.loads((folders[name] / "summary.json").read_text())["paired"]
        for name in ("poacher-all", "transport-all")
    }
    assert pairs["poacher-all"] and all("mcnemar_p" in p for p in pairs["poacher-all"])
    assert pairs["transport-all"] and all("ci95" in p for p in pairs["transport-all"])
    tables = [d for d in lines(folders["poacher-all"] / "decisions.jsonl") if "table" in d]
    assert tables and all(d["planner"] == "game-llm" for d in tables)


def test_a_failed_decision_is_logged_in_the_schema(tmp_path):
    client = make_client("scripted", replies=["no answer here"] * 10)
    run_experiment(
        POACHER, ["direct-llm"], episodes=1, client=client, out_dir=tmp_path, progress=False
    )
    (record,) = lines(tmp_path / "episodes.jsonl")
    assert record["outcome"] == "error" and not errors(EPISODE, record)
    (decision,) = lines(tmp_path / "decisions.jsonl")
    assert decision["error"]["type"] == "LLMOutputError" and "last_answer" in decision["error"]
    assert not errors(DECISION, decision)


def test_the_record_schema_follows_the_dataclasses():
    props = episode_record_schema()["properties"]
    assert episode_record_schema()["required"] == list(COMMON_KEYS)
    assert set(props["llm"]["properties"]) == set(Usage().as_dict())
    design = design_schema()
    assert design["required"] == list(DesignOptions.model_fields)
    written = EpisodeRecord("random", 0, 0, "poached", figures={"ticks": 3}).to_json()
    assert not errors(EPISODE, written)


def test_what_the_readers_refuse_the_schemas_refuse(folders):
    record = lines(folders["poacher-heuristic"] / "episodes.jsonl")[0]
    for key in ("planner", "episode", "seed", "outcome"):
        broken = {k: v for k, v in record.items() if k != key}
        with pytest.raises(KeyError):
            EpisodeRecord.from_json(broken)
        assert errors(EPISODE, broken)
    for key, value in (("episode", "first"), ("llm", {"calls": "many"})):
        broken = {**record, key: value}
        with pytest.raises((TypeError, ValueError)):
            EpisodeRecord.from_json(broken)
        assert errors(EPISODE, broken)


def test_keys_the_writers_never_write_are_refused(folders):
    decision = lines(folders["transport-direct"] / "decisions.jsonl")[0]
    assert errors(DECISION, {**decision, "thoughts": "..."})
    assert errors(DECISION, {k: v for k, v in decision.items() if k != "chosen"})
    summary = json.loads((folders["poacher-all"] / "summary.json").read_text())
    assert errors(SUMMARY, {k: v for k, v in summary.items() if k != "paired"})
    pair = summary["paired"][0]
    assert errors(SUMMARY, {**summary, "paired": [{**pair, "ci95": None}]})
    run = json.loads((folders["poacher-heuristic"] / "run.json").read_text())
    assert errors(RUN, {**run, "format": "gamellm.run/0"})
    assert errors(RUN, {**run, "arguments": {**run["arguments"], "task": 1}})
