"""The behaviour templates of the tuning suite: a seed in, one driving scenario out.

Each template draws a road (2 or 3 lanes), two to four cars (speeds, starts) and writes:

- the scenario (the `scenario` file format, with its `goal` text and `expect:` block; the cars
  carry no cost parameters, so a tuner designs them from scratch);
- the ground truth: the intended motion in stage 1's vocabulary, {car: {lane, speed, ahead_of}}
  (the lane the car aims for and ends in, the speed it aims at, the cars it ends ahead of; see
  `motion_template.txt`). Who ends ahead of whom is stated only where the expect block says so
  (an overtake, `ahead_at_end`, `behind_at_end`), so the solver has checked it;
- the template's own parameters, which meet the expect block (the generator checks it with the
  real solver, `suite.generate_suite`).

Templates: overtake_left, overtake_right, no_overtake, yield, merge, lane_change, keep_gap,
platoon. The two cars a template is about are "the lead" (ahead, slower) and "the follower";
cars beyond them are traffic: they start well behind every other car, slower than all of them,
in a lane of their own draw, and keep their lane and speed (so they never meet the others).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise
from typing import Any, Literal, get_args

NAMES = ("Red", "Green", "Blue", "Orange")
COLORS = {"Red": "red", "Green": "green", "Blue": "blue", "Orange": "orange"}
ROADS: dict[int, dict[str, Any]] = {
    2: {"lanes": {"left": 0.1, "right": -0.1}, "walls": [-0.2, 0.2]},
    3: {"lanes": {"left": 0.2, "centre": 0.0, "right": -0.2}, "walls": [-0.3, 0.3]},
}
SPEED_LIMITS = [0.0, 1.5]
DT, HORIZON, RADIUS = 0.1, 50, 0.08
# Weights of the template's own parameters: a car that must hold its lane, one that may leave
# it, the heading weight of every car.
HOLD_LANE, FREE_LANE, HEADING = 10.0, 1.0, 0.5
#: the behaviour templates, by name (the suite file's `template` key)
Template = Literal[
    "overtake_left",
    "overtake_right",
    "no_overtake",
    "yield",
    "merge",
    "lane_change",
    "keep_gap",
    "platoon",
]
TEMPLATES: tuple[str, ...] = get_args(Template)


@dataclass
class Drawn:
    """One drawn scenario: the scenario mapping, the ground truth and the template's params."""

    scenario: dict[str, Any]
    truth: dict[str, dict[str, Any]]
    params: dict[str, dict[str, Any]]


@dataclass
class _Car:
    name: str
    x: float
    lane: str
    speed: float
    target_lane: str
    target_speed: float
    w_lane: float = HOLD_LANE
    w_speed: float = 1.0


def _r(value: float, digits: int = 2) -> float:
    return round(float(value), digits)


def _neighbour(lanes: list[str], lane: str, side: str) -> str | None:
    """The lane on `side` (left: the one before it in the left-to-right order) of `lane`."""
    i = lanes.index(lane) + (-1 if side == "left" else 1)
    return lanes[i] if 0 <= i < len(lanes) else None


def _with_neighbour(rng: random.Random, lanes: list[str], side: str) -> str:
    return rng.choice([lane for lane in lanes if _neighbour(lanes, lane, side) is not None])


def _traffic(rng: random.Random, cars: list[_Car], lanes: list[str], count: int) -> list[_Car]:
    """`count` traffic cars behind and slower than every car drawn so far."""
    rear = min(c.x for c in cars)
    slow = min(c.speed for c in cars)
    out = []
    for i in range(count):
        name = NAMES[len(cars) + i]
        speed = _r(max(0.2, slow - rng.uniform(0.15, 0.25)))
        x = _r(rear - 0.9 - 0.5 * i - rng.uniform(0.0, 0.3))
        lane = rng.choice(lanes)
        out.append(_Car(name, x, lane, speed, lane, speed))
    return out


def _pair(
    rng: random.Random, gap: tuple[float, float], faster: tuple[float, float]
) -> tuple[float, float, float]:
    lead_speed = _r(rng.uniform(0.45, 0.7))
    follow_speed = _r(lead_speed + rng.uniform(*faster))
    lead_x = _r(rng.uniform(*gap))
    return lead_speed, follow_speed, lead_x


def _overtake(side: str) -> Callable[[random.Random, list[str], int], tuple[list[_Car], Any]]:
    def draw(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
        lane = _with_neighbour(rng, lanes, side)
        passing = _neighbour(lanes, lane, side)
        assert passing is not None
        vl, vf, xl = _pair(rng, (0.45, 0.7), (0.3, 0.45))
        lead = _Car(NAMES[0], xl, lane, vl, lane, vl)
        follower = _Car(NAMES[1], 0.0, lane, vf, passing, vf, FREE_LANE, 5.0)
        cars = [lead, follower]
        expect = [
            {"overtake": {"who": follower.name, "whom": lead.name, "side": side}},
            {"stays_in_lane": {"who": lead.name, "lane": lane}},
        ]
        goal = (
            f"{follower.name} ({vf:g} m/s) drives {xl:g} m behind {lead.name} ({vl:g} m/s) in "
            f"the {lane} lane. Both want to keep their speed; {lead.name} is reluctant to "
            f"switch lanes. {follower.name} overtakes {lead.name} via the {passing} lane, on "
            f"the {side}, and stays there."
        )
        return cars, (expect, goal)

    return draw


def _no_overtake(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    # Passing on the right is banned: the follower, faster, in the lane to the right of the
    # slower lead, must stay behind it (an untuned start would drive past in its free lane).
    lane = _with_neighbour(rng, lanes, "right")
    own = _neighbour(lanes, lane, "right")
    assert own is not None
    vl, vf, xl = _pair(rng, (0.35, 0.5), (0.2, 0.3))
    lead = _Car(NAMES[0], xl, lane, vl, lane, vl)
    follower = _Car(NAMES[1], 0.0, own, vf, own, _r(vl - 0.05), HOLD_LANE, 5.0)
    expect = [
        {"no_overtake": {"who": follower.name, "whom": lead.name}},
        {"behind_at_end": {"who": follower.name, "of": lead.name}},
        {"slows_down": {"who": follower.name}},
        {"stays_in_lane": {"who": lead.name, "lane": lane}},
        {"stays_in_lane": {"who": follower.name, "lane": own}},
    ]
    goal = (
        f"{follower.name} ({vf:g} m/s) drives in the {own} lane, {xl:g} m behind {lead.name} "
        f"({vl:g} m/s), which drives in the {lane} lane. Passing on the right is not allowed: "
        f"{follower.name} slows down, stays in the {own} lane and stays behind {lead.name}; "
        f"{lead.name} keeps its lane."
    )
    return [lead, follower], (expect, goal)


def _yield(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    side = rng.choice(("left", "right"))
    lane = _with_neighbour(rng, lanes, side)
    away = _neighbour(lanes, lane, side)
    assert away is not None
    vl, vf, xl = _pair(rng, (0.7, 0.9), (0.3, 0.45))
    lead = _Car(NAMES[0], xl, lane, vl, away, vl, FREE_LANE)
    follower = _Car(NAMES[1], 0.0, lane, vf, lane, vf)
    passed = "right" if side == "left" else "left"
    expect = [
        {"lane_at_end": {"who": lead.name, "lane": away}},
        {"stays_in_lane": {"who": follower.name, "lane": lane}},
        {"overtake": {"who": follower.name, "whom": lead.name, "side": passed}},
    ]
    goal = (
        f"{follower.name} ({vf:g} m/s) drives {xl:g} m behind {lead.name} ({vl:g} m/s) in the "
        f"{lane} lane. {lead.name} yields to the faster car: it moves over to the {away} lane. "
        f"{follower.name} keeps to the {lane} lane and overtakes {lead.name} on the {passed}."
    )
    return [lead, follower], (expect, goal)


def _merge(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    side = rng.choice(("left", "right"))
    lane = _with_neighbour(rng, lanes, side)
    closing = _neighbour(lanes, lane, side)
    assert closing is not None
    vl = _r(rng.uniform(0.5, 0.65))
    vf = _r(vl + rng.uniform(0.2, 0.3))
    xl = _r(rng.uniform(0.0, 0.08))
    lead = _Car(NAMES[0], xl, lane, vl, lane, vl)
    merger = _Car(NAMES[1], 0.0, closing, vf, lane, vf, FREE_LANE)
    expect = [
        {"lane_at_end": {"who": merger.name, "lane": lane}},
        {"ahead_at_end": {"who": merger.name, "of": lead.name}},
        {"stays_in_lane": {"who": lead.name, "lane": lane}},
    ]
    goal = (
        f"{lead.name} ({vl:g} m/s) drives in the {lane} lane; {merger.name} ({vf:g} m/s) drives "
        f"nearly alongside it in the {closing} lane. The {closing} lane is closing, so "
        f"{merger.name} merges into the {lane} lane in front of {lead.name} and ends there. "
        f"{lead.name} stays in the {lane} lane."
    )
    return [lead, merger], (expect, goal)


def _lane_change(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    lane = rng.choice(lanes)
    to = rng.choice([other for other in lanes if other != lane])
    other_lane = rng.choice([other for other in lanes if other != to])
    v_change = _r(rng.uniform(0.5, 0.9))
    v_other = _r(rng.uniform(0.5, 0.9))
    changer = _Car(NAMES[0], _r(rng.uniform(0.6, 1.0)), lane, v_change, to, v_change, FREE_LANE)
    other = _Car(NAMES[1], 0.0, other_lane, v_other, other_lane, v_other)
    if other_lane == lane:  # the same lane: the other car starts well behind, no faster
        other.speed = other.target_speed = _r(min(v_other, v_change))
    expect = [
        {"lane_at_end": {"who": changer.name, "lane": to}},
        {"stays_in_lane": {"who": other.name, "lane": other_lane}},
        {"keeps_speed": {"who": other.name}},
    ]
    goal = (
        f"{changer.name} ({changer.speed:g} m/s) changes from the {lane} lane to the {to} lane "
        f"and ends there. {other.name} ({other.speed:g} m/s), {changer.x:g} m behind it, keeps "
        f"the {other_lane} lane and its speed."
    )
    return [changer, other], (expect, goal)


def _keep_gap(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    # The lead brakes; the follower keeps its gap behind it, in its lane, braking too.
    lane = rng.choice(lanes)
    vl = _r(rng.uniform(0.6, 0.85))
    vf = _r(vl + rng.uniform(0.0, 0.1))
    xl = _r(rng.uniform(0.4, 0.6))
    slow = _r(vl - rng.uniform(0.25, 0.35))
    lead = _Car(NAMES[0], xl, lane, vl, lane, slow, HOLD_LANE, 5.0)
    follower = _Car(NAMES[1], 0.0, lane, vf, lane, slow, 100.0, 5.0)
    expect = [
        {"slows_down": {"who": lead.name, "by": 0.15}},
        {"slows_down": {"who": follower.name, "by": 0.15}},
        {"behind_at_end": {"who": follower.name, "of": lead.name}},
        {"no_overtake": {"who": follower.name, "whom": lead.name}},
        {"stays_in_lane": {"who": lead.name, "lane": lane}},
        {"stays_in_lane": {"who": follower.name, "lane": lane}},
    ]
    goal = (
        f"{follower.name} ({vf:g} m/s) drives {xl:g} m behind {lead.name} ({vl:g} m/s) in the "
        f"{lane} lane. {lead.name} slows down to {slow:g} m/s; {follower.name} keeps its gap: "
        f"it slows down to the same speed and stays behind {lead.name} in the {lane} lane."
    )
    return [lead, follower], (expect, goal)


def _platoon(rng: random.Random, lanes: list[str], extra: int) -> tuple[list[_Car], Any]:
    # The cars start in different lanes, staggered; they form a line in one lane, in order.
    lane = rng.choice(lanes)
    count = 3 + min(extra, 1)
    v = _r(rng.uniform(0.5, 0.8))
    cars = []
    x = 0.0
    for i in range(count):
        start = lane if i == 0 else rng.choice([other for other in lanes if other != lane])
        speed = v if i == 0 else _r(v + rng.uniform(-0.05, 0.05))
        cars.append(_Car(NAMES[i], _r(x), start, speed, lane, v, FREE_LANE if i else HOLD_LANE))
        x -= rng.uniform(0.45, 0.6)
    expect: list[dict[str, Any]] = [
        {"keeps_speed": {"who": cars[0].name}},
        {"stays_in_lane": {"who": cars[0].name, "lane": lane}},
    ]
    for ahead, behind in pairwise(cars):
        expect.append({"lane_at_end": {"who": behind.name, "lane": lane}})
        expect.append({"behind_at_end": {"who": behind.name, "of": ahead.name}})
    order = ", ".join(c.name for c in cars)
    goal = (
        f"{count} cars form a platoon in the {lane} lane, in this order from the front: "
        f"{order}. The leader {cars[0].name} keeps its speed ({v:g} m/s) and its lane; the "
        f"others move into the {lane} lane behind it, in that order, and match its speed."
    )
    return cars, (expect, goal)


_DRAW: dict[str, Callable[[random.Random, list[str], int], tuple[list[_Car], Any]]] = {
    "overtake_left": _overtake("left"),
    "overtake_right": _overtake("right"),
    "no_overtake": _no_overtake,
    "yield": _yield,
    "merge": _merge,
    "lane_change": _lane_change,
    "keep_gap": _keep_gap,
    "platoon": _platoon,
}


def ends_ahead(expect: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Car -> the cars it ends ahead of, as far as an expect block states it."""
    pairs: list[tuple[str, str]] = []
    for condition in expect:
        for kind, args in condition.items():
            if kind == "overtake":
                pairs.append((args["who"], args["whom"]))
            elif kind == "ahead_at_end":
                pairs.append((args["who"], args["of"]))
            elif kind == "behind_at_end":
                pairs.append((args["of"], args["who"]))
    out: dict[str, list[str]] = {}
    for front, back in pairs:
        if back not in out.setdefault(front, []):
            out[front].append(back)
    return out


def draw(template: str, seed: int, name: str) -> Drawn:
    """Scenario `name` of `template` drawn from `seed` (deterministic)."""
    rng = random.Random(f"{template}:{seed}")
    lane_count = rng.choice((2, 3))
    road = ROADS[lane_count]
    lanes = list(road["lanes"])
    extra = rng.choice((0, 0, 1, 2))
    cars, (expect, goal) = _DRAW[template](rng, lanes, extra)
    if template != "platoon" and extra:
        traffic = _traffic(rng, cars, lanes, extra)
        cars += traffic
        for car in traffic:
            expect.append({"stays_in_lane": {"who": car.name, "lane": car.lane}})
            expect.append({"keeps_speed": {"who": car.name}})
        goal += " " + " ".join(
            f"{c.name} ({c.speed:g} m/s), well behind, keeps the {c.lane} lane and its speed."
            for c in traffic
        )
    scenario = {
        "name": name,
        "description": f"Tuning suite, template {template}, seed {seed}.",
        "goal": goal,
        "expect": expect,
        "dt": DT,
        "horizon": HORIZON,
        "road": {**road, "speed_limits": list(SPEED_LIMITS)},
        "control_bounds": {"steer": [-2.0, 2.0], "accel": [-2.5, 2.5]},
        "players": [
            {
                "name": c.name,
                "color": COLORS[c.name],
                "x0": [c.x, road["lanes"][c.lane], 0.0, c.speed],
                "radius": RADIUS,
            }
            for c in cars
        ],
    }
    ahead = ends_ahead(expect)
    truth = {
        c.name: {"lane": c.target_lane, "speed": c.target_speed, "ahead_of": ahead.get(c.name, [])}
        for c in cars
    }
    params = {
        c.name: {
            "target_speed": c.target_speed,
            "target_lane": c.target_lane,
            "w_speed": c.w_speed,
            "w_lane": c.w_lane,
            "w_heading": HEADING,
        }
        for c in cars
    }
    return Drawn(scenario, truth, params)
