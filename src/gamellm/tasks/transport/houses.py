"""Seeded generator of new houses in the shipped layout format (calibration and stress tests).

A house is a grid of square regions (`cell` metres wide, like TDW-MAT's 5–6 m floor sections),
two rows of `columns` (3 or 4 by default: 6 or 8 regions, as the test scenes); each region gets
a room type: one Bedroom (which holds the bed and nothing else), one Kitchen, one to two Offices,
and Livingrooms for the rest. Doors join neighbouring regions: a random spanning tree of the
grid (so every room can be reached) plus each other neighbouring pair with probability
`extra_doors`, at a random point of the shared wall. Targets and containers follow the TDW-MAT
placement rules (task_rules.md §1; `layouts.object_room_types`): none in the Bedroom; food in
Livingrooms and Kitchens, stuff in Livingrooms and Offices; containers on the floor, the "Rare"
setting's 2 in one room and the "Enough" setting's 5 in at most two (`scene_generate.py`'s
`container_limit, container_room_limit`). Every house gives a start for each of the
`layouts.MAX_AGENTS` agents (any room but the Bedroom); agents 2 and 3 (Carol, Dave) are drawn
last, so the house and the first two starts are the same whatever the team's size. The record
has the same fields as a converted test episode plus explicit geometry, so the simulator and
every planner treat both alike. Same seed, same house.
"""

from __future__ import annotations

import random
from typing import Any

from gamellm.errors import InputError
from gamellm.tasks.transport.layouts import (
    MAX_AGENTS,
    Layout,
    layout_from_record,
    object_room_types,
)

FOOD = ("bread", "burger", "loaf_bread", "apple", "banana", "orange")
FOOD_CONTAINERS = ("bowl", "plate", "tea_tray")
STUFF = ("calculator", "mouse", "pen", "lighter", "purse", "iphone")
STUFF_CONTAINERS = ("plastic_basket", "wicker_basket", "wood_basket")
BANNED_CONTAINER_ROOM = {"food": "Office", "stuff": "Kitchen"}


def _doors(
    rng: random.Random, columns: int, cell: float, extra: float
) -> list[tuple[int, int, float, float]]:
    """(region a, region b, x, z) of each door: a random spanning tree plus extra pairs."""

    def index(r: int, c: int) -> int:
        return r * columns + c

    pairs = [(index(r, c), index(r, c + 1)) for r in range(2) for c in range(columns - 1)]
    pairs += [(index(0, c), index(1, c)) for c in range(columns)]
    rng.shuffle(pairs)
    parent = list(range(2 * columns))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    chosen = []
    for a, b in pairs:
        if root(a) != root(b):
            parent[root(a)] = root(b)
            chosen.append((a, b))
        elif rng.random() < extra:
            chosen.append((a, b))
    out = []
    slack = cell / 2 - 1.0
    for a, b in sorted(chosen):
        (ra, ca), (rb, cb) = divmod(a, columns), divmod(b, columns)
        x = ((ca + cb) / 2 - (columns - 1) / 2) * cell
        z = ((ra + rb) / 2 - 0.5) * cell
        if ra == rb:  # a wall along z between horizontal neighbours
            z += rng.uniform(-slack, slack)
        else:
            x += rng.uniform(-slack, slack)
        out.append((a, b, round(x, 2), round(z, 2)))
    return out


def generate_record(
    seed: int,
    n_targets: int = 10,
    n_containers: int | None = None,
    columns: int | None = None,
    cell: float = 5.5,
    task: str | None = None,
    extra_doors: float = 0.3,
) -> dict[str, Any]:
    """One generated house as a data-format record (see module docstring)."""
    if n_targets < 1:
        raise InputError(f"n_targets: expected at least 1, got {n_targets}")
    rng = random.Random(seed)
    columns = columns if columns is not None else rng.choice((3, 4))
    if columns < 2:
        raise InputError(f"columns: expected at least 2, got {columns}")
    task = task or rng.choice(("food", "stuff"))
    if task not in ("food", "stuff"):
        raise InputError(f"task: expected 'food' or 'stuff', got {task!r}")
    if n_containers is None:
        n_containers = rng.choice((2, 5))
    n_regions = 2 * columns
    types = ["Bedroom", "Kitchen", "Office"]
    types += ["Office" if rng.random() < 0.2 else "Livingroom" for _ in range(n_regions - 3)]
    if "Livingroom" not in types:
        types[-1] = "Livingroom"
    rng.shuffle(types)
    centres = [
        ((c - (columns - 1) / 2) * cell, (r - 0.5) * cell) for r in range(2) for c in range(columns)
    ]

    def spot(region: int, margin: float = 0.5) -> list[float]:
        cx, cz = centres[region]
        half = cell / 2 - margin
        x, z = cx + rng.uniform(-half, half), cz + rng.uniform(-half, half)
        return [round(x, 2), 0.1, round(z, 2)]

    names, boxes = (FOOD, FOOD_CONTAINERS) if task == "food" else (STUFF, STUFF_CONTAINERS)
    kinds = object_room_types(task)
    object_regions = [i for i, t in enumerate(types) if t in kinds]
    box_regions = [i for i in object_regions if types[i] != BANNED_CONTAINER_ROOM[task]]
    next_id = rng.randrange(100_000, 900_000)

    def place(kind_names: tuple[str, ...], regions: list[int], count: int) -> list[dict[str, Any]]:
        nonlocal next_id
        out = []
        for _ in range(count):
            region = rng.choice(regions)
            next_id += rng.randrange(1, 5000)
            out.append(
                {
                    "id": next_id,
                    "name": rng.choice(kind_names),
                    "room": types[region],
                    "region": region,
                    "pos": spot(region),
                    "on_furniture": False,
                }
            )
        return out

    targets = place(names, object_regions, n_targets)
    container_rooms = 1 if n_containers <= 2 else 2  # "Rare": one room; "Enough": at most two
    rooms_for_boxes = rng.sample(box_regions, min(container_rooms, len(box_regions)))
    containers = place(boxes, rooms_for_boxes, n_containers) if box_regions else []
    bed_region = types.index("Bedroom")
    placements: dict[str, list[list[float]]] = {}
    for i, t in enumerate(types):
        placements.setdefault(t, []).append([round(centres[i][0], 2), round(centres[i][1], 2)])
    start_regions = [i for i, t in enumerate(types) if t != "Bedroom"]
    starts = {str(k): spot(rng.choice(start_regions))[::2] for k in range(2)}
    doors = _doors(rng, columns, cell, extra_doors)
    record = {
        "name": f"generated-{seed}",
        "scene": "generated",
        "layout": f"{columns}x2",
        "container_setting": "enough" if n_containers >= 5 else "rare",
        "task": task,
        "regions": [
            {"region_index": i, "type": t, "env_name": f"<{t}> ({1000 * (i + 1)})"}
            for i, t in enumerate(types)
        ],
        "bed": {"model": "bed", "pos": spot(bed_region, margin=1.0)[::2]},
        "agent_start": starts,
        "targets": targets,
        "containers": containers,
        "room_placements": placements,
        "geometry": {
            "source": "generated (gamellm.tasks.transport.houses)",
            "regions": [
                {
                    "region_index": i,
                    "centre": [round(c[0], 2), round(c[1], 2)],
                    "half_size": [cell / 2, cell / 2],
                }
                for i, c in enumerate(centres)
            ],
            "doors": [{"between": [a, b], "pos": [x, z]} for a, b, x, z in doors],
        },
    }
    # the starts of agents 2.. (teams of three and four) are drawn after everything else, so
    # that a house and its first two starts do not depend on them (two-agent houses as before)
    for k in range(2, MAX_AGENTS):
        starts[str(k)] = spot(rng.choice(start_regions))[::2]
    return record


def generate_layout(seed: int, **kwargs: Any) -> Layout:
    """A generated house ready for `TransportEnv` (keyword arguments as `generate_record`)."""
    return layout_from_record(generate_record(seed, **kwargs), where=f"generated house {seed}")


def generate_layouts(n: int, seed: int, **kwargs: Any) -> list[Layout]:
    """`n` houses, house i from seed `seed + i` (so a house does not depend on `n`)."""
    if n < 1:
        raise InputError(f"--generated: expected at least 1 house, got {n}")
    return [generate_layout(seed + i, **kwargs) for i in range(n)]
