"""The fair game-rollout: observations hold only what was seen; beliefs keep it, sample the rest."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest

from gamellm.tasks.transport.belief import object_rooms, sample_world
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.heuristic import heuristic_actions
from gamellm.tasks.transport.layouts import load_layouts
from gamellm.tasks.transport.observation import known_world, observe
from gamellm.tasks.transport.perception import describe
from gamellm.tasks.transport.rollout import OracleRolloutPlanner, TransportRolloutPlanner
from gamellm.tasks.transport.world import ABSENT_ROOM, DELIVERED, FLOOR, TransportWorld


def explored_once(lay) -> TransportEnv:
    """An env after the first explore has finished (some rooms seen, some not)."""
    env = TransportEnv(lay, 2)
    env.reset(seed=0)
    while not any(env.world.explored):
        world = env.world
        env.step(
            dict(zip(env.possible_agents, map(world.label, heuristic_actions(world)), strict=True))
        )
    return env


def test_observation_holds_only_what_was_seen():
    lay = load_layouts()[0]
    env = TransportEnv(lay, 2)
    observations, _ = env.reset(seed=0)
    assert observations["Alice"].items == ()  # nothing revealed yet
    env = explored_once(lay)
    obs = env.observe()
    world = env.world
    assert {it.id for it in obs.items} == {
        it.id for i, it in enumerate(world.items) if world.known[i]
    }
    near = world.view.near_radius
    for i, it in enumerate(world.items):
        if world.known[i]:  # seen from a look around its room, or right next to an agent
            room = world.item_room[i]
            assert world.looks[room] or any(
                q == room and math.dist((x, z), it.pos) <= near for q, x, z in world.viewpoints
            )
    assert obs.looks == tuple(world.looks) and obs.viewpoints == tuple(world.viewpoints)


@pytest.mark.regression_guard
def test_a_look_around_shows_what_is_in_view_not_the_whole_room():
    """Over the 24 layouts, the first look around a room misses some of its objects.

    Regression guard: the view model's `look_probability` (0.6, plus what is seen at stops) was
    calibrated on generated houses 0–199 by the transport rates it gives
    (benchmarks/calibrate_transport.py); the 0.4–0.9 band was set around the share these 24
    layouts' first looks show (44 of 62 objects when it was written), not derived."""
    seen = total = 0
    for lay in load_layouts():
        env = explored_once(lay)
        world = env.world
        for room, looks in enumerate(world.looks):
            if looks:
                inside = [i for i, r in enumerate(world.item_room) if r == room]
                total += len(inside)
                seen += sum(world.known[i] for i in inside)
    assert 0.4 * total < seen < 0.9 * total


def test_sample_keeps_the_known_and_places_the_unseen_where_they_may_still_be():
    lay = load_layouts()[0]
    env = explored_once(lay)
    obs = env.observe()
    allowed_targets = set(object_rooms(obs, containers=False))
    allowed_boxes = set(object_rooms(obs, containers=True))
    assert any(obs.explored[r] for r in allowed_targets)  # a looked-at room may still hide some
    assert all(obs.house.rooms[r].type in ("Livingroom", "Kitchen") for r in allowed_targets)
    known = {it.id: it for it in obs.items}
    view = obs.house.view
    for s in range(20):
        sim = sample_world(obs, random.Random(s))
        for i, item in enumerate(sim.items):
            if item.id in known:
                assert sim.known[i] and item.pos == known[item.id].pos
                assert sim.item_room[i] == known[item.id].room
            else:
                assert not sim.known[i]
                rooms = allowed_targets if sim.is_target(i) else allowed_boxes
                assert sim.item_room[i] in rooms
                assert sim.layout.rooms[sim.item_room[i]].type != "Bedroom"
                # consistent with not having been seen: the looks so far would have missed it
                assert sim.visibility[i] >= view.seen_after(obs.looks[sim.item_room[i]])
        assert sim.n_targets == 10 and all(
            sim.loc[i] == FLOOR for i in range(10) if not sim.known[i]
        )
        boxes = [i for i in range(sim.n_targets, len(sim.items)) if sim.loc[i] != DELIVERED]
        assert len(boxes) in (2, 5) or sum(not it.target for it in obs.items) > 5
        assert sim.delivered == obs.delivered and sim.frame == obs.frame
    assert env.world.items == lay.targets + lay.containers  # the real house is untouched


def test_known_world_gives_the_heuristic_the_same_choice_as_the_true_world():
    for episode in (0, 7, 13, 21):
        env = TransportEnv(load_layouts()[episode], 2)
        env.reset(seed=episode)
        while env.agents:
            truth, known = env.world, known_world(env.observe())
            chosen = [truth.label(a) for a in heuristic_actions(truth)]
            assert chosen == [known.label(a) for a in heuristic_actions(known)]
            env.step(dict(zip(env.possible_agents, chosen, strict=True)))


def shuffled_unseen(lay, seed: int):
    """The same house with every target moved to another object room: what a planner that has
    seen nothing must not be able to tell apart from the original."""
    rng = random.Random(seed)
    rooms = [r for r in lay.rooms if r.type != "Bedroom"]
    targets = []
    for t in lay.targets:
        room = rng.choice(rooms)
        targets.append(
            dataclasses.replace(
                t,
                room=room.name,
                pos=(room.centre[0] + rng.uniform(-1, 1), room.centre[1] + rng.uniform(-1, 1)),
            )
        )
    return dataclasses.replace(lay, targets=tuple(targets))


@pytest.mark.parametrize("episode", [0, 13])
@pytest.mark.slow
def test_first_decision_does_not_depend_on_unseen_objects(episode):
    lay = load_layouts()[episode]
    other = shuffled_unseen(lay, 1)
    assert [t.pos for t in other.targets] != [t.pos for t in lay.targets]
    fair, texts = [], []
    for layout in (lay, other):
        obs = observe(TransportWorld(layout, 2))
        texts.append(describe(obs))
        planner = TransportRolloutPlanner(samples=8)
        planner.reset(3)
        fair.append((planner.choose(obs), planner.last_table))
    assert texts[0] == texts[1]
    assert fair[0] == fair[1]
    oracle = []
    for layout in (lay, other):
        planner = OracleRolloutPlanner(samples=8)
        planner.reset(3)
        obs = observe(TransportWorld(layout, 2, full_information=True))
        assert len(planner.worlds(obs)) == 1  # the omniscient pair's one world: the true house
        planner.choose(obs)
        oracle.append(planner.last_table["value"])
    assert oracle[0] != oracle[1]  # the omniscient pair does see them


def test_the_omniscient_pair_knows_every_object_from_the_start():
    lay = load_layouts()[5]
    env = TransportEnv(lay, 2, full_information=True)
    observations, infos = env.reset(seed=0)
    obs = observations["Alice"]
    assert obs.full_information and all(obs.explored)
    assert {it.id for it in obs.items} == {it.id for it in lay.targets + lay.containers}
    assert any(lab.startswith("go grasp") for lab in infos["Alice"]["legal_actions"])
    fair = TransportEnv(lay, 2).reset(seed=0)[0]["Alice"]
    assert not fair.full_information and fair.items == ()


@pytest.mark.slow
def test_deterministic_under_a_seed_and_seed_sensitive():
    lay = load_layouts()[8]

    def run(seed: int) -> list:
        planner = TransportRolloutPlanner(samples=4)
        planner.reset(seed)
        env = TransportEnv(lay, 2)
        observations, infos = env.reset(seed=seed)
        values = []
        while env.agents:
            joint = planner.act(
                observations["Alice"], {a: infos[a]["legal_actions"] for a in env.agents}
            )
            values.append(planner.last_table["value"])
            observations, _, _, _, infos = env.step(joint)
        return [env.world.delivered, env.world.frame, *values]

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_all_rooms_explored_uses_the_known_world_once():
    lay = load_layouts()[2]
    world = TransportWorld(lay, 2)
    world.explored = [True] * len(world.explored)
    world.known = [True] * len(world.known)
    planner = TransportRolloutPlanner(samples=5)
    worlds = planner.worlds(observe(world))
    assert len(worlds) == 1
    assert [(i.id, i.pos, i.room) for i in worlds[0].items] == [
        (i.id, i.pos, i.room) for i in world.items
    ]
    assert ABSENT_ROOM not in worlds[0].item_room
    with pytest.raises(ValueError, match="samples"):
        TransportRolloutPlanner(samples=0)
