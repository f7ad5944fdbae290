"""The tiny third task runs through the real harness and the real `gamellm` CLI."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from cli_run import CliResult, run_cli
from gamellm.harness import run_experiment
from run_folders import problems

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from rendezvous_task import TASK, RendezvousEnv, RendezvousOptions  # noqa: E402


@pytest.fixture
def cli(capfd):
    """`gamellm ARGS` in-process, the task named in $GAMELLM_TASKS (importable: HERE is on
    sys.path, which worker processes inherit)."""

    def run(*args: str, **env: str) -> CliResult:
        tasks = "rendezvous=rendezvous_task:TASK"
        return run_cli(args, capfd, env={"MPLBACKEND": "Agg", "GAMELLM_TASKS": tasks, **env})

    return run


def test_the_tiny_task_runs_through_the_harness(tmp_path):
    result = run_experiment(
        TASK,
        ["random", "greedy"],
        episodes=12,
        seed=200_000,
        out_dir=tmp_path,
        progress=False,
        workers=2,
    )
    by_name = {s.planner: s.to_json() for s in result.summaries}
    # Greedy meets in every episode (so at least as often as random): the robots start at most
    # cells - 1 apart from the meeting cell and step straight to it (then stay), within the
    # step budget.
    options = RendezvousOptions()
    assert options.cells - 1 < options.steps
    assert by_name["greedy"]["met"] == by_name["greedy"]["episodes"] == 12
    assert list(by_name["greedy"])[:5] == ["planner", "episodes", "met", "success_rate", "ci95"]
    lines = (tmp_path / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 24 and {json.loads(x)["planner"] for x in lines} == {"random", "greedy"}
    # a third task's folder fits the published schemas (its own figures are the open part)
    assert problems(tmp_path) == []


def test_the_tiny_task_is_a_command_of_the_real_cli(tmp_path, cli):
    done = cli(
        "rendezvous",
        "--planner",
        "all",
        "--episodes",
        "3",
        "--model",
        "scripted",
        "--json",
        "--out",
        str(tmp_path / "run"),
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["planner"] == "all" and [p["planner"] for p in data["planners"]] == [
        "random",
        "greedy",
        "direct-llm",
        "game-llm",
    ]
    llm_rows = [p for p in data["planners"] if p["planner"].endswith("llm")]
    assert all(p["errors"] == 3 for p in llm_rows)  # the scripted double has no replies
    assert "Rendezvous" in done.stderr and "SUCCESS" in done.stderr
    listed = cli("--help")
    assert "rendezvous" in listed.stdout


def test_the_tiny_env_follows_the_pettingzoo_parallel_api():
    from pettingzoo.test import parallel_api_test

    parallel_api_test(RendezvousEnv(RendezvousOptions()), num_cycles=50)


def test_the_options_models_knobs_are_the_tasks_flags(tmp_path, cli):
    out = tmp_path / "run"
    args = ("rendezvous", "--planner", "greedy", "--episodes", "2", "--cells", "3")
    done = cli(*args, "--steps", "5", "--out", str(out))
    assert done.returncode == 0, done.stderr
    run = json.loads((out / "run.json").read_text())
    assert run["arguments"]["options"] == {"cells": 3, "steps": 5}
    refused = cli(*args, "--steps", "0")
    assert refused.returncode == 2 and "--steps: must be at least 1, got 0" in refused.stderr
    assert "Traceback" not in refused.stderr
    again = cli(*args, "--steps", "6", "--out", str(out), "--resume")
    assert again.returncode == 2 and "options.steps: was 5, now 6" in again.stderr
