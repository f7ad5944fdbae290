"""Sampled houses consistent with what the transport agents have perceived (rollout beliefs).

A fair planner may not look at objects nobody has found yet, and `sample_world` cannot: it takes
an observation, never the simulator. Everything perceived is kept exactly (every revealed object,
what is held, delivered or inside a container), and every unseen object is drawn from a prior
that uses only the public model of the task — what an agent knows before it looks
(task_rules.md §1, §6; `layouts.object_room_types`; `view.ViewModel`):

- **rooms**: an unseen object lies in a room that may hold the task's objects (never the
  Bedroom; food in Livingrooms and Kitchens, stuff in Livingrooms and Offices), explored or not:
  after n looks around a room an object of it is still unseen with probability
  1 − `seen_after(n)`, its weight (Bayes with a uniform prior over those rooms); its visibility
  is drawn from what is left, uniform on [`seen_after(n)`, 1), so that a further look finds it
  only as often as the view model says;
- **targets**: the goal text names every target, so how many are still unseen is known;
- **containers**: their number is not told. The test set has 2 ("Rare") or 5 ("Enough") per
  task; the prior picks one of the settings still possible given how many have been found (the
  larger one when more than 2 have been seen; beyond 5 found, none are left);
- **positions** inside a room: uniform over the room's extent (centre ± its half size), redrawn
  (up to a few times) where the team has stood within the near radius, since anything there
  would have been seen.

A sampled world has its own seed (drawn from the sampling generator), so what its future looks
find is the sample's randomness, never the episode's.
"""

from __future__ import annotations

import math
import random

from gamellm.tasks.transport.layouts import object_room_types
from gamellm.tasks.transport.observation import Placed, TransportObservation, known_world
from gamellm.tasks.transport.world import TransportWorld

CONTAINER_SETTINGS = (2, 5)  # "Rare" and "Enough" (task_rules.md §1)
NO_OBJECT_ROOM = "Bedroom"
BANNED_CONTAINER_ROOM = {"food": "Office", "stuff": "Kitchen"}
CONTAINER_NAMES = {"food": "plate", "stuff": "basket"}
REDRAWS = 8


def object_rooms(obs: TransportObservation, containers: bool) -> list[int]:
    """Rooms where an unseen target (or container) may still lie (explored ones included)."""
    if obs.full_information:
        return []
    kinds = set(object_room_types(obs.house.task)) - {NO_OBJECT_ROOM}
    if containers:
        kinds.discard(BANNED_CONTAINER_ROOM.get(obs.house.task, ""))
    return [r for r, room in enumerate(obs.house.rooms) if room.type in kinds]


def _looks(obs: TransportObservation) -> tuple[int, ...]:
    return obs.looks or tuple(int(e) for e in obs.explored)


def room_weights(obs: TransportObservation, rooms: list[int]) -> list[float]:
    """Posterior weight of each room for one unseen object: the share a room's looks miss."""
    looks = _looks(obs)
    return [1.0 - obs.house.view.seen_after(looks[r]) for r in rooms]


def _visibility(obs: TransportObservation, room: int, rng: random.Random) -> float:
    """A visibility consistent with not having been seen in `room`'s looks so far."""
    seen = obs.house.view.seen_after(_looks(obs)[room])
    return seen + (1.0 - seen) * rng.random()


def unseen_container_count(obs: TransportObservation, rng: random.Random) -> int:
    """Containers still to find under the prior (a setting consistent with those found)."""
    found = sum(1 for it in obs.items if not it.target)
    settings = [n for n in CONTAINER_SETTINGS if n >= found]
    if not settings:
        return 0
    return rng.choice(settings) - found


def _spot(obs: TransportObservation, room: int, rng: random.Random) -> tuple[float, float]:
    r = obs.house.rooms[room]
    near2 = obs.house.view.near_radius**2
    stood = [(x, z) for q, x, z in obs.viewpoints if q == room]
    spot = r.centre
    for _ in range(REDRAWS):
        spot = (
            r.centre[0] + rng.uniform(-r.half[0], r.half[0]),
            r.centre[1] + rng.uniform(-r.half[1], r.half[1]),
        )
        if all((spot[0] - x) ** 2 + (spot[1] - z) ** 2 > near2 for x, z in stood):
            break
    return spot


def sample_world(
    obs: TransportObservation, rng: random.Random, spread: float | None = None
) -> TransportWorld:
    """A world holding what `obs` knows, with its unseen objects drawn from the prior.

    (`spread` is accepted for compatibility and unused: positions follow the rooms' extents.)"""
    del spread
    target_rooms = object_rooms(obs, containers=False)
    box_rooms = object_rooms(obs, containers=True)
    unseen = obs.house.n_targets - sum(1 for it in obs.items if it.target)
    targets: list[Placed | None] = []
    weights = room_weights(obs, target_rooms)
    for _ in range(unseen):
        if not target_rooms or not math.fsum(weights):
            targets.append(None)
            continue
        room = rng.choices(target_rooms, weights)[0]
        targets.append(Placed(room, _spot(obs, room, rng), "object", _visibility(obs, room, rng)))
    boxes = []
    wanted = unseen_container_count(obs, rng) if box_rooms else 0
    box_weights = room_weights(obs, box_rooms)
    for _ in range(wanted):
        room = rng.choices(box_rooms, box_weights)[0]
        name = CONTAINER_NAMES.get(obs.house.task, "box")
        boxes.append(Placed(room, _spot(obs, room, rng), name, _visibility(obs, room, rng)))
    return known_world(obs, targets, boxes, seed=rng.randrange(1 << 62))
