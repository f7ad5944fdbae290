"""Household-transport layouts: the 24 TDW-MAT test episodes shipped with gamellm, and their loader.

The data file `gamellm/tasks/transport/data/transport_episodes.json` holds facts only, converted by
`convert_shared()` from the shared TDW-MAT extract (Co-LLM-Agents' `tdw_mat/dataset/
dataset_test`, MIT; bed positions from TDW's BSD-2 `floorplan_layouts.json`). Per episode it keeps
the region list, the bed, the agents' start positions, the task's targets and containers (name,
room type, position) and, per room type, the floor positions of every object the layout file
places (both tasks), which is all the room geometry the data holds.

Where the data leaves gaps the loader makes these documented choices:

- **Rooms that occur twice.** Objects are recorded by room *type* only, so the regions of one type
  are merged into one abstract room, named after its first region (`<Livingroom> (1000)`); it
  remembers how many regions it spans (exploring it costs that many explore units).
- **Room geometry.** No bounds or centres are stored anywhere, so a room's centre is the mean
  floor position of all objects the layout places in that type (both tasks; 30 per layout); the
  Bedroom's centre is the bed. Porch regions are not rooms (the TDW env leaves them out too).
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
AGENT_NAMES = ("Alice", "Bob")

Point = tuple[float, float]


@dataclass(frozen=True)
class Room:
    """One abstract room: all regions of one type merged; `centre` is (x, z) in metres."""

    name: str
    type: str
    centre: Point
    regions: int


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


def layout_from_record(record: Mapping[str, Any], where: str = "episode") -> Layout:
    """Build a `Layout` from one episode record of the data format (InputError names the field)."""
    regions = _field(record, "regions", where)
    if not isinstance(regions, list) or not regions:
        raise InputError(f"{where}.regions: expected a non-empty list")
    placements = _field(record, "room_placements", where)
    if not isinstance(placements, Mapping):
        raise InputError(f"{where}.room_placements: expected an object of room type -> positions")
    bed = _point(_field(_field(record, "bed", where), "pos", f"{where}.bed"), f"{where}.bed.pos")

    first_name: dict[str, str] = {}
    region_count: dict[str, int] = {}
    for i, region in enumerate(regions):
        rtype = _field(region, "type", f"{where}.regions[{i}]")
        if rtype not in NAMED_ROOM_TYPES:
            continue  # Porch and other unnamed regions are not rooms in the TDW env either
        first_name.setdefault(rtype, _field(region, "env_name", f"{where}.regions[{i}]"))
        region_count[rtype] = region_count.get(rtype, 0) + 1
    if "Bedroom" not in first_name:
        raise InputError(f"{where}.regions: no Bedroom (the bed's room)")

    rooms: list[Room] = []
    for rtype, name in first_name.items():
        if rtype == "Bedroom":
            centre = bed
        else:
            pts = [_point(p, f"{where}.room_placements.{rtype}") for p in placements.get(rtype, [])]
            if not pts:
                raise InputError(f"{where}.room_placements.{rtype}: no positions for a room")
            centre = (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))
        rooms.append(Room(name=name, type=rtype, centre=centre, regions=region_count[rtype]))

    def items(key: str) -> tuple[Item, ...]:
        raw = _field(record, key, where)
        if not isinstance(raw, list):
            raise InputError(f"{where}.{key}: expected a list")
        out = []
        for i, obj in enumerate(raw):
            w = f"{where}.{key}[{i}]"
            rtype = _field(obj, "room", w)
            if rtype not in first_name or rtype == "Bedroom":
                raise InputError(f"{w}.room: '{rtype}' is not a room of this layout with objects")
            out.append(
                Item(
                    id=int(_field(obj, "id", w)),
                    name=str(_field(obj, "name", w)),
                    room=first_name[rtype],
                    pos=_point(_field(obj, "pos", w), f"{w}.pos"),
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
    starts = tuple(
        _point(_field(starts_raw, str(k), f"{where}.agent_start"), f"{where}.agent_start.{k}")
        for k in range(2)
    )
    return Layout(
        name=str(_field(record, "name", where)),
        task=str(_field(record, "task", where)),
        rooms=tuple(rooms),
        bed=bed,
        bed_room=first_name["Bedroom"],
        starts=starts,
        targets=targets,
        containers=containers,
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


def convert_shared(shared_dir: str | Path) -> dict[str, Any]:
    """Convert the shared TDW-MAT extract (episodes.json + raw/) into the shipped data format."""
    shared = Path(shared_dir)
    raw_dir = shared / "raw" / "dataset_test"
    source = json.loads((shared / "episodes.json").read_text())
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
