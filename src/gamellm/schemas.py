"""Every file format's JSON Schema by name: the registry behind `gamellm schema` and the docs.

Each schema is built where its format is read or written (games, harness, tuning, run folders)
from that code's own models; this module only names them and composes the parts that cross
layers: the scenario's `expect:` block comes from the tuning package, and run.json gets the
arguments of each kind of run from the command that owns it. It sits above the tasks in the
import layers, so that it may import every part and `gamellm.cli` may import it.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any, NamedTuple

from gamellm.design.tuning import formats as tuning_formats
from gamellm.design.tuning.expectations import expect_block_schema
from gamellm.design.tuning.rundir import RUN_KIND as TUNING_KIND
from gamellm.games.normal_form.schema import game_file_schema
from gamellm.games.trajectory.schema import params_file_schema, scenario_file_schema
from gamellm.harness import schema as harness_schema
from gamellm.harness.store import RUN_KIND as EPISODES_KIND
from gamellm.runfolder import run_file_schema
from gamellm.sweep.schema import SCHEMA as SWEEP_SCHEMA


class Format(NamedTuple):
    """One file format: what it is in a line, and the function that builds its schema."""

    summary: str
    build: Callable[[], dict[str, Any]]


def _scenario() -> dict[str, Any]:
    return scenario_file_schema(expect=expect_block_schema())


def _run() -> dict[str, Any]:
    return run_file_schema(
        {EPISODES_KIND: harness_schema.run_part(), TUNING_KIND: tuning_formats.run_part()}
    )


SCHEMAS: dict[str, Format] = {
    "game": Format("a normal-form game file (.json, .yaml)", game_file_schema),
    "scenario": Format("a driving scenario (.yaml)", _scenario),
    "params": Format("a parameter file for a scenario's cars (.json)", params_file_schema),
    "run": Format("run.json of a run folder (episodes and tuning runs)", _run),
    "episode-record": Format("one line of episodes.jsonl", harness_schema.episode_record_schema),
    "decision-record": Format("one line of decisions.jsonl", harness_schema.decision_record_schema),
    "summary": Format("summary.json of an episodes run", harness_schema.summary_schema),
    "tuning-round": Format(
        "one round record of a tuning run's history.json", tuning_formats.round_record_schema
    ),
    "sweep": Format("a sweep file (.yaml, .json)", lambda: copy.deepcopy(SWEEP_SCHEMA)),
}


def schema(name: str) -> dict[str, Any]:
    """The schema of format `name` (KeyError for an unknown name)."""
    return SCHEMAS[name].build()
