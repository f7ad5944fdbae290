"""User files (YAML, JSON) to data, with one kind of error for every file kind: what was read,
the problem, and where.

Both readers refuse a key written twice in one mapping (the YAML and JSON libraries keep the
last one silently, so a mistyped copy would change a run without a word) and numbers too long
to convert.
"""

from __future__ import annotations

import json
from typing import Any

import yaml
from yaml.constructor import ConstructorError

from gamellm.errors import InputError

_MERGE_TAGS = frozenset({"tag:yaml.org,2002:merge", "tag:yaml.org,2002:value"})


class UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses a key written twice in one mapping."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag in _MERGE_TAGS:  # `<<: *base` is folded in by SafeLoader below
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                repeated = key in seen
            except TypeError:  # an unhashable key: SafeLoader reports it below
                break
            if repeated:
                raise ConstructorError(
                    problem=f"the key {key!r} is written twice", problem_mark=key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_yaml(text: str, where: str, loader: type[yaml.SafeLoader] = UniqueKeyLoader) -> Any:
    """The data in YAML `text` (safe types only). A syntax error, a repeated key or an
    unreadable number becomes an InputError "`where`: not valid YAML (problem at line L, column
    C)", so a user sees the file, not a traceback; `loader` may be a stricter subclass."""
    try:
        return yaml.load(text, Loader=loader)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or "syntax error"
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise InputError(f"{where}: not valid YAML ({problem}{at})") from None
    except InputError:  # a stricter loader's own refusal, already worded
        raise
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise InputError(f"{where}: not valid YAML ({exc})") from None
    except RecursionError:
        raise InputError(f"{where}: not valid YAML (nested too deeply)") from None


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"the key {key!r} is written twice")
        out[key] = value
    return out


def load_json(text: str, where: str) -> Any:
    """The data in JSON `text`; a syntax error, a repeated key or an unreadable number becomes
    an InputError "`where`: not valid JSON (problem)", with the line and column of a syntax
    error."""
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"{where}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    except ValueError as exc:  # a repeated key, or an integer too long to convert
        raise InputError(f"{where}: not valid JSON ({exc})") from None
    except RecursionError:
        raise InputError(f"{where}: not valid JSON (nested too deeply)") from None


def _record_positions(node: yaml.Node, path: tuple[str | int, ...], out: dict[Any, Any]) -> None:
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            if key_node.tag in _MERGE_TAGS or not isinstance(key_node, yaml.ScalarNode):
                continue
            here = (*path, key_node.value)
            out.setdefault(here, (key_node.start_mark.line + 1, key_node.start_mark.column + 1))
            _record_positions(value_node, here, out)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            here = (*path, index)
            out.setdefault(here, (item.start_mark.line + 1, item.start_mark.column + 1))
            _record_positions(item, here, out)


def positions_of(text: str) -> dict[tuple[str | int, ...], tuple[int, int]]:
    """Where each key and list item of YAML or JSON `text` starts: its key path to (line,
    column), 1-based, for error messages. Empty when the text does not compose (the loader
    reports that itself)."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except (yaml.YAMLError, ValueError, RecursionError):
        return {}
    out: dict[tuple[str | int, ...], tuple[int, int]] = {}
    if root is not None:
        _record_positions(root, (), out)
    return out
