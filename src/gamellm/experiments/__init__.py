"""gamellm.experiments: the task-neutral experiment harness and the tasks plugged into it.

`run_experiment` runs N episodes × planners on seeds seed..seed+N-1 (in processes, threads sharing
an LLM client, or batches), appends each finished episode to OUT/episodes.jsonl, resumes without
duplicates and summarises with Wilson 95 % intervals. Stop-the-Poacher: `poacher_task.run_poacher`.
"""

from __future__ import annotations

from gamellm.experiments.executors import (
    Executor,
    ProcessExecutor,
    SerialExecutor,
    ThreadExecutor,
    make_executor,
)
from gamellm.experiments.metrics import success_summary, sum_llm, wilson_interval
from gamellm.experiments.runner import (
    ERROR_OUTCOME,
    EpisodeJob,
    ExperimentResult,
    error_record,
    run_experiment,
)
from gamellm.experiments.store import RunStore

__all__ = [
    "ERROR_OUTCOME",
    "EpisodeJob",
    "Executor",
    "ExperimentResult",
    "ProcessExecutor",
    "RunStore",
    "SerialExecutor",
    "ThreadExecutor",
    "error_record",
    "make_executor",
    "run_experiment",
    "success_summary",
    "sum_llm",
    "wilson_interval",
]
