"""The run inspector's API: run folders below --runs, read as data, a running one followed."""

from __future__ import annotations

import json
import shutil

import pytest
from studio_helpers import SCENARIO, ScriptedModels, studio_client, write_poacher_run

import gamellm.studio.runs as runs_module
from gamellm.cli import main
from gamellm.harness import run_experiment
from gamellm.llm import make_client


@pytest.fixture(scope="module")
def poacher_run(tmp_path_factory):
    """A real Stop-the-Poacher run: heuristic and game-llm (null:random), plots, decisions."""
    return write_poacher_run(tmp_path_factory.mktemp("poacher") / "table")


@pytest.fixture(scope="module")
def inspected_runs(tmp_path_factory, poacher_run):
    """A runs folder with the poacher run and a two-round tuning run (the tests only read it)."""
    runs = tmp_path_factory.mktemp("inspected") / "runs"
    shutil.copytree(poacher_run, runs / "table1")
    assert (
        main(
            [
                "tune",
                SCENARIO,
                "--tuner",
                "baseline",
                "--feedback",
                "auto",
                "--rounds",
                "2",
                "--out",
                str(runs / "tunes" / "fo"),
            ]
        )
        == 1  # the goal is not met within the 2 rounds; the run is written all the same
    )
    return runs


@pytest.fixture
def inspector(inspected_runs):
    with studio_client(inspected_runs, ScriptedModels()) as client:
        yield client


@pytest.mark.slow
def test_the_list_shows_task_planners_episodes_model_and_date(inspector):
    listing = inspector.get("/api/runs").json()["runs"]
    by_path = {r["path"]: r for r in listing}
    assert set(by_path) == {"table1", "tunes/fo"}
    table = by_path["table1"]
    assert table["kind"] == "episodes" and table["task"] == "poacher"
    assert table["planners"] == ["heuristic", "game-llm"] and table["model"] == "null:random"
    assert table["episodes"] == 4 and table["episodes_planned"] == 4 and table["status"] == "done"
    assert table["created"].endswith("Z")
    tuning = by_path["tunes/fo"]
    assert tuning["kind"] == "tuning" and tuning["task"] == "tune"
    assert tuning["planners"] == ["baseline"] and tuning["episodes"] >= 1


@pytest.mark.slow
def test_a_run_shows_its_summary_paired_comparisons_episodes_and_plots(inspector):
    view = inspector.get("/api/run", params={"path": "table1"}).json()
    rows = {s["planner"]: s for s in view["summaries"]}
    assert set(rows) == {"heuristic", "game-llm"}
    lo, hi = rows["heuristic"]["ci95"]
    assert 0 <= lo <= rows["heuristic"]["success_rate"] <= hi <= 1
    assert view["paired"][0]["a"] == "heuristic" and "mcnemar_p" in view["paired"][0]
    assert len(view["episodes_list"]) == 4
    llm_episodes = [e for e in view["episodes_list"] if e["planner"] == "game-llm"]
    assert all(e["logged_decisions"] == e["decisions"] > 0 for e in llm_episodes)
    plot = llm_episodes[0]["plot"]
    assert plot == "plots/game-llm-episode0000.png"
    image = inspector.get("/api/run/file", params={"path": "table1", "name": plot})
    assert image.status_code == 200 and image.headers["content-type"] == "image/png"
    assert image.content.startswith(b"\x89PNG")


def test_each_decision_has_scene_options_table_chosen_cell_answer_and_cost(inspector):
    decisions = inspector.get(
        "/api/run/decisions", params={"path": "table1", "planner": "game-llm", "episode": 0}
    ).json()["decisions"]
    assert decisions and [d["decision"] for d in decisions] == sorted(
        d["decision"] for d in decisions
    )
    first = decisions[0]
    assert first["scene"].startswith("Tick 0.") and first["objective"]
    players = list(first["options"])
    assert players == ["Responder", "Drone"]
    table = first["table"]["Responder"]
    assert len(table) == len(first["options"]["Responder"])
    assert len(table[0]) == len(first["options"]["Drone"])
    row, col = first["chosen_index"]["Responder"], first["chosen_index"]["Drone"]
    assert first["options"]["Responder"][row] == first["chosen"]["Responder"]
    assert first["options"]["Drone"][col] == first["chosen"]["Drone"]
    assert json.loads(first["answers"][0])["scores"][row][col] == table[row][col]
    assert first["llm"]["calls"] == 1 and first["seconds"] > 0
    none = inspector.get(
        "/api/run/decisions", params={"path": "table1", "planner": "heuristic", "episode": 0}
    ).json()
    assert none["decisions"] == []


def test_a_tuning_run_shows_its_rounds(inspector):
    view = inspector.get("/api/run", params={"path": "tunes/fo"}).json()
    assert view["kind"] == "tuning" and view["history"][0]["round"] == 1
    assert view["evolution_plot"] == "params_evolution.png"
    motion = inspector.get("/api/run/round", params={"path": "tunes/fo", "number": 1}).json()
    assert set(motion["players"]) == {"Red", "Green"}


@pytest.mark.slow
def test_a_run_still_being_written_is_followed(runs, poacher_run, monkeypatch):
    """A run without summary.json is tallied from episodes.jsonl; /wait hears each new line."""
    live = runs / "live"
    live.mkdir()
    stored = json.loads((poacher_run / "run.json").read_text())
    (live / "run.json").write_text(json.dumps({**stored, "status": "running"}))
    lines = (poacher_run / "episodes.jsonl").read_text().splitlines()
    (live / "episodes.jsonl").write_text(lines[0] + "\n" + '{"planner": "heuris')  # torn line
    with studio_client(runs, ScriptedModels()) as client:
        view = client.get("/api/run", params={"path": "live"}).json()
        assert view["summaries"] is None and view["status"] == "running"
        assert [r["episodes"] for r in view["live"]] == [1]
        # the studio only reads: the torn line is skipped, not repaired
        assert (live / "episodes.jsonl").read_text().endswith('{"planner": "heuris')

        # An episode finishes while /wait is waiting, just before its third look at the folder;
        # it must answer at that look, not at the end of its 10 s (counted in looks, not in
        # seconds, which a busy machine could stretch).
        looks = []
        real_stamp = runs_module.stamp

        def stamp(folder):
            looks.append(folder)
            if len(looks) == 3:
                (live / "episodes.jsonl").write_text(lines[0] + "\n" + lines[1] + "\n")
            return real_stamp(folder)

        monkeypatch.setattr(runs_module, "stamp", stamp)
        answer = client.get(
            "/api/run/wait", params={"path": "live", "stamp": view["stamp"], "wait": 10}
        ).json()
        monkeypatch.setattr(runs_module, "stamp", real_stamp)
        assert answer["changed"] and len(looks) == 3
        assert answer["stamp"] == real_stamp(live) != view["stamp"]
        again = client.get("/api/run", params={"path": "live"}).json()
        assert sum(r["episodes"] for r in again["live"]) == 2
        same = client.get(
            "/api/run/wait", params={"path": "live", "stamp": again["stamp"], "wait": 0.3}
        ).json()
        assert same == {"stamp": again["stamp"], "changed": False}


def test_a_pruned_decision_is_shown_over_the_options_kept(runs):
    """Transport prunes to 5 options per agent: the table's rows and columns, and the chosen
    cell, are among the options kept, not among all the options shown."""
    from gamellm.tasks.transport.task import TASK as TRANSPORT

    run_experiment(
        TRANSPORT,
        ["game-llm"],
        episodes=1,
        client=make_client("null:random"),
        model_spec="null:random",
        out_dir=runs / "pruned",
        max_decisions=4,
        progress=False,
    )
    with studio_client(runs, ScriptedModels()) as client:
        decisions = client.get(
            "/api/run/decisions", params={"path": "pruned", "planner": "game-llm", "episode": 0}
        ).json()["decisions"]
    pruned = [d for d in decisions if "kept" in d]
    assert pruned, "no decision had more options than the prune keeps"
    for d in pruned:
        rows = d["table"]["Alice"]
        assert (len(rows), len(rows[0])) == (len(d["kept"]["Alice"]), len(d["kept"]["Bob"]))
        row, col = d["chosen_index"]["Alice"], d["chosen_index"]["Bob"]
        assert d["kept"]["Alice"][row] == d["chosen"]["Alice"]
        assert d["kept"]["Bob"][col] == d["chosen"]["Bob"]
