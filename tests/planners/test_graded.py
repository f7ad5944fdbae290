"""`game-noisy` in episodes: a reference row that needs --noise, and whose flags only it reads."""

from __future__ import annotations

import json

import pytest

from cli_run import run_cli
from gamellm.harness.registry import get_task


@pytest.fixture
def cli(capfd):
    def run(*args: str):
        return run_cli(args, capfd, env={"GAMELLM_MODEL": None, "MPLBACKEND": "Agg"})

    return run


@pytest.mark.parametrize("name", ["poacher", "transport"])
def test_the_graded_designer_is_a_reference_row_never_in_all(name):
    task = get_task(name)
    assert "game-noisy" in task.all_planners()
    assert "game-noisy" in task.reference_planners()
    assert "game-noisy" not in task.planners


def test_an_episode_of_the_graded_designer_is_labelled_and_recorded(cli, tmp_path, monkeypatch):
    from gamellm.tasks.poacher.task import PoacherTask

    monkeypatch.setattr(PoacherTask, "reference_samples", 32)  # R is not what this is about
    out = tmp_path / "run"
    done = cli(
        "poacher",
        "--planner",
        "game-noisy",
        "--noise",
        "0",
        "--episodes",
        "1",
        "--max-decisions",
        "1",
        "--seed",
        "200000",
        "--json",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    assert "game-noisy (reference, noise 0)" in done.stderr
    summary = json.loads(done.stdout)
    assert summary["planner"] == "game-noisy" and summary["tables"] == 1
    run = json.loads((out / "run.json").read_text())
    assert run["arguments"]["design"]["noise"] == 0.0
    decision = json.loads((out / "decisions.jsonl").read_text().splitlines()[0])
    assert decision["planner"] == "game-noisy" and decision["answers"] == []
    scores = [v for row in decision["table"]["Responder"] for v in row]
    assert min(scores) == 0 and max(scores) == 10  # the worst pair to 0, the best to 10


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--planner", "game-noisy"), "--planner game-noisy: needs --noise SIGMA"),
        (("--planner", "game-llm", "--noise", "1"), "--noise: only game-noisy reads it"),
        (("--planner", "heuristic", "--position-bias", "1"), "--position-bias: only game-noisy"),
        (("--planner", "game-noisy", "--noise", "-1"), "--noise"),
        (("--planner", "game-noisy", "--noise", "1", "--prune", "3"), "--prune: game-noisy asks"),
        (
            ("--planner", "game-noisy", "--noise", "1", "--scores", "per-player"),
            "--scores per-player: game-noisy designs a team table",
        ),
        (("--planner", "heuristic", "--reference-samples", "8"), "--reference-samples: only"),
    ],
    ids=["no-noise", "noise-elsewhere", "bias-elsewhere", "negative", "prune", "per-player", "R"],
)
def test_the_graded_flags_are_refused_where_they_mean_nothing(cli, args, words):
    done = cli("poacher", *args, "--episodes", "1")
    assert done.returncode == 2
    assert words in done.stderr, done.stderr


def test_the_graded_designer_in_parts_with_fewer_samples(cli, tmp_path):
    out = tmp_path / "run"
    done = cli(
        "poacher",
        "--planner",
        "game-noisy",
        "--noise",
        "0",
        "--scores",
        "factored",
        "--reference-samples",
        "16",
        "--episodes",
        "1",
        "--max-decisions",
        "2",
        "--seed",
        "200000",
        "--json",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr
    run = json.loads((out / "run.json").read_text())
    assert run["arguments"]["design"]["reference_samples"] == 16
    assert run["arguments"]["design"]["scores"] == "factored"
    decision = json.loads((out / "decisions.jsonl").read_text().splitlines()[0])
    parts = decision["factored"]
    assert "table" not in decision and parts["name"] == "game-noisy"
    assert [p["players"] for p in parts["pairs"]] == [["Responder", "Drone"]]
    sizes = [len(a) for a in parts["actions"]]
    assert decision["scores"] == sum(sizes) + sizes[0] * sizes[1]
    # the parts span the scale: the noise-free fit of values mapped onto 0..10
    values = [v for row in parts["pairs"][0]["scores"] for v in row] + parts["unary"][0]
    assert 0 <= min(values) < max(values) <= 10


def test_a_probe_refuses_reference_samples(cli):
    done = cli("probe", "--task", "poacher", "--noise", "0", "--reference-samples", "8")
    assert done.returncode == 2 and "--reference-samples: a probe reads" in done.stderr
