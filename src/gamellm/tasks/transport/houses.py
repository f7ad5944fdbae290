"""Seeded generator of new houses in the shipped layout format (training-free stress tests).

A house is a grid of square regions (`cell` metres wide), two rows of `columns`; each region gets
a room type: one Bedroom (which holds the bed and nothing else), one Kitchen, one to two Offices,
and Livingrooms for the rest. Targets and containers follow the TDW-MAT placement rules
(task_rules.md §1): none in the Bedroom; food containers never in an Office, stuff containers
never in a Kitchen; containers on the floor. The record has the same fields as a converted test
episode, so the simulator and every planner treat both alike. Same seed, same house.
"""

from __future__ import annotations

import random
from typing import Any

from gamellm.errors import InputError
from gamellm.tasks.transport.layouts import Layout, layout_from_record

FOOD = ("bread", "burger", "loaf_bread", "apple", "banana", "orange")
FOOD_CONTAINERS = ("bowl", "plate", "tea_tray")
STUFF = ("calculator", "mouse", "pen", "lighter", "purse", "iphone")
STUFF_CONTAINERS = ("plastic_basket", "wicker_basket", "wood_basket")


def generate_record(
    seed: int,
    n_targets: int = 10,
    n_containers: int | None = None,
    columns: int = 3,
    cell: float = 5.0,
    task: str | None = None,
) -> dict[str, Any]:
    """One generated house as a data-format record (see module docstring)."""
    if n_targets < 1:
        raise InputError(f"n_targets: expected at least 1, got {n_targets}")
    if columns < 2:
        raise InputError(f"columns: expected at least 2, got {columns}")
    rng = random.Random(seed)
    task = task or rng.choice(("food", "stuff"))
    if task not in ("food", "stuff"):
        raise InputError(f"task: expected 'food' or 'stuff', got {task!r}")
    if n_containers is None:
        n_containers = rng.choice((2, 5))
    n_regions = 2 * columns
    types = ["Bedroom", "Kitchen", "Office"]
    types += ["Office" if rng.random() < 0.25 else "Livingroom" for _ in range(n_regions - 3)]
    if "Livingroom" not in types:
        types[-1] = "Livingroom"
    rng.shuffle(types)
    centres = [
        ((c - (columns - 1) / 2) * cell, (r - 0.5) * cell) for r in range(2) for c in range(columns)
    ]

    def spot(region: int) -> list[float]:
        cx, cz = centres[region]
        half = cell / 2 - 0.5
        x, z = cx + rng.uniform(-half, half), cz + rng.uniform(-half, half)
        return [round(x, 2), 0.1, round(z, 2)]

    names, boxes = (FOOD, FOOD_CONTAINERS) if task == "food" else (STUFF, STUFF_CONTAINERS)
    banned_box = "Office" if task == "food" else "Kitchen"
    object_regions = [i for i, t in enumerate(types) if t != "Bedroom"]
    box_regions = [i for i in object_regions if types[i] != banned_box]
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
                    "pos": spot(region),
                    "on_furniture": False,
                }
            )
        return out

    targets = place(names, object_regions, n_targets)
    containers = place(boxes, box_regions, n_containers)
    bed_region = types.index("Bedroom")
    placements: dict[str, list[list[float]]] = {}
    for i, t in enumerate(types):
        placements.setdefault(t, []).append([round(centres[i][0], 2), round(centres[i][1], 2)])
    starts = {str(k): spot(rng.choice(object_regions))[::2] for k in range(2)}
    return {
        "name": f"generated-{seed}",
        "scene": "generated",
        "layout": f"{columns}x2",
        "container_setting": "enough" if n_containers >= 5 else "rare",
        "task": task,
        "regions": [
            {"region_index": i, "type": t, "env_name": f"<{t}> ({1000 * (i + 1)})"}
            for i, t in enumerate(types)
        ],
        "bed": {"model": "bed", "pos": [round(centres[bed_region][0], 2), centres[bed_region][1]]},
        "agent_start": starts,
        "targets": targets,
        "containers": containers,
        "room_placements": placements,
    }


def generate_layout(seed: int, **kwargs: Any) -> Layout:
    """A generated house ready for `TransportEnv` (keyword arguments as `generate_record`)."""
    return layout_from_record(generate_record(seed, **kwargs), where=f"generated house {seed}")


def generate_layouts(n: int, seed: int, **kwargs: Any) -> list[Layout]:
    """`n` houses, house i from seed `seed + i` (so a house does not depend on `n`)."""
    if n < 1:
        raise InputError(f"--generated: expected at least 1 house, got {n}")
    return [generate_layout(seed + i, **kwargs) for i in range(n)]
