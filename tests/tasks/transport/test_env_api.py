"""TransportEnv follows PettingZoo's parallel API; observations hold only what was seen."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.layouts import load_layouts
from gamellm.tasks.transport.observation import TransportObservation


@pytest.mark.parametrize("agents", [1, 2])
def test_parallel_api_test_passes(agents):
    parallel_api_test(TransportEnv(load_layouts()[3], agents), num_cycles=400)


def test_the_action_catalogue_does_not_tell_how_many_objects_the_house_holds():
    sizes = {TransportEnv(lay).action_space("Alice").n - len(lay.rooms) for lay in load_layouts()}
    assert len(sizes) == 1  # 2 or 5 containers: the same number of object slots


def test_observations_lie_in_the_space_and_masks_match_the_labels():
    env = TransportEnv(load_layouts()[0], 2)
    observations, infos = env.reset(seed=200_000)
    steps = 0
    while env.agents and steps < 30:
        for agent in env.agents:
            assert isinstance(observations[agent], TransportObservation)
            assert env.observation_space(agent).contains(observations[agent])
            assert int(infos[agent]["action_mask"].sum()) == len(infos[agent]["legal_actions"])
        choice = {a: int(np.flatnonzero(infos[a]["action_mask"])[-1]) for a in env.agents}
        observations, _rewards, _terms, _truncs, infos = env.step(choice)
        steps += 1
    assert steps > 0


def test_the_state_is_the_whole_simulator_and_independent_of_it():
    env = TransportEnv(load_layouts()[0], 2)
    observations, _ = env.reset(seed=0)
    assert observations["Alice"].items == ()
    state = env.state()
    assert len(state.items) == 10 + len(load_layouts()[0].containers)
    state.explored[0] = True
    assert not env.world.explored[0]
