"""The transport simulator's rules: hands, capacity, container delivery, frames, the end."""

from __future__ import annotations

import heapq
import math
from dataclasses import replace

import pytest

from gamellm.errors import InputError
from gamellm.tasks.transport.frames import DEFAULT_FRAMES, FramesModel
from gamellm.tasks.transport.houses import generate_layout, generate_record
from gamellm.tasks.transport.layouts import layout_from_record
from gamellm.tasks.transport.observation import observe
from gamellm.tasks.transport.perception import describe, format_options
from gamellm.tasks.transport.world import CONTINUE, TRANSPORT, TransportWorld

FM = FramesModel(
    frames_per_metre=10.0,
    door_frames=5,
    explore_frames=20,
    grasp_frames=3,
    put_frames=4,
    drop_frames=2,
    max_frames=3000,
)


def record(n_targets: int = 5, n_boxes: int = 1) -> dict:
    """Kitchen at x = 10, bed at the origin, agents start next to the kitchen."""
    return {
        "name": "toy",
        "task": "food",
        "regions": [
            {"region_index": 0, "type": "Bedroom", "env_name": "<Bedroom> (1000)"},
            {"region_index": 1, "type": "Kitchen", "env_name": "<Kitchen> (2000)"},
            {"region_index": 2, "type": "Porch", "env_name": None},
        ],
        "bed": {"pos": [0.0, 0.0]},
        "agent_start": {"0": [10.0, 1.0], "1": [10.0, -1.0]},
        "targets": [
            {"id": 100 + i, "name": f"apple{i}", "room": "Kitchen", "pos": [10.0 + i, 0.1, 0.0]}
            for i in range(n_targets)
        ],
        "containers": [
            {"id": 200 + i, "name": "bowl", "room": "Kitchen", "pos": [10.0, 0.1, 2.0]}
            for i in range(n_boxes)
        ],
        "room_placements": {"Kitchen": [[10.0, 0.0]]},
    }


def make(n_agents: int = 1, **kw) -> TransportWorld:
    return TransportWorld(layout_from_record(record(**kw)), n_agents, FM)


def act(env: TransportWorld, *labels: str) -> None:
    env.step(dict(zip(env.possible_agents, labels, strict=True)))


def explore(env: TransportWorld) -> None:
    act(env, *(["explore current room <Kitchen> (2000)"] + [CONTINUE] * (env.n_agents - 1)))


def test_start_room_porch_excluded_and_explore_reveals_objects():
    env = make()
    assert [r.name for r in env.layout.rooms] == ["<Bedroom> (1000)", "<Kitchen> (2000)"]
    assert env.agents[0].room == 1
    labels = env.legal_actions()["Alice"]
    assert labels == ["go to <Bedroom> (1000)", "explore current room <Kitchen> (2000)"]
    explore(env)
    assert env.frame == math.ceil(10.0 * 1.0) + 20  # walk 1 m to the centre, one region
    labels = env.legal_actions()["Alice"]
    assert "go grasp target object <apple0> (100)" in labels
    assert "go grasp container <bowl> (200)" in labels
    assert "explore current room <Kitchen> (2000)" in labels  # always offered: a search
    assert env.looks[1] == 1 and env.explored[1]


def test_a_look_shows_what_is_in_view_and_looking_again_needs_a_walk():
    env = make(n_targets=5, n_boxes=0)
    view = env.view
    # visibilities: shown by the first look, by the second (a share g of the rest), never
    env.visibility = [0.1, 0.5, view.seen_after(1) + 0.01, 0.99, 0.2]
    kitchen = "explore current room <Kitchen> (2000)"
    act(env, kitchen)  # the agent walked 1 m to the centre (10, 0); apple0 at (10, 0) is near
    assert env.known[:5] == [True, True, False, False, True]
    assert env.looks[1] == 1
    act(env, kitchen)  # looking again without moving: the same view
    assert env.looks[1] == 1 and env.known[2] is False
    act(env, "go grasp target object <apple1> (101)")  # a walk
    act(env, kitchen)  # back to the centre: a new look, which shows part of what was hidden
    assert env.looks[1] == 2
    assert env.known[2] is (view.seen_after(2) > env.visibility[2]) and not env.known[3]
    assert view.seen_after(2) == pytest.approx(
        1 - (1 - view.look_probability) * (1 - view.repeat_gain)
    )


def test_a_glance_shows_what_is_next_to_where_an_agent_stops():
    env = make(n_targets=3, n_boxes=0)
    env.visibility = [0.99] * len(env.items)  # nothing shows from the centre
    act(env, "explore current room <Kitchen> (2000)")  # at the centre (10, 0)
    assert env.known[:3] == [True, True, False]  # apple0 (10, 0) and apple1 (11, 0) are near
    act(env, "go grasp target object <apple1> (101)")  # at (11, 0): apple2 at (12, 0) is 1 m away
    assert env.known[:3] == [True, True, True]


def test_two_hands_without_container():
    env = make()
    explore(env)
    act(env, "go grasp target object <apple0> (100)")
    act(env, "go grasp target object <apple1> (101)")
    assert env.agents[0].held == [0, 1]
    labels = env.legal_actions()["Alice"]
    assert not any(lab.startswith("go grasp") for lab in labels)  # hands full
    assert TRANSPORT in labels
    act(env, TRANSPORT)
    assert env.delivered == 2 and env.agents[0].held == []


def test_container_counts_as_one_hand_and_holds_three():
    env = make()
    explore(env)
    act(env, "go grasp container <bowl> (200)")
    labels = env.legal_actions()["Alice"]
    assert "go grasp container <bowl> (200)" not in labels
    for i in range(3):
        act(env, f"go grasp target object <apple{i}> ({100 + i})")
        act(env, f"put <apple{i}> ({100 + i}) into the container <bowl> (200)")
    assert env.contents[5] == [0, 1, 2]
    act(env, "go grasp target object <apple3> (103)")
    labels = env.legal_actions()["Alice"]
    assert not any(lab.startswith("put") for lab in labels)  # capacity 3
    assert not any(lab.startswith("go grasp") for lab in labels)  # container + target = 2 hands
    with pytest.raises(ValueError, match="not a legal action"):
        act(env, "put <apple3> (103) into the container <bowl> (200)")
    before = env.frame
    act(env, TRANSPORT)
    assert env.delivered == 4  # three inside the container plus the one in hand
    # walk from apple3 at (13, 0) to the bed at the origin, in another room, two drops
    assert env.frame - before == math.ceil(10.0 * 13.0) + 5 + 2 * 2


def test_same_object_goes_to_first_arrival_and_counts_once():
    env = make(n_agents=2)
    kitchen = "explore current room <Kitchen> (2000)"
    act(env, kitchen, kitchen)  # both walk 1 m to the centre: simultaneous finish
    assert env.idle(0) and env.idle(1)
    apple = "go grasp target object <apple0> (100)"
    act(env, apple, apple)  # same distance: Alice resolves first, Bob's grasp fails
    assert env.loc[0] == 0 and env.agents[1].held == []
    assert env.history[-1][1] == "Bob" and env.history[-1][3].startswith("failed")
    act(env, TRANSPORT, "go grasp target object <apple1> (101)")
    while not env.idle(0):
        act(
            env,
            CONTINUE if not env.idle(0) else TRANSPORT,
            CONTINUE if not env.idle(1) else TRANSPORT,
        )
    assert env.delivered == 1
    assert apple not in env.legal_actions()["Bob"]


def test_episode_ends_when_all_delivered_or_frames_spent():
    env = make(n_targets=1, n_boxes=0)
    explore(env)
    act(env, "go grasp target object <apple0> (100)")
    act(env, TRANSPORT)
    assert env.done and env.transport_rate == 1.0 and env.finish_frame == env.frame
    with pytest.raises(ValueError, match="over"):
        act(env, CONTINUE)

    slow = TransportWorld(layout_from_record(record()), 1, replace(FM, max_frames=40))
    explore(slow)  # 30 frames
    act(slow, "go grasp target object <apple4> (104)")  # would end after frame 40: no effect
    assert slow.done and slow.frame == 40 and slow.agents[0].held == []


def test_busy_agent_has_single_continue_option_and_options_are_lettered():
    env = make(n_agents=2)
    act(env, "explore current room <Kitchen> (2000)", "go to <Bedroom> (1000)")
    legal = env.legal_actions()
    busy = [n for n, labels in legal.items() if labels == [CONTINUE]]
    assert len(busy) == 1
    text = describe(observe(env), env.legal_actions())
    assert "A. " in text and "Alice:" in text and "Bob:" in text
    assert format_options(["x", "y"]).splitlines() == ["  A. x", "  B. y"]


def test_clone_is_independent():
    env = make()
    twin = env.clone()
    explore(twin)
    assert env.frame == 0 and not any(env.known)


def test_bad_records_name_the_field():
    rec = record()
    del rec["bed"]
    with pytest.raises(InputError, match="missing field 'bed'"):
        layout_from_record(rec)
    rec = record()
    rec["targets"][0]["room"] = "Bedroom"
    with pytest.raises(InputError, match=r"targets\[0\]\.room"):
        layout_from_record(rec)
    rec = record()
    rec["targets"][1]["pos"] = ["a", 0, 0]
    with pytest.raises(InputError, match=r"targets\[1\]\.pos"):
        layout_from_record(rec)
    with pytest.raises(InputError, match="n_agents"):
        TransportWorld(layout_from_record(record()), 3)


def test_generated_houses_are_seeded_and_follow_placement_rules():
    assert generate_record(7) == generate_record(7)
    assert generate_record(7) != generate_record(8)
    for seed in range(20):
        rec = generate_record(seed)
        assert all(t["room"] != "Bedroom" for t in rec["targets"] + rec["containers"])
        banned = "Office" if rec["task"] == "food" else "Kitchen"
        assert all(c["room"] != banned for c in rec["containers"])
        env = TransportWorld(generate_layout(seed), 2, DEFAULT_FRAMES)
        assert env.n_targets == 10
        # TDW-MAT's container rule: Rare = 2 in one room, Enough = 5 in at most two
        box_rooms = {c["region"] for c in rec["containers"]}
        assert len(box_rooms) == (1 if len(rec["containers"]) == 2 else len(box_rooms))
        assert len(box_rooms) <= 2 and len(rec["containers"]) in (2, 5)
        kinds = ("Livingroom", "Kitchen") if rec["task"] == "food" else ("Livingroom", "Office")
        assert all(t["room"] in kinds for t in rec["targets"])
        # the doors reach every room, a walk to another room crosses at least one, and it is
        # the shortest walk through the doors (found here by a separate Dijkstra search)
        lay = env.layout
        for a, room_a in enumerate(lay.rooms):
            for b, room_b in enumerate(lay.rooms):
                frames = env.travel(room_a.centre, a, room_b.centre, b)
                straight = DEFAULT_FRAMES.frames_per_metre * math.dist(room_a.centre, room_b.centre)
                shortest = door_walk(lay, room_a.centre, a, room_b.centre, b, DEFAULT_FRAMES)
                assert math.isfinite(shortest), (seed, room_a.name, room_b.name)
                assert frames == math.ceil(shortest - 1e-9)
                assert straight - 1e-6 <= frames
                if a != b:
                    assert frames >= straight + DEFAULT_FRAMES.door_frames - 1


def door_walk(layout, start, room_a: int, end, room_b: int, frames: FramesModel) -> float:
    """Frames of the shortest walk from `start` (room index `room_a`) to `end` (`room_b`):
    straight inside one room; else straight legs start -> door -> ... -> door -> end, where
    consecutive doors share a region, each door crossed costing `door_frames`. Dijkstra over
    the doors, independent of `paths.Paths` (Floyd-Warshall between doors)."""
    fpm, cross = frames.frames_per_metre, frames.door_frames
    if room_a == room_b:
        return fpm * math.dist(start, end)
    doors = layout.doors
    region_a, region_b = layout.rooms[room_a].region, layout.rooms[room_b].region
    best = {
        i: fpm * math.dist(start, d.pos) + cross for i, d in enumerate(doors) if region_a in d.areas
    }
    queue = [(cost, i) for i, cost in best.items()]
    heapq.heapify(queue)
    arrive = math.inf
    while queue:
        cost, i = heapq.heappop(queue)
        if cost > best[i]:
            continue
        if region_b in doors[i].areas:
            arrive = min(arrive, cost + fpm * math.dist(doors[i].pos, end))
        for j, other in enumerate(doors):
            if j != i and set(doors[i].areas) & set(other.areas):
                step = cost + fpm * math.dist(doors[i].pos, other.pos) + cross
                if step < best.get(j, math.inf):
                    best[j] = step
                    heapq.heappush(queue, (step, j))
    return arrive


def test_walks_go_through_doors_not_walls():
    """Two rooms side by side whose only door is far along the wall: the walk bends."""
    rec = record(n_targets=1, n_boxes=0)
    rec["geometry"] = {
        "regions": [
            {"region_index": 0, "centre": [0.0, 0.0]},
            {"region_index": 1, "centre": [10.0, 0.0]},
        ],
        "doors": [{"between": [0, 1], "pos": [5.0, 4.0]}],
    }
    env = TransportWorld(layout_from_record(rec), 1, FM)
    via_door = math.dist((10.0, 0.0), (5.0, 4.0)) + math.dist((5.0, 4.0), (0.0, 0.0))
    assert env.travel((10.0, 0.0), 1, (0.0, 0.0), 0) == math.ceil(10.0 * via_door + 5)
    assert env.travel((10.0, 0.0), 1, (11.0, 0.0), 1) == 10  # inside a room: straight
