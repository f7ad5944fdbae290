"""No answer of any endpoint holds a server path (issue 22): the page sees names relative to
the runs folder only, in data (run.json's scenario_source, an episode's plot) and in errors
(a failed model call's message names the run folder)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest
from fastapi.routing import APIRoute
from studio_helpers import SCENARIO, ScriptedModels, act, round_replies, settle, studio_client

import gamellm
from gamellm.cli import main

# Hand-made run folders whose records name server paths where no writer puts them.
pytestmark = pytest.mark.broken_run_folders


def server_paths(runs: Path, tmp_path: Path) -> list[str]:
    package = Path(gamellm.__file__).resolve().parent
    found = {str(runs), str(runs.resolve()), str(tmp_path), str(package), os.getcwd()}
    found.add(sys.prefix)
    return sorted(p for p in found if len(p) > 4)


@pytest.fixture
def populated(runs, tmp_path):
    """A studio over a runs folder with a CLI tuning run, an episodes run whose records name
    their plots by absolute path, and room for the studio's own runs."""
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(runs / "cli" / "fo")]) == 1  # goal not met: exit 1
    run = runs / "table"
    (run / "plots").mkdir(parents=True)
    stored = {
        "format": "gamellm.run/1",
        "kind": "episodes",
        "status": "done",
        "created": "2026-01-01T00:00:00Z",
        "arguments": {"task": "poacher", "planners": ["p"], "episodes": 1, "out": str(run)},
    }
    (run / "run.json").write_text(json.dumps(stored))
    plot = run / "plots" / "p-episode0000.png"
    plot.write_bytes(b"\x89PNG\r\n\x1a\n")
    record = {"planner": "p", "episode": 0, "seed": 0, "outcome": "won", "plot": str(plot)}
    (run / "episodes.jsonl").write_text(json.dumps(record) + "\n")
    (run / "decisions.jsonl").write_text(json.dumps({**record, "decision": 0}) + "\n")
    (run / "summary.json").write_text(json.dumps({"summaries": [], "out": str(run)}))
    models = ScriptedModels()
    with studio_client(runs, models) as client:
        yield client, models


@pytest.mark.slow
def test_no_answer_holds_a_server_path(populated, runs, tmp_path):
    client, models = populated
    bodies: dict[tuple[str, str], list[str]] = {}

    def call(method: str, route: str, url: str, **options) -> dict:
        answer = getattr(client, method.lower())(url, **options)
        bodies.setdefault((method, route), []).append(answer.text)
        try:
            return answer.json()
        except ValueError:
            return {}

    get, post = "GET", "POST"
    call(get, "/api/config", "/api/config")
    call(get, "/api/scenarios", "/api/scenarios")
    call(get, "/api/scenarios/{name}", f"/api/scenarios/{SCENARIO}")
    call(get, "/api/scenarios/{name}", "/api/scenarios/..%2F..%2Fetc%2Fpasswd")
    call(post, "/api/scenarios/check", "/api/scenarios/check", json={"yaml": "name: [1"})
    call(get, "/api/runs", "/api/runs")
    for path in ("table", "cli/fo", "../x", "nope", str(runs / "table")):
        call(get, "/api/run", "/api/run", params={"path": path})
        call(get, "/api/run/wait", "/api/run/wait", params={"path": path, "wait": 0})
        call(
            get,
            "/api/run/decisions",
            "/api/run/decisions",
            params={"path": path, "planner": "p", "episode": 0},
        )
        call(get, "/api/run/round", "/api/run/round", params={"path": path, "number": 1})
        call(get, "/api/run/round", "/api/run/round", params={"path": path, "number": 9})
    for name in ("plots/p-episode0000.png", str(runs / "table" / "plots" / "p-episode0000.png")):
        call(get, "/api/run/file", "/api/run/file", params={"path": "table", "name": name})
    # a run the CLI started (its run.json names the shipped scenario by absolute path)
    opened = call(post, "/api/tuning/open", "/api/tuning/open", json={"path": "cli/fo"})
    call(post, "/api/tuning/open", "/api/tuning/open", json={"path": str(runs / "cli" / "fo")})
    call(get, "/api/tuning/{ident}", f"/api/tuning/{opened['id']}")
    call(get, "/api/tuning/{ident}/rounds/{number}", f"/api/tuning/{opened['id']}/rounds/1")
    # a run whose model fails: the failure's message names the folder the rounds are kept in
    models.queue(["no json", "none", "never"])
    failing = call(post, "/api/tuning", "/api/tuning", json={"scenario": SCENARIO})
    done = act(client, failing, "design", {})
    assert done["status"] == "failed" and "finished rounds are kept in" in done["message"]
    bodies[(get, "/api/tuning/{ident}")].append(json.dumps(done))
    # an uploaded scenario (kept in the run folder) and a full round with its actions
    yaml_text = client.get(f"/api/scenarios/{SCENARIO}").json()["yaml"]
    models.queue(round_replies("left", "right"))
    view = call(post, "/api/tuning", "/api/tuning", json={"yaml": yaml_text})
    base = f"/api/tuning/{view['id']}"
    view = settle(client, call(post, "/api/tuning/{ident}/design", f"{base}/design", json={}))
    params = view["records"][0]["params"]
    call(post, "/api/tuning/{ident}/edit", f"{base}/edit", json={"params": {"Red": {}}})
    call(post, "/api/tuning/{ident}/edit", f"{base}/edit", json={"params": params})
    call(post, "/api/tuning/{ident}/feedback", f"{base}/feedback", json={"decision": "maybe"})
    call(post, "/api/tuning/{ident}/feedback", f"{base}/feedback", json={"decision": "stop"})
    call(get, "/api/tuning/{ident}", base, params={"since": -1})
    call(get, "/api/tuning/{ident}/rounds/{number}", f"{base}/rounds/7")

    routes = {
        (method, route.path)
        for route in client.app.routes
        if isinstance(route, APIRoute) and route.path.startswith("/api")
        for method in route.methods
    }
    assert routes <= set(bodies), f"endpoints not exercised: {sorted(routes - set(bodies))}"
    for key, texts in bodies.items():
        for text in texts:
            for path in server_paths(runs, tmp_path):
                assert path not in text, (key, path, text[:400])


def test_the_list_names_the_runs_folder_by_its_name_only(populated, runs):
    client, _ = populated
    listing = client.get("/api/runs").json()
    assert listing["root"] == "runs"
    assert {r["path"] for r in listing["runs"]} == {"cli/fo", "table"}
    table = client.get("/api/run", params={"path": "table"}).json()
    assert table["run"]["arguments"]["out"] == "table"  # below --runs: relative to it
    assert table["episodes_list"][0]["plot"] == "plots/p-episode0000.png"
    fo = client.get("/api/run", params={"path": "cli/fo"}).json()
    assert fo["run"]["scenario_source"] == f"…/{SCENARIO}.yaml"  # outside: its name only
