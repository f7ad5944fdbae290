"""Shared pieces of the studio tests: scripted model replies, a model factory, waiting helpers."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from starlette.testclient import TestClient

from gamellm.harness import run_experiment
from gamellm.llm import make_client
from gamellm.studio import StudioConfig, create_app
from gamellm.tasks.poacher.task import TASK as POACHER
from tuning_replies import SCENARIO, motion_reply, params_reply  # noqa: F401 - re-exported

BASE_URL = "http://127.0.0.1:8765"


def write_poacher_run(out: Path) -> Path:
    """A real Stop-the-Poacher run folder at `out`: heuristic and game-llm (null:random) on two
    episodes, with plots and decisions, for the run inspector to show."""
    run_experiment(
        POACHER,
        ["heuristic", "game-llm"],
        episodes=2,
        client=make_client("null:random"),
        model_spec="null:random",
        out_dir=out,
        plot=True,
        progress=False,
    )
    return out


def round_replies(*lanes: str) -> list[str]:
    """Stage 1 and stage 2 replies for one round per lane given (Green's target lane)."""
    return [reply for lane in lanes for reply in (motion_reply(lane), params_reply(lane))]


class ScriptedModels:
    """The studio's client factory in tests: each new run gets the next queued script."""

    def __init__(self) -> None:
        self.scripts: list[list[Any]] = []
        self.clients: list[Any] = []

    def queue(self, replies: list[Any]) -> None:
        self.scripts.append(list(replies))

    def __call__(self, spec: str | None, run_dir: Path) -> Any:
        replies = self.scripts.pop(0) if self.scripts else []
        client = make_client(
            "scripted", replies=replies, transcript_path=str(run_dir / "transcript.jsonl")
        )
        self.clients.append(client)
        return client


def studio_client(runs: Path, models: ScriptedModels, **config: Any) -> TestClient:
    """A test client of a studio over `runs` whose model is the scripted double."""
    settings: dict[str, Any] = {"model": "scripted", "client_factory": models, **config}
    app = create_app(StudioConfig(runs=runs, **settings))
    return TestClient(app, base_url=BASE_URL)


def settle(client: TestClient, view: dict[str, Any], timeout: float = 90.0) -> dict[str, Any]:
    """Long-poll a tuning session until its job has finished; the final view."""
    deadline = time.monotonic() + timeout
    while view["busy"]:
        assert time.monotonic() < deadline, f"still busy: {view['busy']}"
        answer = client.get(
            f"/api/tuning/{view['id']}", params={"since": view["version"], "wait": 5}
        )
        assert answer.status_code == 200, answer.text
        view = answer.json()
    return view


def act(client: TestClient, view: dict[str, Any], action: str, body: dict[str, Any]) -> dict:
    """POST one action (design, edit, feedback) and wait for it to finish."""
    answer = client.post(f"/api/tuning/{view['id']}/{action}", json=body)
    assert answer.status_code == 202, answer.text
    return settle(client, answer.json())


def strip_volatile(record: dict[str, Any]) -> dict[str, Any]:
    """A history entry without what differs between two identical runs (timings)."""
    out = json.loads(json.dumps(record))
    out.pop("timing", None)
    out.get("solve", {}).pop("solve_ms", None)
    out.get("llm", {}).pop("latency_s", None)
    return out
