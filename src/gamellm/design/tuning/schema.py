"""The stage-2 answer: its JSON Schema and its check, both from the parameter file's model.

A stage-2 answer is a parameter file (`ParamsFile`) that names every player and gives each the
parameters the paper asks for. Its schema is built from the model's fields, narrowed to the
scenario (its players as required properties, its lanes as an enum, target speed within its
speed limits) and closed to any other field, so a backend that constrains decoding can only
produce well-formed parameters. The check is the parameter file's own (`validate_params`: NaN,
infinities, bounds, lanes, unknown keys), plus completeness; any failure raises ValueError,
which the LLM client quotes back to the model in a re-prompt. Parameters that fail are never
used.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from gamellm.errors import InputError
from gamellm.games.trajectory import PARAM_FIELDS, param_bounds, validate_params

#: the parameters the paper asks the LLM for (§A.0.1); the rest are optional
REQUIRED_FIELDS: tuple[str, ...] = ("target_speed", "target_lane", "w_speed", "w_lane", "w_heading")


def player_names(scenario: Any) -> list[str]:
    """Player names in scenario order (players may be names or objects with `.name`)."""
    return [p if isinstance(p, str) else str(p.name) for p in scenario.players]


def lane_names(scenario: Any) -> list[str]:
    """The road's lane names, the allowed values of target_lane."""
    return [str(name) for name in scenario.road.lanes]


def required_fields() -> list[str]:
    """The parameters every stage-2 answer must give, in the order of PARAM_FIELDS."""
    return [f for f in PARAM_FIELDS if f in REQUIRED_FIELDS]


def params_schema(scenario: Any) -> dict[str, Any]:
    """JSON Schema of a stage-2 answer: {player: {field: value}} for exactly these players."""
    bounds = param_bounds(scenario)
    fields: dict[str, Any] = {
        name: {"type": "string", "enum": lane_names(scenario)}
        if name == "target_lane"
        else {
            "type": "number",
            "minimum": float(bounds[name][0]),
            "maximum": float(bounds[name][1]),
        }
        for name in PARAM_FIELDS
    }
    player = {
        "type": "object",
        "properties": fields,
        "required": required_fields(),
        "additionalProperties": False,
    }
    players = player_names(scenario)
    return {
        "type": "object",
        "properties": {p: player for p in players},
        "required": players,
        "additionalProperties": False,
    }


def check_params(data: Any, scenario: Any) -> dict[str, dict[str, Any]]:
    """Validate a parameter answer completely; ValueError names the player and field.

    Returns a plain copy ({player: {field: float | lane name}}) that is safe to write as JSON.
    """
    if not isinstance(data, Mapping):
        raise ValueError("the answer must be a JSON object mapping player names to parameters")
    try:
        validate_params(data, scenario, where="parameters")
    except InputError as exc:
        raise ValueError(str(exc).removeprefix("parameters: ")) from exc
    out: dict[str, dict[str, Any]] = {}
    for player in player_names(scenario):
        values = data.get(player)
        if not isinstance(values, Mapping):
            raise ValueError(f"{player}: missing; give parameters for every player")
        missing = [f for f in required_fields() if f not in values]
        if missing:
            raise ValueError(f"{player}: missing parameter(s) {', '.join(missing)}")
        out[player] = {
            name: str(value) if name == "target_lane" else float(value)
            for name, value in values.items()
        }
    return out


def params_validator(scenario: Any) -> Callable[[Any], dict[str, dict[str, Any]]]:
    """The `validate` hook for LLMClient.complete: parameters in, checked copy out."""
    return lambda data: check_params(data, scenario)
