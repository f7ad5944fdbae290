"""Cost parameters θ of each player: fields, defaults, documented bounds, validation.

Player i's cost is paper eq. (6):
Σ_t ½(x_t − x_f)ᵀQ(x_t − x_f) + ½u_tᵀRu_t + ½(x_H − x_f)ᵀQf(x_H − x_f)
with x_f = (·, lane centre of ``target_lane``, 0, ``target_speed``),
Q = diag(0, w_lane, w_heading, w_speed), R = diag(w_steer, w_accel), Qf = w_terminal·Q.
Every numeric field has finite bounds so that a search (the LLM tuner) can span them;
``target_speed`` is bounded by the scenario's speed limits.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import ConfigDict, Field, RootModel

from gamellm.errors import InputError
from gamellm.games.trajectory.scenario import Scenario
from gamellm.readers import load_json, positions_of
from gamellm.typed import Number, Omitted, Positions, Strict, Text, parse, register_format

WEIGHT_BOUNDS: tuple[float, float] = (1e-3, 1e3)


def _weight(default: float, text: str) -> Any:
    lo, hi = WEIGHT_BOUNDS
    return Field(default=default, ge=lo, le=hi, description=text)


class PlayerParamsFile(Strict):
    """One car's cost parameters; a field left out keeps the scenario's value, else its
    default."""

    target_speed: Number | Omitted = None
    """The speed the car wants to drive at, in m/s; within the scenario's road.speed_limits
    (default: its initial speed, clipped to them)."""
    target_lane: Text | Omitted = None
    """The name of the lane the car wants to drive in, one of road.lanes (default: the lane it
    starts in)."""
    w_speed: Number = _weight(1.0, "Weight of the squared deviation from target_speed.")
    w_lane: Number = _weight(1.0, "Weight of the squared distance from the target lane's centre.")
    w_heading: Number = _weight(0.5, "Weight of the squared heading (driving along the road).")
    w_accel: Number = _weight(0.1, "Weight of the squared acceleration.")
    w_steer: Number = _weight(0.1, "Weight of the squared steering rate.")
    w_terminal: Number = _weight(
        10.0,
        "Factor of the terminal cost: w_terminal times the running state cost, at the last knot.",
    )


class ParamsFile(RootModel[dict[str, PlayerParamsFile | None] | None]):
    """Cost parameters of a driving scenario's cars as JSON: an object keyed by player name
    (each a player of the scenario; players left out keep their parameters), each value one
    car's parameters or null. target_lane must be a lane of the scenario and target_speed lies
    within its speed limits; the loader checks both against the scenario. The same object is a
    round's params.json in a tuning run."""

    model_config = ConfigDict(title="Parameter file")


register_format(
    "params", ParamsFile, "a parameter file", "a parameter file for a scenario's cars (.json)"
)

PARAM_FIELDS: tuple[str, ...] = tuple(PlayerParamsFile.model_fields)

#: Bounds of every numeric field (target_speed's are replaced by the scenario's speed limits).
PARAM_BOUNDS: dict[str, tuple[float, float]] = {
    "target_speed": (0.0, 5.0),
    **{name: WEIGHT_BOUNDS for name in PARAM_FIELDS if name.startswith("w_")},
}

#: Weights used when neither the scenario nor a parameter file sets them.
DEFAULT_WEIGHTS: dict[str, float] = {
    name: float(field.default)
    for name, field in PlayerParamsFile.model_fields.items()
    if name.startswith("w_")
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


def _check_in_scenario(layer: Mapping[str, Any], scenario: Scenario, where: str) -> None:
    """What a parameter file cannot say alone: the lane is the scenario's, the speed within its
    limits."""
    lane = layer.get("target_lane")
    if "target_lane" in layer and lane not in scenario.road.lanes:
        lanes = ", ".join(scenario.road.lanes)
        raise InputError(f"{where}.target_lane: unknown lane {lane!r} (lanes: {lanes})")
    speed = layer.get("target_speed")
    lo, hi = scenario.road.speed_limits
    if speed is not None and not lo <= speed <= hi:
        raise InputError(
            f"{where}.target_speed: {speed:g} is outside the road's speed limits [{lo:g}, {hi:g}]"
        )


def validate_params(
    overrides: Any,
    scenario: Scenario,
    *,
    where: str = "params",
    positions: Positions | None = None,
) -> dict[str, PlayerParams]:
    """Merge overrides {player: {field: value}} onto the scenario's parameters, checking each.

    Returns complete parameters for every player. Raises InputError naming the player and field
    for an unknown player, unknown field, unknown lane, non-number, NaN or out-of-bounds value.
    """
    given = parse(ParamsFile, overrides, where, positions=positions, kind="a parameter file").root
    layers_given = {k: v.model_dump(exclude_unset=True) for k, v in (given or {}).items() if v}
    for player in given or {}:
        if player not in scenario.players:
            known = ", ".join(scenario.players)
            raise InputError(f"{where}: {player}: unknown player (players: {known})")
    result: dict[str, PlayerParams] = {}
    source = Path(scenario.source).name if scenario.source not in ("", "<dict>") else "scenario"
    for i, spec in enumerate(scenario.player_specs):
        merged = default_params(scenario, spec.name)
        own = parse(PlayerParamsFile, spec.params, f"{source}: players[{i}].params")
        layers = [
            (own.model_dump(exclude_unset=True), f"{source}: players[{i}].params"),
            (layers_given.get(spec.name, {}), f"{where}: {spec.name}"),
        ]
        for layer, layer_where in layers:
            _check_in_scenario(layer, scenario, layer_where)
            merged.update(layer)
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
    return validate_params(
        data, scenario, where=f"params file {file.name}", positions=positions_of(text)
    )
