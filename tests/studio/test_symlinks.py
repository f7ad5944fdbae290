"""Symbolic links inside the runs folder are never followed: no byte of a file they point at
reaches an answer, whichever kind of run file the link stands for (issue 22).

Every test plants links to files holding CANARY, outside the runs folder (and, for the file
kinds, inside it too: a link is refused wherever it points), then checks the answers."""

from __future__ import annotations

import json
import os
import shutil
import threading
from pathlib import Path

import pytest
from studio_helpers import SCENARIO, ScriptedModels, studio_client

import gamellm.studio.files as files
from gamellm.cli import main
from gamellm.studio.files import Refused, RunsTree

# Links and canaries in hand-made run folders: these tests write them malformed on purpose.
pytestmark = pytest.mark.broken_run_folders

CANARY = "OUTSIDE-CANARY-5b1e"
EPISODES_RUN = {
    "format": "gamellm.run/1",
    "kind": "episodes",
    "created": "2026-01-01T00:00:00Z",
    "status": "done",
    "arguments": {"task": "poacher", "planners": ["p"], "episodes": 1, "model": "null:random"},
}


def write_episodes_run(folder: Path, planner: str = "p", extra: str = "") -> Path:
    """A small episodes run: run.json, one episode, its summary and one logged decision."""
    folder.mkdir(parents=True)
    stored = json.loads(json.dumps(EPISODES_RUN))
    stored["arguments"]["planners"] = [planner]
    (folder / "run.json").write_text(json.dumps({**stored, "message": extra}))
    episode = {"planner": planner, "episode": 0, "seed": 0, "outcome": f"won{extra}"}
    (folder / "episodes.jsonl").write_text(json.dumps(episode) + "\n")
    summary = {"summaries": [{"planner": planner, "episodes": 1, "success_rate": 1.0}]}
    (folder / "summary.json").write_text(json.dumps(summary))
    decision = {"planner": planner, "episode": 0, "decision": 0, "scene": f"scene{extra}"}
    (folder / "decisions.jsonl").write_text(json.dumps(decision) + "\n")
    (folder / "plots").mkdir()
    (folder / "plots" / "a.png").write_bytes(b"\x89PNG\r\n\x1a\n" + extra.encode())
    return folder


@pytest.fixture(scope="module")
def tuning_run(tmp_path_factory) -> Path:
    """A real one-round baseline tuning run (round_01/ with result.json, history.json)."""
    out = tmp_path_factory.mktemp("tuning") / "tune"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(out)]) == 1  # goal not met: exit 1
    return out


@pytest.fixture
def outside(tmp_path) -> Path:
    """Beside --runs, not below it: run files of every kind, each holding CANARY."""
    folder = write_episodes_run(tmp_path / "outside" / "run", planner=CANARY, extra=CANARY)
    result = {"success": True, "trajectories": {CANARY: {"t": [0.0], "states": [[0, 0, 0, 0]]}}}
    (folder / "round").mkdir()
    (folder / "round" / "result.json").write_text(json.dumps(result))
    (folder / "history.json").write_text(json.dumps([{"round": 1, "feedback": CANARY}]))
    (folder / "scenario.yaml").write_text(f"name: {CANARY}\n")
    return folder


def relink(path: Path, target: Path) -> None:
    """Replace `path` (a file or a folder) by a symbolic link to `target`."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()
    path.symlink_to(target)


def no_canary(answer) -> None:
    assert CANARY not in answer.text, answer.text[:300]


@pytest.mark.parametrize("where", ["outside", "inside"])
@pytest.mark.parametrize("name", ["episodes.jsonl", "summary.json", "decisions.jsonl"])
def test_a_symlinked_run_file_is_not_read(runs, outside, where, name):
    run = write_episodes_run(runs / "ok")
    # inside: a link to another run's file below --runs is refused just the same
    target = outside / name if where == "outside" else write_episodes_run(runs / "other") / name
    if where == "inside":
        (target.parent / name).write_text((outside / name).read_text())
    relink(run / name, target)
    with studio_client(runs, ScriptedModels()) as client:
        view = client.get("/api/run", params={"path": "ok"})
        decisions = client.get(
            "/api/run/decisions", params={"path": "ok", "planner": "p", "episode": 0}
        )
        listing = client.get("/api/runs")
    for answer in (view, decisions, listing):
        assert answer.status_code == 200
        no_canary(answer)
    data = view.json()
    if name == "episodes.jsonl":
        assert data["episodes_list"] == [] and data["live"] == []
    elif name == "summary.json":
        assert data["summaries"] is None
    else:
        assert (
            decisions.json()["decisions"] == []
            and data["episodes_list"][0]["logged_decisions"] == 0
        )


def test_a_symlinked_run_json_is_neither_listed_nor_opened(runs, outside):
    run = write_episodes_run(runs / "linked")
    relink(run / "run.json", outside / "run.json")
    write_episodes_run(runs / "plain")
    with studio_client(runs, ScriptedModels()) as client:
        listing = client.get("/api/runs")
        assert [r["path"] for r in listing.json()["runs"]] == ["plain"]
        no_canary(listing)
        for url in ("/api/run", "/api/run/wait"):
            answer = client.get(url, params={"path": "linked", "wait": 0})
            assert answer.status_code == 404
            no_canary(answer)


@pytest.mark.parametrize("link", ["round_01", "round_01/result.json"])
@pytest.mark.slow
def test_a_symlinked_round_folder_or_file_is_not_read(runs, outside, tuning_run, link):
    shutil.copytree(tuning_run, runs / "tune")
    target = outside / "round" if link == "round_01" else outside / "round" / "result.json"
    relink(runs / "tune" / link, target)
    with studio_client(runs, ScriptedModels()) as client:
        motion = client.get("/api/run/round", params={"path": "tune", "number": 1})
        assert motion.status_code == 404
        no_canary(motion)
        view = client.get("/api/run", params={"path": "tune"})
        assert view.status_code == 200
        no_canary(view)
        # the tuner will not reopen a run that holds a link (its session reads the folder)
        opened = client.post("/api/tuning/open", json={"path": "tune"})
        assert opened.status_code == 403 and "symbolic link" in opened.json()["detail"]["message"]
        no_canary(opened)


@pytest.mark.parametrize("name", ["history.json", "scenario.yaml", "round_01/params.json"])
def test_a_tuning_run_with_a_link_is_not_read_nor_reopened(runs, outside, tuning_run, name):
    shutil.copytree(tuning_run, runs / "tune")
    target = outside / ("history.json" if name == "history.json" else "scenario.yaml")
    if not (runs / "tune" / name).exists():
        (runs / "tune" / name).write_text("")
    relink(runs / "tune" / name, target)
    with studio_client(runs, ScriptedModels()) as client:
        view = client.get("/api/run", params={"path": "tune"})
        assert view.status_code == 200
        no_canary(view)
        if name == "history.json":
            assert view.json()["history"] == []
            (entry,) = client.get("/api/runs").json()["runs"]
            assert entry["episodes"] == 0
        opened = client.post("/api/tuning/open", json={"path": "tune"})
        assert opened.status_code == 403
        no_canary(opened)


def test_symlinked_plots_and_folders_on_the_way_are_not_followed(runs, outside):
    run = write_episodes_run(runs / "ok")
    (run / "plots" / "b.png").symlink_to(outside / "plots" / "a.png")
    grouped = runs / "group"
    grouped.symlink_to(outside.parent)  # a folder of runs reached through a link
    with studio_client(runs, ScriptedModels()) as client:
        listing = client.get("/api/runs")
        assert [r["path"] for r in listing.json()["runs"]] == ["ok"]
        view = client.get("/api/run", params={"path": "ok"}).json()
        assert view["plots"] == ["plots/a.png"]
        image = client.get("/api/run/file", params={"path": "ok", "name": "plots/b.png"})
        assert image.status_code == 404
        no_canary(image)
        assert client.get("/api/run", params={"path": "group/run"}).status_code == 404
        relink(run / "plots", outside / "plots")
        again = client.get("/api/run/file", params={"path": "ok", "name": "plots/a.png"})
        assert again.status_code == 404
        no_canary(again)
        assert client.get("/api/run", params={"path": "ok"}).json()["plots"] == []


def test_special_files_and_hard_links_are_not_read(runs, outside):
    run = write_episodes_run(runs / "ok")
    (run / "episodes.jsonl").unlink()
    os.mkfifo(run / "episodes.jsonl")  # opening it to read would block without O_NONBLOCK
    (run / "summary.json").unlink()
    try:
        os.link(outside / "summary.json", run / "summary.json")
    except OSError:
        pytest.skip("no hard links on this file system")
    answers = []

    def ask() -> None:
        with studio_client(runs, ScriptedModels()) as client:
            answers.append(client.get("/api/run", params={"path": "ok"}))

    thread = threading.Thread(target=ask, daemon=True)
    thread.start()
    thread.join(timeout=30)
    assert answers, "the request hung on the FIFO"
    (answer,) = answers
    assert answer.status_code == 200
    no_canary(answer)
    assert answer.json()["episodes_list"] == [] and answer.json()["summaries"] is None


@pytest.mark.parametrize("descriptors", [True, False], ids=["dir-fd walk", "lstat walk"])
def test_the_tree_refuses_a_link_at_every_component(tmp_path, outside, monkeypatch, descriptors):
    # both ways of walking down: descriptor-relative opens, and the lstat walk used where the
    # system has no dir_fd support
    monkeypatch.setattr(files, "_DIR_FD", descriptors and files._DIR_FD)
    root = tmp_path / "root"
    (root / "a" / "b").mkdir(parents=True)
    (root / "a" / "b" / "f.json").write_text("{}")
    tree = RunsTree(root)
    assert tree.read_text("a/b/f.json") == "{}"
    assert [(e.name, e.kind) for e in tree.entries("a")] == [("b", "dir")]
    (root / "a" / "c").symlink_to(root / "a" / "b")  # a link to a folder inside
    (root / "a" / "b" / "g.json").symlink_to(outside / "summary.json")
    (root / "d").symlink_to(outside)
    for name in ("a/c/f.json", "a/b/g.json", "d/summary.json", "a/c", "a/b"):
        with pytest.raises(OSError):
            tree.read_bytes(name)
    for name in ("../outside/run/summary.json", "/etc/passwd", "a/../a/b/f.json", "a//b", ""):
        with pytest.raises(Refused):
            tree.read_bytes(name)
    assert [(e.name, e.kind) for e in tree.entries("a")] == [("b", "dir")]  # the link left out
    assert tree.entries("a/b") == [type(tree.entries("a")[0])("f.json", "file")]
    assert tree.links_in("a") == "a/b/g.json"
    assert not tree.is_dir("a/c") and not tree.is_file("a/b/g.json") and tree.is_file("a/b/f.json")
    with pytest.raises(Refused):
        tree.read_bytes("a/b/f.json", limit=1)
