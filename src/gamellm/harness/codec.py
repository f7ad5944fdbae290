"""Observations as JSON and back, for the decision banks: one rule for every dataclass.

`to_data(obj)` turns a (frozen) dataclass of numbers, strings, tuples, dicts, numpy arrays and
nested dataclasses into plain JSON values; `from_data(cls, data)` rebuilds it from its type
hints, so a task whose observation is such a dataclass needs no code of its own. Floats are
rounded to `digits` decimals (a bank stores the rounded observation, and everything it holds is
computed from that one). A value that does not fit its declared type is a ValueError naming
the field.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Mapping
from typing import Any

import numpy as np

DIGITS = 4


def _round(value: Any, digits: int) -> Any:
    if isinstance(value, float):
        return round(value, digits)
    if isinstance(value, list):
        return [_round(v, digits) for v in value]
    return value


def to_data(obj: Any, digits: int = DIGITS) -> Any:
    """`obj` as plain JSON values (dataclasses as objects of their fields)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_data(getattr(obj, f.name), digits) for f in dataclasses.fields(obj)}
    if isinstance(obj, np.ndarray):
        return _round(obj.tolist(), digits)
    if isinstance(obj, np.generic):
        return to_data(obj.item(), digits)
    if isinstance(obj, tuple | list):
        return [to_data(v, digits) for v in obj]
    if isinstance(obj, Mapping):
        return {str(k): to_data(v, digits) for k, v in obj.items()}
    if isinstance(obj, float):
        return round(obj, digits)
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    raise TypeError(f"to_data: cannot store a {type(obj).__name__}")


def from_data(cls: Any, data: Any, where: str = "observation") -> Any:
    """Rebuild a value of type `cls` from `to_data`'s output (ValueError naming the field)."""
    origin = typing.get_origin(cls)
    if cls is Any:
        return data
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(cls)
        if data is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return from_data(arg, data, where)
            except (TypeError, ValueError) as exc:
                errors.append(str(exc))
        raise ValueError(errors[0] if errors else f"{where}: unexpected null")
    if cls is np.ndarray:
        if not isinstance(data, list):
            raise ValueError(f"{where}: expected an array, got {type(data).__name__}")
        return np.asarray(data)
    if dataclasses.is_dataclass(cls):
        if not isinstance(data, dict):
            raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
        hints = typing.get_type_hints(cls)
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        unknown = sorted(set(data) - set(fields))
        if unknown:
            raise ValueError(f"{where}: unknown key {unknown[0]!r}")
        values = {
            name: from_data(hints[name], data[name], f"{where}.{name}")
            for name in fields
            if name in data
        }
        try:
            return typing.cast(Any, cls)(**values)
        except TypeError as exc:
            raise ValueError(f"{where}: {exc}") from None
    if origin is tuple:
        args = typing.get_args(cls)
        if not isinstance(data, list):
            raise ValueError(f"{where}: expected a list, got {type(data).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_data(args[0], v, f"{where}[{i}]") for i, v in enumerate(data))
        if len(args) != len(data):
            raise ValueError(f"{where}: expected {len(args)} entries, got {len(data)}")
        pairs = enumerate(zip(args, data, strict=True))
        return tuple(from_data(a, v, f"{where}[{i}]") for i, (a, v) in pairs)
    if origin in (dict, Mapping) or cls is dict:
        if not isinstance(data, dict):
            raise ValueError(f"{where}: expected an object, got {type(data).__name__}")
        args = typing.get_args(cls)
        inner = args[1] if len(args) == 2 else Any
        return {k: from_data(inner, v, f"{where}.{k}") for k, v in data.items()}
    if origin is list:
        (inner,) = typing.get_args(cls) or (Any,)
        if not isinstance(data, list):
            raise ValueError(f"{where}: expected a list, got {type(data).__name__}")
        return [from_data(inner, v, f"{where}[{i}]") for i, v in enumerate(data)]
    if cls is float:
        if isinstance(data, bool) or not isinstance(data, int | float):
            raise ValueError(f"{where}: expected a number, got {data!r}")
        return float(data)
    if cls is int or cls is bool or cls is str:
        if type(data) is not cls:
            raise ValueError(f"{where}: expected {cls.__name__}, got {data!r}")
        return data
    raise TypeError(f"from_data: {where} has a type it cannot rebuild ({cls!r})")
