"""Driving scenarios of any size: `highway_scenario(cars)` lays N cars on a three-lane highway.

The layout scales a solver benchmark and a user's own experiments alike. Cars alternate
between the left and the right lane, one row every `gap` metres (the right lane's cars half a
gap further on), each at a seeded speed of 0.55–0.70 m/s. The middle lane starts empty. Every
other row (never the last, which has nobody ahead) holds an overtaker that wants 1.0 m/s,
alternately in the left and the right lane: one in two of them keeps its own lane and so must
pass the slower car ahead through the middle lane (or wait behind it); the others move to the
middle lane. The result is a scenario mapping, as a YAML file holds it (`scenario_from_dict`,
or `gamellm scenario highway --cars N --out FILE`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gamellm.errors import InputError

LANES = {"left": 0.2, "middle": 0.0, "right": -0.2}
MAX_CARS = 64
RADIUS = 0.08
OVERTAKE_SPEED = 1.0
COLORS = ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown")


def highway_scenario(
    cars: int, *, horizon: int = 41, seed: int = 0, gap: float = 0.6
) -> dict[str, Any]:
    """A three-lane highway scenario with `cars` cars (2 to MAX_CARS), as a YAML mapping."""
    if not 2 <= cars <= MAX_CARS:
        raise InputError(f"cars: expected 2..{MAX_CARS}, got {cars}")
    if not 2 <= horizon <= 1000:
        raise InputError(f"horizon: expected 2..1000 knots, got {horizon}")
    if not 0.4 <= gap <= 5.0:
        raise InputError(f"gap: expected 0.4..5.0 m between rows (cars are 0.16 m), got {gap}")
    rng = np.random.default_rng(seed)
    last_row = (cars - 1) // 2
    players = []
    for i in range(cars):
        lane = "left" if i % 2 == 0 else "right"
        row = i // 2
        x = row * gap + (gap / 2 if lane == "right" else 0.0) + float(rng.uniform(0.0, 0.05))
        speed = round(float(rng.uniform(0.55, 0.70)), 2)
        overtaker = row < last_row and (row % 2 == 0) == (lane == "left")
        if overtaker and row % 4 == 0:
            params = {"target_speed": OVERTAKE_SPEED, "target_lane": lane}
        elif overtaker:
            params = {"target_speed": OVERTAKE_SPEED, "target_lane": "middle"}
        else:
            params = {"target_speed": speed, "target_lane": lane}
        players.append(
            {
                "name": f"Car{i + 1}",
                "color": COLORS[i % len(COLORS)],
                "x0": [round(x, 3), LANES[lane], 0.0, speed],
                "radius": RADIUS,
                "params": params,
            }
        )
    return {
        "name": f"highway{cars}",
        "description": f"{cars} cars on a three-lane highway (gamellm scenario highway --cars "
        f"{cars} --seed {seed}); some overtakers must pass a slower car ahead.",
        "dt": 0.1,
        "horizon": horizon,
        "road": {"lanes": dict(LANES), "walls": [-0.3, 0.3], "speed_limits": [0.0, 1.5]},
        "control_bounds": {"steer": [-2.0, 2.0], "accel": [-2.5, 2.5]},
        "players": players,
    }
