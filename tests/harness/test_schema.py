"""The episodes run folder's records against real run folders and their published schemas:
every line of episodes.jsonl and decisions.jsonl, run.json and summary.json of runs made here
(a run with a plug-in concept among them), what the readers and the schemas refuse, and the
run-folder check of conftest itself."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator
from pydantic import ValidationError

from cli_run import run_cli
from gamellm.cli import main
from gamellm.harness import run_experiment
from gamellm.harness.records import COMMON_KEYS, EpisodeRecord
from gamellm.harness.store import DecisionRecord, EpisodesRun, RunSummary
from gamellm.llm import Usage, make_client
from gamellm.planners import DesignOptions
from gamellm.schemas import schema
from gamellm.tasks.poacher.task import TASK as POACHER
from run_folders import folder_problems, problems

EPISODE = Draft202012Validator(schema("episode-record"))
DECISION = Draft202012Validator(schema("decision-record"))
SUMMARY = Draft202012Validator(schema("summary"))
RUN = Draft202012Validator(schema("run"))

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

CONCEPTS = Path(__file__).resolve().parents[1] / "games" / "equilibria"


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


@pytest.mark.parametrize("name", list(RUNS))
@pytest.mark.slow
def test_every_file_of_a_real_run_folder_passes(folders, name):
    folder = folders[name]
    assert lines(folder / "episodes.jsonl")
    decisions = folder / "decisions.jsonl"
    if name != "poacher-heuristic":
        assert decisions.stat().st_size > 0
    assert folder_problems(folder) == []
    # the readers read what the writers wrote
    EpisodesRun.model_validate_json((folder / "run.json").read_text(encoding="utf-8"))
    RunSummary.model_validate_json((folder / "summary.json").read_text(encoding="utf-8"))
    if decisions.exists():
        for decision in lines(decisions):
            DecisionRecord.model_validate(decision)


@pytest.mark.slow
def test_the_runs_cover_both_kinds_of_paired_comparison_and_designed_tables(folders):
    pairs = {
        name: json.loads((folders[name] / "summary.json").read_text())["paired"]
        for name in ("poacher-all", "transport-all")
    }
    assert pairs["poacher-all"] and all("mcnemar_p" in p for p in pairs["poacher-all"])
    assert pairs["transport-all"] and all("ci95" in p for p in pairs["transport-all"])
    tables = [d for d in lines(folders["poacher-all"] / "decisions.jsonl") if "table" in d]
    assert tables and all(d["planner"] == "game-llm" for d in tables)
    rows = json.loads((folders["poacher-all"] / "summary.json").read_text())["summaries"]
    game_llm = next(r for r in rows if r["planner"] == "game-llm")
    assert game_llm["tables"] > 0 and 0 <= game_llm["tied_cell_fraction"] <= 1


def test_a_run_with_a_plug_in_concept_fits_its_own_schema(tmp_path, capfd, monkeypatch):
    monkeypatch.syspath_prepend(str(CONCEPTS))
    argv = ["poacher", "--planner", "game-llm", "--concept", "egalitarian", "--model"]
    argv += ["null:random", "--episodes", "1", "--max-decisions", "2", "--out", tmp_path]
    done = run_cli(
        argv, capfd, env={"GAMELLM_CONCEPTS": "egalitarian=egalitarian_concept:EGALITARIAN"}
    )
    assert done.returncode == 0, done.stderr
    run = json.loads((tmp_path / "run.json").read_text(encoding="utf-8"))
    assert run["arguments"]["design"]["concept"] == "egalitarian"
    assert problems(tmp_path) == []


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


def test_the_published_schemas_are_the_models_schemas():
    props = schema("episode-record")["properties"]
    assert list(props)[: len(COMMON_KEYS)] == list(COMMON_KEYS)
    usage = schema("episode-record")["$defs"]["Usage"]["properties"]
    assert set(usage) == set(Usage().as_dict())
    design = schema("run")["$defs"]["DesignOptions"]
    assert set(design["properties"]) == set(DesignOptions.model_fields)
    # a plug-in concept is a concept like the built-in ones: no closed list to fall out of
    assert "enum" not in design["properties"]["concept"]
    written = EpisodeRecord(planner="random", episode=0, seed=0, outcome="poached")
    written.add_figures({"ticks": 3})
    assert written.to_json()["ticks"] == 3 and not errors(EPISODE, written.to_json())


def test_what_the_readers_refuse_the_schemas_refuse(folders):
    record = lines(folders["poacher-heuristic"] / "episodes.jsonl")[0]
    for key in ("planner", "episode", "seed", "outcome"):
        broken = {k: v for k, v in record.items() if k != key}
        with pytest.raises(ValidationError):
            EpisodeRecord.from_json(broken)
        assert errors(EPISODE, broken)
    for key, value in (("episode", "first"), ("llm", {"calls": "many"}), ("llm", {"cost": 1})):
        broken = {**record, key: value}
        with pytest.raises(ValidationError):
            EpisodeRecord.from_json(broken)
        assert errors(EPISODE, broken)


def test_keys_the_writers_never_write_are_refused(folders):
    decision = lines(folders["transport-direct"] / "decisions.jsonl")[0]
    unchosen = {k: v for k, v in decision.items() if k != "chosen"}
    for broken in ({**decision, "thoughts": "..."}, unchosen):
        assert errors(DECISION, broken)
        with pytest.raises(ValidationError):
            DecisionRecord.model_validate(broken)
    summary = json.loads((folders["poacher-all"] / "summary.json").read_text())
    assert errors(SUMMARY, {k: v for k, v in summary.items() if k != "paired"})
    pair = summary["paired"][0]
    assert errors(SUMMARY, {**summary, "paired": [{**pair, "ci95": None}]})
    run = json.loads((folders["poacher-heuristic"] / "run.json").read_text())
    assert errors(RUN, {**run, "format": "gamellm.run/0"})
    assert errors(RUN, {**run, "arguments": {**run["arguments"], "task": 1}})
    assert errors(RUN, {**run, "verdict": "fine"})


@pytest.mark.broken_run_folders
def test_the_run_folder_check_names_a_record_that_breaks_its_schema(folders, tmp_path):
    folder = tmp_path / "copy"
    folder.mkdir()
    for file in ("run.json", "episodes.jsonl", "summary.json"):
        (folder / file).write_bytes((folders["poacher-heuristic"] / file).read_bytes())
    assert problems(tmp_path) == []
    with (folder / "episodes.jsonl").open("a", encoding="utf-8") as out:
        out.write(json.dumps({**lines(folder / "episodes.jsonl")[0], "decisions": -1}) + "\n")
        out.write('{"planner": "torn')  # a torn last line is what the readers drop
    (found,) = problems(tmp_path)
    assert found.startswith(f"{folder / 'episodes.jsonl'}:4: decisions:")
