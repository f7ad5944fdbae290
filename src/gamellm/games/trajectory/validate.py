"""Checks outside the solver's knots: the initial state, and the motion between knots.

Collision is imposed only at knots, so a solution may "pass through" another car between two
knots (a peer solver does this and reports success). `check_between_knots` re-integrates each
step with the piecewise-constant control on a fine grid and reports overlaps of cars, obstacles
and road edges there.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory import compiled
from gamellm.games.trajectory.dynamics import Unicycle
from gamellm.games.trajectory.layout import GameLayout

FloatArray = NDArray[np.float64]


def fine_positions(game: GameLayout, X: FloatArray, U: FloatArray, substeps: int) -> FloatArray:
    """States on a grid of ``substeps`` points per step: (M, T*substeps + 1, 4)."""
    h = game.dt / substeps
    M, T = game.M, game.T
    if isinstance(game.dynamics, Unicycle) and compiled.enabled():
        stepped: FloatArray = compiled.kernels().fine_states(
            np.ascontiguousarray(X, dtype=np.float64), U, h, int(substeps)
        )
        return stepped
    out = np.empty((M, T, substeps, game.nx))
    x = X[:, :-1].copy()
    for s in range(substeps):
        out[:, :, s] = x
        x = game.dynamics.step(x, U, h)
    fine = out.reshape(M, T * substeps, game.nx)
    return np.concatenate([fine, X[:, -1:]], axis=1)


Clearances = tuple[
    list[tuple[int, int, float, int]],
    list[list[tuple[float, int]]],
    list[list[tuple[float, int]]],
]


def _clearances(game: GameLayout, X: FloatArray, U: FloatArray, substeps: int) -> Clearances:
    """On the fine re-integration: each pair (i, j) of cars with its smallest gap and the
    point where it is; per car, its deepest reach past the lower and the upper edge with the
    point; per car, its smallest gap to each obstacle with the point."""
    if isinstance(game.dynamics, Unicycle) and compiled.enabled():
        (lo_xs, lo_ys), (hi_xs, hi_ys) = game.edges
        obstacles = game.obstacle_array
        gaps, where, depth, depth_at, obs_gap, obs_at = compiled.kernels().between_knots(
            np.ascontiguousarray(X, dtype=np.float64), U, game.dt / substeps, int(substeps),
            game.pair_i, game.pair_j, game.pair_reach, game.radii, lo_xs, lo_ys, hi_xs, hi_ys,
            obstacles,
        )  # fmt: skip
        pairs = [
            (i, j, float(g), int(k)) for (i, j), g, k in zip(game.pairs, gaps, where, strict=True)
        ]
    else:
        fine = fine_positions(game, X, U, substeps)
        pairs = _pair_gaps(game, fine)
        depth = np.empty((game.M, 2))
        depth_at = np.zeros((game.M, 2), dtype=np.int64)
        obs_gap = np.empty((game.M, len(game.scenario.obstacles)))
        obs_at = np.zeros(obs_gap.shape, dtype=np.int64)
        for i in range(game.M):
            lo, hi = _edge_y(game, fine[i, :, 0])
            r = game.radii[i]
            for side, pen in enumerate(((lo + r) - fine[i, :, 1], fine[i, :, 1] - (hi - r))):
                depth_at[i, side] = int(np.argmax(pen))
                depth[i, side] = pen[depth_at[i, side]]
            for o, ob in enumerate(game.scenario.obstacles):
                gap = np.hypot(fine[i, :, 0] - ob.x, fine[i, :, 1] - ob.y) - (r + ob.radius)
                obs_at[i, o] = int(np.argmin(gap))
                obs_gap[i, o] = gap[obs_at[i, o]]
    edges = [[(float(depth[i, s]), int(depth_at[i, s])) for s in range(2)] for i in range(game.M)]
    obstacles_near = [
        [(float(obs_gap[i, o]), int(obs_at[i, o])) for o in range(obs_gap.shape[1])]
        for i in range(game.M)
    ]
    return pairs, edges, obstacles_near


def _pair_gaps(game: GameLayout, fine: FloatArray) -> list[tuple[int, int, float, int]]:
    """Each pair (i, j) of cars with its smallest clearance on the fine grid and where it is."""
    pairs, pi, pj, reach = game.pairs, game.pair_i, game.pair_j, game.pair_reach
    if not pairs:
        return []
    d = np.hypot(fine[pi, :, 0] - fine[pj, :, 0], fine[pi, :, 1] - fine[pj, :, 1])
    gap_all = d - reach[:, None]
    where = np.argmin(gap_all, axis=1)
    gaps = gap_all[np.arange(len(pairs)), where]
    return [(i, j, float(gap), int(k)) for (i, j), gap, k in zip(pairs, gaps, where, strict=True)]


def _edge_y(game: GameLayout, px: FloatArray) -> tuple[FloatArray, FloatArray]:
    """y of the lower and upper road edges at each x in ``px`` (as `Road.edge_y`)."""
    return _edge_at(game.edges[0], px), _edge_at(game.edges[1], px)


def _edge_at(edge: tuple[FloatArray, FloatArray], px: FloatArray) -> FloatArray:
    xs, ys = edge
    if xs.size > 1:
        return np.asarray(np.interp(px, xs, ys), dtype=np.float64)
    return np.full_like(np.asarray(px, dtype=float), ys[0])


def check_initial_state(game: GameLayout, x0: FloatArray, tol: float = 1e-3) -> str:
    """Empty string when x0 satisfies every constraint up to ``tol`` (the solver's tolerance, so
    that a receding-horizon step may start from a solution that touches a constraint), else a
    description of the first problem."""
    if isinstance(game.dynamics, Unicycle) and compiled.enabled():
        (lo_xs, lo_ys), (hi_xs, hi_ys) = game.edges
        v_lo, v_hi = game.scenario.road.speed_limits
        fits = compiled.kernels().initial_state_fits(
            np.ascontiguousarray(x0, dtype=np.float64), game.pair_i, game.pair_j,
            game.pair_reach, game.radii, lo_xs, lo_ys, hi_xs, hi_ys, game.obstacle_array,
            float(v_lo), float(v_hi), float(tol),
        )  # fmt: skip
        if fits:
            return ""  # else the checks below word the first problem
    names = game.players
    if game.pairs:
        dist = np.hypot(
            x0[game.pair_i, 0] - x0[game.pair_j, 0], x0[game.pair_i, 1] - x0[game.pair_j, 1]
        )
        for (i, j), d, need in zip(game.pairs, dist, game.pair_reach, strict=True):
            if d < need - tol:
                apart = f"distance {d:.3f} < {need:.3f}"
                return f"{names[i]} and {names[j]} overlap at t = 0 ({apart})"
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
    pairs, edges, obstacles = _clearances(game, X, U, substeps)
    h = game.dt / substeps
    names = game.players
    collisions: list[dict[str, Any]] = []
    min_gap = np.inf
    for i, j, gap, k in pairs:
        min_gap = min(min_gap, gap)
        if gap < -tol:
            collisions.append({"players": [names[i], names[j]], "t": float(k) * h, "overlap": -gap})
    wall_violations: list[dict[str, Any]] = []
    for i in range(game.M):
        for side, (depth, k) in zip(("right", "left"), edges[i], strict=True):
            if depth > tol:
                wall_violations.append(
                    {"who": names[i], "edge": side, "t": float(k) * h, "overlap": depth}
                )
        for o, (gap, k) in zip(game.scenario.obstacles, obstacles[i], strict=True):
            if gap < -tol:
                collisions.append(
                    {
                        "players": [names[i], f"obstacle({o.x:g},{o.y:g})"],
                        "t": float(k) * h,
                        "overlap": -gap,
                    }
                )
    return {
        "substeps": substeps,
        "tolerance": tol,
        "min_gap": None if not np.isfinite(min_gap) else float(min_gap),
        "collisions": collisions,
        "wall_violations": wall_violations,
    }
