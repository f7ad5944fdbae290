"""The shipped transport data file matches the shared TDW-MAT test layouts it was converted from."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from gamellm.tasks.transport.layouts import convert_shared, load_layouts, load_records
from gamellm.tasks.transport.world import TransportWorld

# The shared folder lies beside the repository (where the sessions and CI put it);
# GAMELLM_TDWMAT names the extract's folder for a clone that lives elsewhere.
SHARED = Path(
    os.environ.get("GAMELLM_TDWMAT") or Path(__file__).resolve().parents[4] / "shared" / "tdwmat"
)
needs_shared = pytest.mark.skipif(
    not (SHARED / "episodes.json").exists(),
    reason="the shared TDW-MAT extract is not beside this clone (set GAMELLM_TDWMAT)",
)


def test_shipped_file_has_the_24_test_episodes():
    layouts = load_layouts()
    assert len(layouts) == 24
    for lay in layouts:
        assert len(lay.targets) == 10
        assert len(lay.containers) in (2, 5)
        assert sum(r.type == "Bedroom" for r in lay.rooms) == 1
        bedroom = lay.room(lay.bed_room)
        assert bedroom.type == "Bedroom" and math.dist(bedroom.centre, lay.bed) < 3.0
    doc = load_records()
    assert "Co-LLM-Agents" in doc["source"]["dataset"]
    assert "MIT" in doc["source"]["dataset_licence"]
    assert "BSD-2" in doc["source"]["bed_licence"]
    assert [e["task"] for e in doc["episodes"]] == ["food"] * 12 + ["stuff"] * 12


@needs_shared
def test_shipped_file_matches_shared_episodes():
    shared = json.loads((SHARED / "episodes.json").read_text())
    ours = load_records()["episodes"]
    assert len(ours) == len(shared)
    for mine, theirs in zip(ours, shared, strict=True):
        assert mine["episode"] == theirs["episode"]
        assert (mine["scene"], mine["layout"], mine["task"]) == (
            theirs["scene"],
            theirs["layout"],
            theirs["task"],
        )
        assert mine["bed"]["pos"] == [theirs["goal"]["pos"][0], theirs["goal"]["pos"][2]]
        for k in ("0", "1"):
            assert mine["agent_start"][k] == [
                theirs["agent_start"][k][0],
                theirs["agent_start"][k][2],
            ]
        assert [r["type"] for r in mine["regions"]] == [r["type"] for r in theirs["rooms"]]
        for key in ("targets", "containers"):
            assert [(o["id"], o["name"], o["room"], o["pos"]) for o in mine[key]] == [
                (o["id"], o["name"], o["room"], o["pos"]) for o in theirs[key]
            ]


@needs_shared
def test_shipped_file_matches_raw_layout_files():
    """Every target/container sits where the TDW layout file's add_object command puts it."""
    raw = SHARED / "raw" / "dataset_test"
    for ep in load_records()["episodes"]:
        commands = json.loads((raw / f"{ep['scene']}_{ep['layout']}.json").read_text())
        placed = {c["id"]: c for c in commands if c.get("$type") == "add_object"}
        for obj in ep["targets"] + ep["containers"]:
            cmd = placed[obj["id"]]
            assert cmd["name"] == obj["model"]
            p = cmd["position"]
            assert obj["pos"] == pytest.approx([p["x"], p["y"], p["z"]], abs=0.006)
        assert sum(len(v) for v in ep["room_placements"].values()) == len(placed)


@needs_shared
def test_conversion_reproduces_the_shipped_file():
    assert convert_shared(SHARED) == load_records()


def test_rooms_are_the_regions_and_every_room_is_reached_through_doors():
    records = load_records()["episodes"]
    for lay, rec in zip(load_layouts(), records, strict=True):
        named = [r for r in rec["regions"] if r["type"] != "Porch"]
        assert [r.name for r in lay.rooms] == [r["env_name"] for r in named]  # one room a region
        world = TransportWorld(lay, 2)
        for a, room_a in enumerate(lay.rooms):
            for b, room_b in enumerate(lay.rooms):
                frames = world.travel(room_a.centre, a, room_b.centre, b)
                straight = world.frames_model.frames_per_metre * math.dist(
                    room_a.centre, room_b.centre
                )
                assert frames >= straight - 1e-6  # never shorter than the straight line
                if a != b:  # and at least one door on the way
                    assert frames >= straight + world.frames_model.door_frames - 1


def test_5a_regions_sit_on_tdw_floor_sections_and_agree_with_the_derived_hints():
    """Scene 5a's region centres are TDW flood floor sections; objects go to the nearest region
    of their type, which agrees with the region hints derived independently in the extract
    (regions 0 and 3 are two Livingrooms in every layout: the hints leave them open)."""
    if not (SHARED / "derived_room_hints.json").exists():
        pytest.skip("the shared TDW-MAT extract is not beside this clone (set GAMELLM_TDWMAT)")
    hints = json.loads((SHARED / "derived_room_hints.json").read_text())
    for lay, rec in zip(load_layouts(), load_records()["episodes"], strict=True):
        if rec["scene"] != "5a":
            continue
        assert "doors" in rec["geometry"] and len(rec["geometry"]["doors"]) == 6
        region_of = {r.name: r.region for r in lay.rooms}
        objects = hints["layouts"][f"5a_{rec['layout']}"]["objects"]
        for item in lay.targets + lay.containers:
            hint = objects[str(item.id)]["region_index"]
            allowed = set(hint) if isinstance(hint, list) else {hint}
            assert region_of[item.room] in allowed, (rec["name"], item)
