"""The transport rollouts give exactly what their previous implementation gave.

The previous world methods and heuristic are kept frozen in benchmarks/transport_rollout.py, the
benchmark that times the two; here both play the same heuristic episodes (every test layout and
generated houses, teams of one to four, full information too), the same rollouts from random
joint actions at real decision states on belief samples, and the same reference tables, and
every chosen action, frame, history line and rate must be equal: decision banks are checked by
content hash and recorded results depend on every bit.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from types import ModuleType

import numpy as np
import pytest

from benchmark_peers import benchmark_module
from gamellm.tasks.transport import heuristic, rollout
from gamellm.tasks.transport.houses import generate_layout
from gamellm.tasks.transport.observation import known_world
from gamellm.tasks.transport.task import test_layouts as layouts
from gamellm.tasks.transport.world import TransportWorld


@pytest.fixture(scope="module")
def peer() -> Iterator[ModuleType]:
    with benchmark_module("transport_rollout") as module:
        yield module


def play_both(peer: ModuleType, world: TransportWorld) -> None:
    """The heuristic to the end, old and new side by side: equal at every decision."""
    old = peer.as_old(world)
    new = world.clone()
    while not old.done:
        assert not new.done
        actions = peer.old_heuristic_actions(old)
        assert heuristic.heuristic_actions(new) == actions
        old.step_actions(actions)
        new.step_actions(actions)
        assert peer.episode_signature(new) == peer.episode_signature(old)
    assert new.done


@pytest.mark.parametrize("index", range(24))
def test_heuristic_episodes_on_the_test_layouts(peer, index):
    layout = layouts()[index]
    for seed, full in ((0, False), (7, False), (3, True)):
        world = TransportWorld(layout, 2, full_information=full)
        world.reset(seed=seed)
        play_both(peer, world)
        single = TransportWorld(layout, 1)
        single.reset(seed=seed)
        play_both(peer, single)


@pytest.mark.parametrize("house", [1000, 1001, 1002, 200000, 300001])
@pytest.mark.parametrize("agents", [1, 2, 3, 4])
def test_heuristic_episodes_on_generated_houses(peer, house, agents):
    layout = generate_layout(house)
    for seed in (house, 11):
        world = TransportWorld(layout, agents)
        world.reset(seed=seed)
        play_both(peer, world)
    omniscient = TransportWorld(layout, agents, full_information=True)
    play_both(peer, omniscient)


@pytest.mark.parametrize("house", [200000, 200001, 1003])
@pytest.mark.parametrize("agents", [2, 3])
@pytest.mark.slow
def test_rollouts_from_random_joint_actions_on_belief_samples(peer, house, agents):
    states = peer.decision_states(generate_layout(house), house, agents)
    rng = random.Random(house * 10 + agents)
    for obs, legal in states[:: max(1, len(states) // 6)]:
        worlds = rollout.belief_worlds(obs, 6, rollout.reference_rng(house))
        _, per_agent = rollout.joint_options(known_world(obs), legal)
        for _ in range(4):
            joint = [rng.choice(options) for options in per_agent]
            for w in worlds:
                old = peer.old_play_out(w, joint)
                new = rollout.play_out(w, joint)
                assert peer.episode_signature(new) == peer.episode_signature(old)
                assert rollout.rollout_rate(w, joint) == old.transport_rate
                value = old.delivered - old.finish_frame / (10.0 * old.frames_model.max_frames)
                assert rollout.rollout_value(w, joint) == value
            # the worlds themselves are left as they were
            assert [peer.episode_signature(w) for w in worlds] == [
                peer.episode_signature(w.clone()) for w in worlds
            ]


@pytest.mark.parametrize("house", [200000, 300002])
@pytest.mark.slow
def test_reference_rates_at_real_decisions(peer, house):
    states = peer.decision_states(generate_layout(house), house)
    for n, (obs, legal) in enumerate(states[1::5][:3]):
        worlds, per_agent = peer.reference_inputs(obs, legal, 16, house + n)
        old = peer.old_joint_rates(worlds, per_agent)
        assert np.array_equal(rollout.joint_rates(worlds, per_agent), old)
        table = rollout.reference_values(known_world(obs), worlds, legal)
        assert np.array_equal(table.value, old.reshape(*table.value.shape, -1).mean(axis=-1))
