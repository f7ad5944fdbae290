"""Loading a sweep file: YAML, its shape (`schema`), then what needs the registry and the other
keys. Every mistake is an `InputError` whose one line names the key, e.g.
`grid.planners[2]: unknown planner 'gme-llm' (poacher: random, ...)`.

The result is a `SweepSpec`: the file as loaded (`raw`, kept in sweep.json) and its resolved
parts — models with their limits, per-task settings, the grid axes, the exclusions, the tuning
block. `gamellm.sweep.cells` expands it into cells.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.design.tuning import scenario_expectation, scenario_goal
from gamellm.errors import InputError
from gamellm.games.trajectory import load_scenario
from gamellm.harness.registry import get_task, task_names
from gamellm.harness.task import Task
from gamellm.knobs import KnobError
from gamellm.llm import resolve_spec
from gamellm.llm.limits import Limits
from gamellm.readers import load_yaml, positions_of
from gamellm.sweep.schema import DESIGN_AXES, GRID_AXES, SweepFile
from gamellm.typed import Positions, dotted, parse


@dataclass(frozen=True)
class ModelEntry:
    """One model of the sweep: its resolved spec, its limits over the whole sweep, its cache."""

    name: str
    spec: str
    limits: Limits = field(default_factory=Limits)
    cache: bool | None = None
    cache_dir: str | None = None

    @property
    def kind(self) -> str:
        """The backend kind (local, openai, null, ...)."""
        return self.spec.partition(":")[0]


@dataclass(frozen=True)
class TaskSettings:
    """A task's settings in this sweep: its episode count, decision cap and own options."""

    name: str
    episodes: int
    max_decisions: int | None
    options: Mapping[str, Any]  # the task's own flags by name, as written
    argv: tuple[str, ...]  # the same as command-line flags (`--samples 4`)
    parsed: Any  # the task's options object


@dataclass(frozen=True)
class TuningSpec:
    """The tuning block: scenarios × tuners × models (LLM tuner) × seeds."""

    scenarios: tuple[tuple[str, str, str], ...]  # (name, source to load, goal)
    tuners: tuple[str, ...]
    models: tuple[str, ...]
    seeds: tuple[int, ...]
    rounds: int
    temperature: float


@dataclass(frozen=True)
class SweepSpec:
    """A loaded, validated sweep file."""

    name: str
    source: str
    raw: Mapping[str, Any]
    seeds: tuple[int, ...]
    models: Mapping[str, ModelEntry]
    tasks: Mapping[str, TaskSettings]
    grid: Mapping[str, tuple[Any, ...]]
    exclude: tuple[Mapping[str, tuple[Any, ...]], ...]
    tuning: TuningSpec | None

    def task(self, name: str) -> Task:
        """The registered task `name`."""
        return get_task(name)


class _FlagParser(argparse.ArgumentParser):
    """An argument parser whose errors are InputErrors (a task's own flags, from the file)."""

    def __init__(self, where: str) -> None:
        super().__init__(prog=where, add_help=False)
        self.where = where

    def error(self, message: str) -> Any:  # argparse's hook
        head, sep, rest = message.partition(": ")
        if sep and head.startswith("argument --"):  # "argument --samples: must be ..."
            flag = head.removeprefix("argument --").split("/")[0].replace("-", "_")
            raise InputError(f"{self.where}.{flag}: {rest}")
        raise InputError(f"{self.where}: {message}")


def _as_tuple(value: Any) -> tuple[Any, ...]:
    return tuple(value) if isinstance(value, list) else (value,)


def _no_repeats(values: Sequence[Any], where: str) -> None:
    seen: list[Any] = []
    for i, value in enumerate(values):
        if value in seen:
            raise InputError(f"{where}[{i}]: {value!r} is listed twice")
        seen.append(value)


def read_file(path: str | Path) -> dict[str, Any]:
    """The YAML (or JSON) mapping of a sweep file (InputError naming the problem)."""
    return _read(Path(path))[0]


def _read(source: Path) -> tuple[dict[str, Any], Positions]:
    try:
        text = source.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{source}: cannot read the sweep file ({exc.strerror})") from None
    data = load_yaml(text, str(source))
    if not isinstance(data, dict):
        raise InputError(f"{source}: a sweep file is a mapping of keys (grid:, tuning:, ...)")
    return data, positions_of(text)


def load_sweep(path: str | Path) -> SweepSpec:
    """Load and validate the sweep file at `path` (see the module docstring)."""
    data, positions = _read(Path(path))
    return parse_sweep(data, source=Path(path), positions=positions)


def parse_sweep(
    data: Mapping[str, Any], source: Path | None = None, positions: Positions | None = None
) -> SweepSpec:
    """Validate a sweep mapping; `source` names the file (relative scenario paths start there),
    `positions` where its keys sit (for the line and column of a mistake)."""
    where = str(source) if source is not None else "sweep"
    parse(SweepFile, data, where, positions=positions, kind="a sweep file")
    base = source.parent if source is not None else Path.cwd()
    models = _models(data.get("models") or {})
    seeds = _as_tuple(data.get("seed", 0))
    _no_repeats(seeds, "seed")
    grid: dict[str, tuple[Any, ...]] = {}
    tasks: dict[str, TaskSettings] = {}
    if "grid" in data:
        grid = {axis: _as_tuple(v) for axis, v in data["grid"].items()}
        tasks = _grid(grid, data, models)
    exclude = tuple(_exclusion(i, e, grid) for i, e in enumerate(data.get("exclude") or []))
    if exclude and not grid:
        raise InputError("exclude: needs a grid: section")
    tuning = _tuning(data["tuning"], models, base) if "tuning" in data else None
    name = data.get("name") or (source.stem if source is not None else "sweep")
    return SweepSpec(
        name=str(name),
        source=str(source) if source is not None else "",
        raw=dict(data),
        seeds=tuple(int(s) for s in seeds),
        models=models,
        tasks=tasks,
        grid=grid,
        exclude=exclude,
        tuning=tuning,
    )


def _models(raw: Mapping[str, Any]) -> dict[str, ModelEntry]:
    out: dict[str, ModelEntry] = {}
    for name, entry in raw.items():
        try:
            spec = resolve_spec(entry["spec"])
        except InputError as exc:
            raise InputError(f"models.{name}.spec: {exc}") from None
        limits = Limits(
            concurrency=entry.get("concurrency"),
            calls_per_minute=entry.get("calls_per_minute"),
            budget=entry.get("budget"),
        )
        out[name] = ModelEntry(name, spec, limits, entry.get("cache"), entry.get("cache_dir"))
    return out


def _known_task(name: str, where: str) -> Task:
    if name not in task_names():
        raise InputError(
            f"{where}: unknown task {name!r} (known: {', '.join(task_names()) or 'none'})"
        )
    return get_task(name)


def _grid(
    grid: Mapping[str, tuple[Any, ...]], data: Mapping[str, Any], models: Mapping[str, ModelEntry]
) -> dict[str, TaskSettings]:
    """Check the grid's axes; the settings of each task in it."""
    for axis, values in grid.items():
        _no_repeats(values, f"grid.{axis}")
    tasks = [_known_task(t, f"grid.tasks[{i}]") for i, t in enumerate(grid["tasks"])]
    for i, planner in enumerate(grid["planners"]):
        if not any(planner in task.all_planners() for task in tasks):
            known = "; ".join(f"{t.name}: {', '.join(t.all_planners())}" for t in tasks)
            raise InputError(f"grid.planners[{i}]: unknown planner {planner!r} ({known})")
    for i, model in enumerate(grid.get("models", ())):
        if model not in models:
            defined = ", ".join(models) or "none"
            raise InputError(f"grid.models[{i}]: no model {model!r} under models: ({defined})")
    llm = [p for p in grid["planners"] if any(p in t.llm_planners for t in tasks)]
    if llm and not grid.get("models"):
        raise InputError(f"grid.models: needed by the LLM planner(s) {', '.join(llm)}")
    settings = data.get("tasks") or {}
    for name in settings:
        if name not in grid["tasks"]:
            raise InputError(f"tasks.{name}: not one of grid.tasks ({', '.join(grid['tasks'])})")
    return {task.name: _task_settings(task, settings.get(task.name) or {}, data) for task in tasks}


def _task_settings(task: Task, raw: Mapping[str, Any], data: Mapping[str, Any]) -> TaskSettings:
    where = f"tasks.{task.name}"
    options = dict(raw.get("options") or {})
    argv = _flags(task, options, f"{where}.options")
    parser = _FlagParser(f"{where}.options")
    task.add_arguments(parser)
    try:
        parsed = task.options_from_args(parser.parse_args(list(argv)))
    except InputError as exc:
        if str(exc).startswith(f"{where}."):
            raise
        raise InputError(f"{where}.options: {exc}") from None
    requested = raw.get("episodes", data.get("episodes"))
    episodes_key = f"{where}.episodes" if "episodes" in raw else "episodes"
    try:
        count = task.episode_count(parsed, requested)
    except KnobError as exc:
        raise InputError(exc.render(lambda _field: episodes_key)) from None
    max_decisions = raw.get("max_decisions", data.get("max_decisions"))
    return TaskSettings(task.name, count, max_decisions, options, tuple(argv), parsed)


def _flags(task: Task, options: Mapping[str, Any], where: str) -> list[str]:
    """A task's own options, written like its command's flags, as argv."""
    probe = _FlagParser(where)
    task.add_arguments(probe)
    by_name: dict[str, argparse.Action] = {}
    for action in probe._actions:
        for flag in action.option_strings:
            by_name[flag.lstrip("-").replace("-", "_")] = action
    argv: list[str] = []
    for key, value in options.items():
        found = by_name.get(key.replace("-", "_"))
        if found is None:
            known = ", ".join(sorted({a.dest for a in by_name.values()})) or "none"
            raise InputError(f"{where}.{key}: {task.name} has no such option (known: {known})")
        flag = found.option_strings[-1]
        if found.nargs == 0:  # a switch
            if not isinstance(value, bool):
                raise InputError(f"{where}.{key}: expected true or false, got {value!r}")
            argv += [flag] if value else []
        elif value is not None:
            if isinstance(value, bool):
                raise InputError(f"{where}.{key}: expected a value, got {value!r}")
            argv += [flag, str(value)]
    return argv


def _exclusion(
    index: int, entry: Mapping[str, Any], grid: Mapping[str, tuple[Any, ...]]
) -> dict[str, tuple[Any, ...]]:
    out: dict[str, tuple[Any, ...]] = {}
    for axis, value in entry.items():
        values = _as_tuple(value)
        if axis not in grid:
            raise InputError(f"exclude[{index}].{axis}: the grid has no {axis} axis")
        for i, v in enumerate(values):
            if v not in grid[axis]:
                where = f"exclude[{index}].{axis}" + (f"[{i}]" if isinstance(value, list) else "")
                raise InputError(f"{where}: {v!r} is not in grid.{axis}")
        out[axis] = values
    return out


def _tuning(raw: Mapping[str, Any], models: Mapping[str, ModelEntry], base: Path) -> TuningSpec:
    scenarios = _as_tuple(raw["scenarios"])
    _no_repeats(scenarios, "tuning.scenarios")
    loaded: list[tuple[str, str, str]] = []
    for i, given in enumerate(scenarios):
        where = (
            dotted(["tuning", "scenarios", i])
            if isinstance(raw["scenarios"], list)
            else ("tuning.scenarios")
        )
        source = given
        if str(given).endswith((".yaml", ".yml")) and not Path(given).is_absolute():
            source = str((base / given).resolve())
        try:
            scenario = load_scenario(source)
            if not scenario_expectation(scenario):
                raise InputError(
                    f"scenario {scenario.name!r} has no expect: block (a sweep judges every "
                    "round automatically)"
                )
            goal = scenario_goal(scenario, None)
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        loaded.append((scenario.name, source, goal))
    names = [name for name, _, _ in loaded]
    _no_repeats(names, "tuning.scenarios")
    tuners = _as_tuple(raw.get("tuners", "llm"))
    _no_repeats(tuners, "tuning.tuners")
    chosen = _as_tuple(raw.get("models", []))
    _no_repeats(chosen, "tuning.models")
    for i, model in enumerate(chosen):
        if model not in models:
            defined = ", ".join(models) or "none"
            raise InputError(f"tuning.models[{i}]: no model {model!r} under models: ({defined})")
    if "llm" in tuners and not chosen:
        raise InputError("tuning.models: needed by the llm tuner")
    seeds = _as_tuple(raw.get("seeds", 0))
    _no_repeats(seeds, "tuning.seeds")
    return TuningSpec(
        scenarios=tuple(loaded),
        tuners=tuners,
        models=chosen,
        seeds=tuple(int(s) for s in seeds),
        rounds=int(raw.get("rounds", 8)),
        temperature=float(raw.get("temperature", 0.0)),
    )


__all__ = [
    "DESIGN_AXES",
    "GRID_AXES",
    "ModelEntry",
    "SweepSpec",
    "TaskSettings",
    "TuningSpec",
    "load_sweep",
    "parse_sweep",
    "read_file",
]
