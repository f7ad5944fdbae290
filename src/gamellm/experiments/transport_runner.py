"""Run a transport experiment: episodes × planners, JSONL as episodes finish, resume, summaries.

For each planner, OUT/<planner>/episodes.jsonl gets one line per finished episode (written at
once, so an interrupted run loses nothing), OUT/<planner>/run.json records the arguments that
decide the results (a `--resume` with different ones is refused), OUT/<planner>/summary.json
the Table-2 row. Episode i of a run with seed s uses seed s + i whatever the worker count.
A two-agent planner's EI needs `single` on the same episodes: that run is cached (in memory
for this process and in OUT/single/ when OUT is given) and reused.
"""

from __future__ import annotations

import json
import sys
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from gamellm.errors import InputError
from gamellm.experiments.transport_task import TransportTask, summarise

_SINGLE_CACHE: dict[str, list[dict[str, Any]]] = {}


def _progress(planner: str, done: int, total: int) -> None:
    if not sys.stderr.isatty() and done not in (0, total):
        return
    width = 24
    filled = int(width * done / total) if total else width
    bar = f"[{'#' * filled}{'.' * (width - filled)}]"
    sys.stderr.write(("\r" if sys.stderr.isatty() else "") + f"{planner:>12} {bar} {done}/{total}")
    if done == total or not sys.stderr.isatty():
        sys.stderr.write("\n")
    sys.stderr.flush()


class PlannerRun:
    """One planner's episodes under OUT/<planner>/ (or in memory without OUT)."""

    def __init__(self, task: TransportTask, planner: str, out: Path | None, resume: bool) -> None:
        self.task = task
        self.planner = planner
        self.dir = out / planner if out is not None else None
        self.records: dict[int, dict[str, Any]] = {}
        self._lock = threading.Lock()
        if self.dir is None:
            return
        fingerprint = {"planner": planner, "task": task.fingerprint()}
        episodes = self.dir / "episodes.jsonl"
        meta = self.dir / "run.json"
        if episodes.exists() and episodes.stat().st_size > 0:
            if not resume:
                raise InputError(
                    f"--out: {self.dir} already holds episodes; pass --resume to continue it "
                    "or choose another --out"
                )
            if not meta.exists() or json.loads(meta.read_text()) != fingerprint:
                raise InputError(
                    f"--resume: {self.dir} was run with different arguments "
                    f"(see {meta}); use the same arguments or another --out"
                )
            lines = episodes.read_text().splitlines()
            good: list[str] = []
            for n, line in enumerate(lines, 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    if n == len(lines):
                        break  # the last line was cut short by an interruption: rerun it
                    raise InputError(f"{episodes}: line {n} is not JSON") from None
                self.records[int(rec["episode"])] = rec
                good.append(line)
            if len(good) != len(lines):
                episodes.write_text("".join(x + "\n" for x in good))
        self.dir.mkdir(parents=True, exist_ok=True)
        meta.write_text(json.dumps(fingerprint, indent=1) + "\n")

    def add(self, record: dict[str, Any]) -> None:
        with self._lock:
            self.records[record["episode"]] = record
            if self.dir is not None:
                with open(self.dir / "episodes.jsonl", "a") as fh:
                    fh.write(json.dumps(record) + "\n")

    def missing(self) -> list[int]:
        return [i for i in range(self.task.n_episodes) if i not in self.records]

    def ordered(self) -> list[dict[str, Any]]:
        return [self.records[i] for i in sorted(self.records)]


def run_planner(
    task: TransportTask,
    planner: str,
    *,
    client: Any = None,
    out: Path | None = None,
    resume: bool = False,
    workers: int = 1,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run (or finish) every episode of `task` with `planner`; returns records by episode."""
    run = PlannerRun(task, planner, out, resume)
    todo = run.missing()
    total = task.n_episodes
    done = total - len(todo)

    def one(index: int) -> dict[str, Any]:
        before = client.stats.as_dict() if client is not None else None
        rec = task.run_episode(planner, index, task.seed + index, client)
        if client is not None and workers == 1:
            after = client.stats.as_dict()
            rec["llm"] = {k: after[k] - before[k] for k in after}  # type: ignore[index]
        else:
            rec["llm"] = None  # shared client across threads: totals only in the summary
        return rec

    if progress:
        _progress(planner, done, total)
    if workers <= 1:
        for index in todo:
            run.add(one(index))
            done += 1
            if progress:
                _progress(planner, done, total)
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            futures = [pool.submit(one, index) for index in todo]
            for fut in as_completed(futures):
                run.add(fut.result())
                done += 1
                if progress:
                    _progress(planner, done, total)
    return run.ordered()


def single_records(
    task: TransportTask, out: Path | None, resume: bool, progress: bool
) -> list[dict[str, Any]]:
    """The `single` planner's records on `task`'s episodes (cached: memory, then OUT/single/)."""
    key = json.dumps(task.fingerprint(), sort_keys=True)
    if key not in _SINGLE_CACHE:
        _SINGLE_CACHE[key] = run_planner(
            task, "single", out=out, resume=True if out is not None else resume, progress=progress
        )
    return _SINGLE_CACHE[key]


def run_experiment(
    task: TransportTask,
    planners: Sequence[str],
    *,
    client_factory: Callable[[], Any] | None = None,
    out: Path | None = None,
    resume: bool = False,
    workers: int = 1,
    progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """Every planner's Table-2 row and records, in the order given."""
    rows: list[dict[str, Any]] = []
    all_records: dict[str, list[dict[str, Any]]] = {}
    singles = single_records(task, out, resume, progress)
    for planner in planners:
        llm_planner = planner in ("direct-llm", "game-llm")
        client = client_factory() if (llm_planner and client_factory is not None) else None
        if planner == "single":
            records = singles
        else:
            records = run_planner(
                task, planner, client=client, out=out, resume=resume, workers=workers,
                progress=progress,
            )
        llm = client.stats.as_dict() if client is not None else {}
        row = summarise(planner, records, singles, llm)
        rows.append(row)
        all_records[planner] = records
        if out is not None:
            (out / planner).mkdir(parents=True, exist_ok=True)
            (out / planner / "summary.json").write_text(json.dumps(row, indent=1) + "\n")
    return rows, all_records
