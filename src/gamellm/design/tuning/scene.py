"""What the tuner tells the model about a scenario, and what it checks on a solution.

`scene_text` states the geometry and the cars' starting states (no cost values: the scenario's
own parameters are never shown, so the model designs them from scratch, as in paper §3.1.1).
`motion_of` turns a solver result into the knot states the expectation checks read.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gamellm.design.tuning.expectations import Motion


def scene_text(scenario: Any) -> str:
    """The road, the horizon and each car's start, in a few plain sentences."""
    road = scenario.road
    lanes = sorted(road.lanes.items(), key=lambda kv: -kv[1])
    lane_words = ", ".join(f"{name} (centre y = {y:g} m)" for name, y in lanes)
    lines = [
        f"A straight road along x with {len(lanes)} lane(s), from left to right: {lane_words}.",
        f"Road edges at y = {road.walls[0]:g} m and y = {road.walls[1]:g} m. "
        f"Speeds must stay within [{road.speed_limits[0]:g}, {road.speed_limits[1]:g}] m/s.",
        f"The game covers {scenario.horizon} steps of {scenario.dt:g} s "
        f"({scenario.horizon * scenario.dt:g} s).",
    ]
    for spec in scenario.player_specs:
        px, py, heading, speed = spec.x0
        lane = road.lane_of(py)
        lines.append(
            f"Car {spec.name} starts at x = {px:g} m in the {lane} lane (y = {py:g} m), "
            f"driving at {speed:g} m/s, heading {heading:g} rad; "
            f"collision radius {spec.radius:g} m."
        )
    for obstacle in scenario.obstacles:
        lines.append(
            f"A static obstacle of radius {obstacle.radius:g} m stands at "
            f"x = {obstacle.x:g} m, y = {obstacle.y:g} m."
        )
    return "\n".join(lines)


def motion_of(result: Any, scenario: Any) -> Motion:
    """The knot states of a solution with the radii and lanes the checks need."""
    return Motion(
        states={name: np.asarray(result.states[name], dtype=float) for name in scenario.players},
        radii={spec.name: float(spec.radius) for spec in scenario.player_specs},
        lanes=dict(scenario.road.lanes),
        dt=float(scenario.dt),
    )
