"""The JSON Schema of a normal-form game file (JSON or YAML), from the reader's own rules.

`io.parts_from_dict` is the reader; this schema describes the same shapes: the required fields
(`REQUIRED_FIELDS`), at least `MIN_PLAYERS` players, labels that are non-empty strings or
numbers, actions as one list per player (in order or keyed by player), payoffs as one nested
array per player (in order or keyed by player). What a schema cannot say is left to the reader
and stated in the descriptions: the number of action lists equals the number of players, keys
name players, every payoff array has the shape the action counts give, payoffs are finite.
"""

from __future__ import annotations

from typing import Any

from gamellm.games.normal_form.io import MIN_PLAYERS, REQUIRED_FIELDS
from gamellm.schema_parts import described, document, nullable

NAME = "game"


def _label() -> dict[str, Any]:
    return described(
        "label",
        "A player or action name: a string with a non-blank character, or a number (read as "
        "its text). Labels of one list are unique.",
        {"anyOf": [{"type": "string", "pattern": r"\S"}, {"type": "number"}]},
    )


def _labels(title: str, description: str, least: int) -> dict[str, Any]:
    return described(
        title,
        description,
        {
            "type": "array",
            "items": {"$ref": "#/$defs/label"},
            "minItems": least,
            "uniqueItems": True,
        },
    )


def _payoff_array() -> dict[str, Any]:
    return described(
        "payoff array",
        "One player's payoffs: a number per joint action, nested one list level per player "
        "(rows are the first player's actions). Its shape must be the players' action counts "
        "and every entry finite.",
        {"anyOf": [{"type": "number"}, {"type": "array", "items": {"$ref": "#/$defs/payoffs"}}]},
    )


def game_file_schema() -> dict[str, Any]:
    """The JSON Schema of a `.json`/`.yaml`/`.yml` game file (what `solve GAME` reads)."""
    actions = _labels("action list", "The actions of one player, in order; at least one.", least=1)
    by_player = "keyed by player name (every player once)"
    properties: dict[str, Any] = {
        "name": described(
            "name",
            "The game's name (default: the file's name without its extension).",
            nullable({"type": "string"}),
        ),
        "comment": described(
            "comment",
            "Free text kept with the game (Gambit's comment when written as .nfg).",
            nullable({"type": "string"}),
        ),
        "players": _labels(
            "players", f"The players' names, in order; at least {MIN_PLAYERS}.", MIN_PLAYERS
        ),
        "actions": described(
            "actions",
            "Each player's actions: a list of action lists in player order, or an object "
            f"{by_player}.",
            {
                "anyOf": [
                    {
                        "type": "array",
                        "items": {"$ref": "#/$defs/actions"},
                        "minItems": MIN_PLAYERS,
                    },
                    {
                        "type": "object",
                        "additionalProperties": {"$ref": "#/$defs/actions"},
                        "minProperties": MIN_PLAYERS,
                    },
                ]
            },
        ),
        "payoffs": described(
            "payoffs",
            f"Each player's payoff array: a list in player order, or an object {by_player}.",
            {
                "anyOf": [
                    {
                        "type": "array",
                        "items": {"$ref": "#/$defs/payoffs"},
                        "minItems": MIN_PLAYERS,
                    },
                    {
                        "type": "object",
                        "additionalProperties": {"$ref": "#/$defs/payoffs"},
                        "minProperties": MIN_PLAYERS,
                    },
                ]
            },
        ),
    }
    return document(
        NAME,
        "Normal-form game file",
        "A finite game in strategic form as JSON (.json or any other extension) or YAML "
        "(.yaml, .yml): players, their actions and one payoff array per player. Other keys are "
        "ignored. Gambit's .nfg files are read too; they are Gambit's own text format, not "
        "JSON, and have no schema here.",
        {
            "type": "object",
            "required": list(REQUIRED_FIELDS),
            "properties": properties,
            "$defs": {"label": _label(), "actions": actions, "payoffs": _payoff_array()},
        },
    )
