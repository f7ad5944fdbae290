"""A run started in the studio is `gamellm tune`'s run: the same folder, resumable both ways."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from studio_helpers import SCENARIO, act, round_replies, strip_volatile

import gamellm.cli.tune as tune_cli
from gamellm.cli import main
from gamellm.llm import make_client

FEEDBACK = "Green should pass Red in the right lane"


@pytest.fixture
def cli_model(monkeypatch):
    """`gamellm tune` with the scripted model and the person's lines typed on stdin."""

    def setup(replies, lines):
        def client_from_args(args, run_dir=None):
            transcript = str(Path(run_dir) / "transcript.jsonl")
            return make_client("scripted", replies=replies, transcript_path=transcript)

        typed = io.StringIO("".join(f"{line}\n" for line in lines))
        original = tune_cli.human_feedback
        monkeypatch.setattr(tune_cli, "client_from_args", client_from_args)
        monkeypatch.setattr(tune_cli, "human_feedback", lambda: original(typed, io.StringIO()))
        monkeypatch.setattr(tune_cli, "person_can_answer", lambda stream: True)

    return setup


def files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def result_without_timing(path: Path) -> dict:
    data = json.loads(path.read_text())
    data.pop("solve_ms", None)
    return data


@pytest.mark.slow
def test_the_studio_writes_the_folder_gamellm_tune_writes(
    client, models, runs, tmp_path, cli_model
):
    replies = round_replies("left", "right")
    cli_model(list(replies), [FEEDBACK, ""])
    cli_out = tmp_path / "cli"
    assert (
        main(["tune", SCENARIO, "--model", "scripted", "--out", str(cli_out), "--rounds", "5"]) == 0
    )

    models.queue(list(replies))
    view = client.post("/api/tuning", json={"scenario": SCENARIO, "rounds": 5}).json()
    view = act(client, view, "design", {})
    view = act(client, view, "feedback", {"decision": "retry", "text": FEEDBACK})
    view = act(client, view, "feedback", {"decision": "accept", "text": ""})
    studio_out = runs / view["path"]

    assert files(studio_out) == files(cli_out)
    cli_run, studio_run = (json.loads((f / "run.json").read_text()) for f in (cli_out, studio_out))
    cli_run.pop("created"), studio_run.pop("created")
    assert studio_run == cli_run and studio_run["status"] == "met"
    cli_history, studio_history = (
        [strip_volatile(r) for r in json.loads((f / "history.json").read_text())]
        for f in (cli_out, studio_out)
    )
    assert studio_history == cli_history
    for name in files(cli_out):
        if name.endswith(("params.json", ".txt", "summary.json", "check.json")):
            assert (studio_out / name).read_bytes() == (cli_out / name).read_bytes(), name
        elif name.endswith("result.json"):
            assert result_without_timing(studio_out / name) == result_without_timing(cli_out / name)
    cli_calls, studio_calls = (
        [json.loads(line)["messages"] for line in (f / "transcript.jsonl").read_text().splitlines()]
        for f in (cli_out, studio_out)
    )
    assert studio_calls == cli_calls and len(cli_calls) == 4


@pytest.mark.slow
def test_a_studio_run_resumes_with_gamellm_tune(client, models, runs, cli_model):
    models.queue(round_replies("left"))
    view = client.post("/api/tuning", json={"scenario": SCENARIO, "rounds": 4}).json()
    view = act(client, view, "design", {})
    view = act(
        client, view, "feedback", {"decision": "retry", "text": FEEDBACK, "design_next": False}
    )
    assert view["status"] == "running" and len(view["records"]) == 1 and view["busy"] is None
    out = runs / view["path"]

    cli_model(round_replies("right"), [""])
    args = ["tune", SCENARIO, "--model", "scripted", "--out", str(out), "--resume", "--rounds", "4"]
    assert main(args) == 0
    history = json.loads((out / "history.json").read_text())
    assert [h["decision"] for h in history] == ["retry", "accept"]
    assert history[0]["feedback"] == FEEDBACK and history[1]["check"]["ok"] is True
    assert json.loads((out / "run.json").read_text())["status"] == "met"
    # and the studio shows the finished run when it is opened again
    reopened = client.post("/api/tuning/open", json={"path": view["path"]}).json()
    assert reopened["id"] == view["id"]  # the run is already open: the same live session


@pytest.mark.slow
def test_a_cli_run_opens_and_continues_in_the_studio(client, models, runs, cli_model):
    out = runs / "from-cli"
    cli_model(round_replies("left"), [FEEDBACK])
    args = ["tune", SCENARIO, "--model", "scripted", "--out", str(out), "--rounds", "1"]
    assert main(args) == 1  # the goal was not met within the one round
    assert json.loads((out / "run.json").read_text())["status"] == "exhausted"

    models.queue(round_replies("right"))
    view = client.post("/api/tuning/open", json={"path": "from-cli"}).json()
    assert view["status"] == "exhausted" and len(view["records"]) == 1 and view["can_design"]
    assert view["records"][0]["feedback"] == FEEDBACK and view["model"] == "scripted"
    view = act(client, view, "design", {"rounds": 3})
    assert len(view["records"]) == 2 and view["records"][1]["check"]["ok"] is True
    # the CLI's feedback reached the model's prompt in the studio's round
    assert FEEDBACK in models.clients[0].backend.received[0][-1]["content"]
    view = act(client, view, "feedback", {"decision": "accept", "text": ""})
    stored = json.loads((out / "run.json").read_text())
    assert stored["status"] == "met" and stored["rounds"] == 3 and stored["rounds_played"] == 2


@pytest.mark.slow
def test_a_cli_round_left_without_feedback_is_judged_in_the_studio(client, models, runs):
    from gamellm.design.tuning import BaselineTuner, tune
    from gamellm.games.trajectory import load_scenario

    scenario = load_scenario(SCENARIO)
    out = runs / "interrupted"

    def interrupted(record):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tune(
            scenario,
            BaselineTuner(scenario, seed=0),
            out,
            goal=" ".join(scenario.raw["goal"].split()),
            rounds=3,
            feedback=interrupted,
            feedback_mode="human",
            settings={"model": None, "seed": None, "temperature": 0.0},
        )
    view = client.post("/api/tuning/open", json={"path": "interrupted"}).json()
    assert view["pending"] == 1 and view["can_feedback"] and view["tuner"] == "baseline"
    view = act(client, view, "feedback", {"decision": "retry", "text": "try another lane"})
    assert len(view["records"]) == 2


@pytest.mark.slow
def test_an_uploaded_scenario_is_kept_in_the_run_folder_and_resumes_from_it(
    client, models, runs, cli_model
):
    text = client.get(f"/api/scenarios/{SCENARIO}").json()["yaml"]
    text = text.replace("name: tune_force_overtake", "name: my_overtake")
    models.queue(round_replies("left"))
    view = client.post("/api/tuning", json={"yaml": text}).json()
    assert view["scenario"]["name"] == "my_overtake" and view["scenario_yaml"] == text
    assert view["path"].startswith("tune-my_overtake-")
    view = act(client, view, "design", {})
    view = act(
        client, view, "feedback", {"decision": "retry", "text": FEEDBACK, "design_next": False}
    )
    out = runs / view["path"]
    assert (out / "scenario.yaml").read_text() == text
    stored = json.loads((out / "run.json").read_text())
    assert stored["scenario_source"] == str(out / "scenario.yaml")

    cli_model(round_replies("right"), [""])
    args = ["tune", str(out / "scenario.yaml"), "--model", "scripted", "--out", str(out)]
    assert main([*args, "--resume"]) == 0
    assert json.loads((out / "run.json").read_text())["status"] == "met"


@pytest.mark.slow
def test_a_run_whose_scenario_file_lies_outside_the_runs_folder_is_refused(
    client, runs, tmp_path, cli_model
):
    outside = tmp_path / "elsewhere.yaml"
    text = client.get(f"/api/scenarios/{SCENARIO}").json()["yaml"]
    outside.write_text(text.replace("name: tune_force_overtake", "name: elsewhere"))
    out = runs / "outside"
    args = ["tune", str(outside), "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(out)]) == 1  # not met in one round; the run is written
    answer = client.post("/api/tuning/open", json={"path": "outside"})
    assert answer.status_code == 422
    assert "outside the runs folder" in answer.json()["detail"]["message"]
