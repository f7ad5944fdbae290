"""Car-car constraints only between pairs of cars that come near, validated on the solution.

M cars have M(M−1)/2 pairs, each constrained at every knot: 120 pairs × 40 knots for 16 cars,
many of them cars that stay lanes apart all the way. The solver therefore keeps a pair only
when the boxes that the two cars sweep over the starting trajectory (the cold start or the warm
start), widened by ``pair_margin`` times each car's radius, overlap (a sweep and prune), and
solves that smaller game. The solution is then checked against every pair left out, at the
knots and between them: a pair left out that it violates joins the kept ones, the margin
doubles, and the game is solved again from the same start. A pair left out and satisfied has a
zero multiplier, so the answer is an equilibrium of the whole game. After ``MAX_WIDENINGS``
rounds every pair is kept.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from gamellm.games.trajectory.layout import GameLayout

FloatArray = NDArray[np.float64]
Pair = tuple[int, int]

#: rounds of widening before every pair is kept
MAX_WIDENINGS = 3


def near_pairs(game: GameLayout, X: FloatArray, margin: float) -> tuple[Pair, ...]:
    """The pairs (i < j) whose swept boxes overlap: each car's box holds its centre over every
    knot of the states X (M, N, 4), widened by ``margin`` times its radius on each side.

    A sweep and prune: the boxes sorted by their left end, each compared only with the boxes
    that start before it ends; a pair whose boxes overlap along the road is kept when they
    also overlap across it."""
    widen = margin * game.radii
    left = X[:, :, 0].min(axis=1) - widen
    right = X[:, :, 0].max(axis=1) + widen
    low = X[:, :, 1].min(axis=1) - widen
    high = X[:, :, 1].max(axis=1) + widen
    order = np.argsort(left, kind="stable").tolist()
    kept: set[Pair] = set()
    for rank, i in enumerate(order):
        for j in order[rank + 1 :]:
            if left[j] > right[i]:
                break  # boxes further on start even later
            if low[i] <= high[j] and low[j] <= high[i]:
                kept.add((min(i, j), max(i, j)))
    return tuple(sorted(kept))


def violated_pairs(
    game: GameLayout,
    X: FloatArray,
    kept: tuple[Pair, ...],
    tol: float,
    between_knots: dict[str, object],
) -> tuple[Pair, ...]:
    """The pairs left out of ``kept`` that the states X violate: closer than their combined
    radius (less ``tol``) at a knot, or overlapping between knots (the between-knot check)."""
    kept_set = set(kept)
    dx = X[game.pair_i, 1:, 0] - X[game.pair_j, 1:, 0]
    dy = X[game.pair_i, 1:, 1] - X[game.pair_j, 1:, 1]
    closest = np.sqrt(dx * dx + dy * dy).min(axis=1)
    bad = {
        pair
        for pair, d, reach in zip(game.pairs, closest, game.pair_reach, strict=True)
        if pair not in kept_set and d < reach - tol
    }
    names = {name: i for i, name in enumerate(game.players)}
    collisions = between_knots.get("collisions", [])
    assert isinstance(collisions, list)
    for hit in collisions:
        first, second = hit["players"]
        if first in names and second in names:
            pair = (min(names[first], names[second]), max(names[first], names[second]))
            if pair not in kept_set:
                bad.add(pair)
    return tuple(sorted(bad))


def clearance_violation(game: GameLayout, X: FloatArray, left_out: tuple[Pair, ...]) -> float:
    """The largest car-car constraint value (R² − ‖Δp‖²)/(2R) over the pairs left out and the
    knots 1..N−1, in the units the solver reports violations in (0 when none is positive)."""
    if not left_out:
        return 0.0
    pi = np.array([p[0] for p in left_out])
    pj = np.array([p[1] for p in left_out])
    reach = (game.radii[pi] + game.radii[pj])[:, None]
    dx = X[pi, 1:, 0] - X[pj, 1:, 0]
    dy = X[pi, 1:, 1] - X[pj, 1:, 1]
    values = (reach * reach - dx * dx - dy * dy) / (2.0 * reach)
    return max(float(values.max()), 0.0)
