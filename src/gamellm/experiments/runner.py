"""The experiment harness: N episodes × planners on seeds seed..seed+N-1, in parallel, each
finished episode appended at once, resumable, summarised with Wilson intervals.

A task plugs in with two functions: `run_episode(job, client) -> record` (module-level, so worker
processes can run it; `client` is None outside threads) and `summarise(planner, records) -> dict`
for its table. Episode `i` always uses seed `seed + i`, whatever the worker count or order.
"""

from __future__ import annotations

import functools
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.errors import GameLLMError, InputError, RunError
from gamellm.experiments.executors import make_executor
from gamellm.experiments.progress import Progress
from gamellm.experiments.store import RunStore
from gamellm.llm import CallBudgetExceeded

ERROR_OUTCOME = "error"


@dataclass(frozen=True)
class EpisodeJob:
    """One episode to run: which planner, its index in the run, and its seed."""

    planner: str
    episode: int
    seed: int


EpisodeFn = Callable[[EpisodeJob, Any], dict[str, Any]]
ChunkFn = Callable[[list[EpisodeJob], Any], list[dict[str, Any]]]
Summariser = Callable[[str, list[dict[str, Any]]], dict[str, Any]]


@dataclass
class ExperimentResult:
    """Records per planner (sorted by episode), one summary per planner, the output folder."""

    records: dict[str, list[dict[str, Any]]]
    summaries: list[dict[str, Any]]
    out_dir: Path | None
    resumed_episodes: int = 0
    elapsed_s: float = 0.0
    notes: list[str] = field(default_factory=list)


def error_record(job: EpisodeJob, message: str) -> dict[str, Any]:
    """The record of an episode that could not reach its end (counted as `error`, never hidden)."""
    return {
        "planner": job.planner,
        "episode": job.episode,
        "seed": job.seed,
        "outcome": ERROR_OUTCOME,
        "decisions": 0,
        "error": message,
        "llm": {},
    }


def _guarded(run_episode: EpisodeFn, client: Any, job: EpisodeJob) -> dict[str, Any]:
    """Run one episode; a model that never validated or a failed run becomes outcome `error`."""
    started = time.perf_counter()
    try:
        record = dict(run_episode(job, client))
    except (CallBudgetExceeded, InputError):
        raise
    except (GameLLMError, RunError) as exc:
        record = error_record(job, f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a bug: keep the run going but make it loud in the record
        record = error_record(job, f"unexpected {type(exc).__name__}: {exc}")
        record["traceback"] = traceback.format_exc(limit=5)
    record.update(planner=job.planner, episode=job.episode, seed=job.seed)
    record.setdefault("elapsed_s", round(time.perf_counter() - started, 6))
    return record


def _guarded_chunk(
    run_chunk: ChunkFn, run_episode: EpisodeFn, client: Any, jobs: tuple[EpisodeJob, ...]
) -> list[dict[str, Any]]:
    """Run a chunk of episodes as one batch; if the batch fails, run them one by one."""
    started = time.perf_counter()
    try:
        records = [dict(r) for r in run_chunk(list(jobs), client)]
    except (CallBudgetExceeded, InputError):
        raise
    except Exception:
        return [_guarded(run_episode, client, job) for job in jobs]
    share = round((time.perf_counter() - started) / max(len(jobs), 1), 6)
    for record, job in zip(records, jobs, strict=True):
        record.update(planner=job.planner, episode=job.episode, seed=job.seed)
        record.setdefault("elapsed_s", share)
    return records


def _as_list(fn: Callable[[EpisodeJob], dict[str, Any]], job: EpisodeJob) -> list[dict[str, Any]]:
    return [fn(job)]


def _chunks(jobs: list[EpisodeJob], workers: int) -> list[tuple[EpisodeJob, ...]]:
    """Split into chunks: several per worker (progress, load balance), 16..256 episodes each."""
    size = max(16, min(256, -(-len(jobs) // (4 * workers))))
    return [tuple(jobs[i : i + size]) for i in range(0, len(jobs), size)]


def run_experiment(
    *,
    planners: Sequence[str],
    episodes: int,
    seed: int,
    run_episode: EpisodeFn,
    summarise: Summariser,
    arguments: Mapping[str, Any],
    uses_llm: Callable[[str], bool],
    client: Any = None,
    workers: int = 1,
    out_dir: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
    label: str = "run",
    run_chunk: ChunkFn | None = None,
    chunkable: Callable[[str], bool] = lambda planner: False,
) -> ExperimentResult:
    """Run every planner on the same seeds; see the module docstring.

    `arguments` is everything that changes results (not the worker count): a resume with other
    arguments is refused. Without `out_dir` nothing is written and `resume` is an error.
    """
    if episodes < 1:
        raise InputError(f"--episodes: must be at least 1, got {episodes}")
    if workers < 1:
        raise InputError(f"--workers: must be at least 1, got {workers}")
    started = time.perf_counter()
    store = RunStore(out_dir) if out_dir is not None else None
    if store is None and resume:
        raise InputError("--resume needs --out DIR (the folder of the run to continue)")
    previous = store.open(arguments, resume) if store is not None else []
    done: dict[str, dict[int, dict[str, Any]]] = {p: {} for p in planners}
    for record in previous:
        if record["planner"] in done and 0 <= int(record["episode"]) < episodes:
            done[record["planner"]][int(record["episode"])] = record
    resumed = sum(len(v) for v in done.values())

    for planner in planners:
        todo = [EpisodeJob(planner, i, seed + i) for i in range(episodes) if i not in done[planner]]
        bar = Progress(f"{label} {planner}", episodes, done=episodes - len(todo), enabled=progress)
        llm = uses_llm(planner)
        shared = client if llm else None
        if run_chunk is not None and chunkable(planner):
            items: list[Any] = _chunks(todo, workers)
            fn: Callable[[Any], Any] = functools.partial(
                _guarded_chunk, run_chunk, run_episode, shared
            )
        else:
            items = todo
            single = functools.partial(_guarded, run_episode, shared)
            fn = functools.partial(_as_list, single)
        executor = make_executor(min(workers, max(1, len(items))), llm)
        try:
            for _, batch in executor.map_unordered(fn, items):
                for record in batch:
                    if store is not None:
                        store.append(record)
                    done[planner][int(record["episode"])] = record
                    bar.advance(str(record["outcome"]))
        finally:
            bar.close()

    records = {p: [done[p][i] for i in sorted(done[p])] for p in planners}
    summaries = [summarise(p, records[p]) for p in planners]
    result = ExperimentResult(
        records,
        summaries,
        Path(out_dir) if out_dir else None,
        resumed,
        time.perf_counter() - started,
    )
    if store is not None:
        store.write_summary({"arguments": dict(arguments), "summaries": summaries})
    return result
