"""Machine-checkable behaviour expectations for driving games, and the words they are built on.

A scenario's `expect:` block names conditions on the solved trajectories, for instance
`{overtake: {who: Green, whom: Red, side: right}, stays_in_lane: {who: Red}}`. Each condition is
checked on the knot points of a solution and yields `ok`, a signed `margin` (positive when it
holds, in metres or m/s; the non-LLM baseline tuner climbs it) and a sentence saying what was
wanted and what happened (the automatic feedback given to the LLM).

Behaviour words, defined here once (the docs' tuning guide lists them). Cars drive towards +x;
"right" is the side of smaller y. r_A is A's radius; gap_AB(t) = px_A(t) - px_B(t).

- A is *in lane* L at t when L is the lane centre nearest to y_A(t).
- A is *ahead of* B at the end when gap_AB(T) > r_A + r_B ("behind" is the mirror image).
- A *overtakes* B on side S when A starts behind B (gap_AB(0) < 0), ends ahead of B
  (gap_AB(T) > r_A + r_B), and at the last knot interval where gap_AB turns from negative to
  non-negative, A is on side S of B (right: y_A < y_B; left: y_A > y_B; linearly interpolated).
  This is `gamellm.games.trajectory.Pass`, the definition the behaviour summary uses too.
- A *slows down* when its lowest speed falls at least `by` (default 0.05 m/s) below its start.
- A *keeps its speed* when its speed never leaves [v_A(0) - tol, v_A(0) + tol] (tol 0.1 m/s).
- A *collides* with B when their centres come closer than r_A + r_B - 1e-3 at a knot.

Every expectation implicitly also requires a successful solve and no collision.
"""

from __future__ import annotations

import math
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import ConfigDict, Field, RootModel, model_validator

from gamellm.errors import InputError
from gamellm.games.trajectory.behaviour import Pass as RelativePass
from gamellm.games.trajectory.behaviour import relative_pass
from gamellm.typed import Omitted, Positions, Strict, Text, dotted, parse

COLLISION_TOLERANCE = 1e-3
Side = Literal["left", "right"]
SIDES: tuple[str, ...] = typing.get_args(Side)
IMPLICIT_CONDITIONS = ("solved", "no_collision")


def _finite(value: float) -> bool:
    """A finite number that a float can hold (a huge integer cannot)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


@dataclass(frozen=True)
class Motion:
    """What a check needs from a solution: knot states per player plus the road's geometry."""

    states: Mapping[str, np.ndarray]  # player -> (N, 4): px, py, heading, speed
    radii: Mapping[str, float]
    lanes: Mapping[str, float]  # lane name -> centre y
    dt: float = 1.0  # seconds per knot interval

    def relative_pass(self, a: str, b: str) -> RelativePass:
        """How A moved relative to B (the shared overtake definition)."""
        radius_sum = float(self.radii[a]) + float(self.radii[b])
        return relative_pass(
            np.asarray(self.states[a]), np.asarray(self.states[b]), radius_sum, self.dt
        )

    def px(self, who: str) -> np.ndarray:
        return np.asarray(self.states[who])[:, 0]

    def py(self, who: str) -> np.ndarray:
        return np.asarray(self.states[who])[:, 1]

    def speed(self, who: str) -> np.ndarray:
        return np.asarray(self.states[who])[:, 3]

    def lane_margin(self, y: np.ndarray, lane: str) -> np.ndarray:
        """How far inside lane `lane` each y is: positive iff that lane's centre is the nearest."""
        centre = self.lanes[lane]
        others = [c for name, c in self.lanes.items() if name != lane]
        own = np.abs(y - centre)
        if not others:
            return np.full_like(own, math.inf)
        nearest_other = np.min([np.abs(y - c) for c in others], axis=0)
        return (nearest_other - own) / 2.0

    def lane_at(self, y: float) -> str:
        return min(self.lanes, key=lambda name: abs(y - self.lanes[name]))


@dataclass(frozen=True)
class ConditionResult:
    """One condition's verdict: holds or not, by how much, and a sentence for feedback."""

    name: str
    ok: bool
    margin: float
    text: str

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "ok": self.ok, "margin": self.margin, "text": self.text}


@dataclass(frozen=True)
class CheckResult:
    """All conditions of an expectation on one solution."""

    conditions: list[ConditionResult] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.conditions)

    @property
    def margin(self) -> float:
        """The smallest condition margin, positive iff every condition holds.

        The implicit conditions (solved, no collision) count only when they fail: a collision
        constraint that is active (clearance 0) says nothing about the wanted behaviour.
        """
        margins = [
            c.margin for c in self.conditions if c.name not in IMPLICIT_CONDITIONS or not c.ok
        ]
        if not margins:
            return min((c.margin for c in self.conditions), default=math.inf)
        return min(margins)

    def feedback(self) -> str:
        """The automatic feedback text: what was wanted and what happened."""
        missed = [c.text for c in self.conditions if not c.ok]
        met = [c.text for c in self.conditions if c.ok]
        if not missed:
            return "The behaviour matches the goal: " + " ".join(met)
        text = "The behaviour does not match the goal yet. " + " ".join(missed)
        if met:
            text += " Already right: " + " ".join(met)
        return text

    def as_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "margin": self.margin,
            "conditions": [c.as_dict() for c in self.conditions],
            "feedback": self.feedback(),
        }


@dataclass(frozen=True)
class Condition:
    """One parsed condition of an `expect:` block."""

    name: str
    args: Mapping[str, Any]

    def describe(self) -> str:
        """The condition in words (used in prompts and reports)."""
        return _DESCRIBE[self.name](self.args)


# ---------------------------------------------------------------------------------------------
# Parsing `expect:` blocks


Amount = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]


class Pass(Strict):
    """Holds when who overtakes (or does not overtake) whom, on the side if given."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    whom: Text
    """The other player (a player of the scenario, not who)."""
    side: Side | Omitted = None
    """The side of the pass: left (larger y) or right; left out, either side."""


class EndOrder(Strict):
    """Holds when who ends ahead of (or behind) the other player."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    of: Text
    """The other player (a player of the scenario, not who)."""


class LaneAtEnd(Strict):
    """Holds when who ends in the lane."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    lane: Text
    """A lane of the scenario."""


class StaysInLane(Strict):
    """Holds when who stays in the lane throughout."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    lane: Text | Omitted = None
    """A lane of the scenario (default: the lane who starts in)."""


class SlowsDown(Strict):
    """Holds when who's lowest speed falls at least `by` below its start."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    by: Amount = 0.05
    """How far, in m/s, the lowest speed falls below the start at least."""


class KeepsSpeed(Strict):
    """Holds when who's speed never leaves its start by more than `tol`."""

    who: Text
    """The player the condition is about (a player of the scenario)."""
    tol: Amount = 0.1
    """How far, in m/s, the speed may leave its start."""


class Conditions(Strict):
    """Condition name -> its fields; other names are refused."""

    model_config = ConfigDict(title="conditions")

    overtake: Pass | Omitted = None
    """who overtakes whom (on side, if given)."""
    no_overtake: Pass | Omitted = None
    """who does not overtake whom (on side, if given)."""
    ahead_at_end: EndOrder | Omitted = None
    """who ends ahead of of."""
    behind_at_end: EndOrder | Omitted = None
    """who ends behind of."""
    lane_at_end: LaneAtEnd | Omitted = None
    """who ends in lane."""
    stays_in_lane: StaysInLane | Omitted = None
    """who stays in lane (or its own lane) throughout."""
    slows_down: SlowsDown | Omitted = None
    """who slows down by at least by."""
    keeps_speed: KeepsSpeed | Omitted = None
    """who keeps its speed within tol."""

    def given(self) -> list[tuple[str, dict[str, Any]]]:
        """The conditions written, in order, with the fields written."""
        return [
            (name, getattr(self, name).model_dump(exclude_unset=True))
            for name in self.model_fields_set
            if getattr(self, name) is not None
        ]


class OneCondition(Conditions):
    """Exactly one condition (the list form, to name a condition twice)."""

    model_config = ConfigDict(
        title="one condition", json_schema_extra={"minProperties": 1, "maxProperties": 1}
    )

    @model_validator(mode="after")
    def _exactly_one(self) -> OneCondition:
        if len(self.model_fields_set) != 1:
            raise ValueError("must be a mapping with exactly one condition")
        return self


class ExpectBlock(RootModel[Conditions | list[OneCondition] | None]):
    """Conditions on the solved motion that gamellm tune --feedback auto checks, besides a
    successful solve and no collision: a mapping condition -> fields, or a list of
    one-condition mappings (to name a condition twice)."""

    model_config = ConfigDict(title="expect")


CONDITION_NAMES: tuple[str, ...] = tuple(Conditions.model_fields)


def parse_expectation(
    block: Any,
    players: Sequence[str],
    lanes: Mapping[str, float],
    where: str = "expect",
    *,
    positions: Positions | None = None,
) -> list[Condition]:
    """Parse an `expect:` block (a mapping, or a list of one-key mappings) into conditions;
    `positions` (of the block's keys, from its own root) adds the line and column.

    Raises InputError naming the field on an unknown condition, player, lane, side or number.
    """
    root = parse(ExpectBlock, block, where, positions=positions).root
    if root is None:
        return []
    if isinstance(root, Conditions):
        # in the order written (model_fields_set is a set)
        order = list(block) if isinstance(block, Mapping) else []
        items = sorted(root.given(), key=lambda item: order.index(item[0]))
        found: list[tuple[str, dict[str, Any], tuple[str | int, ...]]] = [
            (name, args, (name,)) for name, args in items
        ]
    else:
        found = [
            (name, args, (i, name)) for i, entry in enumerate(root) for name, args in entry.given()
        ]
    return [
        _in_scenario(name, args, players, lanes, where, key, positions or {})
        for name, args, key in found
    ]


def _in_scenario(
    name: str,
    args: dict[str, Any],
    players: Sequence[str],
    lanes: Mapping[str, float],
    where: str,
    key: tuple[str | int, ...],
    positions: Positions,
) -> Condition:
    """What the block's shape cannot say: the players and lanes are the scenario's."""

    def fail(key_name: str, text: str) -> InputError:
        at = positions.get((*key, key_name))
        line = f" (line {at[0]}, column {at[1]})" if at else ""
        path = dotted((*key, key_name))
        return InputError(f"{where}{'' if path.startswith('[') else '.'}{path}: {text}{line}")

    for who in ("who", "whom", "of"):
        if who in args and args[who] not in players:
            raise fail(who, f"unknown player {args[who]!r} (players: {', '.join(players)})")
    if "lane" in args and args["lane"] not in lanes:
        raise fail("lane", f"unknown lane {args['lane']!r} (lanes: {', '.join(lanes)})")
    for a, b in (("who", "whom"), ("who", "of")):
        if a in args and b in args and args[a] == args[b]:
            raise fail(b, f"must be a different player from {a}")
    return Condition(name, args)


# ---------------------------------------------------------------------------------------------
# Checking


def check_expectation(
    conditions: Sequence[Condition],
    motion: Motion | None,
    solved: bool = True,
    solver_message: str = "",
) -> CheckResult:
    """Check every condition plus the implicit ones (a successful solve, no collision)."""
    if not solved or motion is None:
        text = "The game could not be solved with these parameters"
        text += f" ({solver_message})." if solver_message else "."
        failed = ConditionResult("solved", False, -math.inf, text)
        return CheckResult([failed])
    results = [_check_no_collision(motion)]
    results += [_CHECKS[c.name](motion, c.args) for c in conditions]
    return CheckResult([_signed(r) for r in results])


def _signed(result: ConditionResult) -> ConditionResult:
    """Make the margin's sign agree with the verdict (positive iff the condition holds)."""
    margin = result.margin
    if result.ok and not margin > 0:
        margin = 1e-9
    elif not result.ok and not margin < 0:
        margin = -1e-9
    return ConditionResult(result.name, result.ok, margin, result.text)


def _gap(m: Motion, a: str, b: str) -> np.ndarray:
    return m.px(a) - m.px(b)


def _radii(m: Motion, a: str, b: str) -> float:
    return float(m.radii[a]) + float(m.radii[b])


def _check_no_collision(m: Motion) -> ConditionResult:
    names = list(m.states)
    worst = math.inf
    pair = ("", "")
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            dist = np.hypot(m.px(a) - m.px(b), m.py(a) - m.py(b))
            clearance = float(np.min(dist)) - _radii(m, a, b)
            if clearance < worst:
                worst, pair = clearance, (a, b)
    if not math.isfinite(worst):
        return ConditionResult("no_collision", True, math.inf, "There is a single car.")
    ok = worst >= -COLLISION_TOLERANCE
    if ok:
        return ConditionResult("no_collision", True, worst, "No car collides.")
    return ConditionResult(
        "no_collision",
        False,
        worst,
        f"{pair[0]} and {pair[1]} collide (overlap {-worst:.3f} m).",
    )


def _where_at_end(m: Motion, a: str, b: str) -> str:
    gap = float(_gap(m, a, b)[-1])
    lane = m.lane_at(float(m.py(a)[-1]))
    rel = f"{abs(gap):.2f} m {'ahead of' if gap > 0 else 'behind'} {b}"
    return f"{a} ends {rel}, in the {lane} lane"


def _check_overtake(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a, b, want = args["who"], args["whom"], args.get("side")
    wanted = f"{a} should overtake {b}" + (f" on the {want}" if want else "") + "."
    moved = m.relative_pass(a, b)
    overtook, side, dy_pass, end_margin = moved.overtook, moved.side, moved.dy, moved.end_margin
    if not moved.starts_behind:
        return ConditionResult(
            "overtake", False, -math.inf, f"{wanted} But {a} does not start behind {b}."
        )
    if want is None:
        side_margin = math.inf
    else:
        sign = 1.0 if want == "right" else -1.0
        dy = m.py(b) - m.py(a)
        side_margin = -sign * dy_pass if side is not None else float(np.max(sign * dy))
    margin = min(end_margin, side_margin)
    if overtook and (want is None or side == want):
        return ConditionResult(
            "overtake", True, margin, f"{a} overtakes {b} on the {side}, as wanted."
        )
    if overtook:
        happened = f"{a} overtakes {b} on the {side}"
    elif side is not None:
        happened = f"{a} draws level with {b} on the {side} but does not get clearly ahead"
    else:
        happened = f"{a} stays behind {b}"
    return ConditionResult(
        "overtake", False, margin, f"{wanted} Instead {happened}; {_where_at_end(m, a, b)}."
    )


def _check_no_overtake(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a, b, banned = args["who"], args["whom"], args.get("side")
    wanted = f"{a} should not overtake {b}" + (f" on the {banned}" if banned else "") + "."
    moved = m.relative_pass(a, b)
    overtook, side, end_margin = moved.overtook, moved.side, moved.end_margin
    if overtook and (banned is None or side == banned):
        return ConditionResult(
            "no_overtake", False, -end_margin, f"{wanted} But {a} overtakes {b} on the {side}."
        )
    return ConditionResult(
        "no_overtake",
        True,
        -end_margin if end_margin < 0 else 0.0,
        f"{a} does not overtake {b}"
        + (f" on the {banned}" if banned else "")
        + f"; {_where_at_end(m, a, b)}.",
    )


def _check_ahead(m: Motion, args: Mapping[str, Any], behind: bool = False) -> ConditionResult:
    a, b = args["who"], args["of"]
    first, second = (b, a) if behind else (a, b)
    margin = float(_gap(m, first, second)[-1]) - _radii(m, a, b)
    name = "behind_at_end" if behind else "ahead_at_end"
    word = "behind" if behind else "ahead of"
    if margin > 0:
        return ConditionResult(name, True, margin, f"{a} ends {word} {b}, as wanted.")
    return ConditionResult(
        name, False, margin, f"{a} should end {word} {b}. Instead {_where_at_end(m, a, b)}."
    )


def _check_lane_at_end(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a, lane = args["who"], args["lane"]
    y_end = m.py(a)[-1:]
    margin = float(m.lane_margin(y_end, lane)[0])
    if margin > 0:
        return ConditionResult("lane_at_end", True, margin, f"{a} ends in the {lane} lane.")
    actual = m.lane_at(float(y_end[0]))
    return ConditionResult(
        "lane_at_end",
        False,
        margin,
        f"{a} should end in the {lane} lane but ends in the {actual} lane.",
    )


def _check_stays_in_lane(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a = args["who"]
    y = m.py(a)
    lane = args.get("lane") or m.lane_at(float(y[0]))
    margins = m.lane_margin(y, lane)
    margin = float(np.min(margins))
    if margin > 0:
        return ConditionResult(
            "stays_in_lane", True, margin, f"{a} stays in the {lane} lane throughout."
        )
    k = int(np.argmin(margins))
    return ConditionResult(
        "stays_in_lane",
        False,
        margin,
        f"{a} should stay in the {lane} lane but moves into the {m.lane_at(float(y[k]))} lane.",
    )


def _check_slows_down(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a, by = args["who"], float(args.get("by", 0.05))
    v = m.speed(a)
    drop = float(v[0] - np.min(v))
    margin = drop - by
    if margin >= 0:
        return ConditionResult(
            "slows_down", True, margin, f"{a} slows down from {v[0]:.2f} to {np.min(v):.2f} m/s."
        )
    return ConditionResult(
        "slows_down",
        False,
        margin,
        f"{a} should slow down but its speed only drops from {v[0]:.2f} to {np.min(v):.2f} m/s.",
    )


def _check_keeps_speed(m: Motion, args: Mapping[str, Any]) -> ConditionResult:
    a, tol = args["who"], float(args.get("tol", 0.1))
    v = m.speed(a)
    dev = float(np.max(np.abs(v - v[0])))
    margin = tol - dev
    if margin >= 0:
        return ConditionResult(
            "keeps_speed", True, margin, f"{a} keeps its speed near {v[0]:.2f} m/s."
        )
    return ConditionResult(
        "keeps_speed",
        False,
        margin,
        f"{a} should keep its speed near {v[0]:.2f} m/s but ranges from "
        f"{np.min(v):.2f} to {np.max(v):.2f} m/s.",
    )


_CHECKS: dict[str, Callable[[Motion, Mapping[str, Any]], ConditionResult]] = {
    "overtake": _check_overtake,
    "no_overtake": _check_no_overtake,
    "ahead_at_end": _check_ahead,
    "behind_at_end": lambda m, a: _check_ahead(m, a, behind=True),
    "lane_at_end": _check_lane_at_end,
    "stays_in_lane": _check_stays_in_lane,
    "slows_down": _check_slows_down,
    "keeps_speed": _check_keeps_speed,
}

_DESCRIBE: dict[str, Callable[[Mapping[str, Any]], str]] = {
    "overtake": lambda a: (
        f"{a['who']} overtakes {a['whom']}" + (f" on the {a['side']}" if a.get("side") else "")
    ),
    "no_overtake": lambda a: (
        f"{a['who']} does not overtake {a['whom']}"
        + (f" on the {a['side']}" if a.get("side") else "")
    ),
    "ahead_at_end": lambda a: f"{a['who']} ends ahead of {a['of']}",
    "behind_at_end": lambda a: f"{a['who']} ends behind {a['of']}",
    "lane_at_end": lambda a: f"{a['who']} ends in the {a['lane']} lane",
    "stays_in_lane": lambda a: (
        f"{a['who']} stays in " + (f"the {a['lane']} lane" if a.get("lane") else "its lane")
    ),
    "slows_down": lambda a: f"{a['who']} slows down",
    "keeps_speed": lambda a: f"{a['who']} keeps its speed",
}
