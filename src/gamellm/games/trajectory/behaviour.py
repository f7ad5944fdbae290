"""What happened in a solved game, as data and as text (the tuning loop feeds it to the LLM).

Lane changes, the minimum distance, collisions and road-edge violations are computed on a fine
re-integration between knots; who is ahead and the overtakes (who passed whom, on which side,
when; the definition is `Pass`) on the knots; speeds reached versus targets. Cars drive towards
+x, so "left" is +y.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import permutations
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import ConfigDict

from gamellm.games.trajectory.layout import GameLayout
from gamellm.games.trajectory.scenario import Scenario
from gamellm.games.trajectory.solver import TrajectoryResult
from gamellm.games.trajectory.validate import check_between_knots, fine_positions

SUBSTEPS = 10


@dataclass(frozen=True)
class Pass:
    """How car A moved along x relative to car B, on the knot states: the one definition of
    *overtakes* that the behaviour summary and the tuner's expectations share.

    A *overtakes* B on side S when A starts behind B (gap_AB(0) < 0, gap_AB = px_A − px_B), ends
    ahead of B by more than r_A + r_B, and at the last knot interval where gap_AB turns from
    negative to non-negative A is on side S of B (right: y_A < y_B; left: y_A > y_B; linearly
    interpolated). Cars drive towards +x.
    """

    starts_behind: bool
    end_gap: float  # gap_AB at the last knot
    end_margin: float  # end_gap − (r_A + r_B): positive when A ends clearly ahead
    side: str | None  # side of B at the last crossing from behind; None if A never drew level
    dy: float  # y_A − y_B at that crossing (nan without one)
    t: float | None  # time of that crossing (interpolated)

    @property
    def overtook(self) -> bool:
        """A overtook B (on `side`)."""
        return self.starts_behind and self.end_margin > 0 and self.side is not None


def relative_pass(
    a: NDArray[np.float64], b: NDArray[np.float64], radius_sum: float, dt: float
) -> Pass:
    """The `Pass` of car A (knot states (N, 4)) relative to car B."""
    gap = a[:, 0] - b[:, 0]
    dy = a[:, 1] - b[:, 1]
    crossings = [k for k in range(len(gap) - 1) if gap[k] < 0 <= gap[k + 1]]
    side: str | None = None
    dy_pass, t_pass = float("nan"), None
    if crossings:
        k = crossings[-1]
        frac = -gap[k] / (gap[k + 1] - gap[k]) if gap[k + 1] != gap[k] else 0.0
        dy_pass = float(dy[k] + frac * (dy[k + 1] - dy[k]))
        side = "right" if dy_pass < 0 else "left"
        t_pass = float((k + frac) * dt)
    end_gap = float(gap[-1])
    return Pass(bool(gap[0] < 0), end_gap, end_gap - radius_sum, side, dy_pass, t_pass)


@dataclass
class BehaviourSummary:
    """What happened in a solution: order, lane changes, overtakes, distances, speeds,
    violations; `text()` gives the same in sentences. Its field docstrings describe a tuning
    round's summary.json (the round record's `summary`)."""

    __pydantic_config__ = ConfigDict(extra="forbid", use_attribute_docstrings=True)

    ahead_at_end: str
    """The car furthest along the road at the end."""
    order_at_end: list[str]
    """The cars front to back at the end."""
    lane_changes: list[dict[str, Any]] = field(default_factory=list)
    """Changes of the nearest lane: who, t, from, to, side."""
    overtakes: list[dict[str, Any]] = field(default_factory=list)
    """Passes from behind that end clearly ahead: who, whom, side, t."""
    draws_level: list[dict[str, Any]] = field(default_factory=list)
    """Passes from behind that do not end clearly ahead: who, whom, side, t, end_gap."""
    min_distance: float | None = None
    """The smallest distance between two cars' centres, in m (null: one car)."""
    min_distance_pair: list[str] = field(default_factory=list)
    """The two cars at that distance."""
    min_distance_t: float | None = None
    """When, in s."""
    speeds: dict[str, dict[str, float | None]] = field(default_factory=dict)
    """Per car: initial, final, min, max, mean and target speed in m/s (target null when
    unknown)."""
    lanes_at_end: dict[str, str] = field(default_factory=dict)
    """Per car: the lane it ends in."""
    collisions: list[dict[str, Any]] = field(default_factory=list)
    """Overlaps of cars with each other or with obstacles: players, t, overlap."""
    wall_violations: list[dict[str, Any]] = field(default_factory=list)
    """Crossings of a road edge: who, edge, t, overlap."""
    solved: bool = True
    """Whether the solver converged (else this describes its last iterate)."""

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        return {
            "ahead_at_end": self.ahead_at_end,
            "order_at_end": list(self.order_at_end),
            "lane_changes": list(self.lane_changes),
            "overtakes": list(self.overtakes),
            "draws_level": list(self.draws_level),
            "min_distance": self.min_distance,
            "min_distance_pair": list(self.min_distance_pair),
            "min_distance_t": self.min_distance_t,
            "speeds": dict(self.speeds),
            "lanes_at_end": dict(self.lanes_at_end),
            "collisions": list(self.collisions),
            "wall_violations": list(self.wall_violations),
            "solved": self.solved,
        }

    def text(self) -> str:
        """A short English description of the motion."""
        lines: list[str] = []
        if not self.solved:
            lines.append("Warning: the solver did not converge; this describes its last iterate.")
        if len(self.order_at_end) > 1:
            lines.append(
                f"At the end, {self.ahead_at_end} is ahead (order front to back: "
                f"{', '.join(self.order_at_end)})."
            )
        for ch in self.lane_changes:
            lines.append(
                f"{ch['who']} changes from the {ch['from']} lane to the {ch['to']} lane "
                f"(to its {ch['side']}) at t = {ch['t']:.1f} s."
            )
        for ov in self.overtakes:
            lines.append(
                f"{ov['who']} overtakes {ov['whom']} on the {ov['side']} at t = {ov['t']:.1f} s."
            )
        for lv in self.draws_level:
            lines.append(
                f"{lv['who']} draws level with {lv['whom']} on the {lv['side']} at "
                f"t = {lv['t']:.1f} s but does not get clearly ahead (gap {lv['end_gap']:.2f} m "
                "at the end)."
            )
        if not self.overtakes and len(self.order_at_end) > 1:
            lines.append("Nobody overtakes anybody.")
        for name, lane in self.lanes_at_end.items():
            sp = self.speeds[name]
            lines.append(
                f"{name} ends in the {lane} lane at {sp['final']:.2f} m/s (target "
                f"{sp['target']:.2f}; range {sp['min']:.2f}-{sp['max']:.2f} m/s)."
            )
        if self.min_distance is not None:
            lines.append(
                f"Closest approach: {self.min_distance:.3f} m between "
                f"{' and '.join(self.min_distance_pair)} at t = {self.min_distance_t:.1f} s."
            )
        for col in self.collisions:
            lines.append(
                f"COLLISION: {col['players'][0]} and {col['players'][1]} overlap by "
                f"{col['overlap']:.3f} m at t = {col['t']:.1f} s."
            )
        for wv in self.wall_violations:
            lines.append(
                f"OFF ROAD: {wv['who']} crosses the {wv['edge']} road edge by "
                f"{wv['overlap']:.3f} m at t = {wv['t']:.1f} s."
            )
        return "\n".join(lines)


def _lane_changes(
    name: str, t: np.ndarray, y: np.ndarray, lanes: dict[str, float]
) -> list[dict[str, Any]]:
    """Changes of the nearest lane, with hysteresis (10 % of the lane spacing) so that a car
    driving on the line between two lanes does not flicker between them."""
    names = list(lanes)
    centres = np.array([lanes[n] for n in names])
    gaps = np.diff(np.sort(centres))
    margin = 0.1 * float(gaps.min()) if gaps.size else 0.0
    dist = np.abs(y[:, None] - centres[None, :])
    nearest = dist.argmin(axis=1)
    out = []
    current = int(nearest[0])
    for k in range(1, len(y)):
        cand = int(nearest[k])
        if cand != current and dist[k, cand] < dist[k, current] - margin:
            side = "left" if centres[cand] > centres[current] else "right"
            out.append(
                {
                    "who": name,
                    "t": float(t[k]),
                    "from": names[current],
                    "to": names[cand],
                    "side": side,
                }
            )
            current = cand
    return out


def summarize_behaviour(result: TrajectoryResult, scenario: Scenario) -> BehaviourSummary:
    """Describe a solution: order, lane changes, overtakes, distances, speeds, violations."""
    players = result.players
    X = np.stack([result.states[p] for p in players])
    U = np.stack([result.controls[p] for p in players])
    game = GameLayout(scenario, dt=result.dt, horizon=X.shape[1])
    fine = fine_positions(game, X, U, SUBSTEPS)
    t = np.arange(fine.shape[1]) * (result.dt / SUBSTEPS)
    order = sorted(range(len(players)), key=lambda i: -fine[i, -1, 0])
    lanes = scenario.road.lanes
    lane_changes: list[dict[str, Any]] = []
    for i, name in enumerate(players):
        lane_changes.extend(_lane_changes(name, t, fine[i, :, 1], lanes))
    lane_changes.sort(key=lambda c: c["t"])
    overtakes: list[dict[str, Any]] = []
    level: list[dict[str, Any]] = []
    for i, j in permutations(range(len(players)), 2):
        moved = relative_pass(X[i], X[j], float(game.radii[i] + game.radii[j]), result.dt)
        entry = {"who": players[i], "whom": players[j], "side": moved.side, "t": moved.t}
        if moved.overtook:
            overtakes.append(entry)
        elif moved.starts_behind and moved.side is not None:
            level.append({**entry, "end_gap": moved.end_gap})
    overtakes.sort(key=lambda o: o["t"])
    min_d: float | None = None
    pair: list[str] = []
    min_t: float | None = None
    for i in range(len(players)):
        for j in range(i + 1, len(players)):
            d = np.hypot(fine[i, :, 0] - fine[j, :, 0], fine[i, :, 1] - fine[j, :, 1])
            k = int(d.argmin())
            if min_d is None or d[k] < min_d:
                min_d, pair, min_t = float(d[k]), [players[i], players[j]], float(t[k])
    speeds: dict[str, dict[str, float | None]] = {}
    for i, name in enumerate(players):
        v = X[i, :, 3]
        target = (
            float(result.params.get(name, {}).get("target_speed", np.nan))
            if result.params
            else float("nan")
        )
        speeds[name] = {
            "initial": float(v[0]),
            "final": float(v[-1]),
            "min": float(v.min()),
            "max": float(v.max()),
            "mean": float(v.mean()),
            "target": target,
        }
    checks = check_between_knots(game, X, U, SUBSTEPS)
    return BehaviourSummary(
        ahead_at_end=players[order[0]],
        order_at_end=[players[i] for i in order],
        lane_changes=lane_changes,
        overtakes=overtakes,
        draws_level=sorted(level, key=lambda o: o["t"]),
        min_distance=min_d,
        min_distance_pair=pair,
        min_distance_t=min_t,
        speeds=speeds,
        lanes_at_end={
            name: scenario.road.lane_of(float(X[i, -1, 1])) for i, name in enumerate(players)
        },
        collisions=checks["collisions"],
        wall_violations=checks["wall_violations"],
        solved=bool(result.success),
    )
