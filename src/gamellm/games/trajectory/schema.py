"""JSON Schemas of driving-game data that a tuning run's records hold: one car's parameters
(from the parameter file's model) and the behaviour summary that a tuning round writes
(summary.json, from `BehaviourSummary` and its field docstrings). The scenario and the parameter
file are models of their own (`loading`, `params`) registered as formats.
"""

from __future__ import annotations

from typing import Any

from pydantic import TypeAdapter

from gamellm.games.trajectory.behaviour import BehaviourSummary
from gamellm.games.trajectory.params import PlayerParamsFile


def behaviour_summary_schema() -> dict[str, Any]:
    """What `BehaviourSummary.as_dict()` holds (a tuning round's summary.json), or {}."""
    body = TypeAdapter(BehaviourSummary).json_schema()
    body.pop("required", None)  # {} when there were no trajectories to describe
    speed = {"anyOf": [{"type": "number"}, {"type": "null"}]}  # an unknown target: NaN, as null
    body["properties"]["speeds"]["additionalProperties"]["additionalProperties"] = speed
    return {
        **body,
        "title": "behaviour summary",
        "description": "What happened in a solution: order, lane changes, overtakes, "
        "distances, speeds, violations; empty when there were no trajectories to describe.",
    }


def player_params_schema() -> dict[str, Any]:
    """One player's cost parameters {field: value}: every field optional, no other field."""
    out = PlayerParamsFile.model_json_schema()
    return {**out, "title": "player parameters"}
