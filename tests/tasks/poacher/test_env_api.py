"""PoacherEnv follows PettingZoo's parallel API; its observations are what the team may know."""

from __future__ import annotations

import numpy as np
from pettingzoo.test import parallel_api_test

from gamellm.tasks.poacher.config import ACTION_LABELS
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.observation import PoacherObservation


def test_parallel_api_test_passes():
    parallel_api_test(PoacherEnv(), num_cycles=300)


def test_observations_lie_in_the_space_and_infos_carry_the_legal_actions():
    env = PoacherEnv()
    observations, infos = env.reset(seed=200_000)
    while env.agents:
        for agent in env.agents:
            assert env.observation_space(agent).contains(observations[agent])
            legal = infos[agent]["legal_actions"]
            mask = infos[agent]["action_mask"]
            assert [ACTION_LABELS[i] for i in np.flatnonzero(mask)] == sorted(
                legal, key=ACTION_LABELS.index
            )
        # integer actions (what RL libraries send) and labels are both accepted
        first = {a: int(np.flatnonzero(infos[a]["action_mask"])[0]) for a in env.agents}
        observations, rewards, terms, _truncs, infos = env.step(first)
    assert set(rewards) == {"Responder", "Drone"} and all(terms.values())


def test_an_unseen_animal_is_not_in_the_observation_but_is_in_the_state():
    env = PoacherEnv()
    observations, _ = env.reset(seed=0, options={"rhino": (10.0, 10.0), "poacher": (290.0, 290.0)})
    obs = observations["Responder"]
    assert isinstance(obs, PoacherObservation) and obs.rhino is None and obs.poacher is None
    state = env.state()
    assert state.full_information and np.allclose(state.rhino, (10.0, 10.0))


def test_the_full_information_episode_knows_both_animals_from_the_start():
    env = PoacherEnv(full_information=True)
    observations, infos = env.reset(
        seed=0, options={"rhino": (10.0, 10.0), "poacher": (290.0, 290.0)}
    )
    obs = observations["Responder"]
    assert obs.rhino is not None and obs.poacher is not None
    assert "go to Rhino" in infos["Responder"]["legal_actions"]
