"""Pure Nash equilibria of a `FactoredGame`: joint actions no single player can improve alone.

Every player's payoff is the team value, so a player's best unilateral change only moves its own
unary term and the pairwise terms of its neighbours: `deviation_gains` and `is_pure_equilibrium`
cost `N * A` term look-ups. Listing all equilibria is a brute-force pass over the joint table
(vectorised, one `max` per player axis), so it is bounded by `max_cells`. The team optimum is
always one of them; in a common-interest game there may be many worse ones (coordination traps).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from gamellm.games.factored.game import FactoredGame

DEFAULT_TOL = 1e-9


def _action_values(game: FactoredGame, idx: tuple[int, ...], i: int) -> NDArray[np.float64]:
    """Team value of each action of player i, the others keeping `idx` (up to a constant)."""
    vec = np.array(game.unary[i], dtype=float)
    for (a, b), p in game.pairwise.items():
        if a == i:
            vec += p[:, idx[b]]
        elif b == i:
            vec += p[idx[a], :]
    return vec


def deviation_gains(game: FactoredGame, profile: Sequence[int]) -> dict[str, float]:
    """Each player's best gain in team value from changing only its own action (>= 0)."""
    idx = game.check_profile(profile)
    out = {}
    for i, p in enumerate(game.players):
        vec = _action_values(game, idx, i)
        out[p] = max(0.0, float(vec.max() - vec[idx[i]]))
    return out


def is_pure_equilibrium(
    game: FactoredGame, profile: Sequence[int], tol: float = DEFAULT_TOL
) -> bool:
    """True when no player gains more than `tol` (absolute) by a unilateral change."""
    return all(g <= tol for g in deviation_gains(game, profile).values())


def pure_equilibria(
    game: FactoredGame, *, max_cells: int = 10**6, tol: float = DEFAULT_TOL
) -> list[tuple[int, ...]]:
    """Every pure Nash equilibrium, in lexicographic order, by a pass over the joint table.

    A joint action counts when no player gains more than `tol` (absolute) by a unilateral
    change, as in `is_pure_equilibrium`. `InputError` when the table exceeds `max_cells`.
    """
    table = game.table(max_cells=max_cells)
    mask = np.ones(table.shape, dtype=bool)
    for i in range(game.n_players):
        mask &= table >= table.max(axis=i, keepdims=True) - tol
    return [tuple(int(a) for a in row) for row in np.argwhere(mask)]
