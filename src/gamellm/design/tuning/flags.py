"""Rounds worth a second look: the tuner's own answers that do not hold together.

Two kinds, each a flag {kind, player, field, text} on the round's record (history.json and
round_NN/flags.json), shown by the studio beside the round:

- "contradiction": stage 2 contradicts stage 1: the motion description stated a lane or a speed
  for a car and the parameters the model then set do not match it (target_lane, target_speed),
  or it called one car more reluctant to leave its lane than another and the parameters weigh
  that car's lane less (w_lane: who yields);
- "unchanged": the parameters are the previous round's, although that round got feedback asking
  for a change (a retry with words).

Only what the tuner proposed is judged: a person's correction (`edit`) is not the model's answer.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

SPEED_TOLERANCE = 0.01  # m/s, plus 1 % of the speed: a stated speed rounded is still the speed
#: stage 1's lane_keeping words, from the most reluctant to leave the lane to the most eager
LANE_KEEPING = ("very reluctant", "reluctant", "indifferent", "willing", "eager")


def _proposed(record: Mapping[str, Any]) -> Mapping[str, Any]:
    edit = record.get("edit")
    if isinstance(edit, Mapping) and isinstance(edit.get("proposed"), Mapping):
        return edit["proposed"]
    params = record.get("params")
    return params if isinstance(params, Mapping) else {}


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(float(value)) else None


def round_flags(
    record: Mapping[str, Any], previous: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """The flags of round `record` (a history entry), given the round before it, if any."""
    flags: list[dict[str, Any]] = []
    params = _proposed(record)
    slots = record.get("description_slots")
    for player, stated in (slots if isinstance(slots, Mapping) else {}).items():
        values = params.get(player)
        if not isinstance(stated, Mapping) or not isinstance(values, Mapping):
            continue
        lane, target = stated.get("lane"), values.get("target_lane")
        if isinstance(lane, str) and target is not None and target != lane:
            flags.append(
                {
                    "kind": "contradiction",
                    "player": player,
                    "field": "target_lane",
                    "text": f"stage 1 says {player} drives in the {lane} lane; "
                    f"stage 2 set target_lane {target}",
                }
            )
        speed, set_speed = _number(stated.get("speed")), _number(values.get("target_speed"))
        if (
            speed is not None
            and set_speed is not None
            and abs(speed - set_speed) > SPEED_TOLERANCE + 0.01 * abs(speed)
        ):
            flags.append(
                {
                    "kind": "contradiction",
                    "player": player,
                    "field": "target_speed",
                    "text": f"stage 1 says {player} aims at {speed:g} m/s; "
                    f"stage 2 set target_speed {set_speed:g}",
                }
            )
    flags.extend(_yield_flags(slots if isinstance(slots, Mapping) else {}, params))
    if previous is not None:
        feedback = previous.get("feedback")
        asked = previous.get("decision") == "retry" and isinstance(feedback, str) and feedback
        if asked and params and params == previous.get("params"):
            flags.append(
                {
                    "kind": "unchanged",
                    "player": None,
                    "field": None,
                    "text": f"the parameters are round {previous.get('round')}'s, unchanged "
                    f"although its feedback asked for a change ({_short(str(feedback))})",
                }
            )
    return flags


def _yield_flags(slots: Mapping[str, Any], params: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Who yields: a car stage 1 calls more reluctant to leave its lane than another must not
    get a smaller w_lane than that other car (one flag per car, against the most willing car
    that outweighs it)."""
    ranked = []
    for player, stated in slots.items():
        values = params.get(player)
        word = stated.get("lane_keeping") if isinstance(stated, Mapping) else None
        weight = _number(values.get("w_lane")) if isinstance(values, Mapping) else None
        if word in LANE_KEEPING and weight is not None:
            ranked.append((LANE_KEEPING.index(word), weight, str(player), str(word)))
    flags = []
    for rank, weight, player, word in ranked:
        above = [r for r in ranked if r[0] > rank and r[1] > weight]
        if not above:
            continue
        _, other_weight, other, other_word = max(above, key=lambda r: (r[0], r[1]))
        flags.append(
            {
                "kind": "contradiction",
                "player": player,
                "field": "w_lane",
                "text": f"stage 1 says {player} is {word} to leave its lane and {other} "
                f"{other_word}; stage 2 weighs {player}'s lane less (w_lane {weight:g} < "
                f"{other_weight:g})",
            }
        )
    return flags


def history_flags(history: list[Mapping[str, Any]]) -> list[list[dict[str, Any]]]:
    """Every round's flags, oldest first: those a round recorded, else computed now (a run
    written before rounds were flagged)."""
    out = []
    for index, record in enumerate(history):
        stored = record.get("flags")
        if isinstance(stored, list):
            out.append([f for f in stored if isinstance(f, dict)])
        else:
            out.append(round_flags(record, history[index - 1] if index else None))
    return out


def _short(text: str, limit: int = 60) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"
