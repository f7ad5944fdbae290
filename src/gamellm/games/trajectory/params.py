"""Cost parameters θ of each player: fields, defaults, documented bounds, validation.

Player i's cost is paper eq. (6):
Σ_t ½(x_t − x_f)ᵀQ(x_t − x_f) + ½u_tᵀRu_t + ½(x_H − x_f)ᵀQf(x_H − x_f)
with x_f = (·, lane centre of ``target_lane``, 0, ``target_speed``),
Q = diag(0, w_lane, w_heading, w_speed), R = diag(w_steer, w_accel), Qf = w_terminal·Q.
Every numeric field has finite bounds so that a search (the LLM tuner) can span them;
``target_speed`` is bounded by the scenario's speed limits.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from gamellm.errors import InputError
from gamellm.games.trajectory.scenario import Scenario
from gamellm.readers import load_json

PARAM_FIELDS: tuple[str, ...] = (
    "target_speed",
    "target_lane",
    "w_speed",
    "w_lane",
    "w_heading",
    "w_accel",
    "w_steer",
    "w_terminal",
)

WEIGHT_BOUNDS: tuple[float, float] = (1e-3, 1e3)

#: Bounds of every numeric field (target_speed's are replaced by the scenario's speed limits).
PARAM_BOUNDS: dict[str, tuple[float, float]] = {
    "target_speed": (0.0, 5.0),
    "w_speed": WEIGHT_BOUNDS,
    "w_lane": WEIGHT_BOUNDS,
    "w_heading": WEIGHT_BOUNDS,
    "w_accel": WEIGHT_BOUNDS,
    "w_steer": WEIGHT_BOUNDS,
    "w_terminal": WEIGHT_BOUNDS,
}

#: Weights used when neither the scenario nor a parameter file sets them.
DEFAULT_WEIGHTS: dict[str, float] = {
    "w_speed": 1.0,
    "w_lane": 1.0,
    "w_heading": 0.5,
    "w_accel": 0.1,
    "w_steer": 0.1,
    "w_terminal": 10.0,
}

PlayerParams = dict[str, Any]


def param_bounds(scenario: Scenario) -> dict[str, tuple[float, float]]:
    """PARAM_BOUNDS with target_speed bounded by this scenario's speed limits."""
    bounds = dict(PARAM_BOUNDS)
    bounds["target_speed"] = scenario.road.speed_limits
    return bounds


def default_params(scenario: Scenario, player: str) -> PlayerParams:
    """Parameters before any override: keep the initial speed, stay in the starting lane."""
    spec = scenario.player(player)
    lo, hi = scenario.road.speed_limits
    out: PlayerParams = {
        "target_speed": min(max(spec.x0[3], lo), hi),
        "target_lane": scenario.road.lane_of(spec.x0[1]),
    }
    out.update(DEFAULT_WEIGHTS)
    return out


def _check_field(
    name: str, value: Any, scenario: Scenario, where: str, bounds: dict[str, tuple[float, float]]
) -> Any:
    if name == "target_lane":
        if not isinstance(value, str) or value not in scenario.road.lanes:
            lanes = ", ".join(scenario.road.lanes)
            raise InputError(f"{where}.target_lane: unknown lane {value!r} (lanes: {lanes})")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{where}.{name}: expected a number, got {value!r}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise InputError(f"{where}.{name}: expected a finite number, got {value!r}")
    lo, hi = bounds[name]
    if not lo <= number <= hi:
        raise InputError(
            f"{where}.{name}: {number:g} is outside the allowed range [{lo:g}, {hi:g}]"
        )
    return number


def validate_params(
    overrides: Any, scenario: Scenario, *, where: str = "params"
) -> dict[str, PlayerParams]:
    """Merge overrides {player: {field: value}} onto the scenario's parameters, checking each.

    Returns complete parameters for every player. Raises InputError naming the player and field
    for an unknown player, unknown field, unknown lane, non-number, NaN or out-of-bounds value.
    """
    if overrides is None:
        overrides = {}
    if not isinstance(overrides, dict):
        raise InputError(f"{where}: expected a mapping player name -> parameters")
    bounds = param_bounds(scenario)
    for player in overrides:
        if player not in scenario.players:
            known = ", ".join(scenario.players)
            raise InputError(f"{where}.{player}: unknown player (players: {known})")
    result: dict[str, PlayerParams] = {}
    for spec in scenario.player_specs:
        merged = default_params(scenario, spec.name)
        layers = [
            (spec.params, f"players.{spec.name}.params"),
            (overrides.get(spec.name) or {}, f"{where}.{spec.name}"),
        ]
        for layer, layer_where in layers:
            if not isinstance(layer, dict):
                raise InputError(f"{layer_where}: expected a mapping of parameter -> value")
            for key, value in layer.items():
                if key not in PARAM_FIELDS:
                    raise InputError(
                        f"{layer_where}.{key}: unknown parameter (known: {', '.join(PARAM_FIELDS)})"
                    )
                merged[key] = _check_field(key, value, scenario, layer_where, bounds)
        result[spec.name] = merged
    return result


def load_params(path: str | Path, scenario: Scenario) -> dict[str, PlayerParams]:
    """Read a JSON parameter file and validate it against the scenario."""
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"params: cannot read {file}: {exc.strerror or exc}") from None
    data = load_json(text, f"params file {file.name}")
    return validate_params(data, scenario)
