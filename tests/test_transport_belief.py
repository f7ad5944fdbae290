"""The fair game-rollout: sampled houses keep what is known and never use what is unseen."""

from __future__ import annotations

import dataclasses
import random

import pytest

from gamellm.envs.transport import DELIVERED, FLOOR, TransportEnv
from gamellm.envs.transport_episodes import load_layouts
from gamellm.planners.transport_belief import ABSENT_ROOM, object_rooms, sample_world
from gamellm.planners.transport_heuristic import heuristic_actions
from gamellm.planners.transport_rollout import TransportRolloutPlanner


def explored_once(lay) -> TransportEnv:
    """An env after the first explore has finished (some rooms seen, some not)."""
    env = TransportEnv(lay, 2)
    while not any(env.explored):
        env.step_actions(heuristic_actions(env))
    return env


def test_sample_keeps_the_known_and_moves_the_unseen_to_allowed_unexplored_rooms():
    lay = load_layouts()[0]
    env = explored_once(lay)
    allowed_targets = set(object_rooms(env, containers=False))
    allowed_boxes = set(object_rooms(env, containers=True))
    assert allowed_targets and all(not env.explored[r] for r in allowed_targets)
    for s in range(20):
        sim = sample_world(env, random.Random(s))
        for i in range(len(env.items)):
            if env.known[i]:
                assert sim.items[i] == env.items[i] and sim.item_room[i] == env.item_room[i]
            elif sim.item_room[i] != ABSENT_ROOM:
                rooms = allowed_targets if env.is_target(i) else allowed_boxes
                assert sim.item_room[i] in rooms
                assert sim.layout.rooms[sim.item_room[i]].type != "Bedroom"
        # every unseen target is somewhere in the sample; containers number 2 or 5 in all
        assert all(sim.loc[i] == FLOOR for i in range(env.n_targets) if not env.known[i])
        boxes = [i for i in range(env.n_targets, len(sim.items)) if sim.loc[i] != DELIVERED]
        assert len(boxes) in (2, 5) or sum(env.known[env.n_targets:]) > 5
        assert sim.delivered == env.delivered and sim.frame == env.frame
    # the real env is untouched
    assert env.items == lay.targets + lay.containers


def shuffled_unseen(lay, seed: int):
    """The same house with every target moved to another object room: what a planner that has
    seen nothing must not be able to tell apart from the original."""
    rng = random.Random(seed)
    rooms = [r for r in lay.rooms if r.type != "Bedroom"]
    targets = []
    for t in lay.targets:
        room = rng.choice(rooms)
        targets.append(dataclasses.replace(t, room=room.name, pos=(
            room.centre[0] + rng.uniform(-1, 1), room.centre[1] + rng.uniform(-1, 1))))
    return dataclasses.replace(lay, targets=tuple(targets))


@pytest.mark.parametrize("episode", [0, 13])
def test_first_decision_does_not_depend_on_unseen_objects(episode):
    lay = load_layouts()[episode]
    other = shuffled_unseen(lay, 1)
    assert [t.pos for t in other.targets] != [t.pos for t in lay.targets]
    fair = []
    for layout in (lay, other):
        planner = TransportRolloutPlanner(samples=8)
        planner.reset(3)
        fair.append((planner.choose(TransportEnv(layout, 2)), planner.last_table))
    assert fair[0] == fair[1]
    oracle = []
    for layout in (lay, other):
        planner = TransportRolloutPlanner(oracle=True)
        oracle.append(planner.choose(TransportEnv(layout, 2)) and planner.last_table["value"])
    assert oracle[0] != oracle[1]  # the oracle does look at them


def test_deterministic_under_a_seed_and_seed_sensitive():
    lay = load_layouts()[8]

    def run(seed: int) -> list:
        planner = TransportRolloutPlanner(samples=4)
        planner.reset(seed)
        env = TransportEnv(lay, 2)
        values = []
        while not env.done:
            env.step_actions(planner.choose(env))
            values.append(planner.last_table["value"])
        return [env.delivered, env.frame, *values]

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_all_rooms_explored_uses_the_real_house_once():
    lay = load_layouts()[2]
    env = TransportEnv(lay, 2)
    env.explored = [True] * len(env.explored)
    env.known = [True] * len(env.known)
    planner = TransportRolloutPlanner(samples=5)
    assert planner.worlds(env) == [env]
    with pytest.raises(ValueError, match="samples"):
        TransportRolloutPlanner(samples=0)
