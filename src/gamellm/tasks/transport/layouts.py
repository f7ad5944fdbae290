"""Household-transport layouts: the 24 TDW-MAT test episodes shipped with gamellm, and their loader.

The data file `gamellm/tasks/transport/data/transport_episodes.json` holds facts, converted by
`convert_shared()` from the shared TDW-MAT extract (Co-LLM-Agents' `tdw_mat/dataset/
dataset_test`, MIT; bed positions and floor sections from TDW's BSD-2 `floorplan_layouts.json`
and `floorplan_floods.json`). Per episode it keeps the region list, the bed, the agents' start
positions, the task's targets and containers (name, room type, position), per room type the floor
positions of every object the layout file places (both tasks), and a `geometry` block.

Rooms are the layout's **regions** (TDW-MAT's rooms are `<Type> (1000*(i+1))`, one per region;
task_rules.md §1), not room types: a house with three Livingrooms has three rooms to explore.
Where the data leaves gaps (TDW reports room bounds only at runtime, task_rules.md "Gaps") the
loader makes these documented choices (details and checks in docs/explanation/simulators.md):

- **Region centres.** Given in `geometry.regions` (scene 5a: the TDW flood floor-section centres;
  generated houses: their grid), else estimated by clustering the placements of each room type
  into as many clusters as the layout has regions of that type (2a); the single Bedroom's is the
  bed. Which cluster gets which region index of its type is not knowable (clusters are taken in
  order of x, then z).
- **Objects' regions.** Given per object (`region`, generated houses), else the nearest region
  centre among the regions of the object's recorded type.
- **Doors.** `geometry.doors` lists door positions between regions (5a: the flood sections'
  adjacency, a door midway between adjacent section centres); `geometry.hub` names a region that
  joins every other (2a: its floor sections form a star; the hub is taken to be the Porch, which
  holds no objects and is not a room; it lies at the mean of the room centres, each door midway);
  without either, every pair of rooms shares a door midway between their centres.
- Porch regions are not rooms (the TDW env leaves them out too).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from gamellm.errors import InputError

DATA_FORMAT = "gamellm.transport.layouts/1"
NAMED_ROOM_TYPES = ("Livingroom", "Kitchen", "Bedroom", "Office")
#: The team's names in order: two agents (the paper's task) by default, up to four
#: (`gamellm transport --agents N`).
AGENT_NAMES = ("Alice", "Bob", "Carol", "Dave")
MAX_AGENTS = len(AGENT_NAMES)
# Where a task's objects can be (the public model): never in the Bedroom (task_rules.md §1);
# food containers never in an Office, stuff containers never in a Kitchen (§1); and in all 24
# test episodes food targets lie only in Livingrooms and Kitchens, stuff targets only in
# Livingrooms and Offices (per_room_counts of the extract; the scene generator's rule).
OBJECT_ROOM_TYPES: dict[str, tuple[str, ...]] = {
    "food": ("Livingroom", "Kitchen"),
    "stuff": ("Livingroom", "Office"),
}


def object_room_types(task: str) -> tuple[str, ...]:
    """Room types that may hold a task's targets and containers (any but the Bedroom if the
    task is not one of TDW-MAT's two)."""
    return OBJECT_ROOM_TYPES.get(task, tuple(t for t in NAMED_ROOM_TYPES if t != "Bedroom"))


Point = tuple[float, float]


@dataclass(frozen=True)
class Room:
    """One room: a region of the layout; `centre` is (x, z) in metres, `half` its half extents
    (x, z) as far as known (used to place objects a belief has not seen)."""

    name: str
    type: str
    centre: Point
    regions: int = 1  # always 1: rooms are regions (kept for records and callers)
    region: int = -1  # the region index in the layout
    half: Point = (2.5, 2.5)


@dataclass(frozen=True)
class Door:
    """A door at `pos` between two regions (region indices; a region may be a non-room area)."""

    pos: Point
    areas: tuple[int, int]


@dataclass(frozen=True)
class Item:
    """A target object or a container, where the layout puts it."""

    id: int
    name: str
    room: str
    pos: Point
    on_furniture: bool = False


@dataclass(frozen=True)
class Layout:
    """Everything the simulator needs about one episode's house."""

    name: str
    task: str
    rooms: tuple[Room, ...]
    bed: Point
    bed_room: str
    starts: tuple[Point, ...]
    targets: tuple[Item, ...]
    containers: tuple[Item, ...]
    doors: tuple[Door, ...] = ()

    def room(self, name: str) -> Room:
        """The room called `name` (KeyError if absent)."""
        for room in self.rooms:
            if room.name == name:
                return room
        raise KeyError(name)

    def goal_text(self) -> str:
        """'2 orange, 3 apple, ...' in first-seen order, as the TDW env's goal description."""
        counts: dict[str, int] = {}
        for item in self.targets:
            counts[item.name] = counts.get(item.name, 0) + 1
        return ", ".join(f"{n} {name}" for name, n in counts.items())


# ----------------------------------------------------------------------------------------------
# Loading and validation of the data format


def _field(record: Mapping[str, Any], key: str, where: str) -> Any:
    if not isinstance(record, Mapping) or key not in record:
        raise InputError(f"{where}: missing field '{key}'")
    return record[key]


def _point(value: Any, where: str) -> Point:
    if not isinstance(value, Sequence) or len(value) not in (2, 3):
        raise InputError(f"{where}: expected [x, z] or [x, y, z], got {value!r}")
    try:
        coords = [float(v) for v in value]
    except (TypeError, ValueError) as exc:
        raise InputError(f"{where}: non-numeric coordinate in {value!r}") from exc
    if not all(math.isfinite(c) for c in coords):
        raise InputError(f"{where}: non-finite coordinate in {value!r}")
    return (coords[0], coords[-1])


def _mean(points: Sequence[Point]) -> Point:
    return (sum(p[0] for p in points) / len(points), sum(p[1] for p in points) / len(points))


def _d2(a: Point, b: Point) -> float:
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


def cluster_points(points: Sequence[Point], k: int) -> list[Point]:
    """`k` cluster centres of `points` (deterministic k-means, farthest-point start), in order of
    x then z. A cluster left empty keeps its start point."""
    pts = sorted(points)
    if k <= 1 or len(pts) <= 1:
        return [_mean(pts)] * max(k, 1)
    centres = [pts[0]]
    while len(centres) < k:
        centres.append(max(pts, key=lambda p: min(_d2(p, c) for c in centres)))
    for _ in range(100):
        groups: list[list[Point]] = [[] for _ in centres]
        for p in pts:
            groups[min(range(k), key=lambda j: _d2(p, centres[j]))].append(p)
        moved = [_mean(g) if g else c for g, c in zip(groups, centres, strict=True)]
        if moved == centres:
            break
        centres = moved
    return sorted(centres)


def _geometry_centres(geometry: Mapping[str, Any], where: str) -> dict[int, tuple[Point, Point]]:
    out: dict[int, tuple[Point, Point]] = {}
    regions = geometry.get("regions", [])
    if not isinstance(regions, list):
        raise InputError(f"{where}.geometry.regions: expected a list")
    for i, reg in enumerate(regions):
        w = f"{where}.geometry.regions[{i}]"
        index = int(_field(reg, "region_index", w))
        half = _point(reg.get("half_size", [2.5, 2.5]), f"{w}.half_size")
        out[index] = (_point(_field(reg, "centre", w), f"{w}.centre"), half)
    return out


def layout_from_record(record: Mapping[str, Any], where: str = "episode") -> Layout:
    """Build a `Layout` from one episode record of the data format (InputError names the field)."""
    regions = _field(record, "regions", where)
    if not isinstance(regions, list) or not regions:
        raise InputError(f"{where}.regions: expected a non-empty list")
    placements = _field(record, "room_placements", where)
    if not isinstance(placements, Mapping):
        raise InputError(f"{where}.room_placements: expected an object of room type -> positions")
    bed = _point(_field(_field(record, "bed", where), "pos", f"{where}.bed"), f"{where}.bed.pos")
    geometry = record.get("geometry") or {}
    if not isinstance(geometry, Mapping):
        raise InputError(f"{where}.geometry: expected an object")

    named: list[tuple[int, str, str]] = []  # (region index, type, env name)
    for i, region in enumerate(regions):
        rtype = _field(region, "type", f"{where}.regions[{i}]")
        if rtype not in NAMED_ROOM_TYPES:
            continue  # Porch and other unnamed regions are not rooms in the TDW env either
        index = int(region.get("region_index", i))
        named.append((index, rtype, str(_field(region, "env_name", f"{where}.regions[{i}]"))))
    types = [t for _, t, _ in named]
    if types.count("Bedroom") != 1:
        raise InputError(f"{where}.regions: expected exactly one Bedroom (the bed's room)")

    given = _geometry_centres(geometry, where)
    centre: dict[int, Point] = {}
    half: dict[int, Point] = {}
    for rtype in dict.fromkeys(types):
        indices = [i for i, t, _ in named if t == rtype]
        if all(i in given for i in indices):
            for i in indices:
                centre[i], half[i] = given[i]
            continue
        if rtype == "Bedroom":
            centre[indices[0]] = bed
            continue
        pts = [_point(p, f"{where}.room_placements.{rtype}") for p in placements.get(rtype, [])]
        if not pts:
            raise InputError(f"{where}.room_placements.{rtype}: no positions for a room")
        for i, c in zip(indices, cluster_points(pts, len(indices)), strict=True):
            centre[i] = c
    rooms = tuple(
        Room(name=n, type=t, centre=centre[i], region=i, half=half.get(i, (2.5, 2.5)))
        for i, t, n in named
    )
    by_region = {room.region: room for room in rooms}
    doors = _doors(geometry, rooms, where)

    def items(key: str) -> tuple[Item, ...]:
        raw = _field(record, key, where)
        if not isinstance(raw, list):
            raise InputError(f"{where}.{key}: expected a list")
        out = []
        for i, obj in enumerate(raw):
            w = f"{where}.{key}[{i}]"
            rtype = _field(obj, "room", w)
            if rtype not in types or rtype == "Bedroom":
                raise InputError(f"{w}.room: '{rtype}' is not a room of this layout with objects")
            pos = _point(_field(obj, "pos", w), f"{w}.pos")
            if "region" in obj:
                room = by_region.get(int(obj["region"]))
                if room is None or room.type != rtype:
                    raise InputError(f"{w}.region: {obj['region']!r} is no {rtype} of this layout")
            else:  # the nearest region of the recorded type
                room = min((r for r in rooms if r.type == rtype), key=lambda r: _d2(r.centre, pos))
            out.append(
                Item(
                    id=int(_field(obj, "id", w)),
                    name=str(_field(obj, "name", w)),
                    room=room.name,
                    pos=pos,
                    on_furniture=bool(obj.get("on_furniture", False)),
                )
            )
        return tuple(out)

    targets = items("targets")
    containers = items("containers")
    if not targets:
        raise InputError(f"{where}.targets: an episode needs at least one target")
    ids = [it.id for it in targets + containers]
    if len(set(ids)) != len(ids):
        raise InputError(f"{where}: object ids must be unique")
    starts_raw = _field(record, "agent_start", where)
    # agents 0 and 1 always (the test layouts give two); more where the record has them
    # (generated houses give MAX_AGENTS), in order, so that agent k's start is key str(k)
    count = 2
    while count < MAX_AGENTS and isinstance(starts_raw, Mapping) and str(count) in starts_raw:
        count += 1
    starts = tuple(
        _point(_field(starts_raw, str(k), f"{where}.agent_start"), f"{where}.agent_start.{k}")
        for k in range(count)
    )
    return Layout(
        name=str(_field(record, "name", where)),
        task=str(_field(record, "task", where)),
        rooms=rooms,
        bed=bed,
        bed_room=rooms[types.index("Bedroom")].name,
        starts=starts,
        targets=targets,
        containers=containers,
        doors=doors,
    )


def _midpoint(a: Point, b: Point) -> Point:
    return ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)


def _doors(geometry: Mapping[str, Any], rooms: Sequence[Room], where: str) -> tuple[Door, ...]:
    """The doors of a layout (see the module docstring for the three cases)."""
    centre = {r.region: r.centre for r in rooms}
    if "doors" in geometry:
        raw = geometry["doors"]
        if not isinstance(raw, list):
            raise InputError(f"{where}.geometry.doors: expected a list")
        out = []
        for i, door in enumerate(raw):
            w = f"{where}.geometry.doors[{i}]"
            between = _field(door, "between", w)
            if not isinstance(between, Sequence) or len(between) != 2:
                raise InputError(f"{w}.between: expected two region indices")
            a, b = int(between[0]), int(between[1])
            if "pos" in door:
                pos = _point(door["pos"], f"{w}.pos")
            elif a in centre and b in centre:
                pos = _midpoint(centre[a], centre[b])
            else:
                raise InputError(f"{w}.pos: needed for a door to a region that is not a room")
            out.append(Door(pos=pos, areas=(a, b)))
        return tuple(out)
    if "hub" in geometry:
        hub = int(geometry["hub"])
        middle = _mean([r.centre for r in rooms])
        return tuple(
            Door(pos=_midpoint(r.centre, middle), areas=(r.region, hub))
            for r in rooms
            if r.region != hub
        )
    return tuple(
        Door(pos=_midpoint(a.centre, b.centre), areas=(a.region, b.region))
        for n, a in enumerate(rooms)
        for b in rooms[n + 1 :]
    )


def load_layouts(path: str | Path | None = None) -> list[Layout]:
    """The layouts of a data file; without `path`, the 24 shipped TDW-MAT test episodes."""
    if path is None:
        text = (
            resources.files("gamellm.tasks.transport")
            .joinpath("data/transport_episodes.json")
            .read_text()
        )
        where = "transport_episodes.json"
    else:
        try:
            text = Path(path).read_text()
        except OSError as exc:
            raise InputError(f"{path}: cannot read ({exc.strerror})") from exc
        where = str(path)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not JSON ({exc.msg} at line {exc.lineno})") from exc
    if _field(doc, "format", where) != DATA_FORMAT:
        raise InputError(f"{where}.format: expected '{DATA_FORMAT}'")
    episodes = _field(doc, "episodes", where)
    if not isinstance(episodes, list):
        raise InputError(f"{where}.episodes: expected a list")
    return [layout_from_record(r, f"{where}.episodes[{i}]") for i, r in enumerate(episodes)]


def load_records(path: str | Path | None = None) -> dict[str, Any]:
    """The raw JSON document of a data file (default: the shipped one)."""
    if path is None:
        return json.loads(
            resources.files("gamellm.tasks.transport")
            .joinpath("data/transport_episodes.json")
            .read_text()
        )
    return json.loads(Path(path).read_text())


# ----------------------------------------------------------------------------------------------
# Conversion from the shared extract (run once; the result is the shipped data file)


def _xz(pos: Sequence[float]) -> list[float]:
    return [round(float(pos[0]), 2), round(float(pos[-1]), 2)]


def _layout_placements(raw_dir: Path, scene: str, layout: str) -> dict[str, list[list[float]]]:
    """Floor (x, z) of every object one TDW layout file places, grouped by metadata room type."""
    commands = json.loads((raw_dir / f"{scene}_{layout}.json").read_text())
    meta = json.loads((raw_dir / f"{scene}_{layout}_metadata.json").read_text())
    room_list = meta["object_room_list"]
    if isinstance(room_list, str):
        room_list = json.loads(room_list.replace("'", '"'))
    added = [c for c in commands if c.get("$type") == "add_object"]
    if len(added) != len(room_list):
        raise InputError(
            f"{scene}_{layout}: {len(added)} add_object commands, {len(room_list)} rooms"
        )
    out: dict[str, list[list[float]]] = {}
    for cmd, (model, rtype) in zip(added, room_list, strict=True):
        if cmd["name"] != model:
            raise InputError(f"{scene}_{layout}: object order differs from object_room_list")
        p = cmd["position"]
        out.setdefault(rtype, []).append(_xz((p["x"], p["y"], p["z"])))
    return out


def _scene_geometry(shared: Path, scene: str, scene_episodes: Sequence[Mapping[str, Any]]) -> Any:
    """The `geometry` block of one scene's episodes, from TDW's `floorplan_floods.json`.

    Floor sections with distinct positions (5a): each region index is matched to one section by
    the assignment of regions to sections under which every placement (all layout files of the
    scene, both tasks) and every bed lies nearest a section of a region of its recorded type
    (exhaustive over all assignments, the first best one in `itertools` order: two regions with
    the same type in every layout cannot be told apart); doors midway between adjacent sections.
    Sections that share one placeholder position (2a) give adjacency only: a star, whose hub is
    taken to be the scene's Porch region (see the module docstring). None when neither applies.
    """
    import itertools

    floods_path = shared / "raw" / "tdw" / "floorplan_floods.json"
    sections = json.loads(floods_path.read_text()).get(scene[0])
    if not sections:
        return None
    names = sorted(sections, key=int)
    source = "threedworld-mit/tdw v1.11.23 Python/tdw/add_ons/floorplan_floods.json"
    pos = {n: (sections[n]["position"]["x"], sections[n]["position"]["z"]) for n in names}
    if len(set(pos.values())) == 1:
        porch = {
            r["region_index"] for ep in scene_episodes for r in ep["rooms"] if r["type"] == "Porch"
        }
        hub_is_star = any(len(sections[n]["adjacent_floors"]) == len(names) - 1 for n in names)
        if len(porch) != 1 or not hub_is_star:
            return None
        return {
            "source": f"{source}: adjacency only (a star); hub assumed to be the Porch region",
            "hub": porch.pop(),
        }
    regions = sorted({r["region_index"] for ep in scene_episodes for r in ep["rooms"]})
    if len(regions) != len(names):
        return None
    raw_dir = shared / "raw" / "dataset_test"
    files = []
    for ep in scene_episodes:
        types = {r["region_index"]: r["type"] for r in ep["rooms"]}
        places = _layout_placements(raw_dir, ep["scene"], ep["layout"])
        points = [(t, tuple(p)) for t, ps in places.items() for p in ps]
        points.append(("Bedroom", (ep["goal"]["pos"][0], ep["goal"]["pos"][2])))
        files.append((types, points))

    def cost(perm: tuple[str, ...]) -> float:
        at = dict(zip(regions, perm, strict=True))
        total = 0.0
        for types, points in files:
            for rtype, p in points:
                total += min(math.dist(p, pos[at[r]]) for r in regions if types.get(r) == rtype)
        return total

    best = min(itertools.permutations(names), key=cost)
    at = dict(zip(regions, best, strict=True))
    floor_region = {f: r for r, f in at.items()}
    doors = []
    for n in names:
        for m in sections[n]["adjacent_floors"]:
            a, b = floor_region[n], floor_region[m]
            if a < b:
                mid = ((pos[n][0] + pos[m][0]) / 2, (pos[n][1] + pos[m][1]) / 2)
                doors.append({"between": [a, b], "pos": [round(mid[0], 3), round(mid[1], 3)]})
    return {
        "source": f"{source}: floor-section centres and adjacency; regions matched to sections"
        " by nearest placements (gamellm.tasks.transport.layouts._scene_geometry)",
        "regions": [
            {
                "region_index": r,
                "section": sections[at[r]]["name"],
                "centre": [round(pos[at[r]][0], 3), round(pos[at[r]][1], 3)],
            }
            for r in regions
        ],
        "doors": sorted(doors, key=lambda d: d["between"]),
    }


def convert_shared(shared_dir: str | Path) -> dict[str, Any]:
    """Convert the shared TDW-MAT extract (episodes.json + raw/) into the shipped data format."""
    shared = Path(shared_dir)
    raw_dir = shared / "raw" / "dataset_test"
    source = json.loads((shared / "episodes.json").read_text())
    geometry = {
        scene: _scene_geometry(shared, scene, [ep for ep in source if ep["scene"] == scene])
        for scene in dict.fromkeys(ep["scene"] for ep in source)
    }
    episodes = []
    for ep in source:

        def obj(o: Mapping[str, Any]) -> dict[str, Any]:
            return {
                "id": o["id"],
                "name": o["name"],
                "model": o["model"],
                "room": o["room"],
                "pos": [round(float(v), 2) for v in o["pos"]],
                "on_furniture": bool(o["on_furniture"]),
            }

        episodes.append(
            {
                "name": f"tdwmat-{ep['episode']:02d}",
                "episode": ep["episode"],
                "scene": ep["scene"],
                "layout": ep["layout"],
                "container_setting": ep["container_setting"],
                "task": ep["task"],
                "regions": [
                    {k: r[k] for k in ("region_index", "type", "env_name")} for r in ep["rooms"]
                ],
                "bed": {"model": ep["goal"]["model"], "pos": _xz(ep["goal"]["pos"])},
                "agent_start": {k: _xz(v) for k, v in ep["agent_start"].items()},
                "goal_description": ep["goal_description"],
                "targets": [obj(o) for o in ep["targets"]],
                "containers": [obj(o) for o in ep["containers"]],
                "room_placements": _layout_placements(raw_dir, ep["scene"], ep["layout"]),
                **({"geometry": geometry[ep["scene"]]} if geometry[ep["scene"]] else {}),
            }
        )
    return {
        "format": DATA_FORMAT,
        "source": {
            "dataset": "UMass-Foundation-Model/Co-LLM-Agents"
            " @ 48d0f05e819f783eab78ab4733a017613dbdf4e9, tdw_mat/dataset/dataset_test"
            " (test_env.json, {scene}_{L}_{S}.json, *_metadata.json)",
            "dataset_licence": "MIT (tdw_mat/LICENSE, Copyright (c) 2023 Esther Alter)",
            "bed_positions": "threedworld-mit/tdw v1.11.23"
            " Python/tdw/add_ons/floorplan_layouts.json",
            "bed_licence": "BSD-2-Clause (TDW LICENSE.txt, Copyright 2020 Massachusetts Institute"
            " of Technology)",
            "converted_by": "gamellm.tasks.transport.layouts.convert_shared(SHARED_TDWMAT_DIR)",
            "positions": "metres, rounded to 2 decimals; as placed before physics settles",
            "room_placements": "floor (x, z) of every object the layout file places, by the room"
            " type its metadata records (both tasks); used only to place room centres",
            "geometry": "derived (not in the dataset): region centres and doors from TDW"
            " floorplan_floods.json (BSD-2) where it has positions (5a), adjacency only (2a)",
        },
        "episodes": episodes,
    }


def main() -> None:  # pragma: no cover - maintenance entry point
    """Regenerate the shipped data file: `python -m gamellm.tasks.transport.layouts SHARED OUT`."""
    import sys

    shared, out = sys.argv[1], sys.argv[2]
    Path(out).write_text(json.dumps(convert_shared(shared), indent=1) + "\n")


if __name__ == "__main__":  # pragma: no cover
    main()
