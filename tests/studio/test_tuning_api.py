"""The tuning page's API through the ASGI test client, with the scripted and null models."""

from __future__ import annotations

import json

import pytest
from studio_helpers import SCENARIO, act, round_replies, settle


def start(client, **body):
    answer = client.post("/api/tuning", json={"scenario": SCENARIO, **body})
    assert answer.status_code == 201, answer.text
    return answer.json()


@pytest.mark.slow
def test_a_full_run_with_feedback_and_a_persons_edit(client, models, runs):
    models.queue(round_replies("left", "left", "right"))
    view = start(client, tuner="llm", rounds=5)
    assert view["model"] == "scripted" and view["records"] == [] and view["can_design"]
    folder = runs / view["path"]

    view = act(client, view, "design", {})
    (first,) = view["records"]
    assert view["pending"] == 1 and view["can_feedback"] and view["error"] is None
    assert "Green aims to drive in the left lane." in first["description"]
    assert first["params"]["Green"]["target_lane"] == "left"
    assert first["solve"]["success"] and first["check"]["ok"] is False
    assert (folder / "round_01" / "trajectories.png").is_file()

    # A person's value outside the bounds is refused with the field named; nothing changes.
    edited = json.loads(json.dumps(first["params"]))
    edited["Green"]["w_lane"] = 5000
    answer = client.post(f"/api/tuning/{view['id']}/edit", json={"params": edited})
    assert answer.status_code == 422
    assert answer.json()["detail"] == {
        "message": "Green.w_lane: Input should be less than or equal to 1000, got 5000",
        "field": "Green.w_lane",
    }
    edited["Green"]["w_lane"] = 0.05
    view = act(client, view, "edit", {"params": edited})
    (first,) = view["records"]
    assert first["params"]["Green"]["w_lane"] == 0.05 and view["pending"] == 1
    assert first["edit"]["by"] == "person"
    assert first["edit"]["proposed"]["Green"]["w_lane"] == 1.0
    assert first["edit"]["changes"] == [
        {"player": "Green", "field": "w_lane", "from": 1.0, "to": 0.05}
    ]
    on_disk = json.loads((folder / "round_01" / "params.json").read_text())
    assert on_disk["Green"]["w_lane"] == 0.05

    view = act(
        client,
        view,
        "feedback",
        {"decision": "retry", "text": "Green should pass Red in the right lane"},
    )
    assert [r["round"] for r in view["records"]] == [1, 2] and view["pending"] == 2
    # Round 2's prompts carry the person's sentence and the corrected value.
    received = models.clients[0].backend.received
    assert len(received) == 4
    assert "Green should pass Red in the right lane" in received[2][-1]["content"]
    assert '"w_lane":0.05' in received[2][-1]["content"]

    view = act(client, view, "feedback", {"decision": "retry", "text": "Now overtake!"})
    assert len(view["records"]) == 3 and view["records"][2]["check"]["ok"] is True
    view = act(client, view, "feedback", {"decision": "accept", "text": ""})
    assert view["status"] == "met" and view["success"] is True and not view["can_design"]

    stored = json.loads((folder / "run.json").read_text())
    assert stored["status"] == "met" and stored["feedback"] == "human"
    assert stored["arguments"]["model"] == "scripted" and stored["arguments"]["tuner"] == "llm"
    history = json.loads((folder / "history.json").read_text())
    assert [h["decision"] for h in history] == ["retry", "retry", "accept"]
    assert history[0]["edit"]["changes"][0]["to"] == 0.05 and "edit" not in history[1]
    assert (folder / "params_evolution.png").is_file()
    assert (folder / "round_01" / "feedback.txt").read_text().startswith("[retry] Green should")
    assert len((folder / "transcript.jsonl").read_text().splitlines()) == 6


def test_progress_is_shown_while_the_round_is_designed(client, models):
    view = start(client, tuner="baseline")
    answer = client.post(f"/api/tuning/{view['id']}/design", json={})
    assert answer.status_code == 202
    busy = answer.json()["busy"]
    assert busy["job"] == "design" and busy["stage"] and busy["elapsed_s"] >= 0
    # A second action while the first runs is refused with what is going on.
    again = client.post(f"/api/tuning/{view['id']}/design", json={})
    assert again.status_code == 409 and "busy" in again.json()["detail"]["message"]
    done = settle(client, answer.json())
    assert done["busy"] is None and len(done["records"]) == 1 and done["records"][0]["llm"] == {}


def test_model_stages_and_tokens_in_the_progress(client, models):
    models.queue(round_replies("right"))
    view = start(client, tuner="llm")
    answer = client.post(f"/api/tuning/{view['id']}/design", json={})
    seen, version = [], answer.json()["version"]
    view = answer.json()
    while view["busy"]:
        seen.append(dict(view["busy"]))
        view = client.get(f"/api/tuning/{view['id']}", params={"since": version, "wait": 5}).json()
        version = view["version"]
    assert any("stage 1" in s["stage"] for s in seen)
    assert view["records"][0]["llm"]["calls"] == 2
    assert view["records"][0]["llm"]["prompt_tokens"] > 0


def test_a_failed_model_call_is_a_message_and_the_run_can_go_on(client, models, runs):
    models.queue(["no json here", "still none", "never", *round_replies("right")])
    view = start(client, tuner="llm")
    view = act(client, view, "design", {})
    assert view["status"] == "failed" and view["records"] == []
    assert "no usable answer" in view["error"] and "round 1" in view["error"]
    assert view["can_design"]  # as `gamellm tune --resume` would continue it
    view = act(client, view, "design", {})
    assert view["error"] is None and view["status"] == "running" and len(view["records"]) == 1
    assert json.loads((runs / view["path"] / "run.json").read_text())["status"] == "running"


def test_a_model_that_stops_answering_is_a_message(client, models):
    models.queue([])  # the scripted double has no reply: the call fails as a run error
    view = start(client, tuner="llm")
    view = act(client, view, "design", {})
    assert view["status"] == "failed" and "scripted backend has only 0" in view["error"]


def test_an_infeasible_solve_is_a_round_with_its_status(client, models):
    text = (client.get(f"/api/scenarios/{SCENARIO}").json()["yaml"]).replace(
        "x0: [0.0, 0.1, 0.0, 0.9]", "x0: [0.45, 0.1, 0.0, 0.9]"
    )
    view = client.post("/api/tuning", json={"yaml": text, "tuner": "baseline"}).json()
    view = act(client, view, "design", {})
    (record,) = view["records"]
    assert record["solve"]["success"] is False and record["solve"]["status"] == "infeasible_start"
    assert "overlap" in record["solve"]["message"] and view["error"] is None
    assert view["pending"] == 1  # judged like any other round


@pytest.mark.slow
def test_the_null_model_designs_a_round(runs):
    from studio_helpers import ScriptedModels, studio_client

    from gamellm.studio.config import default_client_factory

    factory = default_client_factory
    with studio_client(
        runs, ScriptedModels(), model="null:first", client_factory=factory
    ) as client:
        view = start(client, tuner="llm", model="null:first")
        assert view["model"] == "null:first"
        view = act(client, view, "design", {})
        (record,) = view["records"]
        assert record["llm"]["calls"] == 2 and record["description"]


@pytest.mark.slow
def test_round_cap_and_raising_it(client, models):
    view = start(client, tuner="baseline", rounds=1)
    view = act(client, view, "design", {})
    view = act(client, view, "feedback", {"decision": "retry", "text": "again"})
    assert view["status"] == "exhausted" and len(view["records"]) == 1
    view = act(client, view, "design", {"rounds": 2})
    assert len(view["records"]) == 2 and view["rounds"] == 2 and view["status"] == "running"


def test_wrong_order_of_actions_is_refused_with_the_reason(client, models):
    view = start(client, tuner="baseline")
    no_round = client.post(
        f"/api/tuning/{view['id']}/feedback", json={"decision": "accept", "text": ""}
    )
    assert no_round.status_code == 409 and "no round waits" in no_round.json()["detail"]["message"]
    no_edit = client.post(f"/api/tuning/{view['id']}/edit", json={"params": {}})
    assert no_edit.status_code == 409
    view = act(client, view, "design", {})
    twice = client.post(f"/api/tuning/{view['id']}/design", json={})
    assert twice.status_code == 409 and "waits for feedback" in twice.json()["detail"]["message"]
    empty = client.post(f"/api/tuning/{view['id']}/feedback", json={"decision": "retry"})
    assert empty.status_code == 422 and empty.json()["detail"]["field"] == "text"
    view = act(client, view, "feedback", {"decision": "stop", "text": "enough"})
    assert view["status"] == "stopped" and not view["can_design"]


def test_round_trajectories_for_the_animation(client, models):
    view = act(client, start(client, tuner="baseline"), "design", {})
    motion = client.get(f"/api/tuning/{view['id']}/rounds/1").json()
    assert set(motion["players"]) == {"Red", "Green"} and motion["success"] is True
    green = motion["players"]["Green"]
    assert len(green["t"]) == len(green["states"]) == 50 and len(green["states"][0]) == 4
    assert client.get(f"/api/tuning/{view['id']}/rounds/2").status_code == 404
    assert client.get("/api/tuning/nosuchid").status_code == 404


def test_scenarios_and_the_scene_drawn(client):
    names = [s["name"] for s in client.get("/api/scenarios").json()["scenarios"]]
    assert names[0].startswith("tune_") and {"b3", "highway", SCENARIO} <= set(names)
    b3 = client.get("/api/scenarios/b3").json()
    assert b3["yaml"].startswith("#") or "name:" in b3["yaml"]
    scene = b3["scene"]
    assert len(scene["players"]) == 3 and all(p["color"].startswith("#") for p in scene["players"])
    assert len(scene["edges"]["lower"]) >= 2  # the ramp's polyline edge
    assert scene["edges"]["upper"] == [[0.0, 0.2]]  # a straight wall: one point
    assert scene["bounds"]["w_lane"] == [0.001, 1000.0] and "target_lane" in scene["fields"]
    assert client.get("/api/scenarios/nope").status_code == 404


def test_config_tells_the_page_the_models_the_tuners_and_the_runs_folder(runs, monkeypatch):
    from starlette.testclient import TestClient
    from studio_helpers import BASE_URL, ScriptedModels

    from gamellm.studio import StudioConfig, create_app
    from gamellm.studio.sessions import TUNERS

    def config(**settings):
        settings = {"model": "scripted", "client_factory": ScriptedModels(), **settings}
        app = create_app(StudioConfig(runs=runs, **settings))
        with TestClient(app, base_url=BASE_URL) as client:
            answer = client.get("/api/config")
        assert answer.status_code == 200
        return answer.json()

    monkeypatch.delenv("GAMELLM_MODEL", raising=False)
    body = config()  # the test studio's --model scripted
    assert body == {
        "model": "scripted",
        "models": ["scripted", "null:first", "null:random"],  # the null models are always there
        "tuners": list(TUNERS),
        "runs": runs.name,
    }
    assert str(runs.parent) not in json.dumps(body)  # the folder by its name, not its path
    # several --model flags: the first is preselected, each offered once
    body = config(model=None, models=("null:random", "scripted"))
    assert body["model"] == "null:random"
    assert body["models"] == ["null:random", "scripted", "null:first"]
    # no --model: the model gamellm tune would use ($GAMELLM_MODEL, else the embedded one)
    assert config(model=None)["models"] == ["local", "null:first", "null:random"]
    monkeypatch.setenv("GAMELLM_MODEL", "null:first")
    assert config(model=None)["models"] == ["null:first", "null:random"]
