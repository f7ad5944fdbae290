"""Finding a task plug-in: $GAMELLM_TASKS entries and entry points, by the rule every plug-in
kind shares (`gamellm.plugins`), and what a wrong entry says."""

from __future__ import annotations

from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

import gamellm.plugins
from cli_run import run_cli
from gamellm.errors import InputError
from gamellm.harness import registry

TINY = Path(__file__).resolve().parents[1] / "tasks" / "tiny"


@pytest.fixture
def fresh(monkeypatch: pytest.MonkeyPatch) -> pytest.MonkeyPatch:
    """An empty in-process registry, the tiny task importable, no task in the environment."""
    monkeypatch.syspath_prepend(str(TINY))
    monkeypatch.delenv("GAMELLM_TASKS", raising=False)
    monkeypatch.setattr(registry, "_paths", {})
    monkeypatch.setattr(registry, "_loaded", {})
    return monkeypatch


def test_a_task_named_in_the_environment_is_found_by_name(fresh: pytest.MonkeyPatch):
    fresh.setenv("GAMELLM_TASKS", " rendezvous = rendezvous_task:TASK ")
    assert "rendezvous" in registry.task_names()
    assert registry.get_task("rendezvous").name == "rendezvous"
    assert registry.env_problems() == []


def test_a_task_declared_as_an_entry_point_is_found_and_the_environment_wins(
    fresh: pytest.MonkeyPatch,
):
    points = [
        EntryPoint("meeting", "rendezvous_task:TASK", "gamellm.tasks"),
        EntryPoint("rendezvous", "nowhere:TASK", "gamellm.tasks"),
        EntryPoint("egalitarian", "egalitarian_concept:EGALITARIAN", "gamellm.concepts"),
    ]
    fresh.setattr(
        gamellm.plugins, "entry_points", lambda group: [p for p in points if p.group == group]
    )
    assert registry.task_names() == ["meeting", "rendezvous"]
    assert registry.get_task("meeting").name == "rendezvous"
    with pytest.raises(InputError, match="task rendezvous: cannot import nowhere:TASK"):
        registry.get_task("rendezvous")
    fresh.setattr(registry, "_loaded", {})
    fresh.setenv("GAMELLM_TASKS", "rendezvous=rendezvous_task:TASK")
    assert registry.get_task("rendezvous").name == "rendezvous"


def test_an_entry_in_the_bare_module_attribute_form_shows_the_form_to_write(
    fresh: pytest.MonkeyPatch,
):
    fresh.setenv("GAMELLM_TASKS", "rendezvous_task:TASK, tasks=json, =x:y")
    assert "rendezvous" not in registry.task_names()
    assert registry.env_problems() == [
        "$GAMELLM_TASKS: 'rendezvous_task:TASK' is not name=module:attribute; skipped "
        "(write rendezvous=rendezvous_task:TASK)",
        "$GAMELLM_TASKS: 'tasks=json' is not name=module:attribute; skipped "
        "(write name=module:attribute, e.g. mine=mypkg.tasks:MINE)",
        "$GAMELLM_TASKS: '=x:y' is not name=module:attribute; skipped "
        "(write name=module:attribute, e.g. mine=mypkg.tasks:MINE)",
    ]


def test_an_object_that_is_not_a_task_is_named(fresh: pytest.MonkeyPatch):
    fresh.setenv("GAMELLM_TASKS", "dumps=json:dumps")
    with pytest.raises(
        InputError, match="task dumps: json:dumps is a function, not a gamellm Task"
    ):
        registry.get_task("dumps")


def test_the_cli_warns_in_one_line_about_an_old_form_entry_and_runs_on(capfd):
    env = {"GAMELLM_TASKS": "rendezvous_task:TASK", "PYTHONPATH": str(TINY)}
    with pytest.MonkeyPatch.context() as patch:
        patch.syspath_prepend(str(TINY))
        done = run_cli(["--version"], capfd, env=env)
    assert done.returncode == 0
    assert done.stderr.count("\n") == 1, done.stderr
    assert "write rendezvous=rendezvous_task:TASK" in done.stderr
