"""Linear-programming solution concepts (scipy's HiGHS): zero-sum value, correlated equilibrium.

Both are polynomial-time and always exist, which makes them dependable fallbacks: a constant-sum
game's maximin strategies form its Nash equilibria, and a welfare-maximising correlated
equilibrium is what a team with a shared random signal would coordinate on.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gamellm.errors import InputError, RunError
from gamellm.games.equilibria.result import Equilibrium, make_equilibrium
from gamellm.games.normal_form import NormalFormGame

# Incentive constraints have |joint actions| * Σ(A_i - 1) entries; beyond this the LP is refused.
MAX_CORRELATED_ENTRIES = 20_000_000


def _maximin(mat: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Row strategy maximising the guaranteed payoff `min_j (xᵀ mat)_j`, and that value."""
    from scipy.optimize import linprog  # scipy is imported only when an LP is solved

    m, n = mat.shape
    c = np.zeros(m + 1)
    c[-1] = -1.0  # maximise v
    a_ub = np.hstack([-mat.T, np.ones((n, 1))])  # v - (xᵀ mat)_j ≤ 0
    a_eq = np.hstack([np.ones((1, m)), np.zeros((1, 1))])
    bounds = [(0, None)] * m + [(None, None)]
    res = linprog(
        c, A_ub=a_ub, b_ub=np.zeros(n), A_eq=a_eq, b_eq=[1.0], bounds=bounds, method="highs"
    )
    if res.status != 0:
        return None
    x = np.clip(res.x[:m], 0.0, None)
    return x / x.sum(), float(res.x[-1])


def zero_sum(game: NormalFormGame) -> Equilibrium:
    """Value and maximin strategies of a 2-player constant-sum game, as an equilibrium.

    `value` is the first player's equilibrium payoff; RunError if the LP solver fails.
    """
    if game.n_players != 2 or not game.is_constant_sum():
        raise InputError("zero_sum: needs a 2-player constant-sum game")
    a = np.asarray(game.payoffs[0])
    offset = float(a.mean())  # centring keeps HiGHS's tolerances relative to the spread
    row = _maximin(a - offset)
    col = _maximin(-(a - offset).T)  # the column player minimises the row player's payoff
    if row is None or col is None:
        raise RunError("zero_sum: the maximin linear program failed")
    x, v = row
    y, _ = col
    return make_equilibrium(game, (x, y), value=v + offset)


def _deviation_rows(game: NormalFormGame) -> Any:
    """Incentive constraints: for every player i and pair a_i ≠ a_i', the expected gain from
    switching a recommended a_i to a_i' must be ≤ 0. One row per (i, a_i, a_i'); sparse CSR."""
    from scipy import sparse

    shape = game.shape
    flat = np.arange(game.n_joint_actions).reshape(shape)
    rows, cols, vals = [], [], []
    row0 = 0
    for i in range(game.n_players):
        u = np.moveaxis(np.asarray(game.payoffs[i]), i, 0).reshape(shape[i], -1)
        idx = np.moveaxis(flat, i, 0).reshape(shape[i], -1)
        for rec in range(shape[i]):
            for dev in range(shape[i]):
                if dev == rec:
                    continue
                gain = u[dev] - u[rec]
                nz = np.flatnonzero(gain)
                rows.append(np.full(len(nz), row0))
                cols.append(idx[rec, nz])
                vals.append(gain[nz])
                row0 += 1
    if row0 == 0:
        return sparse.csr_matrix((0, game.n_joint_actions))
    return sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(row0, game.n_joint_actions),
    )


def correlated_regrets(game: NormalFormGame, dist: np.ndarray) -> np.ndarray:
    """Each player's gain from the best deviation plan (a replacement for every recommendation)."""
    out = np.empty(game.n_players)
    for i in range(game.n_players):
        n_i = game.shape[i]
        p = np.moveaxis(dist, i, 0).reshape(n_i, -1)
        u = np.moveaxis(np.asarray(game.payoffs[i]), i, 0).reshape(n_i, -1)
        cross = p @ u.T  # cross[rec, dev] = Σ p(rec, rest) u(dev, rest)
        gains = cross - np.diag(cross)[:, None]
        out[i] = float(np.clip(gains.max(axis=1), 0.0, None).sum())
    return out


def correlated_equilibrium(
    game: NormalFormGame, weights: Sequence[float] | None = None
) -> Equilibrium:
    """The correlated equilibrium maximising (weighted) total payoff; one LP."""
    from scipy.optimize import linprog

    entries = game.n_joint_actions * sum(n - 1 for n in game.shape)
    if entries > MAX_CORRELATED_ENTRIES:
        raise InputError(
            f"concept correlated: the LP of a {'x'.join(map(str, game.shape))} game would have "
            f"{entries:.3g} constraint entries (limit {MAX_CORRELATED_ENTRIES:.0e}); "
            "use --concept pure or team"
        )
    w = np.ones(game.n_players) if weights is None else np.asarray(weights, dtype=float)
    payoffs = np.asarray(game.payoffs)
    welfare = np.tensordot(w, payoffs, axes=1).ravel()
    offset = float(payoffs.mean())
    a_ub = _deviation_rows(game)
    res = linprog(
        -(welfare - offset * w.sum()),
        A_ub=a_ub if a_ub.shape[0] else None,
        b_ub=np.zeros(a_ub.shape[0]) if a_ub.shape[0] else None,
        A_eq=np.ones((1, game.n_joint_actions)),
        b_eq=[1.0],
        bounds=(0, None),
        method="highs",
    )
    if res.status != 0:
        raise RunError(f"correlated_equilibrium: the linear program failed: {res.message}")
    p = np.where(res.x > 1e-12, res.x, 0.0)
    dist = (p / p.sum()).reshape(game.shape)
    marginals = tuple(
        dist.sum(axis=tuple(j for j in range(game.n_players) if j != i))
        for i in range(game.n_players)
    )
    expected = np.array([float((dist * payoffs[i]).sum()) for i in range(game.n_players)])
    eq = Equilibrium(
        strategies=marginals,
        payoffs=expected,
        regrets=correlated_regrets(game, dist),
        distribution=dist,
    )
    return eq
