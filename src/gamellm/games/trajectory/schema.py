"""JSON Schemas of driving-game data that a tuning run's records hold: one car's parameters
(from the parameter file's model) and the behaviour summary that a tuning round writes
(summary.json). The scenario and the parameter file are models of their own (`loading`,
`params`) registered as formats.
"""

from __future__ import annotations

from typing import Any

from gamellm.games.trajectory.behaviour import BehaviourSummary
from gamellm.games.trajectory.params import PlayerParamsFile
from gamellm.schema_parts import dataclass_properties, described, nullable

BEHAVIOUR_DESCRIPTIONS: dict[str, str] = {
    "ahead_at_end": "The car furthest along the road at the end.",
    "order_at_end": "The cars front to back at the end.",
    "lane_changes": "Changes of the nearest lane: who, t, from, to, side.",
    "overtakes": "Passes from behind that end clearly ahead: who, whom, side, t.",
    "draws_level": "Passes from behind that do not end clearly ahead: who, whom, side, t, end_gap.",
    "min_distance": "The smallest distance between two cars' centres, in m (null: one car).",
    "min_distance_pair": "The two cars at that distance.",
    "min_distance_t": "When, in s.",
    "speeds": "Per car: initial, final, min, max, mean and target speed in m/s (target null "
    "when unknown).",
    "lanes_at_end": "Per car: the lane it ends in.",
    "collisions": "Overlaps of cars with each other or with obstacles: players, t, overlap.",
    "wall_violations": "Crossings of a road edge: who, edge, t, overlap.",
    "solved": "Whether the solver converged (else this describes its last iterate).",
}


def behaviour_summary_schema() -> dict[str, Any]:
    """What `BehaviourSummary.as_dict()` holds (a tuning round's summary.json), or {}."""
    speeds = {
        "type": "object",
        "additionalProperties": {
            "type": "object",
            "additionalProperties": nullable({"type": "number"}),
        },
    }
    properties = dataclass_properties(
        BehaviourSummary, BEHAVIOUR_DESCRIPTIONS, schemas={"speeds": speeds}, defaults=False
    )
    return described(
        "behaviour summary",
        "What happened in a solution: order, lane changes, overtakes, distances, speeds, "
        "violations; empty when there were no trajectories to describe.",
        {"type": "object", "properties": properties, "additionalProperties": False},
    )


def player_params_schema() -> dict[str, Any]:
    """One player's cost parameters {field: value}: every field optional, no other field."""
    out = PlayerParamsFile.model_json_schema()
    return {**out, "title": "player parameters"}
