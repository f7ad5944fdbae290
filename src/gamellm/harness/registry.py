"""Which tasks exist: registered in this process, declared as package entry points, or named in
$GAMELLM_TASKS.

A task is found by name. Packages declare tasks under the entry-point group `gamellm.tasks`
(`poacher = "gamellm.tasks.poacher.task:TASK"`); `GAMELLM_TASKS` adds `name=module:attribute`
entries (comma-separated) without installing anything, e.g. a task that lives in a test suite;
`register_task` adds an instance in-process. Worker processes find a task again by its import
path, so a task must be importable as `module:attribute`.
"""

from __future__ import annotations

import importlib
import os
from importlib.metadata import entry_points
from typing import Any

from gamellm.errors import InputError
from gamellm.harness.task import Task

ENTRY_POINT_GROUP = "gamellm.tasks"
ENV_VAR = "GAMELLM_TASKS"

_paths: dict[str, str] = {}
_loaded: dict[str, Task] = {}


def register_path(name: str, path: str) -> None:
    """Make the task at import path `module:attribute` known as `name` (first one wins)."""
    _paths.setdefault(name, path)


def register_task(task: Task, path: str | None = None) -> None:
    """Register a task instance in this process (`path` lets worker processes import it)."""
    _loaded[task.name] = task
    if path is not None:
        _paths[task.name] = path


def env_problems() -> list[str]:
    """The entries of $GAMELLM_TASKS that are not `name=module:attribute` (they are skipped)."""
    problems = []
    for entry in os.environ.get(ENV_VAR, "").split(","):
        name, sep, path = entry.strip().partition("=")
        if entry.strip() and not (sep and name.strip() and path.strip()):
            problems.append(f"${ENV_VAR}: {entry.strip()!r} is not name=module:attribute; skipped")
    return problems


def _discover() -> dict[str, str]:
    found: dict[str, str] = {}
    for entry in os.environ.get(ENV_VAR, "").split(","):
        name, sep, path = entry.strip().partition("=")
        if sep and name.strip() and path.strip():
            found[name.strip()] = path.strip()
    for point in entry_points(group=ENTRY_POINT_GROUP):
        found.setdefault(point.name, point.value)
    for name, path in _paths.items():
        found.setdefault(name, path)
    return found


def task_names() -> list[str]:
    """Every known task name, sorted."""
    return sorted(set(_discover()) | set(_loaded))


def import_path(name: str) -> str | None:
    """The `module:attribute` a task was found at (None for one registered only in-process)."""
    return _discover().get(name)


def import_object(path: str) -> Any:
    """The object at import path `module:attribute` (InputError if it cannot be imported)."""
    module, _, attribute = path.partition(":")
    try:
        obj: Any = importlib.import_module(module)
        for part in attribute.split("."):
            obj = getattr(obj, part)
    except Exception as exc:  # a plug-in's import can fail in any way; name it, do not crash
        raise InputError(f"task {path!r}: cannot import it ({type(exc).__name__}: {exc})") from None
    return obj


def get_task(name: str) -> Task:
    """The task called `name` (InputError naming the known ones otherwise)."""
    if name in _loaded:
        return _loaded[name]
    path = _discover().get(name)
    if path is None:
        known = ", ".join(task_names()) or "none"
        raise InputError(f"task: unknown task {name!r} (known: {known})")
    task = import_object(path)
    if not isinstance(task, Task):
        raise InputError(f"task {path!r}: not a gamellm Task ({type(task).__name__})")
    _loaded[name] = task
    return task
