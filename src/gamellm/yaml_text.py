"""YAML text to data, with one error for every file kind: what was read, the problem, and where."""

from __future__ import annotations

from typing import Any

import yaml

from gamellm.errors import InputError


def load_yaml(text: str, where: str, loader: type[yaml.SafeLoader] = yaml.SafeLoader) -> Any:
    """The data in YAML `text` (safe types only). A syntax error becomes an InputError
    "`where`: not valid YAML (problem at line L, column C)", so a user sees the file, not a
    traceback; `loader` may be a stricter SafeLoader subclass."""
    try:
        return yaml.load(text, Loader=loader)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or "syntax error"
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise InputError(f"{where}: not valid YAML ({problem}{at})") from None
