"""Scripted answers of the cost tuner's two stages for `tune_force_overtake` (Red and Green),
shared by the tuning-loop and studio tests."""

from __future__ import annotations

import json

SCENARIO = "tune_force_overtake"


def motion_reply(green_lane: str = "left") -> str:
    """Stage 1: the motion description, Green heading for `green_lane`."""
    car = {
        "speed": 0.6,
        "lane": "left",
        "lane_keeping": "very reluctant",
        "speed_keeping": "must hold",
        "heading": "mostly",
        "place": "second",
    }
    green = {**car, "speed": 0.9, "lane": green_lane, "lane_keeping": "willing", "place": "first"}
    return json.dumps({"Red": car, "Green": green})


def params_reply(green_lane: str = "left", **green_extra: object) -> str:
    """Stage 2: the cost parameters, Green's target lane and any of its fields overridden."""
    red = {"target_speed": 0.6, "target_lane": "left", "w_speed": 1.0, "w_lane": 1.0}
    red["w_heading"] = 0.5
    green = {**red, "target_speed": 0.9, "target_lane": green_lane, **green_extra}
    return json.dumps({"Red": red, "Green": green})
