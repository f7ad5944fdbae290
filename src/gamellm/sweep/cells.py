"""Expanding a sweep into cells: the product of the grid's axes, less the exclusions.

A cell is one run folder — exactly what one `gamellm <task> --planner P ...` or `gamellm tune
...` command writes. Design axes and models apply to LLM planners only (a run of a planner with
no model records neither), so a non-LLM planner gets one cell per task and seed, shared by every
model's panel of the final table; the game axes (concept, scores, prune) apply to game-llm only,
so direct-llm gets one cell for all their values. A planner that a task does not have is
skipped for that task (`not_applicable`). A cell's id names it after its values, those that
differ from the task's defaults only, so adding a value to an axis keeps the ids (and folders)
of the cells already there; `params` is the cell's fingerprint (a resume must find it unchanged).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from gamellm.errors import InputError
from gamellm.harness.task import Task
from gamellm.knobs import KnobError, field_value, knob_fields
from gamellm.planners import GAME_DESIGN_FIELDS, GAME_DESIGNERS, DesignOptions
from gamellm.sweep.schema import DESIGN_AXES
from gamellm.sweep.spec import SweepSpec

EPISODES, TUNING = "episodes", "tuning"
CELLS_DIR = "cells"


@dataclass(frozen=True)
class Cell:
    """One run of the sweep: its id (its folder's name), kind and fingerprint."""

    id: str
    kind: str
    params: Mapping[str, Any]

    @property
    def dir(self) -> str:
        """The cell's folder, relative to the sweep folder."""
        return f"{CELLS_DIR}/{self.id}"

    @property
    def model(self) -> str | None:
        """The name of the model it uses (None for a planner or tuner without one)."""
        model = self.params.get("model")
        return str(model) if model is not None else None

    def label(self) -> str:
        """The cell's row name in the final table (planner or tuner, and its variant)."""
        head = str(self.params.get("planner") or self.params.get("tuner"))
        variant = self.params.get("variant")
        return f"{head} ({variant})" if variant else head


@dataclass(frozen=True)
class Expansion:
    """The cells of a sweep, and how many combinations were left out and why."""

    cells: tuple[Cell, ...]
    not_applicable: int = 0
    excluded: int = 0


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-") or "x"


def _value_text(axis: str, value: Any) -> str:
    if value is None:
        return f"{axis}-off"
    if isinstance(value, bool):
        return axis if value else f"no-{axis}"
    return f"{axis.replace('_', '-')}-{value}"


def _design(task: Task, values: Mapping[str, Any], where: str) -> DesignOptions:
    knobs = knob_fields(DesignOptions)
    changes = {axis: field_value(knobs[axis][1], value) for axis, value in values.items()}
    try:
        return task.default_design.replace(**changes)
    except KnobError as exc:
        if len(exc.fields) == 1:  # wrong whatever the other axes hold
            raise InputError(exc.render(lambda f: f"grid.{f} {values.get(f)!r}")) from None
        shown = ", ".join(f"{k} {v!r}" for k, v in values.items())
        raise InputError(
            f"grid: {where} ({shown}) is not a valid design: {exc}; exclude it (exclude:)"
        ) from None


def _variant(task: Task, design: DesignOptions, given: Mapping[str, Any]) -> tuple[str, list[str]]:
    """'scoring=expected, votes=3' and the id parts, for the values off the task's default;
    each value as the file wrote it (`temperature: 1` stays `temperature-1`)."""
    default = task.default_design
    knobs = knob_fields(DesignOptions)
    changed = [axis for axis in DESIGN_AXES if getattr(design, axis) != getattr(default, axis)]
    written = {
        axis: field_value(knobs[axis][1], given[axis]) if axis in given else getattr(design, axis)
        for axis in changed
    }
    words = [f"{axis}={_shown(written[axis])}" for axis in changed]
    return ", ".join(words), [_value_text(axis, written[axis]) for axis in changed]


def _shown(value: Any) -> Any:
    return "off" if value is None else value


def _matches(point: Mapping[str, Any], exclusion: Mapping[str, tuple[Any, ...]]) -> bool:
    return all(
        point.get(axis) is not None and point[axis] in values for axis, values in exclusion.items()
    )


def _episode_points(spec: SweepSpec) -> Iterator[tuple[Task, bool, dict[str, Any] | None]]:
    """(task, uses_llm, point) per combination; point None: the task has no such planner. A
    non-LLM planner gives one point per task (models and design axes do not apply)."""
    grid = spec.grid
    all_axes = [axis for axis in DESIGN_AXES if axis in grid]
    direct_axes = [axis for axis in all_axes if axis not in GAME_DESIGN_FIELDS]
    for task_name in grid.get("tasks", ()):
        task = spec.task(task_name)
        for planner in grid["planners"]:
            if planner not in task.all_planners():
                yield task, False, None
                continue
            if planner not in task.llm_planners:
                yield task, False, {"tasks": task_name, "planners": planner}
                continue
            # a planner that designs no game reads no game axis: one cell for all its values
            design_axes = all_axes if planner in GAME_DESIGNERS else direct_axes
            for combo in itertools.product(*(grid[a] for a in design_axes)):
                for model in grid["models"]:
                    point = {"tasks": task_name, "planners": planner, "models": model}
                    yield task, True, {**point, **dict(zip(design_axes, combo, strict=True))}


def expand(spec: SweepSpec) -> Expansion:
    """Every cell of the sweep, in the order of the file's lists (see the module docstring)."""
    cells: dict[str, Cell] = {}
    not_applicable = excluded = 0
    used = [False] * len(spec.exclude)
    for task, uses_llm, point in _episode_points(spec):
        if point is None:
            not_applicable += 1
            continue
        hits = [i for i, e in enumerate(spec.exclude) if _matches(point, e)]
        if hits:
            for i in hits:
                used[i] = True
            excluded += 1
            continue
        for seed in spec.seeds:
            cell = _episode_cell(spec, task, point, seed, uses_llm)
            cells.setdefault(cell.id, cell)
    for i, was_used in enumerate(used):
        if not was_used:
            raise InputError(f"exclude[{i}]: matches no cell of the grid")
    for cell in _tuning_cells(spec):
        cells.setdefault(cell.id, cell)
    return Expansion(tuple(cells.values()), not_applicable, excluded)


def _episode_cell(
    spec: SweepSpec, task: Task, point: Mapping[str, Any], seed: int, uses_llm: bool
) -> Cell:
    settings = spec.tasks[task.name]
    planner = point["planners"]
    parts = [task.name, planner]
    design = None
    variant = ""
    model = None
    if uses_llm:
        model = spec.models[point["models"]]
        chosen = {a: point[a] for a in DESIGN_AXES if a in point}
        where = f"{task.name} {planner} with {model.name}"
        options = _design(task, chosen, where)
        variant, words = _variant(task, options, chosen)
        design = options.fingerprint()
        parts += [model.name, *words]
    parts.append(f"seed-{seed}")
    params = {
        "kind": EPISODES,
        "task": task.name,
        "planner": planner,
        "model": model.name if model is not None else None,
        "spec": model.spec if model is not None else None,
        "design": design,
        "variant": variant,
        "options": dict(settings.options),
        "episodes": settings.episodes,
        "seed": seed,
        "max_decisions": settings.max_decisions,
    }
    return Cell("--".join(_safe(p) for p in parts), EPISODES, params)


def _tuning_cells(spec: SweepSpec) -> Iterator[Cell]:
    tuning = spec.tuning
    if tuning is None:
        return
    for name, source, goal in tuning.scenarios:
        for tuner in tuning.tuners:
            for model_name in tuning.models if tuner == "llm" else (None,):
                model = spec.models[model_name] if model_name is not None else None
                for seed in tuning.seeds:
                    parts = ["tune", name, tuner]
                    parts += [model.name] if model is not None else []
                    parts.append(f"seed-{seed}")
                    params = {
                        "kind": TUNING,
                        "scenario": name,
                        "source": source,
                        "goal": goal,
                        "tuner": tuner,
                        "model": model.name if model is not None else None,
                        "spec": model.spec if model is not None else None,
                        "seed": seed,
                        "rounds": tuning.rounds,
                        "temperature": tuning.temperature if model is not None else 0.0,
                        "variant": "",
                    }
                    yield Cell("--".join(_safe(p) for p in parts), TUNING, params)


def units(cell: Cell, task: Task | None) -> int:
    """How many items the cell counts on the sweep's progress bar: its episodes (its task's
    reference planner's too, which run beside it), or 1 for a tuning run."""
    if cell.kind == TUNING or task is None:
        return 1
    count = int(cell.params["episodes"])
    reference = task.reference_planner
    return count * (2 if reference and reference != cell.params["planner"] else 1)
