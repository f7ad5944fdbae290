"""Pure-strategy solutions for any number of players, vectorised over the payoff array.

A joint action is a pure Nash equilibrium when every player's payoff there equals the maximum
along that player's own axis (its best-response value against the others' actions). One pass of
`max(axis=i)` per player finds all of them at once, which is what makes 10^6 joint actions cheap.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games.equilibria.result import Equilibrium
from gamellm.games.normal_form import NormalFormGame


def default_tolerance(game: NormalFormGame) -> float:
    """Ties are payoffs within 1e-12 of each other, relative to the payoff scale."""
    return 1e-12 * game.payoff_scale


def pure_equilibria_at(game: NormalFormGame, indices: np.ndarray) -> list[Equilibrium]:
    """Equilibrium objects for joint actions `indices` (k, N), with exact payoffs and regrets.

    Regrets come from each player's row of deviations at those joint actions only (one fancy
    index per player), so a few solutions of a 10^6-entry game cost microseconds.
    """
    indices = np.asarray(indices, dtype=np.int64).reshape(-1, game.n_players)
    if len(indices) == 0:
        return []
    cols = [indices[:, j] for j in range(game.n_players)]
    where: tuple[Any, ...] = (slice(None), *cols)
    payoffs = game.payoffs[where]  # (N, k)
    regrets = np.empty_like(payoffs)
    for i, n_actions in enumerate(game.shape):
        where = tuple(
            np.arange(n_actions)[None, :] if j == i else cols[j][:, None]
            for j in range(game.n_players)
        )
        regrets[i] = np.maximum(game.payoffs[i][where].max(axis=1) - payoffs[i], 0.0)
    return [
        Equilibrium(
            strategies=game.pure_profile(idx),
            payoffs=payoffs[:, k].copy(),
            regrets=regrets[:, k].copy(),
        )
        for k, idx in enumerate(indices.tolist())
    ]


def pure_nash_indices(game: NormalFormGame, tol: float | None = None) -> np.ndarray:
    """All pure Nash equilibria as an `(k, N)` array of action indices, in lexicographic order."""
    tol = default_tolerance(game) if tol is None else float(tol)
    mask = np.ones(game.shape, dtype=bool)
    scratch = np.empty(game.shape, dtype=bool)
    for i in range(game.n_players):
        u = game.payoffs[i]
        best = u.max(axis=i, keepdims=True)
        if tol > 0:
            best = best - tol
        np.greater_equal(u, best, out=scratch)
        mask &= scratch
    return np.argwhere(mask)


def pure_nash(game: NormalFormGame, tol: float | None = None) -> list[Equilibrium]:
    """Every pure Nash equilibrium (regrets are exact: at most `tol`, normally 0)."""
    return pure_equilibria_at(game, pure_nash_indices(game, tol))


def team_weights(game: NormalFormGame, weights: Sequence[float] | None) -> np.ndarray:
    """Validate per-player weights of the team objective (default: all ones, the total payoff)."""
    if weights is None:
        return np.ones(game.n_players)
    w = np.asarray(weights, dtype=float)
    if w.shape != (game.n_players,):
        raise InputError(
            f"weights: expected {game.n_players} numbers (one per player), got {w.size}"
        )
    if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
        raise InputError("weights: expected finite, non-negative numbers, not all zero")
    return w


def team_values(game: NormalFormGame, weights: Sequence[float] | None = None) -> np.ndarray:
    """The team objective at every joint action: the weighted sum of the players' payoffs."""
    if weights is None:
        return np.asarray(game.payoffs.sum(axis=0), dtype=float)
    return np.asarray(np.tensordot(team_weights(game, weights), game.payoffs, axes=1), dtype=float)


def team_optimum_indices(
    game: NormalFormGame, weights: Sequence[float] | None = None, tol: float | None = None
) -> np.ndarray:
    """All joint actions maximising the team objective, `(k, N)`, lexicographic order."""
    values = team_values(game, weights)
    tol = default_tolerance(game) * game.n_players if tol is None else float(tol)
    return np.argwhere(values >= values.max() - tol)


def team_optimum(
    game: NormalFormGame, weights: Sequence[float] | None = None, tol: float | None = None
) -> list[Equilibrium]:
    """Every joint action maximising the (weighted) total payoff — the paper's cooperative case.

    Each comes with its Nash regrets, which tell whether a player would gain by deviating.
    """
    return pure_equilibria_at(game, team_optimum_indices(game, weights, tol))
