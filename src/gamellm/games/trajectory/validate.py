"""Checks outside the solver's knots: the initial state, and the motion between knots.

Collision is imposed only at knots, so a solution may "pass through" another car between two
knots (a peer solver does this and reports success). `check_between_knots` re-integrates each
step with the piecewise-constant control on a fine grid and reports overlaps of cars, obstacles
and road edges there.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory.layout import GameLayout

FloatArray = NDArray[np.float64]


def fine_positions(game: GameLayout, X: FloatArray, U: FloatArray, substeps: int) -> FloatArray:
    """States on a grid of ``substeps`` points per step: (M, T*substeps + 1, 4)."""
    h = game.dt / substeps
    M, T = game.M, game.T
    out = np.empty((M, T, substeps, game.nx))
    x = X[:, :-1].copy()
    for s in range(substeps):
        out[:, :, s] = x
        x = game.dynamics.step(x, U, h)
    fine = out.reshape(M, T * substeps, game.nx)
    return np.concatenate([fine, X[:, -1:]], axis=1)


def _edge_y(game: GameLayout, px: FloatArray) -> tuple[FloatArray, FloatArray]:
    road = game.scenario.road
    return road.edge_y("lower", px), road.edge_y("upper", px)


def check_initial_state(game: GameLayout, x0: FloatArray, tol: float = 1e-3) -> str:
    """Empty string when x0 satisfies every constraint up to ``tol`` (the solver's tolerance, so
    that a receding-horizon step may start from a solution that touches a constraint), else a
    description of the first problem."""
    names = game.players
    for i, j in combinations(range(game.M), 2):
        d = float(np.hypot(*(x0[i, :2] - x0[j, :2])))
        need = game.radii[i] + game.radii[j]
        if d < need - tol:
            return f"{names[i]} and {names[j]} overlap at t = 0 (distance {d:.3f} < {need:.3f})"
    lo, hi = _edge_y(game, x0[:, 0])
    for i in range(game.M):
        r = game.radii[i]
        if x0[i, 1] - r < lo[i] - tol or x0[i, 1] + r > hi[i] + tol:
            return (
                f"{names[i]} (y = {x0[i, 1]:.3f}, radius {r:.3f}) does not fit between the road "
                f"edges [{lo[i]:.3f}, {hi[i]:.3f}]"
            )
        for o in game.scenario.obstacles:
            d = float(np.hypot(x0[i, 0] - o.x, x0[i, 1] - o.y))
            if d < r + o.radius - tol:
                return f"{names[i]} overlaps the obstacle at ({o.x}, {o.y}) at t = 0"
    vlo, vhi = game.scenario.road.speed_limits
    for i in range(game.M):
        if not vlo - tol <= x0[i, 3] <= vhi + tol:
            return (
                f"{names[i]}'s initial speed {x0[i, 3]:.3f} is outside the speed limits "
                f"[{vlo}, {vhi}]"
            )
    return ""


def check_between_knots(
    game: GameLayout, X: FloatArray, U: FloatArray, substeps: int = 10, tol: float = 5e-3
) -> dict[str, Any]:
    """Overlaps on a fine re-integration: cars with each other, obstacles and road edges."""
    fine = fine_positions(game, X, U, substeps)
    times = np.arange(fine.shape[1]) * (game.dt / substeps)
    names = game.players
    collisions: list[dict[str, Any]] = []
    min_gap = np.inf
    for i, j in combinations(range(game.M), 2):
        d = np.hypot(fine[i, :, 0] - fine[j, :, 0], fine[i, :, 1] - fine[j, :, 1])
        gap = d - (game.radii[i] + game.radii[j])
        k = int(np.argmin(gap))
        min_gap = min(min_gap, float(gap[k]))
        if gap[k] < -tol:
            collisions.append(
                {"players": [names[i], names[j]], "t": float(times[k]), "overlap": float(-gap[k])}
            )
    wall_violations: list[dict[str, Any]] = []
    for i in range(game.M):
        lo, hi = _edge_y(game, fine[i, :, 0])
        r = game.radii[i]
        pen_lo = (lo + r) - fine[i, :, 1]
        pen_hi = fine[i, :, 1] - (hi - r)
        for side, pen in (("right", pen_lo), ("left", pen_hi)):
            k = int(np.argmax(pen))
            if pen[k] > tol:
                wall_violations.append(
                    {"who": names[i], "edge": side, "t": float(times[k]), "overlap": float(pen[k])}
                )
        for o in game.scenario.obstacles:
            gap = np.hypot(fine[i, :, 0] - o.x, fine[i, :, 1] - o.y) - (r + o.radius)
            k = int(np.argmin(gap))
            if gap[k] < -tol:
                collisions.append(
                    {
                        "players": [names[i], f"obstacle({o.x:g},{o.y:g})"],
                        "t": float(times[k]),
                        "overlap": float(-gap[k]),
                    }
                )
    return {
        "substeps": substeps,
        "tolerance": tol,
        "min_gap": None if not np.isfinite(min_gap) else float(min_gap),
        "collisions": collisions,
        "wall_violations": wall_violations,
    }
