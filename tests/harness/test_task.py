"""What the `Task` base class gives a plug-in task that overrides little."""

from __future__ import annotations

import pytest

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


class Referee:
    """A planner that may know what the team cannot (a stand-in for `oracle`)."""

    name = "referee"
    privileged = True


class Player:
    name = "player"


def test_a_privileged_planner_plays_with_the_full_information_option_on():
    from gamellm.tasks.poacher.options import PoacherOptions
    from gamellm.tasks.poacher.task import TASK

    options = PoacherOptions(rollout_samples=3)
    assert TASK.episode_options(options, Player()) is options
    full = TASK.episode_options(options, Referee())
    assert full.full_information and full.rollout_samples == 3
    assert not options.full_information
    assert "full_information" not in full.fingerprint()  # resumes of earlier runs still match


def test_a_privileged_planner_on_a_task_without_the_option_is_a_programming_error():
    with pytest.raises(TypeError, match="planner 'referee' is privileged"):
        Plain().episode_options(None, Referee())


def test_the_environments_read_what_to_show_from_the_option_not_the_planner_name():
    from gamellm.tasks.poacher.options import PoacherOptions
    from gamellm.tasks.poacher.task import TASK as POACHER
    from gamellm.tasks.transport.task import TASK as TRANSPORT
    from gamellm.tasks.transport.task import TransportOptions

    assert not POACHER.make_env(PoacherOptions(), 0, 1, "oracle").full_information
    assert POACHER.make_env(
        PoacherOptions(full_information=True), 0, 1, "heuristic"
    ).full_information
    assert not TRANSPORT.make_env(TransportOptions(), 0, 1, "oracle").world.full_information
    full = TransportOptions(full_information=True)
    assert TRANSPORT.make_env(full, 0, 1, "heuristic").world.full_information


@pytest.mark.parametrize("task", ["poacher", "transport"])
def test_the_oracle_is_the_privileged_planner_and_its_episodes_give_full_information(
    task: str, monkeypatch: pytest.MonkeyPatch
):
    from gamellm.harness import run_experiment
    from gamellm.harness.registry import get_task
    from gamellm.planners import is_privileged

    played = get_task(task)
    seen: list[tuple[str, bool]] = []
    real = type(played).make_env

    def make_env(self, options, episode, seed, planner=""):  # type: ignore[no-untyped-def]
        seen.append((planner, options.full_information))
        return real(self, options, episode, seed, planner)

    monkeypatch.setattr(type(played), "make_env", make_env)
    options = played.default_options().replace(rollout_samples=1)
    run_experiment(
        played,
        ["oracle", "game-rollout"],
        episodes=1,
        options=options,
        max_decisions=1,
        progress=False,
    )
    assert ("oracle", True) in seen and ("game-rollout", False) in seen
    oracle = played.make_planner("oracle", options, None, played.default_design)
    assert is_privileged(oracle)
    assert not is_privileged(
        played.make_planner("game-rollout", options, None, played.default_design)
    )
