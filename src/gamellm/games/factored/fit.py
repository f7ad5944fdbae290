"""Between joint tables and factored games: expand, factor exactly, or fit by least squares.

`fit_factored` projects any value table on the functions `constant + sum_i f_i(a_i) + sum over
edges f_ij(a_i, a_j)` (least squares, every joint action weighted the same). On a full product
grid with uniform weights the ANOVA components (grand mean, main effects, two-way interactions)
are orthogonal, so the projection is their sum over the listed pairs: means along axes, no
linear system. `factor_normal_form` is the exact case: it succeeds only when that projection
reproduces the table, i.e. the game has no interaction of three or more players.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.factored.elimination import team_optimum
from gamellm.games.factored.game import Edge, FactoredGame
from gamellm.games.normal_form import NormalFormGame
from gamellm.games.normal_form.validation import first_bad_index, float_array


def to_normal_form(game: FactoredGame, *, max_cells: int = 10**6) -> NormalFormGame:
    """The game as a `NormalFormGame` in which every player's payoff is the team value.

    Builds the joint table, so `InputError` when it has more than `max_cells` joint actions.
    """
    table = game.table(max_cells=max_cells)
    payoffs = np.broadcast_to(table, (game.n_players, *table.shape))
    return NormalFormGame(game.players, game.actions, payoffs, name=game.name)


@dataclass(frozen=True, eq=False)
class FactoredFit:
    """A least-squares factored game of a value table and how well it fits.

    `residual_rms` and `residual_max` are over all joint actions; `r2` is the share of the
    table's variance the fit explains (1.0 for a constant table).
    """

    game: FactoredGame
    residual_rms: float
    residual_max: float
    r2: float


def _edges(edges: Sequence[Sequence[int]] | None, n: int) -> list[Edge]:
    """Validate a list of pairs (either order) into sorted `(i, j)`, `i < j`, no duplicates."""
    if edges is None:
        return list(itertools.combinations(range(n), 2))
    if isinstance(edges, str | bytes) or not isinstance(edges, Sequence):
        raise InputError("edges: expected a list of player-index pairs")
    out: list[Edge] = []
    for k, e in enumerate(edges):
        if (
            isinstance(e, str | bytes)
            or not isinstance(e, Sequence)
            or len(e) != 2
            or any(isinstance(v, bool) or not isinstance(v, int | np.integer) for v in e)
        ):
            raise InputError(f"edges[{k}]: expected a pair of player indices, got {e!r}")
        i, j = sorted((int(e[0]), int(e[1])))
        if i == j:
            raise InputError(f"edges[{k}]: a pair needs two different players, got {e!r}")
        if i < 0 or j >= n:
            raise InputError(f"edges[{k}]: player index out of range 0..{n - 1}, got {e!r}")
        if (i, j) in out:
            raise InputError(f"edges[{k}]: the pair ({i}, {j}) is given twice")
        out.append((i, j))
    return sorted(out)


def _table(table: Any) -> NDArray[np.float64]:
    arr = float_array("table", table)
    if arr.ndim < 2:
        raise InputError(f"table: expected one axis per player (at least 2), got shape {arr.shape}")
    if arr.size == 0:
        raise InputError(f"table: empty (shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        idx = first_bad_index(arr)
        raise InputError(f"table[{']['.join(map(str, idx))}]: not a finite number ({arr[idx]})")
    return arr


def _anova(
    table: NDArray[np.float64], edges: Sequence[Edge]
) -> tuple[float, list[NDArray[np.float64]], dict[Edge, NDArray[np.float64]]]:
    """Grand mean, main effects and the two-way interactions of `edges` (uniform weights)."""
    n = table.ndim
    mean = float(table.mean())
    main = [table.mean(axis=tuple(k for k in range(n) if k != i)) - mean for i in range(n)]
    pairs = {}
    for i, j in edges:
        cell = table.mean(axis=tuple(k for k in range(n) if k not in (i, j)))
        pairs[(i, j)] = cell - main[i][:, None] - main[j][None, :] - mean
    return mean, main, pairs


def fit_factored(
    table: Any,
    edges: Sequence[Sequence[int]] | None = None,
    players: Sequence[str] | None = None,
    actions: Sequence[Sequence[str]] | None = None,
) -> FactoredFit:
    """The least-squares factored game of an N-dim value table, over `edges` (None: all pairs).

    The grand mean goes into the first player's unary term, so the fitted game's values are
    the projection itself. Labels default to `P1, P2, ...` and `a1, a2, ...`.
    """
    arr = _table(table)
    n = arr.ndim
    pairs_e = _edges(edges, n)
    if players is None:
        players = [f"P{i + 1}" for i in range(n)]
    if actions is None:
        actions = [[f"a{k + 1}" for k in range(m)] for m in arr.shape]
    if len(players) != n:
        raise InputError(f"players: expected {n} names (one per table axis), got {len(players)}")
    if len(actions) != n or any(len(a) != m for a, m in zip(actions, arr.shape, strict=False)):
        raise InputError(
            f"actions: expected action lists of lengths {arr.shape} (the table's shape), got "
            f"{tuple(len(a) for a in actions)}"
        )
    mean, main, pairs = _anova(arr, pairs_e)
    unary = [m.copy() for m in main]
    unary[0] = unary[0] + mean
    game = FactoredGame(players, actions, unary, pairs)
    residual = arr - game.table(max_cells=arr.size)
    ss_res = float(np.sum(residual**2))
    ss_tot = float(np.sum((arr - mean) ** 2))
    # A constant table (up to round-off) is fitted exactly by its mean.
    flat = ss_tot <= (1e-12 * max(1.0, float(np.abs(arr).max()))) ** 2 * arr.size
    r2 = 1.0 if flat else 1.0 - ss_res / ss_tot
    return FactoredFit(
        game=game,
        residual_rms=float(np.sqrt(ss_res / arr.size)),
        residual_max=float(np.abs(residual).max()),
        r2=r2,
    )


def factoring_regret(table: Any, fit: FactoredFit | FactoredGame) -> float:
    """What playing the fitted game's optimum loses on the true table: `max - table[opt]` (>= 0).

    The optimum is `team_optimum(fit.game)` (deterministic tie-break).
    """
    arr = _table(table)
    game = fit.game if isinstance(fit, FactoredFit) else fit
    if arr.shape != game.sizes:
        raise InputError(f"table: shape {arr.shape} differs from the fitted game's {game.sizes}")
    best = team_optimum(game).profile
    return max(0.0, float(arr.max() - arr[best]))


def factor_normal_form(
    nfg: NormalFormGame, edges: Sequence[Sequence[int]] | None = None, *, tol: float = 1e-9
) -> FactoredGame:
    """The exact `FactoredGame` of a common-interest normal-form game, or `InputError`.

    Every player's payoffs must be the same table, and that table must be unary + pairwise over
    `edges` (None: all pairs; then pairs whose interaction is zero within tolerance are left
    out). `tol` is relative to `max(1, max |payoff|)`.
    """
    atol = tol * nfg.payoff_scale
    base = nfg.payoffs[0]
    for i in range(1, nfg.n_players):
        diff = np.abs(nfg.payoffs[i] - base)
        if diff.max() > atol:
            idx = tuple(int(k) for k in np.unravel_index(int(np.argmax(diff)), diff.shape))
            raise InputError(
                "players' payoffs differ: a factored team game has one common value "
                f"({nfg.players[0]} and {nfg.players[i]} differ by {diff.max():.6g} at "
                f"{nfg.joint_labels(idx)})"
            )
    fit = fit_factored(base, edges, nfg.players, nfg.actions)
    if fit.residual_max > atol:
        residual = np.abs(base - fit.game.table(max_cells=base.size))
        idx = tuple(int(k) for k in np.unravel_index(int(np.argmax(residual)), residual.shape))
        beyond = (
            "higher-order interactions (of three or more players) are present"
            if edges is None
            else "higher-order interactions (or pairs outside edges) are present"
        )
        raise InputError(
            f"the payoff table is not unary + pairwise: largest residual {fit.residual_max:.6g} "
            f"at {nfg.joint_labels(idx)}; {beyond}"
        )
    game = fit.game
    if edges is None:
        kept = {e: p for e, p in game.pairwise.items() if np.abs(p).max() > atol}
        game = FactoredGame(game.players, game.actions, game.unary, kept, name=nfg.name)
    else:
        game = FactoredGame(game.players, game.actions, game.unary, game.pairwise, name=nfg.name)
    return game
