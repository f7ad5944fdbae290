"""The inspector says which files of a run break their published formats (`studio.checks`):
a run that gamellm wrote has no problem; a missing or unknown key, a wrong type, a corrupt
line in the middle of a file and a bad round are each one line naming the file and the line
or round; a torn last line (a run still being written) is not a problem."""

from __future__ import annotations

import json
import shutil

import pytest
from studio_helpers import ScriptedModels, studio_client, write_poacher_run

from gamellm.cli import main
from gamellm.studio.checks import MAX_PROBLEMS, folder_problems
from gamellm.studio.files import RunsTree

pytestmark = pytest.mark.broken_run_folders  # the folders are broken on purpose


@pytest.fixture(scope="module")
def poacher_run(tmp_path_factory):
    return write_poacher_run(tmp_path_factory.mktemp("poacher") / "table")


@pytest.fixture
def tuning_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("tuning") / "tune"
    argv = ["tune", "tune_yield", "--tuner", "baseline", "--feedback", "auto", "--rounds", "2"]
    assert main([*argv, "--out", str(out)]) in (0, 1)
    return out


def copy(run, root, name):
    shutil.copytree(run, root / name)
    return root / name


def rewrite_line(path, number, change):
    lines = path.read_text().splitlines()
    lines[number - 1] = change(lines[number - 1])
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.slow
def test_runs_gamellm_wrote_fit_their_formats(tmp_path, poacher_run, tuning_run):
    copy(poacher_run, tmp_path, "table")
    copy(tuning_run, tmp_path, "tune")
    tree = RunsTree(tmp_path)
    assert folder_problems(tree, "table") == [] and folder_problems(tree, "tune") == []


@pytest.mark.slow
def test_a_suite_run_and_its_scenarios_fit_their_formats(tmp_path):
    out = tmp_path / "suite"
    argv = ["tune", "--suite", "drive-suite:tuning", "--tuner", "graded", "--out", str(out)]
    assert main(argv) == 0
    tree = RunsTree(tmp_path)
    assert folder_problems(tree, "suite") == []
    assert folder_problems(tree, "suite/scenarios/merge-401") == []
    summary = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps({**summary, "scenarios": "all"}))
    assert folder_problems(tree, "suite")[0].startswith("summary.json: scenarios:")


@pytest.mark.slow
def test_each_broken_file_is_one_line_naming_where(tmp_path, poacher_run):
    run = copy(poacher_run, tmp_path, "table")
    episodes = run / "episodes.jsonl"
    rewrite_line(episodes, 2, lambda line: line.replace('"outcome"', '"outcom"'))
    rewrite_line(episodes, 3, lambda line: line[:-5])  # a corrupt line in the middle
    with episodes.open("a") as out:
        out.write('{"planner": "heur')  # a torn last line: the writer has not finished it
    stored = json.loads((run / "run.json").read_text())
    (run / "run.json").write_text(json.dumps({**stored, "status": 5}))
    found = folder_problems(RunsTree(tmp_path), "table")
    assert found[0].startswith("run.json: status:")
    assert any(p.startswith("episodes.jsonl line 2: missing key 'outcome'") for p in found)
    assert "episodes.jsonl line 3: not a JSON record" in found
    assert not any("line 5" in p for p in found)
    assert len(found) == 3


@pytest.mark.slow
def test_a_bad_round_and_the_cap_on_listed_problems(tmp_path, tuning_run):
    run = copy(tuning_run, tmp_path, "tune")
    history = json.loads((run / "history.json").read_text())
    history[0]["round"] = "first"
    (run / "history.json").write_text(json.dumps(history))
    found = folder_problems(RunsTree(tmp_path), "tune")
    assert found == [f"history.json round 1: {found[0].split(': ', 1)[1]}"]
    assert "round" in found[0]
    (run / "decisions.jsonl").write_text("x\n" * (MAX_PROBLEMS + 3) + "{}\n")
    found = folder_problems(RunsTree(tmp_path), "tune")
    assert len(found) == MAX_PROBLEMS + 1 and found[-1] == "and 5 more problems"


def test_the_run_view_carries_the_problems(tmp_path, poacher_run):
    run = copy(poacher_run, tmp_path, "table")
    rewrite_line(run / "decisions.jsonl", 1, lambda line: line.replace('"chosen"', '"chosn"'))
    copy(poacher_run, tmp_path, "clean")
    with studio_client(tmp_path, ScriptedModels()) as client:
        broken = client.get("/api/run", params={"path": "table"}).json()
        clean = client.get("/api/run", params={"path": "clean"}).json()
    assert clean["problems"] == []
    assert len(broken["problems"]) == 1
    assert broken["problems"][0].startswith("decisions.jsonl line 1: unknown key 'chosn'")
