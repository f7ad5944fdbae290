"""A non-LLM reference tuner: coordinate search over the same parameter bounds.

Round 1 tries a neutral start that uses no scenario tuning: each car targets its starting speed
and lane with the library's default weights. Each later round tries one move away from the best
point so far — another target lane, target speed up or down by a quarter of the speed range, or
one weight multiplied or divided by a factor (10 at first) — and keeps it when more expectation
conditions hold, or as many with a smaller total shortfall (see `expectations`). After a whole
cycle without progress the steps shrink. Lane moves come first, then speed, then the weights on
lane, speed and the rest; the seed shuffles the order of players and directions within each
group. Its rounds-to-success, at the same round cap as the LLM, is the reference for the LLM's.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from gamellm.design.tuning.llm_tuner import Proposal
from gamellm.design.tuning.rundir import RoundRecord
from gamellm.design.tuning.schema import check_params, lane_names, player_names
from gamellm.games.trajectory import PARAM_FIELDS, param_bounds
from gamellm.games.trajectory.params import DEFAULT_WEIGHTS

_WEIGHT_ORDER = ("w_lane", "w_speed", "w_heading", "w_accel", "w_steer", "w_terminal")


@dataclass(frozen=True)
class Move:
    """One coordinate step: a player, a field, and a lane name or a direction (+1/-1)."""

    player: str
    field: str
    value: Any


def neutral_start(scenario: Any) -> dict[str, dict[str, Any]]:
    """The untuned start: starting speed and lane, the library's default weights.

    These are the trajectory package's documented defaults (the same for every scenario), not
    the scenario's own parameters; where it has none, weights sit at mid-bounds (log scale).
    """
    bounds = param_bounds(scenario)
    lo_v, hi_v = bounds["target_speed"]
    params: dict[str, dict[str, Any]] = {}
    for spec in scenario.player_specs:
        values: dict[str, Any] = {}
        for name in PARAM_FIELDS:
            if name == "target_speed":
                values[name] = min(max(float(spec.x0[3]), lo_v), hi_v)
            elif name == "target_lane":
                values[name] = scenario.road.lane_of(float(spec.x0[1]))
            elif name in DEFAULT_WEIGHTS:
                values[name] = float(DEFAULT_WEIGHTS[name])
            else:
                lo, hi = bounds[name]
                values[name] = math.sqrt(lo * hi) if lo > 0 else (lo + hi) / 2.0
        params[spec.name] = values
    return params


def score(record: RoundRecord) -> tuple[int, float]:
    """How close a round came: (conditions met, summed shortfall of the others), compared
    lexicographically; an unsolved game scores lowest."""
    check = record.check or {}
    conditions = check.get("conditions") or []
    met, shortfall = 0, 0.0
    for condition in conditions:
        margin = condition.get("margin")
        if condition.get("name") == "solved" and not condition.get("ok"):
            return (-1, -math.inf)
        if condition.get("ok"):
            met += 1
        elif isinstance(margin, int | float) and math.isfinite(margin):
            shortfall += float(margin)
        else:
            shortfall = -math.inf
    return (met, shortfall)


class BaselineTuner:
    """Coordinate search on the expectation margin; deterministic for a given seed."""

    name = "baseline"

    def __init__(self, scenario: Any, seed: int | None = 0, factor: float = 10.0) -> None:
        self.scenario = scenario
        self.bounds = param_bounds(scenario)
        self.factor = factor
        self.speed_step = 0.25 * (self.bounds["target_speed"][1] - self.bounds["target_speed"][0])
        self.moves = self._ordered_moves(random.Random(0 if seed is None else seed))
        self.best: dict[str, dict[str, Any]] | None = None
        self.best_score: tuple[int, float] = (-2, -math.inf)
        self.position = 0  # index of the next move to try
        self.since_progress = 0
        self.pending: Move | None = None
        self.tried: set[str] = set()

    def _ordered_moves(self, rng: random.Random) -> list[Move]:
        players = player_names(self.scenario)
        lanes = lane_names(self.scenario)
        groups: list[list[Move]] = []
        groups.append([Move(p, "target_lane", lane) for p in players for lane in lanes])
        if "target_speed" in PARAM_FIELDS:
            groups.append([Move(p, "target_speed", d) for p in players for d in (1, -1)])
        for name in _WEIGHT_ORDER:
            if name in PARAM_FIELDS:
                groups.append([Move(p, name, d) for p in players for d in (1, -1)])
        ordered: list[Move] = []
        for group in groups:
            rng.shuffle(group)
            ordered.extend(group)
        return ordered

    def observe(self, record: RoundRecord) -> None:
        """Take in a finished round (also used to replay history on --resume)."""
        value = score(record)
        self.tried.add(_key(record.params))
        if self.best is None or value > self.best_score:
            self.best, self.best_score = record.params, value
            self.since_progress = 0
        else:
            self.since_progress += 1

    def _apply(
        self, move: Move, base: dict[str, dict[str, Any]]
    ) -> dict[str, dict[str, Any]] | None:
        params = {p: dict(v) for p, v in base.items()}
        values = params[move.player]
        current: Any = values.get(move.field)
        if move.field == "target_lane":
            if current == move.value:
                return None
            values[move.field] = move.value
        elif move.field == "target_speed":
            lo, hi = self.bounds["target_speed"]
            new = min(max(float(current) + move.value * self.speed_step, lo), hi)
            if abs(new - float(current)) < 1e-9:
                return None
            values[move.field] = new
        else:
            lo, hi = self.bounds[move.field]
            new = min(max(float(current) * self.factor**move.value, lo), hi)
            if abs(new - float(current)) <= 1e-12 * max(1.0, abs(float(current))):
                return None
            values[move.field] = new
        return params

    def propose(self, history: Sequence[RoundRecord]) -> Proposal:
        """The next candidate: the neutral start first, then one move from the best point."""
        if self.best is None:
            return Proposal(check_params(neutral_start(self.scenario), self.scenario))
        for _ in range(4 * len(self.moves) + 1):
            if self.since_progress >= len(self.moves):
                self._shrink()
            move = self.moves[self.position % len(self.moves)]
            self.position += 1
            candidate = self._apply(move, self.best)
            if candidate is None or _key(candidate) in self.tried:
                self.since_progress += 1
                continue
            return Proposal(check_params(candidate, self.scenario))
        self._shrink()
        return Proposal(check_params(self.best, self.scenario))

    def _shrink(self) -> None:
        self.factor = math.sqrt(self.factor)
        self.speed_step /= 2.0
        self.since_progress = 0


def _key(params: dict[str, dict[str, Any]]) -> str:
    return repr(
        sorted(
            (p, sorted((k, round(v, 9) if isinstance(v, float) else v) for k, v in vals.items()))
            for p, vals in params.items()
        )
    )
