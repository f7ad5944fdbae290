"""The trajectory game: a layout plus constraint families, costs from θ and the KKT pattern.

`TrajectoryGame(scenario)` is built once: index arrays (`layout.GameLayout`), constraint families
and, on first use, the sparsity pattern of the KKT Jacobian (`kkt.KKTPattern`). Parameters θ
enter only through `cost_arrays`, so the tuner re-solves with new costs without rebuilding.
"""

from __future__ import annotations

from functools import cached_property
from itertools import pairwise
from typing import Any

import numpy as np

from gamellm.games.trajectory import compiled
from gamellm.games.trajectory.constraints import (
    Bounds,
    Family,
    ObstacleAvoidance,
    PairCollision,
    RoadEdges,
)
from gamellm.games.trajectory.kkt import KKTPattern
from gamellm.games.trajectory.layout import CostArrays, FloatArray, GameLayout
from gamellm.games.trajectory.options import SolverOptions
from gamellm.games.trajectory.params import PlayerParams, validate_params
from gamellm.games.trajectory.scenario import Scenario

__all__ = ["CostArrays", "TrajectoryGame"]


class TrajectoryGame(GameLayout):
    """A generalized Nash trajectory game built from a scenario (layout, constraints, pattern)."""

    def __init__(self, scenario: Scenario, pairs: tuple[tuple[int, int], ...] | None = None):
        super().__init__(scenario)
        #: the car pairs held apart by car-car constraints: None for every pair, else a subset
        #: (`with_pairs`; the solver prunes pairs that never come near, see `pairs.py`)
        self.pair_subset = pairs
        self._root: TrajectoryGame = self
        self._with_pairs: dict[tuple[tuple[int, int], ...], TrajectoryGame] = {}
        self.families: list[Family] = self._build_families()
        self.n_con = sum(f.size for f in self.families)
        offsets = np.cumsum([0] + [f.size for f in self.families])
        self.con_slices = [slice(int(a), int(b)) for a, b in pairwise(offsets)]
        self.kappa = np.concatenate([np.full(f.size, f.kappa) for f in self.families])
        self.default_params: dict[str, PlayerParams] = validate_params({}, scenario)

    @cached_property
    def pattern(self) -> KKTPattern:
        """The KKT Jacobian's sparsity pattern (built on first use)."""
        return KKTPattern(self, self.families, self.con_slices)

    def prepare(self, options: SolverOptions) -> None:
        """Build now what every solve of this game reuses (its KKT pattern, the fused families,
        the compiled loop's LAPACK handle), which the first solve would otherwise build: a
        receding-horizon loop calls it before its first step, so steps time solving only.
        Where the solver prunes car pairs (`SolverOptions.prune_pairs_from`), it solves the
        sub-games of the pairs that come near, each set up on its first use, so this game's own
        pattern is not built."""
        compiled.refresh()
        if self.prunes_pairs(options):
            return
        if self.pattern.compiled_loop(options):
            compiled.dgbsv()

    def prunes_pairs(self, options: SolverOptions) -> bool:
        """Whether the solver constrains only the car pairs that come near (`pairs.py`): a game
        with every pair and at least ``options.prune_pairs_from`` cars."""
        return self.pair_subset is None and 0 < options.prune_pairs_from <= self.M

    def with_pairs(self, pairs: tuple[tuple[int, int], ...] | None) -> TrajectoryGame:
        """This game with car-car constraints on ``pairs`` only (None: every pair); built once
        per pair set and kept, so that a receding-horizon loop reuses its KKT pattern."""
        root = self._root
        if pairs is None or len(pairs) == len(root.pairs):
            return root
        key = tuple(sorted(pairs))
        game = root._with_pairs.get(key)
        if game is None:
            game = TrajectoryGame(root.scenario, pairs=key)
            game._root = root
            root._with_pairs[key] = game
        return game

    # ----------------------------------------------------------------------------- building
    def _build_families(self) -> list[Family]:
        sc = self.scenario
        fams: list[Family] = []
        chosen = list(self.pairs if self.pair_subset is None else self.pair_subset)
        if chosen:
            fams.append(PairCollision(chosen, self.radii, self.idx_x))
        if sc.obstacles:
            centres = np.array([[o.x, o.y] for o in sc.obstacles])
            orad = np.array([o.radius for o in sc.obstacles])
            fams.append(ObstacleAvoidance(centres, orad, self.radii, self.idx_x))
        fams.append(RoadEdges(self.edges[0], self.edges[1], self.radii, self.idx_x))
        lo, hi = sc.road.speed_limits
        fams.append(Bounds("speed", "x", self.dynamics.speed_index, lo, hi, self.idx_x[:, 1:, 3]))
        for k, cname in enumerate(self.dynamics.control_names):
            clo, chi = sc.control_bounds[cname]
            fams.append(Bounds(cname, "u", k, clo, chi, self.idx_u[:, :, k]))
        return fams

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

    def player_costs(self, costs: CostArrays, X: FloatArray, U: FloatArray) -> FloatArray:
        """Each player's cost J_i of eq. (6) for states X (M, N, 4) and controls U (M, T, 2)."""
        if compiled.enabled():
            return np.asarray(
                compiled.kernels().player_costs(
                    np.ascontiguousarray(X, dtype=np.float64),
                    np.ascontiguousarray(U, dtype=np.float64),
                    costs.q, costs.qf, costs.r, costs.x_goal,
                ),
                dtype=float,
            )  # fmt: skip
        e = X[:, 1:] - costs.x_goal[:, None, :]
        e[:, :, 0] = 0.0
        e *= e
        stage = (e[:, :-1].sum(axis=1) * costs.q).sum(axis=1)
        final = (e[:, -1] * costs.qf).sum(axis=1)
        ctrl = ((U * U).sum(axis=1) * costs.r).sum(axis=1)
        return np.asarray(0.5 * (stage + final + ctrl), dtype=float)

    def constraint_values(self, X: FloatArray, U: FloatArray) -> FloatArray:
        """All constraint values c (≤ 0 is feasible), families concatenated."""
        return np.concatenate([f.evaluate(X, U)[0] for f in self.families])
