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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games.trajectory.behaviour import Pass, relative_pass
from gamellm.schema_parts import check_described

COLLISION_TOLERANCE = 1e-3
SIDES = ("left", "right")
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

    def relative_pass(self, a: str, b: str) -> Pass:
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


_FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # name: (required fields, optional fields)
    "overtake": (("who", "whom"), ("side",)),
    "no_overtake": (("who", "whom"), ("side",)),
    "ahead_at_end": (("who", "of"), ()),
    "behind_at_end": (("who", "of"), ()),
    "lane_at_end": (("who", "lane"), ()),
    "stays_in_lane": (("who",), ("lane",)),
    "slows_down": (("who",), ("by",)),
    "keeps_speed": (("who",), ("tol",)),
}
CONDITION_NAMES: tuple[str, ...] = tuple(_FIELDS)


def parse_expectation(
    block: Any, players: Sequence[str], lanes: Mapping[str, float], where: str = "expect"
) -> list[Condition]:
    """Parse an `expect:` block (a mapping, or a list of one-key mappings) into conditions.

    Raises InputError naming the field on an unknown condition, player, lane, side or number.
    """
    if block is None:
        return []
    items: list[tuple[str, Any, str]] = []
    if isinstance(block, Mapping):
        items = [(str(k), v, f"{where}.{k}") for k, v in block.items()]
    elif isinstance(block, list):
        for i, entry in enumerate(block):
            if not isinstance(entry, Mapping) or len(entry) != 1:
                raise InputError(f"{where}[{i}]: must be a mapping with exactly one condition")
            ((key, value),) = entry.items()
            items.append((str(key), value, f"{where}[{i}].{key}"))
    else:
        raise InputError(f"{where}: must be a mapping of conditions or a list of them")
    return [_parse_condition(name, value, players, lanes, path) for name, value, path in items]


def _parse_condition(
    name: str, value: Any, players: Sequence[str], lanes: Mapping[str, float], path: str
) -> Condition:
    if name not in _FIELDS:
        raise InputError(f"{path}: unknown condition (known: {', '.join(CONDITION_NAMES)})")
    if not isinstance(value, Mapping):
        raise InputError(f"{path}: must be a mapping of fields")
    required, optional = _FIELDS[name]
    for key in value:
        if key not in required + optional:
            raise InputError(
                f"{path}.{key}: unknown field (allowed: {', '.join(required + optional)})"
            )
    args: dict[str, Any] = {}
    for key in required:
        if key not in value:
            raise InputError(f"{path}.{key}: missing")
    for key, raw in value.items():
        args[key] = _parse_field(key, raw, players, lanes, f"{path}.{key}")
    for a, b in (("who", "whom"), ("who", "of")):
        if a in args and b in args and args[a] == args[b]:
            raise InputError(f"{path}.{b}: must be a different player from {a}")
    return Condition(name, args)


def _parse_field(
    key: str, raw: Any, players: Sequence[str], lanes: Mapping[str, float], path: str
) -> Any:
    if key in ("who", "whom", "of"):
        if raw not in players:
            raise InputError(f"{path}: unknown player {raw!r} (players: {', '.join(players)})")
        return str(raw)
    if key == "lane":
        if raw not in lanes:
            raise InputError(f"{path}: unknown lane {raw!r} (lanes: {', '.join(lanes)})")
        return str(raw)
    if key == "side":
        if raw not in SIDES:
            raise InputError(f"{path}: must be left or right")
        return str(raw)
    if isinstance(raw, bool) or not isinstance(raw, int | float) or not _finite(raw) or raw < 0:
        raise InputError(f"{path}: must be a finite non-negative number")
    return float(raw)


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


# ---------------------------------------------------------------------------------------------
# The JSON Schema of `expect:` blocks (composed into the scenario schema by `gamellm.schemas`)

_FIELD_DESCRIPTIONS: dict[str, str] = {
    "who": "The player the condition is about (a player of the scenario).",
    "whom": "The other player (a player of the scenario, not who).",
    "of": "The other player (a player of the scenario, not who).",
    "lane": "A lane of the scenario (stays_in_lane: default the lane who starts in).",
    "side": "The side of the pass: left (larger y) or right; left out, either side.",
    "by": "How far, in m/s, the lowest speed falls below the start at least (default 0.05).",
    "tol": "How far, in m/s, the speed may leave its start (default 0.1).",
}


def _field_schema(key: str) -> dict[str, Any]:
    if key in ("who", "whom", "of", "lane"):
        schema: dict[str, Any] = {"type": "string"}
    elif key == "side":
        schema = {"type": "string", "enum": list(SIDES)}
    else:
        schema = {"type": "number", "minimum": 0}
    return {"title": key, "description": _FIELD_DESCRIPTIONS[key], **schema}


def condition_schemas() -> dict[str, dict[str, Any]]:
    """Each condition's schema, from the parser's fields (`_FIELDS`) and descriptions."""
    keys = {k for required, optional in _FIELDS.values() for k in (*required, *optional)}
    check_described(keys, _FIELD_DESCRIPTIONS, "expect condition fields")
    out: dict[str, dict[str, Any]] = {}
    for name, (required, optional) in _FIELDS.items():
        example = Condition(name, {k: k.upper() for k in required}).describe()
        out[name] = {
            "title": name,
            "description": f"Holds when {example}.",
            "type": "object",
            "required": list(required),
            "properties": {k: _field_schema(k) for k in (*required, *optional)},
            "additionalProperties": False,
        }
    return out


def expect_block_schema() -> dict[str, Any]:
    """The schema of a scenario's `expect:` block: a mapping or a list of one-key mappings."""
    conditions = condition_schemas()
    one_each = {
        "title": "conditions",
        "description": "Condition name -> its fields; other names are refused.",
        "type": "object",
        "properties": conditions,
        "additionalProperties": False,
    }
    return {
        "title": "expect",
        "description": "Conditions on the solved motion that gamellm tune --feedback auto "
        "checks, besides a successful solve and no collision: a mapping condition -> fields, "
        "or a list of one-condition mappings (to name a condition twice).",
        "anyOf": [
            one_each,
            {
                "title": "condition list",
                "description": "Conditions one by one, each a mapping with exactly one key.",
                "type": "array",
                "items": {**one_each, "minProperties": 1, "maxProperties": 1},
            },
            {"type": "null"},
        ],
    }
