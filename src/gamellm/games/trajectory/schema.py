"""JSON Schemas of the driving-game files: the scenario YAML, the parameter file, and the
behaviour summary that a tuning round writes (summary.json).

Built from what the loaders use: the dynamics models (`DYNAMICS`), the solver options a scenario
may set (`SolverOptions.scenario_fields`, with their defaults), the control bounds
(`DEFAULT_CONTROL_BOUNDS`), the loader's defaults and horizon range, and the cost parameters
(`PARAM_FIELDS`, `PARAM_BOUNDS`, `DEFAULT_WEIGHTS`). What depends on the scenario itself (lane
and player names, the speed limits that bound `target_speed`, lanes inside the walls, bounds in
increasing order) is checked by the loaders and stated in the descriptions.

The `expect:` block is read by the tuning package, which games must not import: here it is any
mapping or list; `gamellm.schemas` passes the tuning package's schema of it in (`expect=`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from gamellm.games.trajectory.behaviour import BehaviourSummary
from gamellm.games.trajectory.dynamics import DYNAMICS
from gamellm.games.trajectory.loading import (
    DEFAULT_DYNAMICS,
    DEFAULT_RADIUS,
    DEFAULT_SPEED_LIMITS,
    HORIZON_RANGE,
)
from gamellm.games.trajectory.options import OPTION_RANGES, SolverOptions
from gamellm.games.trajectory.params import DEFAULT_WEIGHTS, PARAM_BOUNDS, PARAM_FIELDS
from gamellm.games.trajectory.scenario import DEFAULT_CONTROL_BOUNDS
from gamellm.schema_parts import (
    check_described,
    dataclass_properties,
    described,
    document,
    nullable,
)

SCENARIO = "scenario"
PARAMS = "params"

PARAM_DESCRIPTIONS: dict[str, str] = {
    "target_speed": "The speed the car wants to drive at, in m/s; within the scenario's "
    "road.speed_limits (default: its initial speed, clipped to them).",
    "target_lane": "The name of the lane the car wants to drive in, one of road.lanes "
    "(default: the lane it starts in).",
    "w_speed": "Weight of the squared deviation from target_speed.",
    "w_lane": "Weight of the squared distance from the target lane's centre.",
    "w_heading": "Weight of the squared heading (driving straight along the road).",
    "w_accel": "Weight of the squared acceleration.",
    "w_steer": "Weight of the squared steering rate.",
    "w_terminal": "Factor of the terminal cost: w_terminal times the running state cost, at "
    "the last knot.",
}

SOLVER_DESCRIPTIONS: dict[str, str] = {
    "tol": "Tolerance on the dynamics, constraint and optimality residuals.",
    "max_outer": "Most outer (augmented Lagrangian) iterations.",
    "max_inner": "Most Newton steps per outer iteration.",
    "rho0": "Penalty weight at the first outer iteration.",
    "rho_growth": "Factor the penalty weight grows by at each outer iteration.",
    "reg0": "Regularisation of the Newton system at the first inner step.",
    "reg_growth": "Factor the regularisation grows by at each inner step.",
    "max_backtracks": "Most line-search halvings of a Newton step.",
    "active_predictions": "Re-solves of the Newton system with the constraints a full step "
    "would switch on (0, the default, turns this off).",
    "smoothing0": "Smoothing of the penalty switch at the first outer iteration (0, the "
    "default: none).",
    "smoothing_decay": "Factor the smoothing shrinks by at each outer iteration.",
    "armijo": "Sufficient-decrease constant of the line search.",
    "stall_window": "Newton steps over which the inner loop looks for progress.",
    "stall_decrease": "Relative merit decrease below which the inner loop counts as stalled.",
    "inner_tol0": "Inner-loop residual tolerance at the first outer iteration (times 0.1 per "
    "outer iteration, never below tol).",
    "between_knot_substeps": "Points per step of the fine re-integration that checks for "
    "overlaps between knots.",
    "between_knot_tol": "Metres of overlap tolerated between knots.",
}

CONTROL_DESCRIPTIONS: dict[str, str] = {
    "steer": "Bounds of the steering (turn) rate, in rad/s.",
    "accel": "Bounds of the acceleration, in m/s².",
}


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


def _number(description: str, title: str = "number", **limits: float) -> dict[str, Any]:
    return described(title, description, {"type": "number", **limits})


def _pair(title: str, description: str, default: Any = None) -> dict[str, Any]:
    out = described(
        title,
        f"{description} Two numbers [low, high], low below high.",
        {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
    )
    if default is not None:
        out["default"] = [float(x) for x in default]
    return out


def player_params_schema() -> dict[str, Any]:
    """One player's cost parameters {field: value}: every field optional, no other field."""
    check_described(PARAM_FIELDS, PARAM_DESCRIPTIONS, "PARAM_FIELDS")
    properties: dict[str, Any] = {}
    for name in PARAM_FIELDS:
        if name == "target_lane":
            schema: dict[str, Any] = {"type": "string"}
        else:
            schema = {"type": "number"}
            if name != "target_speed":  # bounded by the scenario's speed limits instead
                lo, hi = PARAM_BOUNDS[name]
                schema.update(minimum=lo, maximum=hi)
        prop = described(name, PARAM_DESCRIPTIONS[name], schema)
        if name in DEFAULT_WEIGHTS:
            prop["default"] = DEFAULT_WEIGHTS[name]
        properties[name] = prop
    return described(
        "player parameters",
        "One car's cost parameters; a field left out keeps the scenario's value, else its "
        "default. Other fields are refused.",
        {"type": "object", "properties": properties, "additionalProperties": False},
    )


def params_file_schema() -> dict[str, Any]:
    """The JSON Schema of a `--params` file: {player: {field: value}}."""
    return document(
        PARAMS,
        "Parameter file",
        "Cost parameters of a driving scenario's cars as JSON: an object keyed by player name "
        "(each a player of the scenario; players left out keep their parameters), each value "
        "one car's parameters or null. target_lane must be a lane of the scenario and "
        "target_speed lies within its speed limits; the loader checks both against the "
        "scenario. The same object is a round's params.json in a tuning run.",
        {
            "type": ["object", "null"],
            "additionalProperties": nullable({"$ref": "#/$defs/player_params"}),
            "$defs": {"player_params": player_params_schema()},
        },
    )


def _road() -> dict[str, Any]:
    point = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
    edge = "polyline of [x, y] points, x strictly increasing, held constant outside its x range"
    return described(
        "road",
        "A straight road along +x (left is +y): lanes, walls and speed limits.",
        {
            "type": "object",
            "required": ["lanes", "walls"],
            "properties": {
                "lanes": described(
                    "lanes",
                    "Lane name to the y of its centre; every centre lies between the walls.",
                    {
                        "type": "object",
                        "minProperties": 1,
                        "additionalProperties": {"type": "number"},
                    },
                ),
                "walls": _pair("walls", "The y of the right and the left road edge."),
                "speed_limits": _pair(
                    "speed_limits",
                    "Lowest and highest speed, in m/s; they also bound target_speed.",
                    DEFAULT_SPEED_LIMITS,
                ),
                "lower_edge": described(
                    "lower_edge",
                    f"The right edge as a {edge} (default: the straight wall walls[0]).",
                    nullable({"type": "array", "items": point, "minItems": 2}),
                ),
                "upper_edge": described(
                    "upper_edge",
                    f"The left edge as a {edge} (default: the straight wall walls[1]).",
                    nullable({"type": "array", "items": point, "minItems": 2}),
                ),
            },
        },
    )


def _players() -> dict[str, Any]:
    model = DYNAMICS[DEFAULT_DYNAMICS]
    state = ", ".join(model.state_names)
    player = described(
        "player",
        "One car: its name, initial state, size, colour and cost parameters.",
        {
            "type": "object",
            "required": ["name", "x0"],
            "properties": {
                "name": described(
                    "name",
                    "The car's name, unique in the scenario.",
                    {"type": "string", "pattern": r"\S"},
                ),
                "x0": described(
                    "x0",
                    f"Initial state [{state}] (m, m, rad, m/s); the speed lies within the speed "
                    "limits and the car fits between the road edges.",
                    {
                        "type": "array",
                        "items": {"type": "number"},
                        "minItems": model.n_x,
                        "maxItems": model.n_x,
                    },
                ),
                "radius": _number(
                    "Radius of the disc the car occupies, in m; positive.",
                    "radius",
                    exclusiveMinimum=0,
                )
                | {"default": DEFAULT_RADIUS},
                "color": described(
                    "color", "A matplotlib colour name for plots.", nullable({"type": "string"})
                ),
                "params": described(
                    "params",
                    "The car's cost parameters (a --params file overrides them field by field).",
                    nullable({"$ref": "#/$defs/player_params"}),
                ),
            },
        },
    )
    return described(
        "players",
        "The cars, in order; at least one.",
        {"type": "array", "items": player, "minItems": 1},
    )


def _obstacles() -> dict[str, Any]:
    obstacle = described(
        "obstacle",
        "A static disc the cars must avoid.",
        {
            "type": "object",
            "required": ["x", "y", "radius"],
            "properties": {
                "x": _number("Centre x, in m.", "x"),
                "y": _number("Centre y, in m.", "y"),
                "radius": _number("Radius, in m; positive.", "radius", exclusiveMinimum=0),
            },
        },
    )
    return described(
        "obstacles",
        "Static circular obstacles (default: none).",
        nullable({"type": "array", "items": obstacle}),
    )


def _control_bounds() -> dict[str, Any]:
    check_described(DEFAULT_CONTROL_BOUNDS, CONTROL_DESCRIPTIONS, "DEFAULT_CONTROL_BOUNDS")
    return described(
        "control_bounds",
        "Bounds of each control; a control left out keeps its default. Other controls are refused.",
        nullable(
            {
                "type": "object",
                "properties": {
                    name: _pair(name, CONTROL_DESCRIPTIONS[name], default)
                    for name, default in DEFAULT_CONTROL_BOUNDS.items()
                },
                "additionalProperties": False,
            }
        ),
    )


def _solver() -> dict[str, Any]:
    options = SolverOptions.scenario_fields()
    check_described(options, SOLVER_DESCRIPTIONS, "SolverOptions.scenario_fields()")
    properties: dict[str, Any] = {}
    for name, default in options.items():
        kind = "integer" if isinstance(default, int) else "number"
        allowed = OPTION_RANGES[name]
        bounds: dict[str, float] = {
            "minimum" if allowed.low_closed else "exclusiveMinimum": allowed.low
        }
        if math.isfinite(allowed.high):
            bounds["maximum" if allowed.high_closed else "exclusiveMaximum"] = allowed.high
        properties[name] = described(
            name,
            SOLVER_DESCRIPTIONS[name] + f" In {allowed.words()}.",
            {"type": kind, **bounds, "default": default},
        )
    return described(
        "solver",
        "Options of the trajectory-game solver; an option left out keeps its default. Other "
        "options are refused.",
        nullable({"type": "object", "properties": properties, "additionalProperties": False}),
    )


def _expect_placeholder() -> dict[str, Any]:
    return described(
        "expect",
        "Conditions on the solved motion that the tuning loop checks (gamellm tune --feedback "
        "auto): a mapping of conditions, or a list of one-condition mappings.",
        {"type": ["object", "array", "null"]},
    )


def scenario_file_schema(expect: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The JSON Schema of a scenario YAML file; `expect` refines the `expect:` block."""
    lo, hi = HORIZON_RANGE
    properties: dict[str, Any] = {
        "name": described(
            "name",
            "The scenario's name (default: the file's name without its extension).",
            {"type": "string"},
        ),
        "description": described(
            "description", "A sentence for people; gamellm does not read it.", {"type": "string"}
        ),
        "goal": described(
            "goal",
            "The wanted behaviour in words: what gamellm tune asks the model for when no "
            "--goal is given.",
            {"type": "string"},
        ),
        "expect": dict(expect) if expect is not None else _expect_placeholder(),
        "dt": _number("Seconds between two knots; positive.", "dt", exclusiveMinimum=0),
        "horizon": described(
            "horizon",
            f"Number of knots (states x_0 .. x_N-1), from {lo} to {hi}.",
            {"type": "integer", "minimum": lo, "maximum": hi},
        ),
        "dynamics": described(
            "dynamics",
            "The vehicle model of every car.",
            {"type": "string", "enum": list(DYNAMICS), "default": DEFAULT_DYNAMICS},
        ),
        "road": _road(),
        "players": _players(),
        "obstacles": _obstacles(),
        "control_bounds": _control_bounds(),
        "solver": _solver(),
    }
    return document(
        SCENARIO,
        "Driving scenario",
        "A generalized Nash trajectory game as YAML: the road, the cars with their initial "
        "states and cost parameters, obstacles, control bounds and solver options; shipped "
        "ones are named by their file name (gamellm drive highway). Other top-level keys are "
        "ignored.",
        {
            "type": "object",
            "required": ["dt", "horizon", "road", "players"],
            "properties": properties,
            "$defs": {"player_params": player_params_schema()},
        },
    )
