"""The positive control of the tuning suite, and how each stage of an answer is scored.

`GradedTuner` is a reference row, not a model: stage 1 answers with a suite scenario's ground
truth (`truth_slots`), stage 2 with the template's own parameters, and then exactly `corrupt`
fields of those parameters are spoiled (`corrupt_params`: seeded, deterministic). At k = 0 it
meets every scenario (the suite's entries are checked to be solvable); its success against k
shows that the suite tells a better tuner from a worse one.

Per answer (a round with a stage-1 description):

- `stage1_accuracy`: the fraction of ground-truth facts — each car's lane and speed, and who
  ends ahead of whom — that the description's slots state correctly (the lane exactly, the
  speed within SPEED_FACT_TOLERANCE, an `ahead_of` pair by the two cars' `place` slots: the
  first strictly in front); read from the structured answer, never from its prose;
- `stage2_consistency`: whether the parameters agree with the description they were made from:
  the lanes and speeds it stated, and who yields (`flags.round_flags`' contradictions).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from typing import Any

from gamellm.design.tuning.flags import round_flags
from gamellm.design.tuning.llm_tuner import Proposal
from gamellm.design.tuning.motion import MotionTemplate, motion_template, place_index, places
from gamellm.design.tuning.rundir import RoundRecord
from gamellm.design.tuning.schema import check_params, lane_names, player_names
from gamellm.design.tuning.suite import end_order
from gamellm.games.trajectory import param_bounds

#: m/s: a stated speed this close to the intended one states the fact
SPEED_FACT_TOLERANCE = 0.1
#: the fields a corruption may spoil, per car
CORRUPTIBLE = ("target_lane", "target_speed", "w_lane", "w_speed")
#: a spoiled target speed moves this far (m/s), a spoiled weight this factor
SPEED_SHIFT, WEIGHT_FACTOR = 0.4, 100.0
#: where a weight at or below this says "willing" to leave the lane, above it "reluctant"
WILLING_AT = 1.0


def truth_slots(
    scenario: Any, truth: Mapping[str, Mapping[str, Any]], params: Mapping[str, Any]
) -> dict[str, dict[str, Any]]:
    """A complete stage-1 answer that states the ground truth: each car's lane and speed as
    the truth has them, places from the front that keep every `ahead_of` pair (the rest in
    start order); the other slots follow the template's parameters (lane_keeping: willing when
    its w_lane is at most WILLING_AT, else reluctant) or stay neutral."""
    template = motion_template(player_names(scenario), lane_names(scenario))
    by_start = sorted(template.cars, key=lambda car: -scenario.player(car).x0[0])
    place = {car: i for i, car in enumerate(end_order(truth, by_start))}
    words = places(len(template.cars))
    out: dict[str, dict[str, Any]] = {}
    for car in template.cars:
        w_lane = float(params.get(car, {}).get("w_lane", 1.0))
        out[car] = {
            "speed": float(truth[car]["speed"]),
            "lane": str(truth[car]["lane"]),
            "lane_keeping": "willing" if w_lane <= WILLING_AT else "reluctant",
            "speed_keeping": "prefers to hold",
            "heading": "mostly",
            "place": words[place[car]],
        }
    return template.validate(out)


def corrupt_params(
    scenario: Any, params: Mapping[str, Mapping[str, Any]], k: int, seed: str
) -> tuple[dict[str, dict[str, Any]], list[dict[str, Any]]]:
    """`params` with exactly `k` (car, field) values spoiled, drawn by `seed`, and the list of
    changes {player, field, from, to}. A lane moves to another lane, a speed by SPEED_SHIFT
    (down where up would leave the speed limits), a weight by WEIGHT_FACTOR (towards the
    bound that is farther, in log scale)."""
    out = {car: dict(values) for car, values in params.items()}
    slots = [(car, name) for car in player_names(scenario) for name in CORRUPTIBLE]
    if not 0 <= k <= len(slots):
        raise ValueError(f"corrupt: k must lie in [0, {len(slots)}] for this scenario, got {k}")
    rng = random.Random(seed)
    bounds = param_bounds(scenario)
    lanes = lane_names(scenario)
    changes = []
    for car, name in sorted(rng.sample(slots, k), key=slots.index):
        before = out[car].get(name)
        if name == "target_lane":
            after: Any = rng.choice([lane for lane in lanes if lane != before])
        elif name == "target_speed":
            lo, hi = bounds[name]
            speed = float(before if before is not None else 0.0)
            after = speed + SPEED_SHIFT if speed + SPEED_SHIFT <= hi else speed - SPEED_SHIFT
            after = round(min(max(after, lo), hi), 6)
        else:
            lo, hi = bounds[name]
            weight = float(before if before is not None else 1.0)
            up = math.log(hi / weight) >= math.log(weight / lo)
            after = min(weight * WEIGHT_FACTOR, hi) if up else max(weight / WEIGHT_FACTOR, lo)
        out[car][name] = after
        changes.append({"player": car, "field": name, "from": before, "to": after})
    return check_params(out, scenario), changes


class GradedTuner:
    """The reference row: ground truth, the template's parameters, `corrupt` fields spoiled.

    Its answer does not depend on feedback, so every round proposes the same parameters; a
    suite run plays it for one round."""

    name = "graded"

    def __init__(
        self,
        scenario: Any,
        truth: Mapping[str, Mapping[str, Any]],
        params: Mapping[str, Mapping[str, Any]],
        corrupt: int,
        seed: str,
    ) -> None:
        self.template: MotionTemplate = motion_template(
            player_names(scenario), lane_names(scenario)
        )
        self.slots = truth_slots(scenario, truth, params)
        self.params, self.changes = corrupt_params(scenario, params, corrupt, seed)

    def observe(self, record: RoundRecord) -> None:
        """Nothing to learn: the answer is fixed."""

    def propose(self, history: Sequence[RoundRecord]) -> Proposal:
        slots = {car: dict(values) for car, values in self.slots.items()}
        return Proposal(
            {car: dict(values) for car, values in self.params.items()},
            self.template.render(slots),
            slots,
            {},
        )


def stage1_accuracy(
    slots: Mapping[str, Any] | None, truth: Mapping[str, Mapping[str, Any]]
) -> dict[str, Any] | None:
    """How many ground-truth facts the stage-1 slots state: {facts, correct, accuracy, wrong}
    (None without a description)."""
    if not isinstance(slots, Mapping):
        return None
    wrong = []
    facts = 0
    for car, fact in truth.items():
        stated = _stated(slots, car)
        facts += 2
        if stated.get("lane") != fact["lane"]:
            wrong.append(f"{car}.lane")
        speed = stated.get("speed")
        if (
            isinstance(speed, bool)
            or not isinstance(speed, int | float)
            or not abs(float(speed) - float(fact["speed"])) <= SPEED_FACT_TOLERANCE
        ):
            wrong.append(f"{car}.speed")
        for other in fact.get("ahead_of", []):
            facts += 1
            front, back = _place(stated), _place(_stated(slots, other))
            if front is None or back is None or not front < back:
                wrong.append(f"{car}.ahead_of.{other}")
    correct = facts - len(wrong)
    return {
        "facts": facts,
        "correct": correct,
        "accuracy": correct / facts if facts else 1.0,
        "wrong": wrong,
    }


def _stated(slots: Mapping[str, Any], car: str) -> Mapping[str, Any]:
    stated = slots.get(car)
    return stated if isinstance(stated, Mapping) else {}


def _place(stated: Mapping[str, Any]) -> int | None:
    """A car's stated place from the front (0 = first), None where it states none."""
    word = stated.get("place")
    return place_index(word) if isinstance(word, str) else None


def stage2_consistency(
    slots: Mapping[str, Any] | None, params: Mapping[str, Any]
) -> dict[str, Any] | None:
    """Whether the parameters agree with the description they were made from: {consistent,
    contradictions: [field ...]} (None without a description)."""
    if not isinstance(slots, Mapping):
        return None
    flags = round_flags({"params": params, "description_slots": slots})
    found = [f"{f['player']}.{f['field']}" for f in flags if f["kind"] == "contradiction"]
    return {"consistent": not found, "contradictions": found}


__all__ = [
    "CORRUPTIBLE",
    "SPEED_FACT_TOLERANCE",
    "GradedTuner",
    "corrupt_params",
    "stage1_accuracy",
    "stage2_consistency",
    "truth_slots",
]
