"""The team optimum of a `FactoredGame` by exact variable elimination (max-sum).

Players are eliminated one at a time in a min-fill order (ties: fewest neighbours, then lowest
index). Eliminating a player sums the terms that involve it into one table over it and its
current neighbours and maximises it out, which leaves a new term over the neighbours (who then
all interact). The largest such table has `prod` of the sizes of a player and its neighbours at
elimination: `A^(w + 1)` with `w` the induced width of the order, 1 on a tree or forest and
`N - 1` on a complete graph. Back-substitution in reverse order then reads off an optimal
profile. The result is exact on every graph; only the cost depends on the graph.

Beside each maximum the elimination counts the profiles that reach it, so the number of optimal
profiles comes for free, and a random tie-break can pick each optimal profile with the same
probability (each choice weighted by how many optimal completions it has).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.factored.game import FactoredGame

TIE_RTOL = 1e-12  # values within TIE_RTOL * game.scale of the maximum are ties
METHOD = "variable-elimination"


@dataclass(frozen=True)
class EliminationOrder:
    """An elimination order and its cost: induced width and largest intermediate table."""

    order: tuple[int, ...]
    induced_width: int
    largest_factor: int  # cells of the largest table built while eliminating


@dataclass(frozen=True)
class FactoredSolution:
    """An optimal joint action of a `FactoredGame` and how it was found.

    `tied` is the number of optimal profiles (ties within 1e-12 of the value scale), counted
    exactly during the elimination.
    """

    profile: tuple[int, ...]
    joint: dict[str, str]
    value: float
    induced_width: int
    method: str = METHOD
    tied: int = 1
    elimination_order: tuple[int, ...] = ()
    largest_factor: int = 0


def elimination_order(game: FactoredGame) -> EliminationOrder:
    """The min-fill elimination order of the interaction graph (ties: min degree, then index).

    Cheap (graph only, no scores): call it to see what `team_optimum` will cost before solving.
    """
    n = game.n_players
    sizes = game.sizes
    adj: list[set[int]] = [set(game.neighbours(i)) for i in range(n)]
    left = set(range(n))
    order: list[int] = []
    width = 0
    largest = 0
    while left:
        best: tuple[int, int, int] | None = None
        for v in sorted(left):
            nbrs = sorted(adj[v])
            fill = sum(
                1
                for a in range(len(nbrs))
                for b in range(a + 1, len(nbrs))
                if nbrs[b] not in adj[nbrs[a]]
            )
            key = (fill, len(nbrs), v)
            if best is None or key < best:
                best = key
        assert best is not None
        v = best[2]
        nbrs = sorted(adj[v])
        width = max(width, len(nbrs))
        largest = max(largest, sizes[v] * math.prod(sizes[u] for u in nbrs))
        for a in nbrs:
            adj[a].discard(v)
            adj[a].update(u for u in nbrs if u != a)
        adj[v] = set()
        left.remove(v)
        order.append(v)
    return EliminationOrder(tuple(order), width, largest)


@dataclass
class _Factor:
    scope: tuple[int, ...]  # sorted player indices, one axis each
    values: NDArray[np.float64]
    counts: np.ndarray | None  # optimal completions behind each entry; None: all ones


def _expand(f: _Factor, scope: Sequence[int], arr: np.ndarray) -> np.ndarray:
    """`arr` (over `f.scope`) reshaped to broadcast over the sorted `scope`."""
    shape = [arr.shape[f.scope.index(v)] if v in f.scope else 1 for v in scope]
    return arr.reshape(shape)


def _count_dtype(game: FactoredGame) -> type:
    # A count never exceeds the number of joint actions; past int64, Python ints.
    return np.int64 if game.cells < 2**62 else object


def _eliminate(
    v: int, bucket: list[_Factor], sizes: Sequence[int], tol: float, cdt: type
) -> _Factor:
    """Sum the terms that involve player v and maximise v out, counting the ties."""
    scope = tuple(sorted({u for f in bucket for u in f.scope}))
    values = np.zeros(tuple(sizes[u] for u in scope))
    for f in bucket:
        values += _expand(f, scope, f.values)
    axis = scope.index(v)
    best = values.max(axis=axis, keepdims=True)
    tied = values >= best - tol
    with_counts = [f for f in bucket if f.counts is not None]
    if with_counts:
        counts: np.ndarray = np.ones(values.shape, dtype=cdt)
        for f in with_counts:
            assert f.counts is not None
            counts = counts * _expand(f, scope, f.counts)
        message_counts: np.ndarray | None = np.where(tied, counts, 0).sum(axis=axis)
    else:
        n_tied = tied.sum(axis=axis)
        message_counts = n_tied.astype(cdt) if n_tied.max() > 1 else None
    return _Factor(tuple(u for u in scope if u != v), best.squeeze(axis=axis), message_counts)


def team_optimum(
    game: FactoredGame,
    *,
    max_factor_cells: int = 10**7,
    rng: np.random.Generator | None = None,
) -> FactoredSolution:
    """An optimal joint action (maximal team value) by exact variable elimination.

    Ties: with `rng=None` the lowest action index wins at every back-substitution step, so the
    answer is deterministic; with an `rng` every optimal profile is equally likely. Raises
    `InputError` when the order's largest table would exceed `max_factor_cells`.
    """
    plan = elimination_order(game)
    if plan.largest_factor > max_factor_cells:
        raise InputError(
            f"team_optimum: the interaction graph has induced width {plan.induced_width} "
            f"(min-fill order), so variable elimination needs a table of {plan.largest_factor} "
            f"cells, over max_factor_cells={max_factor_cells}"
        )
    tol = TIE_RTOL * game.scale
    sizes = game.sizes
    cdt = _count_dtype(game)
    pending = [_Factor(scope, arr, None) for scope, arr in game.iter_terms()]
    buckets: list[tuple[int, list[_Factor]]] = []
    n_optimal = 1
    for v in plan.order:
        bucket = [f for f in pending if v in f.scope]
        pending = [f for f in pending if v not in f.scope]
        message = _eliminate(v, bucket, sizes, tol, cdt)
        buckets.append((v, bucket))
        if message.scope:
            pending.append(message)
        elif message.counts is not None:
            n_optimal *= int(message.counts)

    profile = [0] * game.n_players
    for v, bucket in reversed(buckets):
        vec = np.zeros(sizes[v])
        for f in bucket:
            vec += f.values[tuple(slice(None) if u == v else profile[u] for u in f.scope)]
        ties = np.flatnonzero(vec >= vec.max() - tol)
        if rng is None or len(ties) == 1:
            profile[v] = int(ties[0])
            continue
        # Weight each tied action by its optimal completions: every optimum equally likely.
        weights = np.ones(len(ties))
        for f in bucket:
            if f.counts is not None:
                where = tuple(slice(None) if u == v else profile[u] for u in f.scope)
                weights *= np.array([float(c) for c in f.counts[where][ties]])
        profile[v] = int(rng.choice(ties, p=weights / weights.sum()))
    return FactoredSolution(
        profile=tuple(profile),
        joint=game.joint_labels(profile),
        value=game.value(profile),
        induced_width=plan.induced_width,
        method=METHOD,
        tied=n_optimal,
        elimination_order=plan.order,
        largest_factor=plan.largest_factor,
    )
