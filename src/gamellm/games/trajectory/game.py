"""The trajectory game: players, unknown-vector layout, costs from θ, constraint families.

`TrajectoryGame(scenario)` is built once: index arrays, constraint families and the sparsity
pattern of the KKT Jacobian (see `kkt.py`). Parameters θ enter only through `cost_arrays`, so the
tuner re-solves with new costs without rebuilding anything.

Unknown vector layout, time-major so that the KKT matrix is block-banded: the block of step
t = 0..N−2 holds every player's u_t^i (2 controls), then ν_t^i (4 multipliers of the dynamics
x_{t+1} = f(x_t, u_t)), then x_{t+1}^i (4 states). x_0 is data, not an unknown.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, pairwise
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory.constraints import (
    Bounds,
    Family,
    ObstacleAvoidance,
    PairCollision,
    RoadEdges,
)
from gamellm.games.trajectory.dynamics import DYNAMICS, Dynamics
from gamellm.games.trajectory.params import PlayerParams, validate_params
from gamellm.games.trajectory.scenario import Scenario

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CostArrays:
    """θ as arrays for all players: Q and R diagonals, terminal Qf diagonal, desired state."""

    q: FloatArray  # (M, 4)
    r: FloatArray  # (M, 2)
    qf: FloatArray  # (M, 4)
    x_goal: FloatArray  # (M, 4)


class TrajectoryGame:
    """A generalized Nash trajectory game built from a scenario (layout, constraints, pattern)."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.players: list[str] = scenario.players
        self.dynamics: Dynamics = DYNAMICS[scenario.dynamics]()
        self.dt = float(scenario.dt)
        self.N = int(scenario.horizon)
        self.T = self.N - 1
        self.M = len(self.players)
        nx, nu = self.dynamics.n_x, self.dynamics.n_u
        self.nx, self.nu = nx, nu
        self.block = nu + 2 * nx
        self.n = self.T * self.M * self.block
        self.x0 = np.array([p.x0 for p in scenario.player_specs], dtype=float)
        self.radii = np.array([p.radius for p in scenario.player_specs], dtype=float)

        # within a time block: all players' u_t, then their ν_t, then their x_{t+1}; this keeps
        # every coupling (u_t–x_t, ν_t–x_t, ν_t–x_{t+1}, car–car at x_{t+1}) within about one
        # block of the diagonal, so the banded factorisation stays narrow (half-bandwidth 15 for
        # 2 players, 21 for 3: the narrowest of the grouped and per-player orders)
        start = (np.arange(self.T) * self.M * self.block)[None, :, None]  # (1, T, 1)
        player = np.arange(self.M)[:, None, None]
        self.idx_u = start + player * nu + np.arange(nu)  # (M, T, nu)
        self.idx_nu = start + self.M * nu + player * nx + np.arange(nx)  # (M, T, nx)
        idx_x = np.full((self.M, self.N, nx), -1, dtype=np.int64)
        idx_x[:, 1:, :] = start + self.M * (nx + nu) + player * nx + np.arange(nx)
        self.idx_x = idx_x  # (M, N, nx), -1 at the fixed initial state
        primal = np.zeros(self.n, dtype=bool)
        primal[self.idx_u.ravel()] = True
        primal[self.idx_x[:, 1:].ravel()] = True
        self.primal_mask = primal
        self.families: list[Family] = self._build_families()
        self.n_con = sum(f.size for f in self.families)
        offsets = np.cumsum([0] + [f.size for f in self.families])
        self.con_slices = [slice(int(a), int(b)) for a, b in pairwise(offsets)]
        self.kappa = np.concatenate([np.full(f.size, f.kappa) for f in self.families])
        self.default_params: dict[str, PlayerParams] = validate_params({}, scenario)
        # local import keeps kkt (which needs the built layout) out of module import cycles
        from gamellm.games.trajectory.kkt import KKTPattern

        self.pattern = KKTPattern(self)

    # ----------------------------------------------------------------------------- building
    def _build_families(self) -> list[Family]:
        sc = self.scenario
        fams: list[Family] = []
        if self.M > 1:
            fams.append(PairCollision(list(combinations(range(self.M), 2)), self.radii, self.idx_x))
        if sc.obstacles:
            centres = np.array([[o.x, o.y] for o in sc.obstacles])
            orad = np.array([o.radius for o in sc.obstacles])
            fams.append(ObstacleAvoidance(centres, orad, self.radii, self.idx_x))
        fams.append(
            RoadEdges(
                self.edge_profile("lower"), self.edge_profile("upper"), self.radii, self.idx_x
            )
        )
        lo, hi = sc.road.speed_limits
        fams.append(Bounds("speed", "x", self.dynamics.speed_index, lo, hi, self.idx_x[:, 1:, 3]))
        for k, cname in enumerate(self.dynamics.control_names):
            clo, chi = sc.control_bounds[cname]
            fams.append(Bounds(cname, "u", k, clo, chi, self.idx_u[:, :, k]))
        return fams

    def edge_profile(self, which: str) -> tuple[FloatArray, FloatArray]:
        """Polyline (xs, ys) of the lower or upper road edge (one point = straight wall)."""
        road = self.scenario.road
        points = road.lower_edge if which == "lower" else road.upper_edge
        if points:
            arr = np.array(points, dtype=float)
            return arr[:, 0].copy(), arr[:, 1].copy()
        wall = road.walls[0] if which == "lower" else road.walls[1]
        return np.zeros(1), np.array([wall], dtype=float)

    # ------------------------------------------------------------------------------- costs
    def cost_arrays(self, params: dict[str, PlayerParams] | None) -> CostArrays:
        """Turn complete, validated parameters into the cost matrices of eq. (6)."""
        params = params or self.default_params
        lanes = self.scenario.road.lanes
        q = np.empty((self.M, 4))
        r = np.empty((self.M, 2))
        xg = np.zeros((self.M, 4))
        wt = np.empty(self.M)
        for i, name in enumerate(self.players):
            p = params[name]
            q[i] = (0.0, p["w_lane"], p["w_heading"], p["w_speed"])
            r[i] = (p["w_steer"], p["w_accel"])
            xg[i, 1] = lanes[p["target_lane"]]
            xg[i, 3] = p["target_speed"]
            wt[i] = p["w_terminal"]
        return CostArrays(q=q, r=r, qf=q * wt[:, None], x_goal=xg)

    def resolve_params(self, params: Any) -> dict[str, PlayerParams]:
        """Accept None, partial overrides or complete parameters; always validate."""
        if params is None:
            return self.default_params
        return validate_params(params, self.scenario)

    # ---------------------------------------------------------------------- vector helpers
    def unpack(self, w: FloatArray, x0: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """States (M, N, 4) incl. x0, controls (M, T, 2), dynamics multipliers (M, T, 4)."""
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
        """States (M, N, 4) from x0 under controls U (M, T, 2)."""
        X = np.empty((self.M, self.N, self.nx))
        X[:, 0] = x0
        for t in range(self.T):
            X[:, t + 1] = self.dynamics.step(X[:, t], U[:, t], self.dt)
        return X

    def player_costs(self, costs: CostArrays, X: FloatArray, U: FloatArray) -> FloatArray:
        """Each player's cost J_i of eq. (6) for states X (M, N, 4) and controls U (M, T, 2)."""
        e = X[:, 1:] - costs.x_goal[:, None, :]
        e[:, :, 0] = 0.0
        stage = 0.5 * np.einsum("mtk,mk,mtk->m", e[:, :-1], costs.q, e[:, :-1])
        final = 0.5 * np.einsum("mk,mk,mk->m", e[:, -1], costs.qf, e[:, -1])
        ctrl = 0.5 * np.einsum("mtk,mk,mtk->m", U, costs.r, U)
        return stage + final + ctrl

    def constraint_values(self, X: FloatArray, U: FloatArray) -> FloatArray:
        """All constraint values c (≤ 0 is feasible), families concatenated."""
        return np.concatenate([f.evaluate(X, U)[0] for f in self.families])
