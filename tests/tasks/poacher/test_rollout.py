"""game-rollout: its rollout base policy and its success against the heuristic's."""

from __future__ import annotations

import numpy as np
import pytest

from gamellm.harness import run_experiment
from gamellm.tasks.poacher.config import GO_POACHER, GO_RHINO, PoacherConfig
from gamellm.tasks.poacher.dynamics import BatchState, Geometry
from gamellm.tasks.poacher.heuristic import heuristic_actions
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.rollout import continuation_actions
from gamellm.tasks.poacher.task import TASK

CFG = PoacherConfig()
GEO = Geometry.of(CFG)


def _both_known(responder, rhino, poacher) -> BatchState:
    return BatchState(
        team=np.array([[responder, responder]], dtype=float),
        rhino=np.array([rhino], dtype=float),
        poacher=np.array([poacher], dtype=float),
        covered=np.zeros((1, GEO.centres.shape[0]), dtype=bool),
        detected=np.array([[True, True]]),
        seen_by=np.ones((1, 2, 2), dtype=bool),
        outcome=np.zeros(1, dtype=np.int8),
        tick=np.zeros(1, dtype=np.int64),
        actions=np.zeros((1, 2), dtype=np.int64),
        responder=np.array([[True, False]]),
    )


def _legal() -> np.ndarray:
    return np.ones((1, 11), dtype=bool)


def test_continuation_secures_a_reachable_rhino_even_when_the_poacher_is_closer():
    # Poacher 40 m away, Rhino 50 m: the Responder reaches the Rhino in ~12 ticks, the Poacher
    # needs ~26 to get there, so securing is a sure win; the heuristic chases the Poacher.
    state = _both_known((150, 150), rhino=(100, 150), poacher=(150, 190))
    assert list(heuristic_actions(state, _legal(), GEO)[0]) == [GO_POACHER, GO_POACHER]
    assert list(continuation_actions(state, _legal(), GEO, CFG)[0]) == [GO_RHINO, GO_RHINO]


def test_continuation_chases_the_poacher_when_the_rhino_cannot_be_reached_first():
    state = _both_known((150, 150), rhino=(150, 100), poacher=(150, 95))
    assert list(heuristic_actions(state, _legal(), GEO)[0]) == [GO_RHINO, GO_RHINO]
    assert list(continuation_actions(state, _legal(), GEO, CFG)[0]) == [GO_POACHER, GO_POACHER]


def test_continuation_is_the_heuristic_while_at_most_one_animal_is_known():
    state = _both_known((150, 150), rhino=(150, 100), poacher=(150, 95))
    state.detected[:] = [[True, False]]
    np.testing.assert_array_equal(
        continuation_actions(state, _legal(), GEO, CFG), heuristic_actions(state, _legal(), GEO)
    )


def wins(planners: list[str], n: int, seed: int, samples: int = 16) -> dict[str, int]:
    result = run_experiment(
        TASK,
        planners,
        episodes=n,
        seed=seed,
        options=PoacherOptions(rollout_samples=samples),
        progress=False,
        workers=2,
    )
    return {
        name: sum(r.outcome in ("intercepted", "secured") for r in result.records[name])
        for name in planners
    }


@pytest.mark.slow
def test_rollout_is_not_worse_than_the_heuristic_on_unseen_seeds():
    """Same seeds, deterministic planners: game-rollout wins at least as often, on seeds that
    were never used while the rollout planner was being changed."""
    got = wins(["heuristic", "game-rollout"], 60, 200_000)
    assert got["game-rollout"] >= got["heuristic"], got


@pytest.mark.slow
def test_the_omniscient_oracle_wins_at_least_as_often_as_the_heuristic():
    got = wins(["heuristic", "oracle"], 30, 200_100, samples=4)
    assert got["oracle"] >= got["heuristic"], got
