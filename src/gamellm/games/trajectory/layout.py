"""The unknown-vector layout of a trajectory game: sizes, index arrays, radii, road edges.

Light to build (no constraints, no sparsity pattern), so that what only needs the layout — the
checks between knots, the behaviour summary — does not build a whole game. `TrajectoryGame`
extends it with constraints, costs and the KKT pattern.

Layout, time-major so that the KKT matrix is block-banded: the block of step t = 0..N−2 holds
every player's u_t^i (nu controls), then ν_t^i (nx multipliers of the dynamics
x_{t+1} = f(x_t, u_t)), then x_{t+1}^i (nx states). x_0 is data, not an unknown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory.dynamics import DYNAMICS, Dynamics
from gamellm.games.trajectory.scenario import Scenario

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class CostArrays:
    """θ as arrays for all players: Q and R diagonals, terminal Qf diagonal, desired state."""

    q: FloatArray  # (M, nx)
    r: FloatArray  # (M, nu)
    qf: FloatArray  # (M, nx)
    x_goal: FloatArray  # (M, nx)


class GameLayout:
    """Sizes and index arrays of a scenario's game; `dt`/`horizon` may override the scenario's."""

    def __init__(
        self, scenario: Scenario, dt: float | None = None, horizon: int | None = None
    ) -> None:
        self.scenario = scenario
        self.players: list[str] = scenario.players
        self.dynamics: Dynamics = DYNAMICS[scenario.dynamics]()
        self.dt = float(scenario.dt if dt is None else dt)
        self.N = int(scenario.horizon if horizon is None else horizon)
        self.T = self.N - 1
        self.M = len(self.players)
        nx, nu = self.dynamics.n_x, self.dynamics.n_u
        self.nx, self.nu = nx, nu
        self.block = nu + 2 * nx
        self.n = self.T * self.M * self.block
        self.x0: FloatArray = np.array([p.x0 for p in scenario.player_specs], dtype=float)
        self.radii: FloatArray = np.array([p.radius for p in scenario.player_specs], dtype=float)
        # within a time block: all players' u_t, then their ν_t, then their x_{t+1}; this keeps
        # every coupling (u_t–x_t, ν_t–x_t, ν_t–x_{t+1}, car–car at x_{t+1}) within about one
        # block of the diagonal, so the banded factorisation stays narrow
        start = (np.arange(self.T) * self.M * self.block)[None, :, None]  # (1, T, 1)
        player = np.arange(self.M)[:, None, None]
        self.idx_u: IntArray = start + player * nu + np.arange(nu)  # (M, T, nu)
        self.idx_nu: IntArray = start + self.M * nu + player * nx + np.arange(nx)  # (M, T, nx)
        idx_x = np.full((self.M, self.N, nx), -1, dtype=np.int64)
        idx_x[:, 1:, :] = start + self.M * (nx + nu) + player * nx + np.arange(nx)
        self.idx_x: IntArray = idx_x  # (M, N, nx), -1 at the fixed initial state
        primal = np.zeros(self.n, dtype=bool)
        primal[self.idx_u.ravel()] = True
        primal[self.idx_x[:, 1:].ravel()] = True
        self.primal_mask = primal
        self.primal_index: IntArray = np.flatnonzero(primal).astype(np.int64)
        #: the (xs, ys) polylines of the lower and upper road edges, read once
        self.edges = (self.edge_profile("lower"), self.edge_profile("upper"))
        pairs = [(i, j) for i in range(self.M) for j in range(i + 1, self.M)]
        #: every pair of cars (i < j) and the distance their centres must keep
        self.pairs = pairs
        self.pair_i: IntArray = np.array([p[0] for p in pairs], dtype=np.int64)
        self.pair_j: IntArray = np.array([p[1] for p in pairs], dtype=np.int64)
        self.pair_reach: FloatArray = self.radii[self.pair_i] + self.radii[self.pair_j]
        #: the static obstacles as rows (x, y, radius)
        self.obstacle_array: FloatArray = np.array(
            [[o.x, o.y, o.radius] for o in scenario.obstacles], dtype=np.float64
        ).reshape(-1, 3)

    def edge_profile(self, which: str) -> tuple[FloatArray, FloatArray]:
        """Polyline (xs, ys) of the lower or upper road edge (one point = straight wall)."""
        return self.scenario.road.edge_profile(which)

    def unpack(self, w: FloatArray, x0: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """States (M, N, nx) incl. x0, controls (M, T, nu), dynamics multipliers (M, T, nx)."""
        X = np.empty((self.M, self.N, self.nx))
        X[:, 0] = x0
        X[:, 1:] = w[self.idx_x[:, 1:]]
        return X, w[self.idx_u], w[self.idx_nu]

    def pack(self, X: FloatArray, U: FloatArray, NU: FloatArray | None = None) -> FloatArray:
        """Inverse of `unpack` (x0 dropped)."""
        w = np.zeros(self.n)
        w[self.idx_x[:, 1:]] = X[:, 1:]
        w[self.idx_u] = U
        if NU is not None:
            w[self.idx_nu] = NU
        return w

    def rollout(self, x0: FloatArray, U: FloatArray) -> FloatArray:
        """States (M, N, nx) from x0 under controls U (M, T, nu)."""
        X = np.empty((self.M, self.N, self.nx))
        X[:, 0] = x0
        for t in range(self.T):
            X[:, t + 1] = self.dynamics.step(X[:, t], U[:, t], self.dt)
        return X
