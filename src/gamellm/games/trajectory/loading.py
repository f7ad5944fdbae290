"""Scenario files: YAML in, a validated `Scenario` out, every problem an `InputError`.

A scenario is either the name of a file shipped in ``gamellm/games/trajectory/scenarios``
(``highway``, ``b1``, ``b3``, ``tune_*``) or a path. Each problem is reported naming the field
(``players[1].x0: expected 4 numbers``) so that the CLI can print one line and exit 2.
"""

from __future__ import annotations

import math
from importlib import resources
from itertools import pairwise
from pathlib import Path
from typing import Any

from gamellm.errors import InputError
from gamellm.games.trajectory.dynamics import DYNAMICS
from gamellm.games.trajectory.options import SolverOptions
from gamellm.games.trajectory.params import validate_params
from gamellm.games.trajectory.scenario import (
    DEFAULT_CONTROL_BOUNDS,
    Obstacle,
    PlayerSpec,
    Road,
    Scenario,
)
from gamellm.readers import load_yaml

#: What a scenario may leave out, and the range of its horizon (knots).
DEFAULT_DYNAMICS = "unicycle"
DEFAULT_SPEED_LIMITS: tuple[float, float] = (0.0, 2.0)
DEFAULT_RADIUS = 0.08
HORIZON_RANGE: tuple[int, int] = (2, 400)


def _scenario_dir() -> Path:
    return Path(str(resources.files("gamellm.games.trajectory") / "scenarios"))


def list_scenarios() -> list[str]:
    """Names of the scenarios shipped with gamellm."""
    return sorted(p.stem for p in _scenario_dir().glob("*.yaml"))


def _number(value: Any, where: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}: expected a number, got {value!r}")
    try:
        out = float(value)
    except OverflowError:
        out = math.inf
    if not math.isfinite(out):
        raise InputError(f"{where}: expected a finite number, got {value!r}")
    if positive and out <= 0:
        raise InputError(f"{where}: must be > 0, got {value!r}")
    return out


def _pair(value: Any, where: str) -> tuple[float, float]:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise InputError(f"{where}: expected a list of 2 numbers, got {value!r}")
    lo, hi = (_number(v, f"{where}[{i}]") for i, v in enumerate(value))
    if lo >= hi:
        raise InputError(f"{where}: lower bound {lo} must be below upper bound {hi}")
    return lo, hi


def _edge(value: Any, where: str) -> tuple[tuple[float, float], ...]:
    if value is None:
        return ()
    if not isinstance(value, list) or len(value) < 2:
        raise InputError(f"{where}: expected a list of at least 2 [x, y] points")
    points: list[tuple[float, float]] = []
    for i, point in enumerate(value):
        if not isinstance(point, list | tuple) or len(point) != 2:
            raise InputError(f"{where}[{i}]: expected [x, y], got {point!r}")
        points.append(
            (_number(point[0], f"{where}[{i}][0]"), _number(point[1], f"{where}[{i}][1]"))
        )
    xs = [p[0] for p in points]
    if any(b <= a for a, b in pairwise(xs)):
        raise InputError(f"{where}: x coordinates must increase strictly")
    return tuple(points)


def _road(data: Any) -> Road:
    if not isinstance(data, dict):
        raise InputError("road: expected a mapping with lanes, walls, speed_limits")
    lanes_raw = data.get("lanes")
    if not isinstance(lanes_raw, dict) or not lanes_raw:
        raise InputError("road.lanes: expected a mapping lane name -> centre y")
    lanes = {str(k): _number(v, f"road.lanes.{k}") for k, v in lanes_raw.items()}
    if "walls" not in data:
        raise InputError("road.walls: missing (expected [y_low, y_high])")
    walls = _pair(data["walls"], "road.walls")
    speed_limits = _pair(data.get("speed_limits", list(DEFAULT_SPEED_LIMITS)), "road.speed_limits")
    for name, y in lanes.items():
        if not walls[0] < y < walls[1]:
            raise InputError(f"road.lanes.{name}: centre {y} lies outside road.walls {list(walls)}")
    return Road(
        lanes=lanes,
        walls=walls,
        speed_limits=speed_limits,
        lower_edge=_edge(data.get("lower_edge"), "road.lower_edge"),
        upper_edge=_edge(data.get("upper_edge"), "road.upper_edge"),
    )


def _players(data: Any, road: Road) -> tuple[PlayerSpec, ...]:
    if not isinstance(data, list) or not data:
        raise InputError("players: expected a non-empty list of players")
    specs: list[PlayerSpec] = []
    seen: set[str] = set()
    for i, item in enumerate(data):
        where = f"players[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"{where}: expected a mapping with name, x0, radius")
        name = item.get("name")
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"{where}.name: expected a non-empty string")
        if name in seen:
            raise InputError(f"{where}.name: duplicate player name {name!r}")
        seen.add(name)
        x0 = item.get("x0")
        if not isinstance(x0, list | tuple) or len(x0) != 4:
            raise InputError(f"{where}.x0: expected 4 numbers [px, py, heading, speed], got {x0!r}")
        x0_vals = tuple(_number(v, f"{where}.x0[{j}]") for j, v in enumerate(x0))
        radius = _number(item.get("radius", DEFAULT_RADIUS), f"{where}.radius", positive=True)
        params = item.get("params", {}) or {}
        if not isinstance(params, dict):
            raise InputError(f"{where}.params: expected a mapping of parameter -> value")
        color = item.get("color")
        if color is not None and not isinstance(color, str):
            raise InputError(f"{where}.color: expected a colour name string")
        specs.append(PlayerSpec(name, x0_vals, radius, dict(params), color))  # type: ignore[arg-type]
    return tuple(specs)


def _obstacles(data: Any) -> tuple[Obstacle, ...]:
    if data is None:
        return ()
    if not isinstance(data, list):
        raise InputError("obstacles: expected a list of {x, y, radius}")
    out = []
    for i, item in enumerate(data):
        if not isinstance(item, dict):
            raise InputError(f"obstacles[{i}]: expected a mapping with x, y, radius")
        out.append(
            Obstacle(
                _number(item.get("x"), f"obstacles[{i}].x"),
                _number(item.get("y"), f"obstacles[{i}].y"),
                _number(item.get("radius"), f"obstacles[{i}].radius", positive=True),
            )
        )
    return tuple(out)


def _control_bounds(data: Any) -> dict[str, tuple[float, float]]:
    bounds = dict(DEFAULT_CONTROL_BOUNDS)
    if data is None:
        return bounds
    if not isinstance(data, dict):
        raise InputError("control_bounds: expected a mapping {steer: [lo, hi], accel: [lo, hi]}")
    for key, value in data.items():
        if key not in bounds:
            raise InputError(f"control_bounds.{key}: unknown control (known: steer, accel)")
        bounds[key] = _pair(value, f"control_bounds.{key}")
    return bounds


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a scenario mapping (as read from YAML) and build a `Scenario`."""
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a YAML mapping at the top level")
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise InputError("name: expected a string")
    dt = _number(data.get("dt"), "dt", positive=True)
    horizon = data.get("horizon")
    lo, hi = HORIZON_RANGE
    if isinstance(horizon, bool) or not isinstance(horizon, int) or not lo <= horizon <= hi:
        raise InputError(
            f"horizon: expected an integer number of knots in [{lo}, {hi}], got {horizon!r}"
        )
    dynamics = data.get("dynamics", DEFAULT_DYNAMICS)

    if dynamics not in DYNAMICS:
        raise InputError(f"dynamics: unknown model {dynamics!r} (known: {', '.join(DYNAMICS)})")
    road = _road(data.get("road"))
    players = _players(data.get("players"), road)
    solver = data.get("solver", {}) or {}
    if not isinstance(solver, dict):
        raise InputError("solver: expected a mapping of solver options")
    scenario = Scenario(
        name=name,
        dt=dt,
        horizon=horizon,
        road=road,
        player_specs=players,
        obstacles=_obstacles(data.get("obstacles")),
        control_bounds=_control_bounds(data.get("control_bounds")),
        dynamics=dynamics,
        solver=dict(solver),
        raw=data,
        source=source,
    )
    # the players' own parameters must pass the same checks as a --params file
    validate_params({}, scenario)
    SolverOptions.from_mapping(scenario.solver)  # unknown or nonsense options fail on load
    return scenario


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a shipped scenario by name or a YAML file by path; InputError on any bad field."""
    text_path = Path(name_or_path)
    shipped = _scenario_dir() / text_path.name
    if text_path.exists():
        path = text_path
    elif text_path.suffix in {".yaml", ".yml"}:
        path = shipped if shipped.exists() and text_path.name == str(name_or_path) else text_path
    else:
        path = _scenario_dir() / f"{name_or_path}.yaml"
        if not path.exists():
            known = ", ".join(list_scenarios())
            raise InputError(
                f"scenario: no file or shipped scenario {str(name_or_path)!r} (shipped: {known})"
            )
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"scenario: cannot read {path}: {exc.strerror or exc}") from None
    data = load_yaml(text, f"scenario file {path.name}")
    return scenario_from_dict(data, source=str(path))
