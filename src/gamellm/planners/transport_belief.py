"""Sampled houses consistent with what the transport agents have perceived (rollout beliefs).

A fair planner may not look at objects nobody has found yet. `sample_world(env, rng)` returns a
copy of the simulator in which everything perceived is kept exactly (explored rooms' contents,
every revealed object, what is held, delivered or inside a container) and every unseen object is
replaced by a draw from a prior that uses only what an agent knows before it looks
(task_rules.md §1, §6):

- **targets**: the goal text names every target, so how many are still unseen is known; each is
  placed in a random unexplored room that may hold objects (never the Bedroom);
- **containers**: their number is not told. The test set has 2 ("Rare") or 5 ("Enough") per
  task; the prior picks one of the settings still possible given how many have been found (the
  larger one when more than 2 have been seen; beyond 5 found, none are left), and places each
  unseen one in a random unexplored room that may hold the task's containers (not the Bedroom;
  not an Office for food, not a Kitchen for stuff);
- **positions** inside a room: the room centre plus a uniform offset of up to `spread` metres
  per axis, scaled with the square root of the regions the room spans.

The true positions of unseen objects never enter a sample; the real unseen slots are kept only
as bookkeeping (marked absent: never revealed, never graspable), with extra container slots
appended when the prior wants more containers than the house holds.
"""

from __future__ import annotations

import math
import random

from gamellm.envs.transport import DELIVERED, FLOOR, TransportEnv
from gamellm.envs.transport_episodes import Item

CONTAINER_SETTINGS = (2, 5)  # "Rare" and "Enough" (task_rules.md §1)
NO_OBJECT_ROOM = "Bedroom"
BANNED_CONTAINER_ROOM = {"food": "Office", "stuff": "Kitchen"}
ABSENT_ROOM = -1  # item_room of a slot that does not exist in the sample


def object_rooms(env: TransportEnv, containers: bool) -> list[int]:
    """Unexplored rooms where an unseen target (or container) may lie."""
    banned = {NO_OBJECT_ROOM}
    if containers:
        banned.add(BANNED_CONTAINER_ROOM.get(env.layout.task, ""))
    return [
        r
        for r, room in enumerate(env.layout.rooms)
        if not env.explored[r] and room.type not in banned
    ]


def unseen_container_count(env: TransportEnv, rng: random.Random) -> int:
    """Containers still to find under the prior (a setting consistent with those found)."""
    found = sum(1 for i in range(env.n_targets, len(env.items)) if env.known[i])
    settings = [n for n in CONTAINER_SETTINGS if n >= found]
    if not settings:
        return 0
    return rng.choice(settings) - found


def _spot(env: TransportEnv, room: int, rng: random.Random, spread: float) -> tuple[float, float]:
    r = env.layout.rooms[room]
    half = spread * math.sqrt(r.regions)
    return (r.centre[0] + rng.uniform(-half, half), r.centre[1] + rng.uniform(-half, half))


def sample_world(env: TransportEnv, rng: random.Random, spread: float = 2.0) -> TransportEnv:
    """A clone of `env` whose unseen objects are drawn from the prior (see module docstring)."""
    sim = env.clone()
    items = list(env.items)
    item_room = list(env.item_room)
    target_rooms = object_rooms(env, containers=False)
    box_rooms = object_rooms(env, containers=True)

    for i in range(env.n_targets):
        if env.known[i] or env.loc[i] != FLOOR:
            continue
        if target_rooms:
            room = rng.choice(target_rooms)
            items[i] = _relocated(items[i], env, room, rng, spread)
            item_room[i] = room
        else:  # every room explored yet one unseen: cannot happen in a consistent house
            item_room[i] = ABSENT_ROOM
            sim.loc[i] = DELIVERED

    unseen_slots = [
        i for i in range(env.n_targets, len(env.items)) if not env.known[i] and env.loc[i] == FLOOR
    ]
    wanted = unseen_container_count(env, rng) if box_rooms else 0
    template = next(iter(env.layout.containers), None)
    for n, i in enumerate(unseen_slots):
        if n < wanted:
            room = rng.choice(box_rooms)
            items[i] = _relocated(items[i], env, room, rng, spread)
            item_room[i] = room
        else:
            item_room[i] = ABSENT_ROOM
            sim.loc[i] = DELIVERED  # not in this sample: never revealed nor graspable
    if template is not None:
        for _ in range(wanted - len(unseen_slots)):
            room = rng.choice(box_rooms)
            items.append(_relocated(template, env, room, rng, spread, new_id=-len(items)))
            item_room.append(room)
            sim.loc.append(FLOOR)
            sim.known.append(False)

    sim.items = tuple(items)
    sim.item_room = item_room
    return sim


def _relocated(
    item: Item,
    env: TransportEnv,
    room: int,
    rng: random.Random,
    spread: float,
    new_id: int | None = None,
) -> Item:
    return Item(
        id=item.id if new_id is None else new_id,
        name=item.name,
        room=env.layout.rooms[room].name,
        pos=_spot(env, room, rng, spread),
    )
