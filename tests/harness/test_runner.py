"""The one harness, through Stop-the-Poacher: seeds, workers, JSON, errors, kill + resume, plots."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_run import CliResult, run_cli
from gamellm.harness import run_experiment
from gamellm.harness.statistics import wilson_interval
from gamellm.llm import make_client
from gamellm.tasks.poacher.task import TASK, PoacherTask
from held_model import HeldModel

GAMELLM = [str(Path(sys.executable).parent / "gamellm")]
KEYS = [
    "planner",
    "episodes",
    "poaches",
    "interceptions",
    "secured",
    "errors",
    "success_rate",
    "ci95",
    "llm",
]


@pytest.fixture
def cli(capfd):
    """`gamellm poacher ARGS` in-process."""

    def run(*args: str) -> CliResult:
        return run_cli(["poacher", *args], capfd, env={"MPLBACKEND": "Agg"})

    return run


def without_timing(records):
    out = []
    for record in records:
        data = record.to_json() if hasattr(record, "to_json") else dict(record)
        out.append({k: v for k, v in data.items() if k not in ("elapsed_s", "decision_s")})
    return out


def run_poacher(planners, **kwargs):
    kwargs.setdefault("progress", False)
    return run_experiment(TASK, planners, **kwargs)


def test_wilson_interval_known_values():
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.27753, abs=1e-4)
    lo, hi = wilson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.23659, abs=1e-4), pytest.approx(0.76341, abs=1e-4))
    lo, hi = wilson_interval(52, 64)
    assert lo < 52 / 64 < hi and lo >= 0 and hi <= 1
    with pytest.raises(ValueError):
        wilson_interval(3, 2)


def test_seeds_and_results_do_not_depend_on_workers():
    one = run_poacher(["random"], episodes=6, seed=40, workers=1, progress=False)
    two = run_poacher(["random"], episodes=6, seed=40, workers=2, progress=False)
    assert [r["seed"] for r in one.records["random"]] == list(range(40, 46))
    assert without_timing(one.records["random"]) == without_timing(two.records["random"])
    assert [s.to_json() for s in one.summaries] == [s.to_json() for s in two.summaries]


def test_json_output_is_one_object_with_the_contract_keys(cli):
    done = cli("--planner", "heuristic", "--episodes", "4", "--seed", "3", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert list(data)[: len(KEYS)] == KEYS
    assert data["episodes"] == 4 and data["poaches"] + data["interceptions"] + data["secured"] == 4
    assert 0 <= data["ci95"][0] <= data["success_rate"] <= data["ci95"][1] <= 1
    assert "success rate" in done.stderr and "heuristic" in done.stderr


@pytest.mark.slow
def test_all_planners_same_seeds_and_errors_are_counted(cli):
    # The scripted model has no replies: every LLM decision fails -> outcome "error", counted.
    done = cli("--planner", "all", "--episodes", "2", "--model", "scripted", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["planner"] == "all" and data["episodes"] == 2
    data = data["planners"]
    assert [d["planner"] for d in data] == [
        "random",
        "heuristic",
        "direct-llm",
        "game-llm",
        "game-rollout",
    ]
    by_name = {d["planner"]: d for d in data}
    assert by_name["game-llm"]["errors"] == 2 and by_name["direct-llm"]["errors"] == 2
    assert by_name["game-llm"]["success_rate"] == 0.0
    assert by_name["heuristic"]["errors"] == 0
    assert "errors" in done.stderr and "game-llm" in done.stderr


def test_a_decision_that_never_validates_ends_the_episode_as_error(tmp_path):
    client = make_client("scripted", replies=["not json"] * 9)
    result = run_poacher(["game-llm"], episodes=3, client=client, out_dir=tmp_path)
    summary = result.summaries[0]
    assert summary["errors"] == 3 and summary["episodes"] == 3
    record = result.records["game-llm"][0]
    assert record.outcome == "error" and "LLMOutputError" in record.message
    assert record.llm.failures == 1
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["summaries"][0]["errors"] == 3


def test_existing_run_needs_resume_and_resume_needs_same_arguments(tmp_path, cli):
    out = str(tmp_path / "run")
    assert cli("--planner", "random", "--episodes", "3", "--out", out).returncode == 0
    again = cli("--planner", "random", "--episodes", "3", "--out", out)
    assert again.returncode == 2 and "--resume" in again.stderr
    other = cli("--planner", "random", "--episodes", "3", "--seed", "1", "--out", out, "--resume")
    assert other.returncode == 2
    assert "different arguments" in other.stderr and "seed: was 0, now 1" in other.stderr
    assert "Traceback" not in other.stderr
    same = cli("--planner", "random", "--episodes", "3", "--out", out, "--resume", "--json")
    assert same.returncode == 0 and json.loads(same.stdout)["episodes"] == 3


class FlakyPoacher(PoacherTask):
    """Stop-the-Poacher whose fourth episode is interrupted (as by Ctrl-C)."""

    calls = 0

    def make_env(self, options, episode, seed, planner=""):
        FlakyPoacher.calls += 1
        if FlakyPoacher.calls == 4:
            raise KeyboardInterrupt
        return super().make_env(options, episode, seed, planner)


def test_interrupted_run_resumes_without_duplicates(tmp_path):
    def run(task, resume):
        return run_experiment(
            task,
            ["heuristic"],
            episodes=7,
            seed=5,
            out_dir=tmp_path,
            resume=resume,
            progress=False,
        )

    flaky = FlakyPoacher()
    flaky.batch_planners = frozenset()  # one episode at a time, so the fourth is interrupted
    with pytest.raises(KeyboardInterrupt):
        run(flaky, resume=False)
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 3
    result = run(TASK, resume=True)
    assert result.resumed_episodes == 3
    records = [json.loads(x) for x in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode"] for r in records) == list(range(7))
    assert result.summaries[0]["episodes"] == 7
    run_json = json.loads((tmp_path / "run.json").read_text())
    assert run_json["kind"] == "episodes" and run_json["arguments"]["task"] == "poacher"


@pytest.mark.slow
def test_killed_run_resumes_to_exactly_n_episodes_without_duplicates(tmp_path, cli):
    out = tmp_path / "run"
    episodes = out / "episodes.jsonl"
    n = 10

    def finished() -> int:
        return len(episodes.read_text().splitlines()) if episodes.exists() else 0

    with HeldModel() as model:
        spec = f"openai:held@{model.url}"
        args = ["--planner", "game-llm", "--model", spec, "--no-cache"]
        args += ["--episodes", str(n), "--out", str(out)]
        # Once three episodes are written the model answers no more: the run cannot finish
        # before it is killed, however fast the machine (every episode needs the model).
        model.hold_when(lambda: finished() >= 3)
        env = dict(os.environ, MPLBACKEND="Agg")
        # a process of its own: the test kills it
        proc = subprocess.Popen(
            [*GAMELLM, "poacher", *args],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None and not model.holding.is_set():
            time.sleep(0.05)
        assert model.holding.is_set(), f"the run never reached episode 4 (exit {proc.poll()})"
        assert proc.poll() is None
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        model.release()
        lines_before = episodes.read_text().splitlines()
        assert 3 <= len(lines_before) < n
        # a kill during a write leaves half a line: the resume must drop it, not choke on it
        with episodes.open("a") as fh:
            fh.write('{"planner": "game-llm", "episo')
        done = cli(*args, "--resume", "--json")
        assert done.returncode == 0, done.stderr
        records = [json.loads(line) for line in episodes.read_text().splitlines()]
        assert sorted(r["episode"] for r in records) == list(range(n))
        assert sorted(r["seed"] for r in records) == list(range(n))
        assert json.loads(done.stdout)["episodes"] == n
        assert f"resumed: {len(lines_before)} episode(s)" in done.stderr
        # the resumed run equals an uninterrupted one
        client = make_client(spec, cache=False)
        fresh = run_poacher(["game-llm"], episodes=n, client=client, model_spec=spec)
    by_episode = {r["episode"]: r for r in records}
    assert without_llm_timing([by_episode[i] for i in range(n)]) == without_llm_timing(
        fresh.records["game-llm"]
    )


def without_llm_timing(records):
    """`without_timing`, and the seconds spent waiting for the model left out too."""
    out = without_timing(records)
    for data in out:
        data["llm"] = {k: v for k, v in data["llm"].items() if k != "latency_s"}
    return out


@pytest.mark.slow
def test_plots_are_written_per_episode(tmp_path, cli):
    out = tmp_path / "run"
    done = cli("--planner", "heuristic", "--episodes", "2", "--out", str(out), "--plot")
    assert done.returncode == 0, done.stderr
    plots = sorted(Path(out, "plots").glob("*.png"))
    assert [p.name for p in plots] == ["heuristic-episode0000.png", "heuristic-episode0001.png"]
    assert plots[0].stat().st_size > 5000


def test_bad_flags_are_one_line_errors(tmp_path, cli):
    done = cli("--planner", "heuristic", "--plot")
    assert done.returncode == 2 and "--plot needs --out" in done.stderr
    done = cli("--planner", "nope")
    assert done.returncode == 2
    done = cli("--planner", "game-rollout", "--concept", "zero-sum", "--episodes", "1")
    assert done.returncode == 2 and "constant-sum" in done.stderr
    assert "Traceback" not in done.stderr
    done = cli("--planner", "game-llm", "--model", "nonsense:thing", "--episodes", "1")
    assert done.returncode == 2 and "Traceback" not in done.stderr


def test_malformed_task_entries_in_the_environment_are_named_not_dropped(capfd):
    done = run_cli(["--version"], capfd, env={"GAMELLM_TASKS": "poacher-copy, =x"})
    assert done.returncode == 0
    assert "'poacher-copy' is not name=module:attribute; skipped" in done.stderr
    assert "'=x' is not name=module:attribute" in done.stderr


def test_a_resumed_run_is_running_again_until_it_ends(tmp_path):
    from gamellm.harness.store import EpisodesArguments, RunStore

    arguments = EpisodesArguments(
        task="poacher",
        planners=["random"],
        episodes=1,
        seed=0,
        model=None,
        max_decisions=None,
        design=None,
        options={},
    )
    store = RunStore(tmp_path / "run")
    store.start(arguments, resume=False)
    store.update(status="stopped", message="server down")
    store.start(arguments, resume=True)
    assert (store.read()["status"], store.read()["message"]) == ("running", "")
