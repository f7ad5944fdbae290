"""Running a sweep: every cell into its run folder, on an engine, resumably; then the results.

Cells that sweep.json marks done, and whose folders hold all they should, are not run again;
every other cell runs with `resume`, so an episode already in its episodes.jsonl is kept as it
is and only the missing ones run (a tuning run continues from its last round). Transcript lines
of episodes that have no record (cut short by a kill) are dropped before a cell resumes, as
their decisions are, so each finished episode's lines appear once. A cell whose model's budget
is spent stops (`budget`) and the others go on; a model that never answers validly marks its
episodes `error`, counted in the tables; a model server that cannot be reached fails the cell
(`failed`, no episode scored), and a resume runs it again.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.errors import InputError, RunError
from gamellm.harness.progress import ProgressBar
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.registry import get_task
from gamellm.harness.runner import run_experiment
from gamellm.harness.store import RunStore
from gamellm.llm import CallBudgetExceeded, Usage
from gamellm.planners import DesignOptions
from gamellm.runfolder import TRANSCRIPT_FILE, read_jsonl, write_json, write_text
from gamellm.sweep.cells import EPISODES, Cell, expand, units
from gamellm.sweep.engine import Engine, SweepStopped
from gamellm.sweep.folder import BUDGET, DONE, FAILED, PENDING, RUNNING, SweepFolder
from gamellm.sweep.plots import PLOTS_DIR, plot_results
from gamellm.sweep.procs import RUNTIME_FILE, end_leftovers
from gamellm.sweep.results import SUMMARY_FILE, TABLE_FILE, Results, collect, render
from gamellm.sweep.spec import SweepSpec
from gamellm.sweep.tuning import FINISHED, tuning_row


@dataclass
class SweepResult:
    """How a sweep ended: its folder, status, every cell's status, the results."""

    out: Path
    status: str  # "done" or "incomplete"
    cells: list[dict[str, Any]]
    results: Results
    elapsed_s: float
    engine: dict[str, Any]
    limits: dict[str, dict[str, Any]] = field(default_factory=dict)
    plots: list[Path] = field(default_factory=list)
    input_errors: int = 0

    def to_json(self, name: str) -> dict[str, Any]:
        """The `--json` object."""
        results = self.results.to_json()
        return {
            "sweep": name,
            "out": str(self.out),
            "status": self.status,
            "cells": self.cells,
            "episodes": sum(
                int((r["summary"] or {}).get("episodes") or 0) for r in results["episodes"]
            ),
            "tuning_runs": len(results["tuning_runs"]),
            "errors": results["errors"],
            "llm": results["llm"],
            "elapsed_s": round(self.elapsed_s, 3),
            "engine": self.engine,
            "limits": self.limits,
            "results": results["episodes"],
            "paired": results["paired"],
            "detectable_difference": results["detectable_difference"],
            "tuning": results["tuning"],
        }


def backend_calls(usage: Mapping[str, Any] | None) -> int:
    """Requests a model actually received: first attempts not served by the cache, re-asks."""
    if not usage:
        return 0
    return (
        int(usage.get("calls") or 0)
        - int(usage.get("cached") or 0)
        + int(usage.get("retries") or 0)
    )


def _finished_keys(folder: Path) -> set[tuple[str, int]]:
    if not (folder / "episodes.jsonl").exists():
        return set()
    return {r.key for r in RunStore(folder).records()}


def drop_unfinished_transcript(folder: Path) -> int:
    """Drop the tagged transcript lines of episodes with no record; how many."""
    path = folder / TRANSCRIPT_FILE
    if not path.exists():
        return 0
    finished = _finished_keys(folder)
    lines = read_jsonl(path)
    kept = [
        line
        for line in lines
        if "episode" not in line or (str(line.get("planner")), int(line["episode"])) in finished
    ]
    if len(kept) != len(lines):
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(json.dumps(x, ensure_ascii=False) + "\n" for x in kept), "utf-8")
        os.replace(tmp, path)
    return len(lines) - len(kept)


class _Sweep:
    """One run of a sweep (see `run_sweep`)."""

    def __init__(self, spec: SweepSpec, folder: SweepFolder, engine: Engine) -> None:
        self.spec, self.folder, self.engine = spec, folder, engine
        self.statuses: dict[str, str] = {}
        self.input_errors = 0
        self.progress: ProgressBar | None = None

    def done_units(self, cell: Cell) -> int:
        if self.statuses.get(cell.id) == DONE:
            return units(cell, self._task(cell))
        folder = self.folder.cell_dir(cell)
        if cell.kind == EPISODES:
            return len(_finished_keys(folder))
        return 0

    def on_disk(self, cell: Cell) -> bool:
        """Whether the cell's folder holds all it should (a cell marked done whose folder was
        deleted or cut short is run again on a resume, not reported as done)."""
        folder = self.folder.cell_dir(cell)
        if cell.kind == EPISODES:
            return len(_finished_keys(folder)) >= units(cell, self._task(cell))
        return tuning_row(folder)["status"] in FINISHED

    def _task(self, cell: Cell) -> Any:
        return get_task(str(cell.params["task"])) if cell.kind == EPISODES else None

    def spent(self, cells: Sequence[Cell]) -> dict[str, int]:
        """Per model, the requests its recorded episodes and tuning rounds made."""
        out: dict[str, int] = {}
        for cell in cells:
            model = cell.model
            if model is None:
                continue
            folder = self.folder.cell_dir(cell)
            if cell.kind == EPISODES:
                usage = [r.llm.as_dict() for r in _records(folder)]
            else:
                usage = [tuning_row(folder)["llm"]]
            out[model] = out.get(model, 0) + sum(backend_calls(u) for u in usage)
        return out

    def on_record(self, record: EpisodeRecord) -> None:
        if self.progress is not None:
            self.progress.advance(record.outcome, count=record.llm.calls)

    def run_cell(self, cell: Cell) -> None:
        folder = self.folder.cell_dir(cell)
        self.folder.set_cell(cell.id, RUNNING)
        self.statuses[cell.id] = RUNNING
        model = self.spec.models.get(cell.model) if cell.model is not None else None
        try:
            if cell.kind == EPISODES:
                self._episodes(cell, folder)
                status, message = DONE, ""
            else:
                before = Usage.from_dict(tuning_row(folder)["llm"]).calls
                row = self.engine.run_tuning(cell, folder, model)
                if self.progress is not None:
                    self.progress.advance(
                        row["status"], count=Usage.from_dict(row["llm"]).calls - before
                    )
                status, message = DONE, f"{row['status']}: {row.get('message', '')}"
                if row["status"] == "failed":  # the model failed it; a resume continues it
                    spent = model is not None and self.engine.exhausted(model.name)
                    status = BUDGET if spent else FAILED
                elif row["status"] not in FINISHED:
                    status = FAILED
        except SweepStopped:
            return
        except CallBudgetExceeded as exc:
            status, message = BUDGET, str(exc)
        except InputError as exc:
            self.input_errors += 1
            status, message = FAILED, f"{type(exc).__name__}: {exc}"
        except RunError as exc:
            status, message = FAILED, f"{type(exc).__name__}: {exc}"
        self.statuses[cell.id] = status
        self.folder.set_cell(cell.id, status, message)

    def _episodes(self, cell: Cell, folder: Path) -> None:
        params = cell.params
        task = get_task(str(params["task"]))
        settings = self.spec.tasks[task.name]
        drop_unfinished_transcript(folder)
        model = self.spec.models.get(cell.model) if cell.model is not None else None
        client = self.engine.episode_client(model, folder) if model is not None else None
        design = DesignOptions(**params["design"]) if params["design"] else None
        try:
            run_experiment(
                task,
                [str(params["planner"])],
                episodes=int(params["episodes"]),
                seed=int(params["seed"]),
                options=settings.parsed,
                design=design,
                client=client,
                model_spec=params["spec"],
                workers=self.engine.workers,
                out_dir=folder,
                resume=True,
                progress=False,
                max_decisions=params["max_decisions"],
                executor=self.engine.executor_factory(cell, folder),
                on_record=self.on_record,
            )
        finally:
            close = getattr(client, "close", None)
            if callable(close):
                close()


def _records(folder: Path) -> list[EpisodeRecord]:
    if not (folder / "episodes.jsonl").exists():
        return []
    return RunStore(folder).records()


def _run_all(sweep: _Sweep, cells: Sequence[Cell], concurrency: int) -> None:
    if concurrency <= 1:
        for cell in cells:
            sweep.run_cell(cell)
        return
    pool = cf.ThreadPoolExecutor(max_workers=concurrency, thread_name_prefix="gamellm-cell")
    futures = [pool.submit(sweep.run_cell, cell) for cell in cells]
    try:
        pending = set(futures)
        while pending:
            _, pending = cf.wait(pending, timeout=0.5, return_when=cf.FIRST_EXCEPTION)
        for future in futures:
            future.result()
    except BaseException:
        sweep.engine.stop.set()
        for future in futures:
            future.cancel()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    engine: Engine,
    *,
    resume: bool = False,
    progress: bool = False,
    on_start: Callable[[dict[str, Any]], None] | None = None,
) -> SweepResult:
    """Run the sweep `spec` into `out` on `engine` (see the module docstring)."""
    started = time.perf_counter()
    expansion = expand(spec)
    cells = list(expansion.cells)
    folder = SweepFolder(out)
    statuses = folder.open(spec.name, spec.source, spec.raw, cells, resume)
    end_leftovers(folder.root / RUNTIME_FILE)
    if hasattr(engine, "runtime_file"):
        engine.runtime_file = folder.root / RUNTIME_FILE
    sweep = _Sweep(spec, folder, engine)
    statuses = dict(statuses)
    for cell in cells:
        if statuses.get(cell.id) == DONE and not sweep.on_disk(cell):
            statuses[cell.id] = PENDING
    sweep.statuses = dict(statuses)
    todo = [c for c in cells if statuses.get(c.id) != DONE]
    total = sum(units(c, sweep._task(c)) for c in cells)
    done = sum(sweep.done_units(c) for c in cells)
    engine.start(spec.models, sweep.spent(cells))
    folder.update(engine=engine.info())
    if on_start is not None:
        on_start(engine.info())
    sweep.progress = ProgressBar(
        "sweep", total, done, enabled=progress, counter="model calls", heartbeat_s=60.0
    )
    limits: dict[str, dict[str, Any]] = {}
    try:
        _run_all(sweep, todo, engine.cell_concurrency)
        limits = engine.limiter_stats()
    except BaseException:
        engine.stop.set()
        folder.update(status="interrupted", message="stopped before every cell finished")
        raise
    finally:
        sweep.progress.close()
        engine.close()
    results = collect(cells, folder.cell_dir, sweep.statuses)
    write_json(
        folder.root / SUMMARY_FILE,
        {
            "sweep": spec.name,
            **results.to_json(),
            "cells": _cell_list(cells, sweep.statuses, folder),
        },
    )
    write_text(folder.root / TABLE_FILE, render(results, stream=_Plain()))
    plots = plot_results(results, folder.root / PLOTS_DIR)
    unfinished = [c.id for c in cells if sweep.statuses.get(c.id) != DONE]
    status = "done" if not unfinished else "incomplete"
    message = f"{len(cells)} cell(s)" + (f", {len(unfinished)} unfinished" if unfinished else "")
    folder.update(status=status, message=message)
    return SweepResult(
        out=folder.root,
        status=status,
        cells=_cell_list(cells, sweep.statuses, folder),
        results=results,
        elapsed_s=time.perf_counter() - started,
        engine=engine.info(),
        limits=limits,
        plots=plots,
        input_errors=sweep.input_errors,
    )


def _cell_list(
    cells: Sequence[Cell], statuses: Mapping[str, str], folder: SweepFolder | None = None
) -> list[dict[str, Any]]:
    messages = {}
    if folder is not None:
        messages = {c["id"]: c.get("message", "") for c in folder.read().get("cells", [])}
    return [
        {
            "id": c.id,
            "kind": c.kind,
            "dir": c.dir,
            "status": statuses.get(c.id, ""),
            "message": messages.get(c.id, ""),
        }
        for c in cells
    ]


class _Plain:
    """A stream that is not a terminal (plain ASCII tables for table.txt)."""

    def isatty(self) -> bool:
        return False


__all__ = ["SweepResult", "backend_calls", "drop_unfinished_transcript", "run_sweep"]
