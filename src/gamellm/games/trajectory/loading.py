"""Scenario files: YAML in, a validated `Scenario` out, every problem an `InputError`.

A scenario is either the name of a file shipped in ``gamellm/games/trajectory/scenarios``
(``highway``, ``b1``, ``b3``, ``tune_*``) or a path. Each problem is reported naming the field
(``players[1].x0: ...``), with its line and column, so that the CLI can print one line and
exit 2. The file's shape is `ScenarioFile`; what depends on the scenario (lanes and speed limits
of the cars' parameters) is checked against the built `Scenario`.
"""

from __future__ import annotations

from importlib import resources
from itertools import pairwise
from pathlib import Path
from typing import Annotated, Any

from pydantic import (
    AfterValidator,
    BeforeValidator,
    ConfigDict,
    Field,
    WithJsonSchema,
    model_validator,
)

from gamellm.errors import InputError
from gamellm.games.trajectory.dynamics import DYNAMICS
from gamellm.games.trajectory.options import SolverFile
from gamellm.games.trajectory.params import PlayerParamsFile, validate_params
from gamellm.games.trajectory.scenario import (
    DEFAULT_CONTROL_BOUNDS,
    Obstacle,
    PlayerSpec,
    Road,
    Scenario,
)
from gamellm.readers import load_yaml, positions_of
from gamellm.typed import (
    Name,
    Number,
    Positions,
    Positive,
    Problem,
    Strict,
    Text,
    parse,
    register_format,
)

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


def _increasing(pair: tuple[float, float]) -> tuple[float, float]:
    if pair[0] >= pair[1]:
        raise ValueError(f"lower bound {pair[0]:g} must be below upper bound {pair[1]:g}")
    return pair


Pair = Annotated[tuple[Number, Number], AfterValidator(_increasing)]
"""Two numbers [low, high], low below high."""
Point = tuple[Number, Number]


def _edge(points: list[Point] | None) -> list[Point] | None:
    if points is not None and any(b[0] <= a[0] for a, b in pairwise(points)):
        raise ValueError("x coordinates must increase strictly")
    return points


Edge = Annotated[list[Point] | None, Field(min_length=2), AfterValidator(_edge)]


class RoadFile(Strict):
    """A straight road along +x (left is +y): lanes, walls and speed limits."""

    lanes: Annotated[dict[str, Number], Field(min_length=1)]
    """Lane name to the y of its centre; every centre lies between the walls."""
    walls: Pair
    """The y of the right and the left road edge: [low, high], low below high."""
    speed_limits: Pair = DEFAULT_SPEED_LIMITS
    """Lowest and highest speed, in m/s; they also bound target_speed."""
    lower_edge: Edge = None
    """The right edge as a polyline of [x, y] points, x strictly increasing, held constant
    outside its x range (default: the straight wall walls[0])."""
    upper_edge: Edge = None
    """The left edge as a polyline of [x, y] points, x strictly increasing, held constant
    outside its x range (default: the straight wall walls[1])."""

    @model_validator(mode="after")
    def _lanes_inside_walls(self) -> RoadFile:
        low, high = self.walls
        for name, y in self.lanes.items():
            if not low < y < high:
                raise Problem(
                    ("lanes", name), f"centre {y:g} lies outside walls [{low:g}, {high:g}]"
                )
        return self

    def road(self) -> Road:
        """The road as the solver sees it."""
        return Road(
            lanes=dict(self.lanes),
            walls=self.walls,
            speed_limits=self.speed_limits,
            lower_edge=tuple(self.lower_edge or ()),
            upper_edge=tuple(self.upper_edge or ()),
        )


def _four_numbers(value: Any) -> Any:
    """An initial state of the wrong length is named as what it should be, in one line."""
    if isinstance(value, list | tuple) and len(value) != 4:
        raise ValueError(f"expected 4 numbers [px, py, heading, speed], got {list(value)}")
    return value


class PlayerFile(Strict):
    """One car: its name, initial state, size, colour and cost parameters."""

    name: Name
    """The car's name, unique in the scenario."""
    x0: Annotated[tuple[Number, Number, Number, Number], BeforeValidator(_four_numbers)]
    """Initial state [px, py, heading, speed] (m, m, rad, m/s)."""
    radius: Positive = DEFAULT_RADIUS
    """Radius of the disc the car occupies, in m; positive."""
    color: Text | None = None
    """A matplotlib colour name for plots."""
    params: PlayerParamsFile | None = None
    """The car's cost parameters (a --params file overrides them field by field)."""


class ObstacleFile(Strict):
    """A static disc the cars must avoid."""

    x: Number
    """Centre x, in m."""
    y: Number
    """Centre y, in m."""
    radius: Positive
    """Radius, in m; positive."""


class ControlBoundsFile(Strict):
    """Bounds of each control; a control left out keeps its default."""

    steer: Pair = DEFAULT_CONTROL_BOUNDS["steer"]
    """Bounds of the steering (turn) rate, in rad/s."""
    accel: Pair = DEFAULT_CONTROL_BOUNDS["accel"]
    """Bounds of the acceleration, in m/s²."""


def _known_dynamics(name: str) -> str:
    if name not in DYNAMICS:
        raise ValueError(f"unknown model {name!r} (known: {', '.join(DYNAMICS)})")
    return name


class ScenarioFile(Strict):
    """A generalized Nash trajectory game as YAML: the road, the cars with their initial
    states and cost parameters, obstacles, control bounds and solver options; shipped ones are
    named by their file name (gamellm drive highway)."""

    model_config = ConfigDict(title="Driving scenario")

    name: Text | None = None
    """The scenario's name (default: the file's name without its extension)."""
    description: Text | None = None
    """A sentence for people; gamellm does not read it."""
    goal: Text | None = None
    """The wanted behaviour in words: what gamellm tune asks the model for when no --goal is
    given."""
    expect: dict[str, Any] | list[dict[str, Any]] | None = None
    """Conditions on the solved motion that the tuning loop checks (gamellm tune --feedback
    auto): a mapping of conditions, or a list of one-condition mappings."""
    dt: Positive
    """Seconds between two knots; positive."""
    horizon: Annotated[int, Field(strict=True, ge=HORIZON_RANGE[0], le=HORIZON_RANGE[1])]
    """Number of knots (states x_0 .. x_N-1)."""
    dynamics: Annotated[
        Text,
        AfterValidator(_known_dynamics),
        WithJsonSchema({"type": "string", "enum": list(DYNAMICS)}),
    ] = DEFAULT_DYNAMICS
    """The vehicle model of every car."""
    road: RoadFile
    """The road: lanes, walls, speed limits, edges."""
    players: Annotated[list[PlayerFile], Field(min_length=1)]
    """The cars, in order; at least one."""
    obstacles: list[ObstacleFile] | None = None
    """Static circular obstacles (default: none)."""
    control_bounds: ControlBoundsFile | None = None
    """Bounds of each control; a control left out keeps its default."""
    solver: SolverFile | None = None  # type: ignore[valid-type]
    """Options of the trajectory-game solver; an option left out keeps its default."""

    @model_validator(mode="after")
    def _names_unique(self) -> ScenarioFile:
        seen: set[str] = set()
        for i, player in enumerate(self.players):
            if player.name in seen:
                raise Problem(("players", i, "name"), f"duplicate player name {player.name!r}")
            seen.add(player.name)
        return self


register_format("scenario", ScenarioFile, "a scenario", "a driving scenario (.yaml)")


def scenario_from_dict(
    data: Any, source: str = "<dict>", *, positions: Positions | None = None
) -> Scenario:
    """Validate a scenario mapping (as read from YAML) and build a `Scenario`; `positions`
    (from `readers.positions_of`) adds the line and column to an error."""
    where = Path(source).name if source != "<dict>" else "scenario"
    model = parse(ScenarioFile, data, where, positions=positions, kind="a scenario")
    bounds = model.control_bounds or ControlBoundsFile()
    scenario = Scenario(
        name=model.name if model.name is not None else Path(source).stem,
        dt=model.dt,
        horizon=model.horizon,
        road=model.road.road(),
        player_specs=tuple(
            PlayerSpec(
                p.name,
                p.x0,
                p.radius,
                p.params.model_dump(exclude_unset=True) if p.params else {},
                p.color,
            )
            for p in model.players
        ),
        obstacles=tuple(Obstacle(o.x, o.y, o.radius) for o in model.obstacles or ()),
        control_bounds={"steer": bounds.steer, "accel": bounds.accel},
        dynamics=model.dynamics,
        solver=model.solver.model_dump(exclude_unset=True) if model.solver else {},
        raw=data,
        source=source,
        positions=dict(positions or {}),
    )
    # what depends on the scenario itself: lanes and speed limits of the cars' own parameters
    validate_params({}, scenario)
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
    return scenario_from_dict(data, source=str(path), positions=positions_of(text))
