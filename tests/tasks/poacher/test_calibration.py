"""Stop-the-Poacher calibration: the decision rule, the bands, and the full-information ceiling."""

from __future__ import annotations

import numpy as np
import pytest

from gamellm.harness import run_experiment
from gamellm.harness.records import EpisodeJob
from gamellm.tasks.poacher.batch import run_episodes
from gamellm.tasks.poacher.config import GO_RHINO, RHINO, PoacherConfig
from gamellm.tasks.poacher.dynamics import geometry, initial_state, tick
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.task import TASK

CFG = PoacherConfig()
GEO = geometry(CFG)
CENTRE = CFG.map_size / 2


def success(planner: str, seeds: range) -> float:
    records = run_episodes(
        PoacherOptions(), [EpisodeJob(planner, i, s) for i, s in enumerate(seeds)]
    )
    return sum(r.outcome in ("intercepted", "secured") for r in records) / len(records)


def test_a_members_first_sight_of_an_animal_the_team_knows_is_a_decision():
    """The Drone found the Rhino; the Responder's own first sight of it is a decision too."""
    rhino = np.array([[CENTRE, CENTRE + CFG.perception_radius + 20.0]])
    poacher = np.array([[5.0, 5.0]])
    state = initial_state(CFG, GEO, rhino, poacher)
    assert not state.detected[0, RHINO]
    state.detected[0, RHINO] = True  # as if the Drone had reported it
    state.seen_by[0, 1, RHINO] = True
    state.actions[0] = [GO_RHINO, GO_RHINO]
    ticks = 0
    while not tick(state, CFG, GEO)[0]:
        ticks += 1
        assert ticks < 100
    distance = np.linalg.norm(state.team[0, 0] - rhino[0])
    assert CFG.perception_radius - CFG.team_speed < distance <= CFG.perception_radius
    assert state.seen_by[0, 0, RHINO]
    # once each member has seen it, approaching it further is no decision
    for _ in range(3):
        assert not tick(state, CFG, GEO)[0]


def test_observation_tells_which_member_has_seen_what():
    env = PoacherEnv()
    obs, _ = env.reset(seed=0, options={"rhino": (CENTRE + 10.0, CENTRE), "poacher": (5.0, 5.0)})
    seen = obs["Responder"].perceived_by
    assert seen is not None and seen.tolist() == [[True, False], [True, False]]


@pytest.mark.regression_guard
@pytest.mark.slow
def test_random_and_heuristic_stay_in_the_calibration_bands():
    """Regression guard: the configuration was tuned (on seeds below 100000, these among them)
    so that Random wins 14 ± 4 % and the Heuristic 81 ± 4 % (paper Table 1)."""
    seeds = range(0, 1000)
    assert abs(success("random", seeds) - 0.14) <= 0.04
    assert abs(success("heuristic", seeds) - 0.81) <= 0.04


@pytest.mark.regression_guard
@pytest.mark.slow
def test_the_full_information_ceiling_stays_above_90_percent():
    """Regression guard: the configuration was tuned so that the omniscient team (`oracle`) wins
    at least 90 % — clearly above the paper's Game LLM (85.94 %) — on tuning seeds like these."""
    result = run_experiment(TASK, ["oracle"], episodes=400, seed=20_000, progress=False)
    assert result.summaries[0].to_json()["success_rate"] >= 0.90
