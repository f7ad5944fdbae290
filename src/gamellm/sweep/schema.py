"""The sweep file's model: its keys, types and ranges, its grid axes generated from the knobs.

`SweepFile` is the single description of the file's shape; it is published by `gamellm schema
sweep` and checked first when a file is loaded. Its grid has one axis per knob of
`DesignOptions` (`gamellm.knobs`), so a new design knob is a new axis without an edit here.
What needs the registry or the other keys (known tasks, planners and concepts, model names,
scenario files, exclusions that match nothing) is checked afterwards by `gamellm.sweep.spec`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, ConfigDict, Field, StringConstraints, create_model
from pydantic import model_validator as after_model
from pydantic.fields import FieldInfo

from gamellm.knobs import Knob, axis_fields, flag_value, knob_fields
from gamellm.planners import DesignOptions
from gamellm.typed import Omitted, Strict, json_schema, register_format

NAME_PATTERN = "^[A-Za-z0-9_.-]+$"
#: the design axes of LLM planners, by their sweep-file names (the knobs of `DesignOptions`);
#: each takes one value or a list of values
DESIGN_AXES: tuple[str, ...] = axis_fields(DesignOptions)
GRID_AXES: tuple[str, ...] = ("tasks", "planners", "models", *DESIGN_AXES)
TUNERS = ("llm", "baseline")

Name = Annotated[str, StringConstraints(pattern=NAME_PATTERN)]
Seed = Annotated[int, Field(ge=0)]
Text = Annotated[str, StringConstraints(min_length=1)]


def _as_list(value: Any) -> Any:
    return value if isinstance(value, list) else [value]


def one_or_many(item: Any) -> Any:
    """A value, or a non-empty list of values (a grid axis); read as a list."""
    many = Annotated[list[item], Field(min_length=1)]
    return Annotated[
        many,
        BeforeValidator(_as_list, json_schema_input_type=item | many),
    ]


class Part(Strict):
    """A section of the sweep file: unknown keys are errors, numbers finite, kinds not
    coerced."""

    model_config = ConfigDict(
        strict=True, allow_inf_nan=False, field_title_generator=lambda name, _: name
    )


def _axis_item(field: FieldInfo, knob: Knob) -> Any:
    """One value of a knob's axis: the field's type and checks, and its `off` value (`prune:
    0`) for None."""
    item: Any = Annotated[(field.annotation, *field.metadata)]
    if knob.off is None:
        return item
    off = knob.off

    def read_off(value: Any) -> Any:
        return None if type(value) is type(off) and value == off else value

    shown = item | Literal[off]
    return Annotated[item, BeforeValidator(read_off, json_schema_input_type=shown)]


def _design_axes(kind: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, (field, knob) in knob_fields(DesignOptions).items():
        if not knob.axis:
            continue
        default = flag_value(knob, field.default)
        meaning = knob.help % {"default": default}
        described = Field(None, description=f"{meaning} ({knob.flag}). {kind}")
        out[name] = (one_or_many(_axis_item(field, knob)) | Omitted, described)
    return out


def _not_empty(self: Any) -> Any:
    if not self.model_fields_set:
        raise ValueError("must name at least one axis value")
    return self


Grid = create_model(
    "Grid",
    __base__=Part,
    __doc__="The episodes cells: every combination of the axes (a value, or a list).",
    tasks=(
        one_or_many(Name),
        Field(description="The tasks (gamellm poacher, gamellm transport, any registered task)."),
    ),
    planners=(
        one_or_many(Name),
        Field(description="The planners; one a task does not have is skipped for that task."),
    ),
    models=(
        one_or_many(Name) | Omitted,
        Field(None, description="The models (names from the models key) the LLM planners ask."),
    ),
    **_design_axes("An axis of the grid."),
)

Exclusion = create_model(  # type: ignore[call-overload]
    "Exclusion",
    __base__=Part,
    __doc__="Combinations to leave out: the cells that have all these values.",
    __validators__={"not_empty": after_model(mode="after")(_not_empty)},
    **{
        axis: (
            one_or_many(Name) | Omitted,
            Field(None, description=f"Values of {axis} a left-out cell has."),
        )
        for axis in ("tasks", "planners", "models")
    },
    **_design_axes("Values a left-out cell has."),
)


class SweepModel(Part):
    """A model by name, with its limits over the whole sweep."""

    spec: Text = Field(description="The model spec (--model): local, openai:MODEL@URL, ...")
    concurrency: Annotated[int, Field(ge=1)] | Omitted = Field(
        None, description="At most this many calls in flight at once, over the whole sweep."
    )
    calls_per_minute: Annotated[float, Field(gt=0)] | Omitted = Field(
        None, description="At most this many calls started per minute, over the whole sweep."
    )
    budget: Annotated[int, Field(ge=0)] | Omitted = Field(
        None,
        description="At most this many model requests in all (re-asks included; across resumes).",
    )
    cache: bool | Omitted = Field(
        None, description="Read and write the answer cache (default true)."
    )
    cache_dir: Text | Omitted = Field(None, description="The answer cache's folder.")


class SweepTask(Part):
    """A task's settings in this sweep."""

    episodes: Annotated[int, Field(ge=1)] | Omitted = Field(
        None, description="Episodes per cell of this task."
    )
    max_decisions: Annotated[int, Field(ge=1)] | None = Field(
        None, description="End an episode as capped after this many decisions (null: no cap)."
    )
    options: dict[str, str | int | float | bool | None] = Field(
        default_factory=dict,
        description="The task's own flags by name (e.g. generated: 48 for --generated 48).",
    )


class Tuning(Part):
    """The tuning cells: scenarios x tuners x models x seeds (gamellm tune --feedback auto)."""

    scenarios: one_or_many(Text) = Field(  # type: ignore[valid-type]
        description="Shipped scenario names or YAML paths."
    )
    tuners: one_or_many(Literal[TUNERS]) = Field(  # type: ignore[valid-type]
        ["llm"], description="The LLM tuner, the baseline, or both."
    )
    models: one_or_many(Name) | Omitted = Field(  # type: ignore[valid-type]
        None, description="The models the LLM tuner asks."
    )
    seeds: one_or_many(Seed) = Field([0], description="The sampling seeds.")  # type: ignore[valid-type]
    rounds: Annotated[int, Field(ge=1, le=100)] = Field(8, description="The round cap.")
    temperature: Annotated[float, Field(ge=0, le=2)] = Field(
        0.0, description="The sampling temperature."
    )


class SweepFile(Part):
    """A sweep (gamellm sweep FILE): the grid of tasks x planners x models x design options x
    seeds and the tuning runs to run, the models with their limits, and per-task settings;
    every cell becomes a normal run folder."""

    model_config = ConfigDict(
        json_schema_extra={"anyOf": [{"required": ["grid"]}, {"required": ["tuning"]}]}
    )

    name: Name | Omitted = Field(None, description="The sweep's name (default: the file's stem).")
    seed: one_or_many(Seed) = Field(  # type: ignore[valid-type]
        [0], description="Seed of episode 0 (episode i uses seed + i); a list is an axis."
    )
    episodes: Annotated[int, Field(ge=1)] | Omitted = Field(
        None, description="Episodes per cell (default: each task's)."
    )
    max_decisions: Annotated[int, Field(ge=1)] | None = Field(
        None, description="End an episode as capped after this many decisions (null: no cap)."
    )
    models: dict[Name, SweepModel] = Field(
        default_factory=dict,
        description="The models by name, each with its limits over the whole sweep.",
    )
    tasks: dict[Name, SweepTask] = Field(
        default_factory=dict,
        description="Per-task settings: episodes, max_decisions, the task's own flags.",
    )
    grid: Grid | Omitted = Field(  # type: ignore[valid-type]
        None, description="The episodes cells: every combination of the grid's axes."
    )
    exclude: list[Exclusion] = Field(  # type: ignore[valid-type]
        default_factory=list,
        description="Combinations to leave out: each item matches the cells that have all its "
        "values.",
    )
    tuning: Tuning | Omitted = Field(
        None, description="The tuning cells: scenarios x tuners x models."
    )

    @after_model(mode="after")
    def _something_to_run(self) -> SweepFile:
        if self.grid is None and self.tuning is None:
            raise ValueError("the file needs a grid: section, a tuning: section, or both")
        return self


TITLE = "gamellm sweep file"
SUMMARY = "a sweep file (.yaml, .json)"
register_format("sweep", SweepFile, "a sweep file", SUMMARY)
#: the published JSON Schema (`gamellm schema sweep`)
SCHEMA: dict[str, Any] = json_schema(
    SweepFile, "sweep", TITLE, " ".join((SweepFile.__doc__ or "").split())
)
