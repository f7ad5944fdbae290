"""Which tasks exist: registered in this process, or declared as plug-ins.

A task is found by name. It is declared the way every plug-in is (`gamellm.plugins`): an entry
point of the group `gamellm.tasks` (`poacher = "gamellm.tasks.poacher.task:TASK"`), or an entry
`name=module:attribute` of $GAMELLM_TASKS (comma-separated) without installing anything, e.g. a
task that lives in a test suite; `register_task` adds an instance in-process. Worker processes
find a task again by its import path, so a task must be importable as `module:attribute`.
"""

from __future__ import annotations

from gamellm.errors import InputError
from gamellm.harness.task import Task
from gamellm.plugins import PluginKind, import_object

KIND = PluginKind("task", group="gamellm.tasks", env_var="GAMELLM_TASKS")
ENTRY_POINT_GROUP = KIND.group
ENV_VAR = KIND.env_var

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
    return KIND.problems()


def _discover() -> dict[str, str]:
    found = KIND.declared()
    for name, path in _paths.items():
        found.setdefault(name, path)
    return found


def task_names() -> list[str]:
    """Every known task name, sorted."""
    return sorted(set(_discover()) | set(_loaded))


def get_task(name: str) -> Task:
    """The task called `name` (InputError naming the known ones otherwise)."""
    if name in _loaded:
        return _loaded[name]
    path = _discover().get(name)
    if path is None:
        known = ", ".join(task_names()) or "none"
        raise InputError(f"task: unknown task {name!r} (known: {known})")
    task = import_object(path, f"task {name}")
    if not isinstance(task, Task):
        raise InputError(f"task {name}: {path} is a {type(task).__name__}, not a gamellm Task")
    _loaded[name] = task
    return task
