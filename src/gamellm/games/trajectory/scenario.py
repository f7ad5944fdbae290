"""Driving scenarios as data: road, players, obstacles, bounds (validated by `loading`).

Cars drive towards +x; "left" is +y. `loading.load_scenario` reads and validates YAML files.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

DEFAULT_CONTROL_BOUNDS: dict[str, tuple[float, float]] = {
    "steer": (-2.0, 2.0),  # rad/s
    "accel": (-2.5, 2.5),  # m/s²
}


def _floats(value: Any) -> Any:
    """`value` with every number a float and tuples as lists (1 and 1.0 read alike)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, dict):
        return {str(k): _floats(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_floats(v) for v in value]
    return value


@dataclass(frozen=True)
class Obstacle:
    """A static circular obstacle."""

    x: float
    y: float
    radius: float


@dataclass(frozen=True)
class Road:
    """Straight road along +x; optional piecewise-linear edges (e.g. an on-ramp that ends).

    ``lower_edge``/``upper_edge`` are polylines [(x, y), ...] of the road boundary, held constant
    outside their x range; when absent the edge is the straight wall ``walls[0]``/``walls[1]``.
    """

    lanes: dict[str, float]
    walls: tuple[float, float]
    speed_limits: tuple[float, float]
    lower_edge: tuple[tuple[float, float], ...] = ()
    upper_edge: tuple[tuple[float, float], ...] = ()

    def lane_of(self, y: float) -> str:
        """Name of the lane whose centre is nearest to ``y``."""
        return min(self.lanes, key=lambda name: abs(self.lanes[name] - y))

    def edge_profile(self, which: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Polyline (xs, ys) of the "lower" or "upper" edge (one point = straight wall)."""
        points = self.lower_edge if which == "lower" else self.upper_edge
        if points:
            arr = np.array(points, dtype=float)
            return arr[:, 0].copy(), arr[:, 1].copy()
        wall = self.walls[0] if which == "lower" else self.walls[1]
        return np.zeros(1), np.array([wall], dtype=float)

    def edge_y(self, which: str, px: NDArray[np.float64]) -> NDArray[np.float64]:
        """y of the "lower" or "upper" edge at each x in ``px`` (constant outside its range)."""
        xs, ys = self.edge_profile(which)
        if xs.size > 1:
            return np.interp(px, xs, ys)
        return np.full_like(np.asarray(px, dtype=float), ys[0])


@dataclass(frozen=True)
class PlayerSpec:
    """One car: name, initial state (px, py, heading, speed), radius, scenario parameters."""

    name: str
    x0: tuple[float, float, float, float]
    radius: float
    params: dict[str, Any]
    color: str | None = None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; ``raw`` keeps the YAML dict (incl. optional ``goal``/``expect``)."""

    name: str
    dt: float
    horizon: int
    road: Road
    player_specs: tuple[PlayerSpec, ...]
    obstacles: tuple[Obstacle, ...]
    control_bounds: dict[str, tuple[float, float]]
    dynamics: str = "unicycle"
    solver: dict[str, Any] = field(default_factory=dict)
    raw: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    #: where each key of the file sits (`readers.positions_of`), for errors found later, such
    #: as the tuning package's in the `expect:` block
    positions: dict[tuple[str | int, ...], tuple[int, int]] = field(
        default_factory=dict, compare=False, repr=False
    )

    def game_fields(self) -> dict[str, Any]:
        """Everything that decides the solved game, as plain data with numbers as floats (not
        the name, the goal, the expectations, the cars' colours or where the file was)."""
        players = [
            {**asdict(spec), "params": _floats(spec.params), "color": None}
            for spec in self.player_specs
        ]
        fields: dict[str, Any] = _floats(
            {
                "dt": self.dt,
                "horizon": self.horizon,
                "road": asdict(self.road),
                "players": players,
                "obstacles": [asdict(o) for o in self.obstacles],
                "control_bounds": {k: list(v) for k, v in sorted(self.control_bounds.items())},
                "dynamics": self.dynamics,
                "solver": {k: self.solver[k] for k in sorted(self.solver)},
            }
        )
        return fields

    @property
    def players(self) -> list[str]:
        """Player names in order."""
        return [p.name for p in self.player_specs]

    def player(self, name: str) -> PlayerSpec:
        """The spec of one player by name."""
        for spec in self.player_specs:
            if spec.name == name:
                return spec
        raise KeyError(name)
