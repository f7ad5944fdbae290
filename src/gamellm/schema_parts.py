"""Small builders for the JSON Schemas of gamellm's file formats (draft 2020-12).

Each format's schema is built next to the code that reads or writes it, from that code's own
dataclasses and constants; this module holds what they share: the document frame (`$schema`,
`$id`, title, description), a field with its title and description, and the translation of a
dataclass's type hints into JSON types. A dataclass field without a written description (or a
description of a field that no longer exists) is an error when the schema is built, so a new
field cannot slip into a format undocumented.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Collection, Mapping, Sequence
from typing import Any

DRAFT = "https://json-schema.org/draft/2020-12/schema"
ID_PREFIX = "gamellm:"

Schema = dict[str, Any]


def document(name: str, title: str, description: str, body: Mapping[str, Any]) -> Schema:
    """A whole schema: the draft, `$id` `gamellm:<name>`, title and description, then `body`."""
    head = {"$schema": DRAFT, "$id": ID_PREFIX + name, "title": title, "description": description}
    return {**head, **body}


def described(title: str, description: str, schema: Mapping[str, Any] | None = None) -> Schema:
    """One field's schema with its title and description in front."""
    return {"title": title, "description": description, **(schema or {})}


def nullable(schema: Mapping[str, Any]) -> Schema:
    """`schema` or JSON null (what a file holds where the code writes None)."""
    out = dict(schema)
    kind = out.get("type")
    if isinstance(kind, str) and "enum" not in out and "const" not in out:
        out["type"] = [kind, "null"]
        return out
    if isinstance(kind, list) and "enum" not in out and "const" not in out:
        out["type"] = [*kind, "null"] if "null" not in kind else kind
        return out
    head: Schema = {k: out.pop(k) for k in ("title", "description", "default") if k in out}
    return {**head, "anyOf": [out, {"type": "null"}]}


_SIMPLE: dict[Any, Schema] = {
    str: {"type": "string"},
    bool: {"type": "boolean"},
    int: {"type": "integer"},
    float: {"type": "number"},
    type(None): {"type": "null"},
    Any: {},
}


def json_type(hint: Any) -> Schema:
    """The JSON Schema of a Python type hint (str, int, float, bool, None, unions, lists,
    tuples, dicts with string keys, Any); TypeError for anything else, e.g. a nested dataclass,
    which the caller describes itself."""
    if hint in _SIMPLE:
        return dict(_SIMPLE[hint])
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        others = [a for a in args if a is not type(None)]
        inner = (
            json_type(others[0]) if len(others) == 1 else {"anyOf": [json_type(a) for a in others]}
        )
        return nullable(inner) if len(others) < len(args) else inner
    if origin in (list, Sequence, Collection):
        return {"type": "array", "items": json_type(args[0])} if args else {"type": "array"}
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return {"type": "array", "items": json_type(args[0])}
        return {
            "type": "array",
            "prefixItems": [json_type(a) for a in args],
            "minItems": len(args),
            "maxItems": len(args),
        }
    if origin in (dict, Mapping):
        value = json_type(args[1]) if args else {}
        return {"type": "object", "additionalProperties": value} if value else {"type": "object"}
    raise TypeError(f"no JSON type for {hint!r}: describe this field's schema explicitly")


def check_described(names: Collection[str], descriptions: Mapping[str, Any], where: str) -> None:
    """ValueError unless `descriptions` covers exactly `names` (none missing, none stale)."""
    missing = [n for n in names if n not in descriptions]
    stale = [n for n in descriptions if n not in names]
    if missing or stale:
        raise ValueError(
            f"{where}: fields without a description: {missing or 'none'}; "
            f"descriptions of unknown fields: {stale or 'none'}"
        )


def _json_default(f: dataclasses.Field[Any]) -> tuple[bool, Any]:
    """(True, value) when the field has a plain JSON default worth showing."""
    if f.default is dataclasses.MISSING:
        return False, None
    value = f.default
    if value is None or isinstance(value, bool | int | float | str):
        return True, value
    return False, None


def dataclass_properties(
    cls: type,
    descriptions: Mapping[str, str],
    *,
    names: Sequence[str] | None = None,
    schemas: Mapping[str, Mapping[str, Any]] | None = None,
    defaults: bool = True,
) -> dict[str, Schema]:
    """The `properties` of a dataclass's fields (`names`, default all, in that order).

    Types come from the type hints unless `schemas` gives a field's schema; the default shows
    the dataclass default; `descriptions` must describe exactly these fields.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    chosen = list(names) if names is not None else list(fields)
    unknown = [n for n in chosen if n not in fields]
    if unknown:
        raise ValueError(f"{cls.__name__}: no such fields: {unknown}")
    check_described(chosen, descriptions, cls.__name__)
    hints = typing.get_type_hints(cls)
    extra = schemas or {}
    out: dict[str, Schema] = {}
    for name in chosen:
        schema = dict(extra[name]) if name in extra else json_type(hints[name])
        prop = described(name, descriptions[name], schema)
        has_default, value = _json_default(fields[name])
        if defaults and has_default and "default" not in prop:
            prop["default"] = value
        out[name] = prop
    return out


def required_fields(cls: type, names: Sequence[str] | None = None) -> list[str]:
    """The fields of `cls` (among `names`) that have no default: what a reader cannot miss."""
    chosen = set(names) if names is not None else None
    return [
        f.name
        for f in dataclasses.fields(cls)
        if f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
        and (chosen is None or f.name in chosen)
    ]


def walk(schema: Any, path: str = "#") -> list[tuple[str, Schema]]:
    """Every subschema of `schema` that is an object, with its JSON pointer-like path."""
    found: list[tuple[str, Schema]] = []
    if isinstance(schema, dict):
        found.append((path, schema))
        for key, value in schema.items():
            if key in ("properties", "$defs", "patternProperties"):
                for name, sub in value.items():
                    found.extend(walk(sub, f"{path}/{key}/{name}"))
            elif key in ("items", "additionalProperties", "not", "if", "then", "else"):
                found.extend(walk(value, f"{path}/{key}"))
            elif key in ("anyOf", "oneOf", "allOf", "prefixItems"):
                for i, sub in enumerate(value):
                    found.extend(walk(sub, f"{path}/{key}/{i}"))
    return found
