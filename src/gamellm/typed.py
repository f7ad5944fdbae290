"""The base of every typed file format: strict pydantic models and one error wording for them.

Every format gamellm reads or writes (game file, scenario, sweep file, run folder records, ...)
is one `Strict` model beside the code that owns it. Its JSON Schema, its reader's checks and its
writer's shape all come from that model, so they cannot disagree. `parse` turns a validation
failure into one `InputError` line that names the file, the key path, the problem, and the line
and column where the YAML reader recorded them; an unknown key is named with the closest known
one ("unknown key 'horizn' (did you mean 'horizon'?)"); data that fits another registered format
better is named as that kind of file.
"""

from __future__ import annotations

import ast
import difflib
import functools
import inspect
import sys
import types
import typing
from collections.abc import Iterator, Mapping, Sequence
from typing import Annotated, Any, Self, TypeVar

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    GetCoreSchemaHandler,
    GetJsonSchemaHandler,
    RootModel,
    TypeAdapter,
    ValidationError,
    model_validator,
)
from pydantic.json_schema import GenerateJsonSchema, JsonSchemaValue, SkipJsonSchema
from pydantic_core import CoreSchema, core_schema

from gamellm.errors import InputError

DRAFT = "https://json-schema.org/draft/2020-12/schema"
ID_PREFIX = "gamellm:"

Path = tuple[str | int, ...]
Positions = Mapping[Path, tuple[int, int]]
"""Where each key (or list item) of a read file sits: its path to (line, column), 1-based."""

M = TypeVar("M", bound=BaseModel)


@functools.cache
def _attribute_docstrings(filename: str) -> dict[str, dict[str, str]]:
    """For each class of a source file (by qualified name), the docstring under each annotated
    attribute, read once per file (pydantic's own `use_attribute_docstrings` walks the import
    frames for every class, at every import of the package)."""
    try:
        with open(filename, encoding="utf-8") as handle:
            tree = ast.parse(handle.read())
    except (OSError, SyntaxError, ValueError):
        return {}
    found: dict[str, dict[str, str]] = {}

    def visit(body: list[ast.stmt], prefix: str) -> None:
        for node in body:
            if not isinstance(node, ast.ClassDef):
                continue
            name = prefix + node.name
            docs: dict[str, str] = {}
            for first, second in zip(node.body, node.body[1:], strict=False):
                if (
                    isinstance(first, ast.AnnAssign)
                    and isinstance(first.target, ast.Name)
                    and isinstance(second, ast.Expr)
                    and isinstance(second.value, ast.Constant)
                    and isinstance(second.value.value, str)
                ):
                    docs[first.target.id] = inspect.cleandoc(second.value.value)
            found[name] = docs
            visit(node.body, name + ".")

    visit(tree.body, "")
    return found


def describe_fields(model: type[BaseModel]) -> None:
    """Give each field of `model` without a description the docstring written under it."""
    module = sys.modules.get(model.__module__)
    filename = getattr(module, "__file__", None)
    if not filename or "<" in model.__qualname__:
        return
    docs = _attribute_docstrings(filename).get(model.__qualname__, {})
    for name, field in model.model_fields.items():
        if field.description is None and name in docs:
            field.description = docs[name]


class Strict(BaseModel):
    """A file format's model: unknown keys are errors, values are not coerced across kinds
    (use the types below), and each field's docstring is its description in the schema."""

    model_config = ConfigDict(
        extra="forbid",
        populate_by_name=False,
        validate_default=False,
        # built on first use, after `__pydantic_init_subclass__` has described the fields
        defer_build=True,
    )

    @classmethod
    def __pydantic_init_subclass__(cls, **kwargs: Any) -> None:
        super().__pydantic_init_subclass__(**kwargs)
        describe_fields(cls)
        if not cls.model_config.get("defer_build"):  # built already: again, with descriptions
            cls.model_rebuild(force=True)

    @model_validator(mode="after")
    def _no_null_where_omitted(self) -> Self:
        for name in self.model_fields_set:
            field = type(self).model_fields.get(name)  # None: an extra key of an open model
            if field is not None and getattr(self, name) is None and _omitted_in(field.annotation):
                raise Problem((name,), "expected a value, got null (leave the key out instead)")
        return self


Omitted = SkipJsonSchema[None]
"""`X | Omitted = None`: a key that may be left out but not written as null (the published
schema has no null either)."""


def _omitted_in(hint: Any) -> bool:
    for arg in typing.get_args(hint):
        if typing.get_origin(arg) is typing.Annotated and any(
            isinstance(m, typing.cast(type, SkipJsonSchema))
            for m in getattr(arg, "__metadata__", ())
        ):
            return True
    return False


def _whole(value: Any) -> Any:
    """A float that is a whole number (`3.0`) as that integer; anything else as it is."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
"""A finite number as a file writes it: an integer or a decimal, never text or true/false."""
Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
"""A finite number above 0."""
Whole = Annotated[int, BeforeValidator(_whole), Field(strict=True)]
"""An integer (a decimal with nothing after the point, `3.0`, counts), never true/false."""
Text = Annotated[str, Field(strict=True)]
"""A string, never a number read as its text."""
Name = Annotated[str, Field(strict=True, pattern=r"\S")]
"""A string with at least one non-blank character."""


class Problem(ValueError):
    """A model validator's finding at `path` below the value it checks (so the error names
    `players[1].name`, with its line and column, not just the model it was raised in)."""

    def __init__(self, path: Sequence[str | int], text: str) -> None:
        super().__init__(text)
        self.path = tuple(path)
        self.text = text


class Format(typing.NamedTuple):
    """One registered file format: its model, its kind in words, and its `gamellm schema`
    summary."""

    name: str
    model: type[BaseModel]
    kind: str
    summary: str


_FORMATS: dict[str, Format] = {}


def register_format(name: str, model: type[BaseModel], kind: str, summary: str) -> None:
    """Make `model` the format `name` ("a game file" is its `kind`): `gamellm schema NAME`
    shows it, and `parse` can say that data of this kind was given where another was
    expected. Registering the same name twice with another model is a programming error."""
    known = _FORMATS.get(name)
    if known is not None and known.model is not model:
        raise ValueError(f"format {name!r} is already registered to {known.model.__name__}")
    _FORMATS[name] = Format(name, model, kind, summary)


def formats() -> dict[str, Format]:
    """Every registered format by name, in registration order."""
    return dict(_FORMATS)


class _Titled(GenerateJsonSchema):
    """Pydantic's schema generator with a title on every field, a field of a model type
    included (pydantic leaves those out, and the format pages list fields by title)."""

    def field_title_should_be_set(self, schema: Any) -> bool:
        return True


def json_schema(model: type[BaseModel], name: str, title: str, description: str) -> dict[str, Any]:
    """The published JSON Schema (draft 2020-12) of `model`: `$schema`, `$id` `gamellm:<name>`,
    title and description in front of what pydantic generates."""
    body = model.model_json_schema(mode="validation", schema_generator=_Titled)
    body.pop("title", None)
    body.pop("description", None)
    head = {"$schema": DRAFT, "$id": ID_PREFIX + name, "title": title, "description": description}
    return {**head, **body}


def schema_of(name: str) -> dict[str, Any]:
    """The published schema of the registered format `name`: its model's title (the model's
    `title` setting, else the class name) and docstring head the document."""
    model = _FORMATS[name].model
    body = model.model_json_schema(mode="validation", schema_generator=_Titled)
    title = str(model.model_config.get("title") or body.get("title") or model.__name__)
    return json_schema(model, name, title, str(body.get("description", "")))


def parse(
    model: type[M],
    data: Any,
    where: str,
    *,
    positions: Positions | None = None,
    kind: str | None = None,
) -> M:
    """`data` as a `model`, or an InputError that says where and what is wrong.

    `where` names the file (or the flag) the data came from; `positions` (from
    `readers.positions_of`) adds the line and column; `kind` ("a scenario") lets the
    error name a file of another registered kind given in its place.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InputError(explain(exc, model, data, where, positions=positions, kind=kind)) from None


def explain(
    exc: ValidationError,
    model: type[BaseModel],
    data: Any,
    where: str,
    *,
    positions: Positions | None = None,
    kind: str | None = None,
) -> str:
    """The one-line message for `exc`: the first problem (unknown keys before the rest, since
    a misspelt key usually causes the missing one), and how many more there are."""
    errors = exc.errors(include_url=False)
    other = _other_kind(model, data, kind) if kind is not None else None
    if other is not None:
        return f"{where}: this is {other}, not {kind}"
    errors = _past_union_branches([_with_problem_path(_in_data(e, data)) for e in errors])
    errors.sort(key=lambda e: (e["type"] != "extra_forbidden", len(e["loc"])))
    first = errors[0]
    message = f"{where}: {_problem(first, model, data)}"
    at = _position(tuple(first["loc"]), positions)
    if at is not None:
        message += f" (line {at[0]}, column {at[1]})"
    more = len({tuple(e["loc"]) for e in errors}) - 1  # the branches of a union count once
    if more > 0:
        message += f"; and {more} more problem{'s' if more > 1 else ''}"
    return message


_WRONG_CONTAINER = frozenset(
    {"dict_type", "list_type", "model_type", "tuple_type", "none_required"}
)


def _past_union_branches(errors: list[Any]) -> list[Any]:
    """`errors` without "not a mapping" (or list) at a path where another error shows that the
    value matched another branch of a union: that error is the real problem."""
    kept = []
    for error in errors:
        loc = tuple(error["loc"])
        deeper = any(
            tuple(other["loc"][: len(loc)]) == loc
            and (len(other["loc"]) > len(loc) or other["type"] not in _WRONG_CONTAINER)
            for other in errors
        )
        if not (error["type"] in _WRONG_CONTAINER and deeper):
            kept.append(error)
    return kept or errors


def _in_data(error: Any, data: Any) -> Any:
    """`error` with its path as keys and indices of `data`: the names pydantic gives the
    branches of a union (`list[str]`, `function-after[...]`) are left out; a missing key, the
    last part, stays."""
    loc = list(error["loc"])
    kept: list[Any] = []
    here = data
    for k, part in enumerate(loc):
        keyed = isinstance(here, Mapping) and part in here
        listed = isinstance(here, list | tuple) and isinstance(part, int) and 0 <= part < len(here)
        if keyed or listed:
            here = here[part]
        elif not (k == len(loc) - 1 and error["type"] == "missing"):
            continue
        kept.append(part)
    return {**error, "loc": tuple(kept)}


def _with_problem_path(error: Any) -> Any:
    """`error` with the path and text of a `Problem` it was raised with folded in."""
    found = (error.get("ctx") or {}).get("error")
    if not isinstance(found, Problem):
        return error
    return {**error, "loc": (*error["loc"], *found.path), "msg": found.text, "type": "problem"}


def dotted(loc: Sequence[str | int]) -> str:
    """A key path as people write it: `players[0].radius`."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _problem(error: Mapping[str, Any], model: type[BaseModel], data: Any) -> str:
    loc = [p for p in error["loc"] if isinstance(p, str | int)]
    kind = error["type"]
    if kind == "extra_forbidden" and loc:
        key = loc[-1]
        parent = dotted(loc[:-1])
        known = sorted(known_keys(model, loc[:-1], data))
        close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        inside = f" in {parent}" if parent else ""
        listed = f"; known keys: {', '.join(known)}" if not close and known else ""
        return f"unknown key {key!r}{inside}{hint}{listed}"
    if kind == "missing" and loc and isinstance(loc[-1], int):
        have = error.get("input")
        count = f" (got {len(have)})" if isinstance(have, list | tuple) else ""
        return f"{dotted(loc[:-1])}: too few items, item {loc[-1]} is missing{count}"
    if kind == "missing" and loc:
        parent = dotted(loc[:-1])
        inside = f" in {parent}" if parent else ""
        return f"missing key {loc[-1]!r}{inside}"
    ctx = error.get("ctx") or {}
    if kind in ("too_short", "too_long") and "actual_length" in ctx:
        bound = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        wanted = f"expected at {'least' if kind == 'too_short' else 'most'} {bound} item"
        wanted += f"{'s' if bound != 1 else ''}, got {ctx['actual_length']}"
        return f"{dotted(loc)}: {wanted}" if loc else wanted
    text = str(error["msg"])
    if text.startswith("Value error, "):
        text = text[len("Value error, ") :]
    if kind in ("model_type", "dict_type"):
        wanted = f"expected a mapping of keys to values, got {_kind_of(error.get('input'))}"
        return f"{dotted(loc)}: {wanted}" if loc else wanted
    quiet = kind.startswith("value_error") or kind in ("problem", "too_short", "too_long")
    got = "" if quiet else _got(error.get("input"))
    return f"{dotted(loc)}: {text}{got}" if loc else f"{text}{got}"


def _got(value: Any) -> str:
    if isinstance(value, dict | list):
        return f", got {_kind_of(value)}"
    text = repr(value)
    return f", got {text if len(text) <= 40 else text[:37] + '...'}"


def _kind_of(value: Any) -> str:
    names = {dict: "a mapping", list: "a list", str: "text", bool: "true/false", type(None): "null"}
    for cls, word in names.items():
        if isinstance(value, cls):
            return word
    return "a number" if isinstance(value, int | float) else type(value).__name__


def _position(loc: Path, positions: Positions | None) -> tuple[int, int] | None:
    if not positions:
        return None
    path = tuple(p for p in loc if isinstance(p, str | int))
    while path:
        if path in positions:
            return positions[path]
        path = path[:-1]
    return None


def _models_in(hint: Any) -> Iterator[type[BaseModel]]:
    """The models a type hint can hold directly (through unions and Annotated)."""
    if isinstance(hint, type) and issubclass(hint, RootModel):
        yield from _models_in(hint.model_fields["root"].annotation)
        return
    if isinstance(hint, type) and issubclass(hint, BaseModel):
        yield hint
        return
    origin = typing.get_origin(hint)
    if origin is typing.Annotated:
        yield from _models_in(typing.get_args(hint)[0])
    elif origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(hint):
            yield from _models_in(arg)


def _step(hint: Any, part: str | int) -> list[Any]:
    """The type hints one level below `hint` at key or index `part`."""
    found: list[Any] = []
    for candidate in _flatten(hint):
        if isinstance(candidate, type) and issubclass(candidate, RootModel):
            found.extend(_step(candidate.model_fields["root"].annotation, part))
            continue
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            if isinstance(part, str):
                for name, field in candidate.model_fields.items():
                    if part in (name, field.alias):
                        found.append(field.annotation)
            continue
        origin = typing.get_origin(candidate)
        args = typing.get_args(candidate)
        if origin in (list, tuple, Sequence) and args:
            if origin is tuple and len(args) > 1 and args[1] is not Ellipsis:
                if isinstance(part, int) and part < len(args):
                    found.append(args[part])
            else:
                found.append(args[0])
        elif origin in (dict, Mapping) and len(args) == 2:
            found.append(args[1])
    return found


def _flatten(hint: Any) -> list[Any]:
    origin = typing.get_origin(hint)
    if origin is typing.Annotated:
        return _flatten(typing.get_args(hint)[0])
    if origin in (typing.Union, types.UnionType):
        return [h for arg in typing.get_args(hint) for h in _flatten(arg)]
    return [hint]


def known_keys(model: type[BaseModel], loc: Sequence[str | int], data: Any = None) -> set[str]:
    """The keys the models reachable at `loc` below `model` accept (for "did you mean")."""
    hints: list[Any] = [model]
    for part in loc:
        hints = [h for hint in hints for h in _step(hint, part)]
    keys: set[str] = set()
    for hint in hints:
        for sub in (m for h in _flatten(hint) for m in _models_in(h)):
            keys.update(field.alias or name for name, field in sub.model_fields.items())
    return keys


def _required_keys(model: type[BaseModel]) -> set[str]:
    return {
        field.alias or name for name, field in model.model_fields.items() if field.is_required()
    }


def _other_kind(model: type[BaseModel], data: Any, kind: str) -> str | None:
    """The kind of another registered format that `data` fits at the top level (every key
    known, every required key there) when it does not fit `model` there."""
    if not isinstance(data, Mapping) or not data:
        return None
    mine = known_keys(model, ())
    if all(key in mine for key in data) and _required_keys(model) <= set(data):
        return None
    for fmt in _FORMATS.values():
        if fmt.model is model or fmt.kind == kind:
            continue
        if all(key in known_keys(fmt.model, ()) for key in data) and _required_keys(
            fmt.model
        ) <= set(data):
            return fmt.kind
    return None


class Record(Strict):
    """A file gamellm writes (a run folder's records): each field's schema title is its key, as
    the format pages list it."""

    model_config = ConfigDict(field_title_generator=lambda name, _info: name)


class Shaped:
    """`Annotated[dict[str, Any], Shaped(Model)]`: a mapping the code keeps reading and writing
    as a plain dict, whose keys and values must fit `Model` (a model or a pydantic dataclass;
    validated by it, and published as its schema)."""

    def __init__(self, model: type[Any]) -> None:
        self.adapter: TypeAdapter[Any] = TypeAdapter(model)

    def __get_pydantic_core_schema__(
        self, source: Any, handler: GetCoreSchemaHandler
    ) -> CoreSchema:
        return core_schema.no_info_after_validator_function(self._fits, handler(source))

    def _fits(self, value: Any) -> Any:
        self.adapter.validate_python(value)
        return value

    def __get_pydantic_json_schema__(
        self, schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        return handler(self.adapter.core_schema)
