"""A run's folder always says how it ended: a resume with more episodes extends it, Ctrl-C and
SIGTERM leave it "interrupted" (never "running"), and a reader reports a run whose owner was
killed without a word (SIGKILL) as interrupted."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_run import run_cli
from gamellm.harness import run_experiment
from gamellm.runfolder import RunFolder, effective_status

GAMELLM = [sys.executable, "-m", "gamellm"]


def read_run(out: Path) -> dict:
    return json.loads((out / "run.json").read_text())


def test_a_resume_with_more_episodes_extends_the_run(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["poacher", "--planner", "heuristic", "--seed", "5", "--out", out]
    first = run_cli([*args, "--episodes", "3", "--json"], capsys)
    assert first.returncode == 0, first.stderr
    more = run_cli([*args, "--episodes", "5", "--resume", "--json"], capsys)
    assert more.returncode == 0, more.stderr
    assert json.loads(more.stdout)["episodes"] == 5
    assert "resumed: 3 episode(s) were already in" in more.stderr
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode"] for r in lines) == [0, 1, 2, 3, 4]
    assert [r["seed"] for r in sorted(lines, key=lambda r: r["episode"])] == [5, 6, 7, 8, 9]
    stored = read_run(out)
    assert stored["arguments"]["episodes"] == 5 and stored["status"] == "done"
    # the same as a run of five from the start
    fresh = run_cli(
        ["poacher", "--planner", "heuristic", "--seed", "5", "--episodes", "5", "--json"], capsys
    )
    assert json.loads(fresh.stdout) == json.loads(more.stdout)


def test_a_resume_cannot_drop_episodes_or_change_the_rest(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["poacher", "--planner", "heuristic", "--out", out, "--resume"]
    assert run_cli([*args, "--episodes", "4"], capsys).returncode == 0
    fewer = run_cli([*args, "--episodes", "2"], capsys)
    assert fewer.returncode == 2
    assert "has episodes 4; a resume can raise it to extend the run" in fewer.stderr
    other_seed = run_cli([*args, "--episodes", "6", "--seed", "9"], capsys)
    assert other_seed.returncode == 2 and "seed: was 0, now 9" in other_seed.stderr
    assert read_run(out)["arguments"]["episodes"] == 4  # a refused resume changes nothing


def test_more_generated_houses_extend_a_transport_run(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["transport", "--planner", "heuristic", "--seed", "200000", "--out", out]
    assert run_cli([*args, "--generated", "1"], capsys).returncode == 0
    more = run_cli([*args, "--generated", "2", "--resume", "--json"], capsys)
    assert more.returncode == 0, more.stderr
    assert json.loads(more.stdout)["episodes"] == 2
    assert read_run(out)["arguments"]["options"]["generated"] == 2


@pytest.mark.slow
def test_ctrl_c_leaves_the_run_interrupted_and_resumable(tmp_path):
    out = tmp_path / "run"
    seen: list[int] = []

    def press_ctrl_c(record) -> None:
        seen.append(record.episode)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_experiment(
            "poacher",
            ["game-rollout"],
            episodes=6,
            out_dir=out,
            progress=False,
            on_record=press_ctrl_c,
        )
    stored = read_run(out)
    assert stored["status"] == "interrupted"
    assert "--resume continues" in stored["message"]
    again = run_experiment(
        "poacher", ["game-rollout"], episodes=6, out_dir=out, resume=True, progress=False
    )
    assert again.resumed_episodes == 2 and read_run(out)["status"] == "done"


@pytest.mark.slow
def test_sigterm_leaves_the_run_interrupted(tmp_path):
    out = tmp_path / "run"
    episodes = out / "episodes.jsonl"
    # a process of its own: the test signals it; game-rollout writes one episode at a time
    proc = subprocess.Popen(
        [*GAMELLM, "poacher", "--planner", "game-rollout", "--episodes", "500", "--out", out],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    deadline = time.time() + 120
    while (
        time.time() < deadline
        and proc.poll() is None
        and not (episodes.exists() and episodes.read_text().strip())
    ):
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be signalled"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "gamellm poacher: terminated (SIGTERM)" in err and "Traceback" not in err
    stored = read_run(out)
    assert stored["status"] == "interrupted" and "SIGTERM" in stored["message"]


@pytest.mark.broken_run_folders  # a run of kind "demo", which no gamellm command writes
def test_a_reader_reports_a_run_whose_owner_is_gone_as_interrupted(tmp_path):
    folder = RunFolder(tmp_path / "run")
    folder.open("demo", {"seed": 1}, resume=False)
    stored = folder.read()
    assert stored["owner"] == {"pid": os.getpid(), "host": socket.gethostname()}
    assert effective_status(stored) == "running"  # its owner, this process, lives
    gone = subprocess.Popen([sys.executable, "-c", "pass"])  # a process that has ended
    gone.wait()
    killed = {**stored, "owner": {"pid": gone.pid, "host": socket.gethostname()}}
    assert effective_status(killed) == "interrupted"
    elsewhere = {**killed, "owner": {"pid": gone.pid, "host": "another-host"}}
    assert effective_status(elsewhere) == "running"  # cannot be told from here
    assert effective_status({**killed, "status": "done"}) == "done"


@pytest.mark.slow
def test_the_studio_lists_a_killed_run_as_interrupted(tmp_path):
    from gamellm.studio.files import RunsTree
    from gamellm.studio.runs import entry

    proc = subprocess.Popen(
        [
            *GAMELLM,
            "poacher",
            "--planner",
            "game-rollout",
            "--episodes",
            "500",
            "--out",
            tmp_path / "killed",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while time.time() < deadline and not (tmp_path / "killed" / "episodes.jsonl").exists():
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert read_run(tmp_path / "killed")["status"] == "running"  # it could not say otherwise
    assert entry(RunsTree(tmp_path), "killed")["status"] == "interrupted"


def test_a_sweep_folder_names_its_owner_too(tmp_path):
    from gamellm.sweep.folder import SweepFolder

    folder = SweepFolder(tmp_path / "sweep")
    folder.open("demo", "demo.yaml", {"grid": {}}, [], resume=False)
    stored = json.loads((tmp_path / "sweep" / "sweep.json").read_text())
    assert stored["owner"]["pid"] == os.getpid() and effective_status(stored) == "running"
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    killed = {**stored, "owner": {**stored["owner"], "pid": gone.pid}}
    assert effective_status(killed) == "interrupted"
