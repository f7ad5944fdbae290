"""What the inspector's pictures are drawn from (issue 22), through the API: reference rows and
their count, each episode's plot and trace, the paper's figures, a tuning run's scene and
flags (the browser tests draw them)."""

from __future__ import annotations

import json
import shutil

import pytest
from studio_helpers import SCENARIO, ScriptedModels, studio_client

from gamellm.cli import main
from gamellm.harness import run_experiment
from gamellm.tasks.transport.task import TASK as TRANSPORT


@pytest.fixture(scope="module")
def transport_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("transport") / "table2"
    run_experiment(
        TRANSPORT,
        ["heuristic"],
        episodes=2,
        client=None,
        out_dir=out,
        max_decisions=3,
        plot=True,
        progress=False,
    )
    return out


def test_reference_rows_are_labelled_and_counted_alike_in_the_list_and_the_run(runs, transport_run):
    shutil.copytree(transport_run, runs / "t")
    with studio_client(runs, ScriptedModels()) as client:
        (listed,) = client.get("/api/runs").json()["runs"]
        view = client.get("/api/run", params={"path": "t"}).json()
        trace = client.get(
            "/api/run/decisions", params={"path": "t", "planner": "single", "episode": 1}
        ).json()
    assert (listed["episodes"], listed["episodes_planned"], listed["reference_episodes"]) == (
        2,
        2,
        2,
    )
    assert {k: view[k] for k in ("episodes", "episodes_planned", "reference_episodes")} == {
        "episodes": 2,
        "episodes_planned": 2,
        "reference_episodes": 2,
    }
    rows = [(e["planner"], e["episode"], e["reference"]) for e in view["episodes_list"]]
    assert rows == [
        ("single", 0, True),
        ("single", 1, True),
        ("heuristic", 0, False),
        ("heuristic", 1, False),
    ]
    assert view["reference_planners"] == ["single"] and view["reference"] == "single"
    # transport draws one plot per episode (every planner's curve): attached to its rows
    assert {e["plot"] for e in view["episodes_list"]} == {
        "plots/episode_000.png",
        "plots/episode_001.png",
    }
    assert view["plots"] == ["plots/transport_rate.png"]
    stored = [json.loads(line) for line in (transport_run / "episodes.jsonl").open()]
    single = next(r for r in stored if (r["planner"], r["episode"]) == ("single", 1))
    assert trace == {"decisions": [], "trace": single["trace"]} and single["trace"]
    assert view["paper"] == {
        "source": "paper Table 2 (GPT-4, 24 episodes)",
        "figures": {
            "transport_rate": {"direct-llm": 0.64, "game-llm": 0.67},
            "ei": {"direct-llm": 0.19, "game-llm": 0.22},
        },
    }


def test_a_run_of_an_unknown_task_opens_without_paper_figures(runs, transport_run):
    shutil.copytree(transport_run, runs / "t")
    stored = json.loads((runs / "t" / "run.json").read_text())
    stored["arguments"]["task"] = "no-such-task"
    (runs / "t" / "run.json").write_text(json.dumps(stored))
    with studio_client(runs, ScriptedModels()) as client:
        view = client.get("/api/run", params={"path": "t"}).json()
    assert view["paper"] is None and len(view["episodes_list"]) == 4


@pytest.mark.slow
def test_a_tuning_run_comes_with_its_scene_and_its_rounds_flags(runs):
    out = runs / "fo"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "2"]
    assert main([*args, "--out", str(out)]) == 1  # goal not met: exit 1
    history = json.loads((out / "history.json").read_text())
    for record in history:  # a run written before rounds were flagged
        record.pop("flags")
    history[1]["params"] = history[0]["params"]
    history[0].update(decision="retry", feedback="Green should overtake")
    (out / "history.json").write_text(json.dumps(history))
    with studio_client(runs, ScriptedModels()) as client:
        view = client.get("/api/run", params={"path": "fo"}).json()
    assert view["scene"]["name"] == SCENARIO and view["scene_error"] is None
    assert [p["name"] for p in view["scene"]["players"]] == ["Red", "Green"]
    assert [[f["kind"] for f in r["flags"]] for r in view["history"]] == [[], ["unchanged"]]
