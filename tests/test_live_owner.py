"""`--resume` refuses a run folder or a sweep folder that another live process on this host is
writing now (its recorded owner), and reopens it once that process is gone."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from tests.cli_run import run_cli

from gamellm.errors import InputError
from gamellm.harness import run_experiment


def held_by(folder_file: Path, pid: int) -> None:
    """Make the folder's record say that process `pid` on this host is running it."""
    stored = json.loads(folder_file.read_text())
    stored.update(status="running", owner={"pid": pid, "host": socket.gethostname()})
    folder_file.write_text(json.dumps(stored))


@pytest.fixture
def sleeper():
    process = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    yield process
    process.kill()
    process.wait()


def test_a_run_held_by_a_live_process_is_refused_and_reopens_once_it_is_gone(tmp_path, sleeper):
    out = tmp_path / "run"
    run_experiment("poacher", ["random"], episodes=1, out_dir=out)
    held_by(out / "run.json", sleeper.pid)
    with pytest.raises(InputError, match=rf"is being run now by process {sleeper.pid}"):
        run_experiment("poacher", ["random"], episodes=2, out_dir=out, resume=True)
    sleeper.kill()
    sleeper.wait()
    resumed = run_experiment("poacher", ["random"], episodes=2, out_dir=out, resume=True)
    assert resumed.resumed_episodes == 1
    assert json.loads((out / "run.json").read_text())["status"] == "done"


def test_a_sweep_held_by_a_live_process_is_refused_with_one_line(tmp_path, capsys, sleeper):
    file = tmp_path / "s.yaml"
    file.write_text(
        yaml.safe_dump(
            {"grid": {"tasks": "poacher", "planners": "random"}, "episodes": 1, "seed": 5}
        )
    )
    out = tmp_path / "sweep"
    assert run_cli(["sweep", str(file), "--out", str(out)], capsys).returncode == 0
    held_by(out / "sweep.json", sleeper.pid)
    refused = run_cli(["sweep", str(file), "--out", str(out), "--resume"], capsys)
    assert refused.returncode == 2
    assert f"is being run now by process {sleeper.pid}" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    sleeper.kill()
    sleeper.wait()
    assert run_cli(["sweep", str(file), "--out", str(out), "--resume"], capsys).returncode == 0
