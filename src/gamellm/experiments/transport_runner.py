"""Run a transport experiment on the shared experiment harness (`gamellm.experiments.runner`).

Each planner is one harness run in OUT/<planner>/ (run.json, episodes.jsonl appended as
episodes finish, summary.json with its Table-2 row; `--resume` continues it and refuses changed
arguments), with its own model client so its LLM totals are its own. EI needs the `single`
planner on the same episodes: that reference run is cached — in memory for this process, and
in OUT/single/ when an output folder is given, where a later run with the same arguments
reuses it.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gamellm.experiments.runner import EpisodeJob
from gamellm.experiments.runner import run_experiment as run_harness
from gamellm.experiments.transport_task import TransportTask, summarise
from gamellm.planners.transport_adapter import LLM_PLANNERS

_SINGLE_CACHE: dict[str, list[dict[str, Any]]] = {}


def run_job(task: TransportTask, job: EpisodeJob, client: Any) -> dict[str, Any]:
    """The harness's episode function (module-level, so worker processes can run it)."""
    return task.run_episode(job.planner, job.episode, job.seed, client)


def _arguments(task: TransportTask, planner: str, llm_spec: str | None) -> dict[str, Any]:
    args: dict[str, Any] = {"task": "transport", "planner": planner, **task.fingerprint()}
    if planner in LLM_PLANNERS:
        args["model"] = llm_spec
    return args


def _harness(
    task: TransportTask,
    planner: str,
    *,
    client: Any,
    out: Path | None,
    resume: bool,
    workers: int,
    progress: bool,
    llm_spec: str | None,
    singles: list[dict[str, Any]] | None = None,
) -> list[dict[str, Any]]:
    def table_row(name: str, records: list[dict[str, Any]]) -> dict[str, Any]:
        llm = client.stats.as_dict() if client is not None else {}
        return summarise(name, records, singles, llm)

    result = run_harness(
        planners=[planner],
        episodes=task.n_episodes,
        seed=task.seed,
        run_episode=functools.partial(run_job, task),
        summarise=table_row,
        arguments=_arguments(task, planner, llm_spec),
        uses_llm=lambda p: p in LLM_PLANNERS,
        client=client,
        workers=workers,
        out_dir=out / planner if out is not None else None,
        resume=resume,
        progress=progress,
        label="transport",
    )
    return result.records[planner]


def single_records(
    task: TransportTask, out: Path | None, workers: int = 1, progress: bool = True
) -> list[dict[str, Any]]:
    """The `single` planner's records on `task`'s episodes (cached: memory, then OUT/single/)."""
    key = json.dumps(task.fingerprint(), sort_keys=True)
    if key not in _SINGLE_CACHE:
        resume = out is not None and (out / "single" / "run.json").exists()
        _SINGLE_CACHE[key] = _harness(
            task, "single", client=None, out=out, resume=resume, workers=workers,
            progress=progress, llm_spec=None,
        )
    return _SINGLE_CACHE[key]


def run_experiment(
    task: TransportTask,
    planners: Sequence[str],
    *,
    client_factory: Callable[[str], Any] | None = None,
    llm_spec: str | None = None,
    out: Path | None = None,
    resume: bool = False,
    workers: int = 1,
    progress: bool = True,
) -> tuple[list[dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """Every planner's Table-2 row and records, in the order given."""
    rows: list[dict[str, Any]] = []
    all_records: dict[str, list[dict[str, Any]]] = {}
    singles = single_records(task, out, workers, progress)
    for planner in planners:
        client = None
        if planner in LLM_PLANNERS and client_factory is not None:
            client = client_factory(planner)
        if planner == "single":
            records = singles
        else:
            records = _harness(
                task, planner, client=client, out=out, resume=resume, workers=workers,
                progress=progress, llm_spec=llm_spec, singles=singles,
            )
        llm = client.stats.as_dict() if client is not None else {}
        row = summarise(planner, records, singles, llm)
        rows.append(row)
        all_records[planner] = records
    return rows, all_records
