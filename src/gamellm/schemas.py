"""Every file format's JSON Schema by name: the list behind `gamellm schema` and the docs.

The list is the format registry (`gamellm.typed.formats()`): each format is a pydantic model
registered beside the code that reads or writes it, and its schema is that model's
`model_json_schema()`. This module imports the packages that register them and composes what
crosses layers: the scenario's `expect:` block is the tuning package's model, which the games
layer cannot import, and run.json is an episodes run or a tuning run (`RunFile`). It sits above
the tasks in the import layers, so that it may import every part and `gamellm.cli` may import
it.
"""

from __future__ import annotations

import copy
import inspect
from collections.abc import Callable
from typing import Annotated, Any, NamedTuple

from pydantic import ConfigDict, Field, RootModel

import gamellm.games.normal_form.io
import gamellm.games.trajectory.loading
import gamellm.games.trajectory.params
import gamellm.harness.bank
import gamellm.harness.power
import gamellm.harness.records
import gamellm.sweep.schema  # noqa: F401  (these register the game, scenario, params, sweep, ...)
from gamellm import typed
from gamellm.design.tuning.expectations import ExpectBlock
from gamellm.design.tuning.rundir import TuningRun
from gamellm.design.tuning.suite import SuiteFile  # noqa: F401  (registers the suite format)
from gamellm.design.tuning.suite_formats import SuiteSummary  # noqa: F401  (registers it)
from gamellm.design.tuning.suite_run import TuningSuiteRun
from gamellm.harness.probe import ProbeRun
from gamellm.harness.store import EpisodesRun
from gamellm.sweep.schema import SCHEMA as SWEEP_SCHEMA


class Format(NamedTuple):
    """One file format: what it is in a line, and the function that builds its schema."""

    summary: str
    build: Callable[[], dict[str, Any]]


class RunFile(
    RootModel[
        Annotated[EpisodesRun | TuningRun | TuningSuiteRun | ProbeRun, Field(discriminator="kind")]
    ]
):
    """run.json, the first file of every run folder: what the run is and how far it got; an
    episodes run (gamellm poacher, transport and every other task command), a tuning run
    (gamellm tune) or a suite of them (gamellm tune --suite), told apart by `kind`. A resume
    continues only with the same arguments."""

    model_config = ConfigDict(title="Run folder record (run.json)")


typed.register_format(
    "run", RunFile, "a run folder's run.json", "run.json of a run folder (episodes and tuning runs)"
)


#: The order `gamellm schema` lists the formats in; formats registered later follow.
ORDER = (
    "game",
    "scenario",
    "params",
    "run",
    "episode-record",
    "decision-record",
    "summary",
    "power",
    "tuning-round",
    "suite",
    "suite-summary",
    "sweep",
    "bank",
    "probe-answer",
    "probe-summary",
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
    found: dict[str, Format] = {}
    for name, fmt in typed.formats().items():
        found[name] = Format(fmt.summary, _registered(name))
    ordered = {name: found.pop(name) for name in ORDER if name in found}
    return {**ordered, **found}


def schema(name: str) -> dict[str, Any]:
    """The schema of format `name` (KeyError for an unknown name)."""
    return formats()[name].build()
