"""Inequality constraints c(X, U) ≤ 0 of the driving game, in vectorised families.

Each family evaluates all its constraints at once over players, pairs and knots and returns the
values ``c`` (n,), gradients ``g`` (n, d) with respect to its ``d`` dependent variables (whose
positions in the solver's unknown vector are in ``deps`` (n, d)), and Hessians ``h`` (n, d, d)
or None for linear families. Values are in metres (or the bound's units) so that the
tolerance 1e-3 means the same thing everywhere: collision constraints use
(R² − ‖Δp‖²)/(2R) ≈ R − ‖Δp‖ near contact. In every family the knot is the last axis of the
value array (shape (groups, T)), which lets a receding-horizon warm start shift multipliers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory import compiled

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

# Penalty weights κ per family: car–car constraints get 10 so that the first outer iteration
# (ρ = 1) already keeps a fast car from squeezing into a slow one; the others keep 1.
GEOMETRIC_KAPPA = 1.0  # obstacles, road edges
BOUND_KAPPA = 1.0  # speed and control bounds
COLLISION_KAPPA = 10.0  # car–car


@dataclass
class Family:
    """One group of constraints sharing a formula."""

    name: str
    deps: IntArray  # (n, d) indices into the unknown vector
    groups: int  # n = groups * T
    #: penalty weight; the augmented Lagrangian sees κ·c, so ρ = 1 already holds cars apart
    #: against the costs (violations are still reported in natural units)
    kappa: float = 1.0

    def evaluate(
        self, X: FloatArray, U: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        raise NotImplementedError

    @property
    def size(self) -> int:
        return int(self.deps.shape[0])


class PairCollision(Family):
    """‖p_i − p_j‖ ≥ r_i + r_j for every pair at knots 1..N−1."""

    def __init__(self, pairs: list[tuple[int, int]], radii: FloatArray, idx_x: IntArray):
        pi = np.array([p[0] for p in pairs])
        pj = np.array([p[1] for p in pairs])
        self.pi, self.pj = pi, pj
        self.R = (radii[pi] + radii[pj])[:, None]  # (P, 1)
        deps = np.stack(
            [idx_x[pi, 1:, 0], idx_x[pi, 1:, 1], idx_x[pj, 1:, 0], idx_x[pj, 1:, 1]], axis=-1
        )  # (P, T, 4)
        super().__init__("collision", deps.reshape(-1, 4), len(pairs), COLLISION_KAPPA)
        k = np.array([[1.0, 0, -1, 0], [0, 1, 0, -1], [-1, 0, 1, 0], [0, -1, 0, 1]])
        T = idx_x.shape[1] - 1
        self._h = np.broadcast_to((-k / self.R[:, :, None, None]), (len(pairs), T, 4, 4)).reshape(
            -1, 4, 4
        )

    def evaluate(self, X: FloatArray, U: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        if compiled.enabled():
            c, g = compiled.kernels().pair_collision(X, self.pi, self.pj, self.R[:, 0])
            return c, g, self._h
        dx = X[self.pi, 1:, 0] - X[self.pj, 1:, 0]
        dy = X[self.pi, 1:, 1] - X[self.pj, 1:, 1]
        R = self.R
        c = (R * R - dx * dx - dy * dy) / (2.0 * R)
        inv = 1.0 / R
        g = np.stack([-dx * inv, -dy * inv, dx * inv, dy * inv], axis=-1)
        return c.ravel(), g.reshape(-1, 4), self._h

    def distances(self, X: FloatArray) -> FloatArray:
        return np.hypot(
            X[self.pi, 1:, 0] - X[self.pj, 1:, 0], X[self.pi, 1:, 1] - X[self.pj, 1:, 1]
        )


class ObstacleAvoidance(Family):
    """‖p_i − o‖ ≥ r_i + r_o for every player and static circular obstacle."""

    def __init__(
        self, centres: FloatArray, obstacle_radii: FloatArray, radii: FloatArray, idx_x: IntArray
    ):
        M = radii.shape[0]
        n_obs = centres.shape[0]
        self.player = np.repeat(np.arange(M), n_obs)
        self.centre = np.tile(centres, (M, 1))  # (M*O, 2)
        self.R = (radii[self.player] + np.tile(obstacle_radii, M))[:, None]
        deps = np.stack([idx_x[self.player, 1:, 0], idx_x[self.player, 1:, 1]], axis=-1)
        super().__init__("obstacle", deps.reshape(-1, 2), M * n_obs, GEOMETRIC_KAPPA)
        T = idx_x.shape[1] - 1
        eye = np.eye(2)
        self._h = np.broadcast_to(-eye / self.R[:, :, None, None], (M * n_obs, T, 2, 2)).reshape(
            -1, 2, 2
        )

    def evaluate(self, X: FloatArray, U: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        if compiled.enabled():
            c, g = compiled.kernels().obstacle_avoidance(X, self.player, self.centre, self.R[:, 0])
            return c, g, self._h
        dx = X[self.player, 1:, 0] - self.centre[:, 0:1]
        dy = X[self.player, 1:, 1] - self.centre[:, 1:2]
        R = self.R
        c = (R * R - dx * dx - dy * dy) / (2.0 * R)
        g = np.stack([-dx / R, -dy / R], axis=-1)
        return c.ravel(), g.reshape(-1, 2), self._h


class RoadEdges(Family):
    """Distance to each road edge ≥ the car's radius (edges piecewise linear in x)."""

    def __init__(
        self,
        lower: tuple[FloatArray, FloatArray],
        upper: tuple[FloatArray, FloatArray],
        radii: FloatArray,
        idx_x: IntArray,
    ):
        M = radii.shape[0]
        self.lower = lower
        self.upper = upper
        self.r = radii[:, None]
        deps = np.stack([idx_x[:, 1:, 0], idx_x[:, 1:, 1]], axis=-1)  # (M, T, 2)
        both = np.concatenate([deps, deps], axis=0)  # lower then upper
        super().__init__("road_edge", both.reshape(-1, 2), 2 * M, GEOMETRIC_KAPPA)

    @staticmethod
    def _profile(
        px: FloatArray, edge: tuple[FloatArray, FloatArray]
    ) -> tuple[FloatArray, FloatArray]:
        xs, ys = edge
        if xs.size == 1:
            return np.full_like(px, ys[0]), np.zeros_like(px)
        y = np.interp(px, xs, ys)
        seg = np.clip(np.searchsorted(xs, px) - 1, 0, xs.size - 2)
        slope = (ys[seg + 1] - ys[seg]) / (xs[seg + 1] - xs[seg])
        slope = np.where((px < xs[0]) | (px > xs[-1]), 0.0, slope)
        return y, slope

    def evaluate(self, X: FloatArray, U: FloatArray) -> tuple[FloatArray, FloatArray, None]:
        if compiled.enabled():
            (lo_xs, lo_ys), (hi_xs, hi_ys) = self.lower, self.upper
            c, g = compiled.kernels().road_edges(X, lo_xs, lo_ys, hi_xs, hi_ys, self.r[:, 0])
            return c, g, None
        px = X[:, 1:, 0]
        py = X[:, 1:, 1]
        y_lo, s_lo = self._profile(px, self.lower)
        y_hi, s_hi = self._profile(px, self.upper)
        c = np.concatenate([y_lo + self.r - py, py + self.r - y_hi], axis=0)
        one = np.ones_like(px)
        g = np.concatenate(
            [np.stack([s_lo, -one], axis=-1), np.stack([-s_hi, one], axis=-1)], axis=0
        )
        return c.ravel(), g.reshape(-1, 2), None

    def edge_y(self, px: FloatArray) -> tuple[FloatArray, FloatArray]:
        return self._profile(px, self.lower)[0], self._profile(px, self.upper)[0]


class Bounds(Family):
    """Simple bounds lo ≤ z ≤ hi on one state or control component (speed, steer, accel)."""

    def __init__(self, name: str, source: str, component: int, lo: float, hi: float, idx: IntArray):
        # idx: (M, T) indices of that component; value rows: all lower bounds then all upper ones
        M = idx.shape[0]
        self.source = source
        self.component = component
        self.lo = lo
        self.hi = hi
        deps = np.concatenate([idx, idx], axis=0).reshape(-1, 1)
        super().__init__(name, deps, 2 * M, BOUND_KAPPA)
        T = idx.shape[1]
        self._g = np.concatenate([-np.ones((M * T, 1)), np.ones((M * T, 1))], axis=0)

    def evaluate(self, X: FloatArray, U: FloatArray) -> tuple[FloatArray, FloatArray, None]:
        z = X[:, 1:, self.component] if self.source == "x" else U[:, :, self.component]
        if compiled.enabled():
            return compiled.kernels().bounds(z, float(self.lo), float(self.hi)), self._g, None
        c = np.concatenate([self.lo - z, z - self.hi], axis=0)
        return c.ravel(), self._g, None
