"""Sampled houses consistent with what the transport agents have perceived (rollout beliefs).

A fair planner may not look at objects nobody has found yet, and `sample_world` cannot: it takes
an observation, never the simulator. Everything perceived is kept exactly (explored rooms'
contents, every revealed object, what is held, delivered or inside a container), and every
unseen object is drawn from a prior that uses only the public model of the task — what an agent
knows before it looks (task_rules.md §1, §6):

- **targets**: the goal text names every target, so how many are still unseen is known; each is
  placed in a random unexplored room that may hold objects (never the Bedroom);
- **containers**: their number is not told. The test set has 2 ("Rare") or 5 ("Enough") per
  task; the prior picks one of the settings still possible given how many have been found (the
  larger one when more than 2 have been seen; beyond 5 found, none are left), and places each
  unseen one in a random unexplored room that may hold the task's containers (not the Bedroom;
  not an Office for food, not a Kitchen for stuff);
- **positions** inside a room: the room centre plus a uniform offset of up to `spread` metres
  per axis, scaled with the square root of the regions the room spans.
"""

from __future__ import annotations

import math
import random

from gamellm.tasks.transport.observation import Placed, TransportObservation, known_world
from gamellm.tasks.transport.world import TransportWorld

CONTAINER_SETTINGS = (2, 5)  # "Rare" and "Enough" (task_rules.md §1)
NO_OBJECT_ROOM = "Bedroom"
BANNED_CONTAINER_ROOM = {"food": "Office", "stuff": "Kitchen"}
CONTAINER_NAMES = {"food": "plate", "stuff": "basket"}


def object_rooms(obs: TransportObservation, containers: bool) -> list[int]:
    """Unexplored rooms where an unseen target (or container) may lie."""
    banned = {NO_OBJECT_ROOM}
    if containers:
        banned.add(BANNED_CONTAINER_ROOM.get(obs.house.task, ""))
    return [
        r
        for r, room in enumerate(obs.house.rooms)
        if not obs.explored[r] and room.type not in banned
    ]


def unseen_container_count(obs: TransportObservation, rng: random.Random) -> int:
    """Containers still to find under the prior (a setting consistent with those found)."""
    found = sum(1 for it in obs.items if not it.target)
    settings = [n for n in CONTAINER_SETTINGS if n >= found]
    if not settings:
        return 0
    return rng.choice(settings) - found


def _spot(
    obs: TransportObservation, room: int, rng: random.Random, spread: float
) -> tuple[float, float]:
    r = obs.house.rooms[room]
    half = spread * math.sqrt(r.regions)
    return (r.centre[0] + rng.uniform(-half, half), r.centre[1] + rng.uniform(-half, half))


def sample_world(
    obs: TransportObservation, rng: random.Random, spread: float = 2.0
) -> TransportWorld:
    """A world holding what `obs` knows, with its unseen objects drawn from the prior."""
    target_rooms = object_rooms(obs, containers=False)
    box_rooms = object_rooms(obs, containers=True)
    unseen = obs.house.n_targets - sum(1 for it in obs.items if it.target)
    targets: list[Placed | None] = []
    for _ in range(unseen):
        if not target_rooms:  # every object room explored: no target can still be unseen
            targets.append(None)
            continue
        room = rng.choice(target_rooms)
        targets.append(Placed(room, _spot(obs, room, rng, spread), "object"))
    boxes = []
    wanted = unseen_container_count(obs, rng) if box_rooms else 0
    for _ in range(wanted):
        room = rng.choice(box_rooms)
        boxes.append(
            Placed(room, _spot(obs, room, rng, spread), CONTAINER_NAMES.get(obs.house.task, "box"))
        )
    return known_world(obs, targets, boxes)
