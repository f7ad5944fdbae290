"""gamellm.harness: one experiment harness for every task.

`Task` is the protocol a task implements once (`harness.task`); `run_experiment` runs episodes ×
planners on seeded episodes, in parallel, resumably, into the run folder of `harness.store`,
with typed records (`EpisodeRecord`, `Summary`), intervals from `harness.statistics` and tables
and progress on stderr.
"""

from __future__ import annotations

from gamellm.harness.episode import build_planner, play_episode
from gamellm.harness.executors import (
    Executor,
    ProcessExecutor,
    SerialExecutor,
    ThreadExecutor,
    make_executor,
)
from gamellm.harness.records import (
    CAPPED,
    ERROR,
    EpisodeJob,
    EpisodeRecord,
    Summary,
    error_record,
)
from gamellm.harness.registry import get_task, register_path, register_task, task_names
from gamellm.harness.run_options import RunOptions
from gamellm.harness.runner import ExperimentResult, RunSpec, run_experiment, summarise
from gamellm.harness.statistics import count_outcomes, mean_interval, wilson_interval
from gamellm.harness.store import RunStore
from gamellm.harness.tables import Column, print_table, render_table
from gamellm.harness.task import Task

__all__ = [
    "CAPPED",
    "ERROR",
    "Column",
    "EpisodeJob",
    "EpisodeRecord",
    "Executor",
    "ExperimentResult",
    "ProcessExecutor",
    "RunOptions",
    "RunSpec",
    "RunStore",
    "SerialExecutor",
    "Summary",
    "Task",
    "ThreadExecutor",
    "build_planner",
    "count_outcomes",
    "error_record",
    "get_task",
    "make_executor",
    "mean_interval",
    "play_episode",
    "print_table",
    "register_path",
    "register_task",
    "render_table",
    "run_experiment",
    "summarise",
    "task_names",
    "wilson_interval",
]
