"""Helpers of the sweep tests, importable by worker processes (Ray workers find this folder on
PYTHONPATH): a task whose worker dies once mid-episode, and record comparisons.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path
from typing import Any

from gamellm.tasks.poacher.task import PoacherTask

HERE = Path(__file__).resolve().parent
SRC = HERE.parents[1] / "src"
KILL_DIR = "GAMELLM_TEST_KILL_DIR"


class KillOncePoacher(PoacherTask):
    """Stop-the-Poacher whose worker process dies (SIGKILL) the first time episode 2 starts,
    as a machine losing a worker would; the marker file makes the rerun go through."""

    name = "poacher-kill"
    batch_planners = frozenset()

    def make_env(self, options: Any, episode: int, seed: int, planner: str = "") -> Any:
        folder = os.environ.get(KILL_DIR)
        if folder and episode == 2:
            marker = Path(folder) / f"killed-{planner}-{episode}"
            if not marker.exists():
                marker.write_text(str(os.getpid()))
                os.kill(os.getpid(), signal.SIGKILL)
        return super().make_env(options, episode, seed, planner)


KILL_ONCE = KillOncePoacher()
KILL_ONCE_PATH = "sweep_helpers:KILL_ONCE"
KILL_ONCE_TASKS = f"poacher-kill={KILL_ONCE_PATH}"


def without_timing(record: dict) -> dict:
    """An episodes.jsonl line without what depends on the clock."""
    out = {k: v for k, v in record.items() if k not in ("elapsed_s", "decision_s")}
    if isinstance(out.get("llm"), dict):
        out["llm"] = {k: v for k, v in out["llm"].items() if k != "latency_s"}
    return out


def episode_lines(folder: Path) -> list[dict]:
    """Every episodes.jsonl line of a run folder, without timing, sorted by planner/episode."""
    path = folder / "episodes.jsonl"
    lines = [json.loads(x) for x in path.read_text().splitlines()] if path.exists() else []
    return sorted((without_timing(x) for x in lines), key=lambda r: (r["planner"], r["episode"]))


def summary_rows(folder: Path) -> list[dict]:
    """A run folder's summary.json rows without timing."""
    data = json.loads((folder / "summary.json").read_text())
    rows = []
    for row in data["summaries"]:
        row = dict(row)
        row["llm"] = {k: v for k, v in row["llm"].items() if k != "latency_s"}
        rows.append(row)
    return rows


def history_without_timing(folder: Path) -> list[dict]:
    """A tuning run's history.json without timing fields."""
    history = json.loads((folder / "history.json").read_text())
    out = []
    for record in history:
        record = {k: v for k, v in record.items() if k != "timing"}
        record["solve"] = {k: v for k, v in record["solve"].items() if k != "solve_ms"}
        out.append(record)
    return out


def ask_and_report(handle: Any, item: int) -> tuple[int, int]:
    """One structured call through a worker's client; (this process, backends it built)."""
    from gamellm.sweep import worker

    schema = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
    handle.complete([{"role": "user", "content": f"item {item}"}], schema=schema)
    return os.getpid(), worker.BUILT[handle.spec]


def worker_env_changes(**extra: str) -> dict[str, str | None]:
    """What `worker_env` changes in this environment (None: removed); `run_cli(env=...)` takes
    it for an in-process `gamellm` run (tests/cli_run.py)."""
    parts = (str(SRC), str(HERE), str(SRC.parent), os.environ.get("PYTHONPATH"))  # + devtools
    path = os.pathsep.join(p for p in parts if p)
    changes: dict[str, str | None] = {"GAMELLM_MODEL": None}
    changes.update(
        PYTHONPATH=path, MPLBACKEND="Agg", GAMELLM_TASKS="poacher-kill=sweep_helpers:KILL_ONCE"
    )
    # Ray starts its workers at niceness 15: beside the rest of a busy suite they would get
    # almost no CPU and a Ray test would take minutes; at 0 they share it like every test
    changes["RAY_worker_niceness"] = "0"
    changes.update(extra)
    return changes


def worker_env(**extra: str) -> dict[str, str]:
    """The environment of a `gamellm` subprocess or a Ray worker: these sources first, the
    helpers importable, the test tasks known."""
    env = dict(os.environ)
    for name, value in worker_env_changes(**extra).items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return env
