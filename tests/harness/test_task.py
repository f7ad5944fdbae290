"""What the `Task` base class gives a plug-in task that overrides little."""

from __future__ import annotations

from gamellm.harness.records import EpisodeRecord
from gamellm.harness.statistics import wilson_interval
from gamellm.harness.task import Task
from gamellm.planners import LLM_PLANNERS


def records(*outcomes: str) -> list[EpisodeRecord]:
    return [
        EpisodeRecord(planner="p", episode=i, seed=i, outcome=o, decisions=1)
        for i, o in enumerate(outcomes)
    ]


class Plain(Task):
    name = "plain"


class Winnable(Task):
    name = "winnable"
    success_outcomes = ("won", "drawn")


def test_the_default_summary_is_the_success_rate_when_outcomes_say_what_succeeds():
    summary = Winnable().summarise("p", records("won", "lost", "drawn", "error"))
    assert summary == {"success_rate": 0.5, "ci95": list(wilson_interval(2, 4))}
    assert Winnable().summarise("p", [])["success_rate"] == 0.0


def test_a_task_without_success_outcomes_has_no_default_figures():
    assert Plain().summarise("p", records("won", "lost")) == {}


def test_the_llm_planners_of_a_task_are_the_planner_packages_set():
    assert Plain.llm_planners is LLM_PLANNERS
