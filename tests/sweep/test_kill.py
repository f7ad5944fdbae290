"""Killing a sweep (SIGINT, SIGTERM, SIGKILL) mid-cell and running it again with --resume:
every episode present exactly once, the finished ones unchanged, the transcript holding each
finished episode's calls once, the result equal to an uninterrupted sweep."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from sweep_helpers import episode_lines, worker_env, worker_env_changes

from cli_run import run_cli
from gamellm.cli import main
from held_model import HeldModel

# one held model server and one clean sweep (module fixtures) for every kill, on one xdist worker
pytestmark = pytest.mark.xdist_group("kill")

GAMELLM = str(Path(sys.executable).parent / "gamellm")
# the cell killed mid-way (its model holds its answers once a few episodes are written)
LLM_CELL = "poacher--game-llm--rand--seed-900"
# The killed cell's LLM episodes: the model's hold, not their number, makes the kill land
# mid-cell, so a few suffice.
HELD_EPISODES = 12


def held_sweep(model: HeldModel) -> dict:
    """The killed sweep, its model `rand` served by `model` (null:first answers over HTTP, no
    cache: every call reaches the server, which can hold it)."""
    return {
        "seed": 900,
        "models": {"rand": {"spec": f"openai:held@{model.url}", "cache": False}},
        "tasks": {"transport": {"episodes": 4}, "poacher": {"episodes": HELD_EPISODES}},
        "grid": {
            "tasks": ["transport", "poacher"],
            "planners": ["game-llm", "heuristic"],
            "models": ["rand"],
        },
    }


@pytest.fixture(scope="module")
def model():
    with HeldModel() as server:
        yield server


def llm_lines_in(path: Path) -> int:
    """The LLM planner's lines (the cell also holds its task's reference planner's)."""
    if not path.exists():
        return 0
    return sum('"planner":"game-llm"' in line for line in path.read_text().splitlines())


def start(args: list[str], log: Path) -> subprocess.Popen:
    # a process of its own: the tests signal and kill it
    # stderr to a file: a pipe would stay open as long as any child process lives
    with log.open("w") as sink:
        return subprocess.Popen(
            [GAMELLM, "sweep", *args],
            stdout=subprocess.DEVNULL,
            stderr=sink,
            env=worker_env(),
            preexec_fn=_default_interrupt,
        )


def _default_interrupt() -> None:
    """In the child: Ctrl-C's default action, even where this test runs with SIGINT ignored
    (a shell's background job), since Python only turns SIGINT into KeyboardInterrupt then."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def kill_mid_cell(
    proc: subprocess.Popen, model: HeldModel, episodes: Path, sig: int, at_least: int = 4
) -> None:
    """Signal `proc` once `at_least` of the cell's LLM episodes are written, while the model
    holds every later answer: the cell cannot finish before the signal, however fast the
    machine (a wait for the work to be slow failed on a fast one). The answers come again
    right after the signal, so that a Ctrl-C or SIGTERM can let the episodes under way end."""
    model.hold_when(lambda: llm_lines_in(episodes) >= at_least)
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None and not model.holding.is_set():
        time.sleep(0.05)
    assert model.holding.is_set(), f"the sweep never reached the held model (exit {proc.poll()})"
    assert proc.poll() is None
    proc.send_signal(sig)
    model.release()
    proc.wait(timeout=120)


def check_resumed_equals_clean(out: Path, clean: Path, episodes: int = HELD_EPISODES) -> None:
    stored = json.loads((out / "sweep.json").read_text())
    assert stored["status"] == "done"
    for cell in stored["cells"]:
        mine = episode_lines(out / cell["dir"])
        keys = [(r["planner"], r["episode"]) for r in mine]
        assert len(keys) == len(set(keys)), cell["id"]  # exactly once
        assert mine == episode_lines(clean / cell["dir"]), cell["id"]
    folder = out / "cells" / LLM_CELL
    transcript = [json.loads(x) for x in (folder / "transcript.jsonl").read_text().splitlines()]
    per_episode: dict[tuple[str, int], int] = {}
    for line in transcript:
        key = (line["planner"], line["episode"])
        per_episode[key] = per_episode.get(key, 0) + 1
    calls = {
        (r["planner"], r["episode"]): r["llm"]["calls"]
        for r in episode_lines(folder)
        if r["llm"]["calls"]
    }
    played = [r for r in episode_lines(folder) if r["planner"] == "game-llm"]
    # each finished episode's calls, once
    assert len(played) == episodes and per_episode == calls


@pytest.fixture(scope="module")
def clean(tmp_path_factory, model):
    root = tmp_path_factory.mktemp("clean")
    path = root / "sweep.yaml"
    path.write_text(yaml.safe_dump(held_sweep(model)))
    assert main(["sweep", str(path), "--out", str(root / "out"), "--workers", "2"]) == 0
    return root / "out"


@pytest.mark.slow  # a sweep process killed and resumed, after a clean sweep: 14 s for SIGKILL
@pytest.mark.parametrize(
    "sig", [signal.SIGKILL, signal.SIGINT, signal.SIGTERM], ids=["SIGKILL", "SIGINT", "SIGTERM"]
)
def test_killed_sweep_resumes_to_every_episode_exactly_once(tmp_path, clean, model, sig, capfd):
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(held_sweep(model)))
    out = tmp_path / "out"
    args = [str(path), "--out", str(out), "--workers", "2"]
    log = tmp_path / "stderr.txt"
    proc = start(args, log)
    kill_mid_cell(proc, model, out / "cells" / LLM_CELL / "episodes.jsonl", sig)
    err = log.read_text()
    kept = [r for r in episode_lines(out / "cells" / LLM_CELL) if r["planner"] == "game-llm"]
    assert 4 <= len(kept) < HELD_EPISODES
    if sig == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
        # a kill during a write leaves half a line: the resume drops it
        with (out / "cells" / LLM_CELL / "episodes.jsonl").open("a") as fh:
            fh.write('{"planner": "game-llm", "epis')
    else:
        assert proc.returncode == 130, err
        assert "continue it with: gamellm sweep" in err and "Traceback" not in err
        assert json.loads((out / "sweep.json").read_text())["status"] == "interrupted"
    done = run_cli(["sweep", *args, "--resume", "--json"], capfd, env=worker_env_changes())
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["status"] == "done"
    check_resumed_equals_clean(out, clean, HELD_EPISODES)
    by_key = {(r["planner"], r["episode"]): r for r in episode_lines(out / "cells" / LLM_CELL)}
    assert all(by_key[(r["planner"], r["episode"])] == r for r in kept)
