"""Knobs: option models whose every field says its command-line flag, help, range and sweep axis.

A set of options (the LLM planners' `DesignOptions`, a task's own options) is one immutable
pydantic model, a subclass of `Knobs`. A field that users set is marked with a `Knob` in its
`Annotated` type; everything else about it comes from the field itself (type, default, range
from `Field(ge=...)`, choices from `Knob.choices`). From that one definition come

- the argparse flags of a command (`add_flags`) and the options they give (`from_flags`);
- the sweep file's grid axes (`axis_fields`, one per knob with `axis=True`);
- the run's fingerprint (`Knobs.fingerprint`);
- the JSON Schema (`Knobs.model_json_schema`, the help as each field's description).

The library speaks of fields ("votes: expected at least 1"); a `KnobError` keeps which fields it
names, so that the CLI words the same error with flags (`--votes: ...`) and a sweep file with
its keys (`grid.votes: ...`).
"""

from __future__ import annotations

import argparse
import typing
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Self, TypeVar

import annotated_types
from pydantic import (
    BaseModel,
    ConfigDict,
    GetCoreSchemaHandler,
    GetJsonSchemaHandler,
    ValidationError,
)
from pydantic.fields import FieldInfo
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema, core_schema

from gamellm.argtypes import float_between, int_at_least, int_between
from gamellm.errors import InputError

Choices = Sequence[str] | Callable[[], Sequence[str]]


@dataclass(frozen=True)
class Knob:
    """What a field is to users: its flag, its help, and how it behaves on a command and a grid.

    - `flag` ("--prune") and `help` (may hold `%(default)s`, the command's default as its flag
      shows it); `metavar` for a flag that takes a value;
    - `choices`: the allowed values, fixed or computed when asked (registered plug-ins);
    - `off`: the flag's and the grid's value that stands for None ("--prune 0" is no pruning);
    - `axis`: a sweep file may list several values of it (a grid axis named after the field);
    - `game`: of the LLM planners, only those that design a game read it (direct-llm ignores
      it, so a sweep gives direct-llm one cell for all its values); `solvers`: a task's own
      game-solving planners read it too (so a command without game-llm still accepts it);
    - `omit_default`: left out of the fingerprint while at its default, so that a knob added
      after runs were recorded lets those runs resume (their results did not depend on it).
    """

    flag: str
    help: str
    metavar: str | None = None
    choices: Choices | None = None
    off: int | str | None = None
    axis: bool = True
    game: bool = False
    solvers: bool = False
    omit_default: bool = False

    @property
    def dest(self) -> str:
        """The flag's name in parsed arguments and in a sweep's task options ("option_order")."""
        return self.flag.lstrip("-").replace("-", "_")

    def allowed(self) -> tuple[str, ...] | None:
        """The allowed values now (None: any value of the field's type)."""
        if self.choices is None:
            return None
        return tuple(self.choices() if callable(self.choices) else self.choices)

    def _check(self, value: Any) -> Any:
        allowed = self.allowed()
        if allowed is not None and value not in allowed:
            raise ValueError(f"expected one of {', '.join(allowed)}")
        return value

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> CoreSchema:
        schema = handler(source)
        if self.choices is None:
            return schema
        return core_schema.no_info_after_validator_function(self._check, schema)

    def __get_pydantic_json_schema__(
        self, schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        out = handler(schema)
        if self.choices is not None and not callable(self.choices):
            out["enum"] = list(self.choices)
        return out


class KnobError(InputError):
    """A value of one or more fields is wrong. `template` names them as `{field}`; the message
    (`str`) names them as fields, `render` as whatever the caller calls them (flags, keys)."""

    def __init__(
        self, template: str, fields: Sequence[str], flags: Mapping[str, str] | None = None
    ) -> None:
        self.template = template
        self.fields = tuple(fields)
        self.flags = dict(flags or {})
        super().__init__(self.render(str))

    def render(self, name: Callable[[str], str]) -> str:
        """The message with each field named by `name(field)`."""
        return self.template.format_map({f: name(f) for f in self.fields})

    def with_flags(self) -> str:
        """The message with each field named by its flag (its model's knob, else `as_flag`)."""
        return self.render(lambda f: self.flags.get(f) or as_flag(f))


def _escape(text: str) -> str:
    return text.replace("{", "{{").replace("}", "}}")


class Knobs(BaseModel):
    """Base of every option model: immutable, hashable, strict about unknown fields; a bad
    value is a `KnobError` about its field (see the module docstring)."""

    model_config = ConfigDict(
        frozen=True,
        extra="forbid",
        strict=True,
        allow_inf_nan=False,
        json_schema_serialization_defaults_required=True,
    )

    def __init__(self, **values: Any) -> None:
        try:
            super().__init__(**values)
        except ValidationError as exc:
            error = _knob_error(exc)
            error.flags = {**flag_names(type(self)), **error.flags}
            raise error from None

    @classmethod
    def __get_pydantic_json_schema__(
        cls, schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        out = handler(schema)
        body = handler.resolve_ref_schema(out)
        body["description"] = (cls.__doc__ or "").strip().split("\n\n")[0]
        properties = body.get("properties", {})
        for name, (field, knob) in knob_fields(cls).items():
            if name in properties:
                shown = flag_value(knob, field.default)
                properties[name]["description"] = knob.help % {"default": shown}
                properties[name]["x-flag"] = knob.flag
            if knob.omit_default and name in body.get("required", []):
                body["required"].remove(name)
        return out

    def fingerprint(self) -> dict[str, Any]:
        """The fields as recorded in run.json, which a resume must find unchanged: every field,
        less the `omit_default` knobs still at their default."""
        out = self.model_dump(mode="python")
        for name, (field, knob) in knob_fields(type(self)).items():
            if knob.omit_default and name in out and out[name] == field.default:
                del out[name]
        return out

    def replace(self, **changes: Any) -> Self:
        """A copy with `changes`, validated like a new one."""
        return type(self)(**{**_fields_of(self), **changes})


def _fields_of(options: BaseModel) -> dict[str, Any]:
    return {name: getattr(options, name) for name in type(options).model_fields}


def _knob_error(exc: ValidationError) -> KnobError:
    """The first problem of `exc` as a KnobError (a KnobError raised by a validator as is)."""
    first = exc.errors(include_url=False)[0]
    cause = (first.get("ctx") or {}).get("error")
    if isinstance(cause, KnobError):
        return cause
    loc = [str(p) for p in first["loc"]]
    if not loc:
        return KnobError(_escape(str(cause or first["msg"])), ())
    field = loc[0]
    where = field + "".join(f".{p}" for p in loc[1:])
    problem = _wording(first)
    return KnobError("{" + field + "}" + _escape(where[len(field) :]) + ": " + problem, (field,))


def _wording(error: Mapping[str, Any]) -> str:
    """pydantic's problem in the project's words: 'expected at least 1, got 0'."""
    kind, ctx, value = error["type"], error.get("ctx") or {}, error.get("input")
    bounds = {
        "greater_than_equal": ("at least", "ge"),
        "greater_than": ("above", "gt"),
        "less_than_equal": ("at most", "le"),
        "less_than": ("below", "lt"),
    }
    if kind in bounds:
        word, key = bounds[kind]
        return _escape(f"expected {word} {ctx[key]}, got {value!r}")
    if kind == "extra_forbidden":
        return "unknown field"
    kinds = {
        "int_type": "a whole number",
        "float_type": "a number",
        "bool_type": "true or false",
        "string_type": "text",
    }
    if kind in kinds:
        return _escape(f"expected {kinds[kind]}, got {value!r}")
    if kind == "value_error":
        return _escape(str(ctx.get("error", error["msg"])))
    return _escape(f"{error['msg']}, got {value!r}")


# --- reading the fields --------------------------------------------------------------------


def knob_of(field: FieldInfo) -> Knob | None:
    """The field's `Knob`, or None for a field users do not set."""
    for item in field.metadata:
        if isinstance(item, Knob):
            return item
    return None


def knob_fields(model: type[BaseModel]) -> dict[str, tuple[FieldInfo, Knob]]:
    """Every knob of `model` by field name, in definition order."""
    out: dict[str, tuple[FieldInfo, Knob]] = {}
    for name, field in model.model_fields.items():
        knob = knob_of(field)
        if knob is not None:
            out[name] = (field, knob)
    return out


def axis_fields(model: type[BaseModel]) -> tuple[str, ...]:
    """The fields a sweep grid may list several values of (its axes, by field name)."""
    return tuple(name for name, (_, knob) in knob_fields(model).items() if knob.axis)


def as_flag(field: str) -> str:
    """A field's flag by the rule every knob follows: `max_calls` is `--max-calls`."""
    return "--" + field.replace("_", "-")


def flag_names(model: type[BaseModel]) -> dict[str, str]:
    """Each knob's flag by field name."""
    return {name: knob.flag for name, (_, knob) in knob_fields(model).items()}


def _bound(field: FieldInfo, kind: type, attribute: str) -> Any:
    for item in field.metadata:
        if isinstance(item, kind):
            return getattr(item, attribute)
    return None


def _base_type(field: FieldInfo) -> type:
    """int, float, str or bool: the field's type without None."""
    args = [a for a in typing.get_args(field.annotation) if a is not type(None)]
    base = args[0] if args else field.annotation
    return base if isinstance(base, type) else str


def value_type(field: FieldInfo, name: str, off: Any = None) -> Callable[[str], Any]:
    """An argparse `type=` for the field: its kind of number within its bounds, `off` too (the
    shared `argtypes` parsers, so every flag words a bad value alike)."""
    base = _base_type(field)
    low = _bound(field, annotated_types.Ge, "ge")
    high = _bound(field, annotated_types.Le, "le")
    if isinstance(off, int | float) and low is not None and off < low:
        low = off  # "--prune 0" is no pruning: the flag takes it, the field holds None
    if base is int and low is not None:
        return int_at_least(low, name) if high is None else int_between(low, high, name)
    if base is float and low is not None and high is not None:
        return float_between(low, high, name)
    return base


# --- command-line flags --------------------------------------------------------------------

K = TypeVar("K", bound=Knobs)


def flag_value(knob: Knob, value: Any) -> Any:
    """A field's value as its flag writes it (None as the knob's `off`)."""
    return knob.off if value is None and knob.off is not None else value


def field_value(knob: Knob, value: Any) -> Any:
    """A flag's (or a grid's) value as the field holds it (`off` as None)."""
    return None if knob.off is not None and value == knob.off else value


def add_flags(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    defaults: BaseModel,
    helps: Mapping[str, str] | None = None,
) -> None:
    """Add a flag per knob of `defaults`' model to `parser`, each defaulting to its value
    there (a task's defaults may differ from the model's); `helps` replaces a field's help on
    this command (a default that only the command knows)."""
    for name, (field, knob) in knob_fields(type(defaults)).items():
        default = flag_value(knob, getattr(defaults, name))
        text = (helps or {}).get(name, knob.help)
        dest = knob.dest
        if _base_type(field) is bool:
            action = argparse.BooleanOptionalAction if default else "store_true"
            parser.add_argument(knob.flag, dest=dest, action=action, default=default, help=text)
            continue
        allowed = knob.allowed()
        if allowed is not None:
            parser.add_argument(knob.flag, dest=dest, choices=allowed, default=default, help=text)
            continue
        parser.add_argument(
            knob.flag,
            dest=dest,
            type=value_type(field, knob.flag.lstrip("-"), knob.off),
            default=default,
            metavar=knob.metavar,
            help=text,
        )


def from_flags(defaults: K, args: argparse.Namespace) -> K:
    """The options that parsed flags (`add_flags`) give over `defaults`; a bad combination is
    an InputError naming the flags."""
    model = type(defaults)
    changes = {
        name: field_value(knob, getattr(args, knob.dest))
        for name, (_, knob) in knob_fields(model).items()
        if hasattr(args, knob.dest)
    }
    flags = flag_names(model)
    try:
        return defaults.replace(**changes)
    except KnobError as exc:
        raise InputError(exc.render(lambda f: flags.get(f, f))) from None


def changed_flags(defaults: BaseModel, chosen: BaseModel) -> Iterator[str]:
    """The knobs (field names) whose value in `chosen` differs from `defaults`."""
    for name in knob_fields(type(defaults)):
        if getattr(chosen, name) != getattr(defaults, name):
            yield name
