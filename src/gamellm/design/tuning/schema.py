"""The stage-2 parameter schema and validator, built from a scenario and the trajectory bounds.

The schema lists the scenario's players as required properties, lane names as an enum, every
numeric parameter with the documented bounds as minimum/maximum (target speed within the
scenario's speed limits) and forbids any other field, so a backend that constrains decoding can
only produce well-formed parameters. The validator re-checks everything (NaN and infinities
included, which JSON parsers accept and schema bounds do not catch) and then runs the trajectory
package's own `validate_params`; any failure raises ValueError, which the LLM client quotes back
to the model in a re-prompt. Parameters that fail are never used.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from gamellm.errors import InputError
from gamellm.games.trajectory import PARAM_BOUNDS, PARAM_FIELDS, validate_params

# The parameters the paper asks the LLM for (§A.0.1); the rest are optional.
REQUIRED_FIELDS: tuple[str, ...] = ("target_speed", "target_lane", "w_speed", "w_lane", "w_heading")


def player_names(scenario: Any) -> list[str]:
    """Player names in scenario order (players may be names or objects with `.name`)."""
    return [p if isinstance(p, str) else str(p.name) for p in scenario.players]


def lane_names(scenario: Any) -> list[str]:
    """The road's lane names, the allowed values of target_lane."""
    return [str(name) for name in scenario.road.lanes]


def speed_bounds(scenario: Any) -> tuple[float, float]:
    """The road's speed limits, the bounds of target_speed."""
    lo, hi = scenario.road.speed_limits
    return float(lo), float(hi)


def field_bounds(scenario: Any) -> dict[str, tuple[float, float]]:
    """Numeric parameter -> (lo, hi): PARAM_BOUNDS, with target_speed from the speed limits."""
    bounds = {name: (float(lo), float(hi)) for name, (lo, hi) in PARAM_BOUNDS.items()}
    bounds["target_speed"] = speed_bounds(scenario)
    return bounds


def required_fields() -> list[str]:
    """The parameters every stage-2 answer must give, in the order of PARAM_FIELDS."""
    return [f for f in REQUIRED_FIELDS if f in PARAM_FIELDS]


def optional_fields() -> list[str]:
    """The parameters an answer may leave out (the defaults stay)."""
    return [f for f in PARAM_FIELDS if f not in REQUIRED_FIELDS]


def params_schema(scenario: Any) -> dict[str, Any]:
    """JSON Schema of a stage-2 answer: {player: {field: value}} for exactly these players."""
    bounds = field_bounds(scenario)
    lanes = lane_names(scenario)
    fields: dict[str, Any] = {}
    for name in PARAM_FIELDS:
        if name == "target_lane":
            fields[name] = {"type": "string", "enum": lanes}
        else:
            lo, hi = bounds[name]
            fields[name] = {"type": "number", "minimum": lo, "maximum": hi}
    player_schema = {
        "type": "object",
        "properties": fields,
        "required": required_fields(),
        "additionalProperties": False,
    }
    players = player_names(scenario)
    return {
        "type": "object",
        "properties": {p: player_schema for p in players},
        "required": players,
        "additionalProperties": False,
    }


def check_params(data: Any, scenario: Any) -> dict[str, dict[str, Any]]:
    """Validate a parameter answer completely; ValueError names the player and field.

    Returns a plain copy ({player: {field: float | lane name}}) that is safe to write as JSON.
    """
    if not isinstance(data, Mapping):
        raise ValueError("the answer must be a JSON object mapping player names to parameters")
    players = player_names(scenario)
    lanes = lane_names(scenario)
    bounds = field_bounds(scenario)
    out: dict[str, dict[str, Any]] = {}
    for player, values in data.items():
        if player not in players:
            raise ValueError(f"unknown player {player!r}; the players are {', '.join(players)}")
        if not isinstance(values, Mapping):
            raise ValueError(f"{player}: must be an object of parameters")
        clean: dict[str, Any] = {}
        for name, value in values.items():
            where = f"{player}.{name}"
            if name not in PARAM_FIELDS:
                raise ValueError(f"{where}: unknown parameter (allowed: {', '.join(PARAM_FIELDS)})")
            if name == "target_lane":
                if value not in lanes:
                    raise ValueError(f"{where}: unknown lane {value!r} (lanes: {', '.join(lanes)})")
                clean[name] = str(value)
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{where}: must be a number")
            try:
                number = float(value)
            except OverflowError:
                raise ValueError(f"{where}: too large for a float") from None
            lo, hi = bounds[name]
            if not math.isfinite(number):
                raise ValueError(f"{where}: must be a finite number, got {value!r}")
            if not lo <= number <= hi:
                raise ValueError(
                    f"{where}: {number:g} is outside the allowed range [{lo:g}, {hi:g}]"
                )
            clean[name] = number
        missing = [f for f in required_fields() if f not in clean]
        if missing:
            raise ValueError(f"{player}: missing parameter(s) {', '.join(missing)}")
        out[str(player)] = clean
    absent = [p for p in players if p not in out]
    if absent:
        raise ValueError(f"missing player(s) {', '.join(absent)}; give parameters for every player")
    try:
        validate_params(out, scenario)
    except InputError as exc:
        raise ValueError(str(exc)) from exc
    return out


def params_validator(scenario: Any) -> Callable[[Any], dict[str, dict[str, Any]]]:
    """The `validate` hook for LLMClient.complete: parameters in, checked copy out."""
    return lambda data: check_params(data, scenario)
