"""gamellm.tasks: the task plug-ins, one package each (Stop-the-Poacher, household transport).

A task imports the core layers (games, llm, design, planners, harness) and never another task;
the core never imports a task. Tasks are found by name through `gamellm.harness.registry`
(package entry points under `gamellm.tasks`).
"""

from __future__ import annotations

BUILTIN_TASKS: dict[str, str] = {
    "poacher": "gamellm.tasks.poacher.task:TASK",
    "transport": "gamellm.tasks.transport.task:TASK",
}
