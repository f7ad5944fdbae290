"""Every file format's JSON Schema by name: the list behind `gamellm schema` and the docs.

The list is the format registry (`gamellm.typed.formats()`): each format is a pydantic model
registered beside the code that reads or writes it, and its schema is that model's
`model_json_schema()`. This module imports the packages that register them, composes what
crosses layers (the scenario's `expect:` block is the tuning package's model, which the games
layer cannot import), and keeps the formats whose model is still a hand-built schema
(`UNCONVERTED`) in the same list. It sits above the tasks in the import layers, so that it may
import every part and `gamellm.cli` may import it.
"""

from __future__ import annotations

import copy
import inspect
from collections.abc import Callable
from typing import Any, NamedTuple

import gamellm.games.normal_form.io
import gamellm.games.trajectory.loading
import gamellm.games.trajectory.params
import gamellm.sweep.schema  # noqa: F401  (these register the game, scenario, params, sweep)
from gamellm import typed
from gamellm.design.tuning import formats as tuning_formats
from gamellm.design.tuning.expectations import ExpectBlock
from gamellm.design.tuning.rundir import RUN_KIND as TUNING_KIND
from gamellm.harness import schema as harness_schema
from gamellm.harness.store import RUN_KIND as EPISODES_KIND
from gamellm.runfolder import run_file_schema
from gamellm.sweep.schema import SCHEMA as SWEEP_SCHEMA


class Format(NamedTuple):
    """One file format: what it is in a line, and the function that builds its schema."""

    summary: str
    build: Callable[[], dict[str, Any]]


def _run() -> dict[str, Any]:
    return run_file_schema(
        {EPISODES_KIND: harness_schema.run_part(), TUNING_KIND: tuning_formats.run_part()}
    )


#: Formats whose schema is still built by hand, until their code registers a model; a
#: registered model of the same name takes their place.
UNCONVERTED: dict[str, Format] = {
    "run": Format("run.json of a run folder (episodes and tuning runs)", _run),
    "episode-record": Format("one line of episodes.jsonl", harness_schema.episode_record_schema),
    "decision-record": Format("one line of decisions.jsonl", harness_schema.decision_record_schema),
    "summary": Format("summary.json of an episodes run", harness_schema.summary_schema),
    "tuning-round": Format(
        "one round record of a tuning run's history.json", tuning_formats.round_record_schema
    ),
}

#: The order `gamellm schema` lists the formats in; formats registered later follow.
ORDER = (
    "game",
    "scenario",
    "params",
    "run",
    "episode-record",
    "decision-record",
    "summary",
    "tuning-round",
    "sweep",
)


def _scenario() -> dict[str, Any]:
    """The scenario's schema with the tuning package's `expect:` block in place."""
    out = typed.schema_of("scenario")
    text = inspect.cleandoc(ExpectBlock.__doc__ or "")
    expect = typed.json_schema(ExpectBlock, "expect", "expect", text)
    out.setdefault("$defs", {}).update(expect.pop("$defs", {}))
    out["properties"]["expect"] = {k: v for k, v in expect.items() if k not in ("$schema", "$id")}
    return out


#: Registered formats whose published schema is built by their own code, not `schema_of`.
_COMPOSED: dict[str, Callable[[], dict[str, Any]]] = {
    "scenario": _scenario,
    "sweep": lambda: copy.deepcopy(SWEEP_SCHEMA),
}


def _registered(name: str) -> Callable[[], dict[str, Any]]:
    return _COMPOSED.get(name) or (lambda: typed.schema_of(name))


def formats() -> dict[str, Format]:
    """Every format by name: those of `ORDER` in that order, then any registered later."""
    found = dict(UNCONVERTED)
    for name, fmt in typed.formats().items():
        found[name] = Format(fmt.summary, _registered(name))
    ordered = {name: found.pop(name) for name in ORDER if name in found}
    return {**ordered, **found}


def schema(name: str) -> dict[str, Any]:
    """The schema of format `name` (KeyError for an unknown name)."""
    return formats()[name].build()
