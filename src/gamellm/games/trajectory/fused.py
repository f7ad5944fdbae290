"""The per-game arguments of the compiled one-call residual and Jacobian.

With ``GAMELLM_JIT=1``, `compiled.evaluate_all` computes the whole residual (unpacking, the
unicycle's Jacobians, stationarity, every constraint family and its penalty force) and
`compiled.jacobian_all` every nonzero of the Jacobian, each in one call instead of one call per
part and family: the Newton iteration of a small game then costs little more than its
factorisation. Their arguments that depend only on the game (which families, where their rows
start, their data) are built here once per KKT pattern.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory.constraints import (
    Bounds,
    Family,
    ObstacleAvoidance,
    PairCollision,
    RoadEdges,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: the widest constraint gradient (a car-car pair: both cars' px, py)
WIDTH = 4
_KINDS: dict[type, int] = {PairCollision: 0, ObstacleAvoidance: 1, RoadEdges: 2, Bounds: 3}


@dataclass(frozen=True)
class FusedFamilies:
    """The constraint families as the fused kernels read them (rows padded to WIDTH)."""

    kinds: IntArray  # (F,) 0 car-car, 1 obstacle, 2 road edges, 3 bounds
    starts: IntArray  # (F + 1,) first row of each family in c_all, then n_con
    widths: IntArray  # (F,) gradient width of each family
    kappas: FloatArray  # (F,)
    deps: IntArray  # (n_con, WIDTH) unknowns each row depends on, 0 where padded
    smooth: int  # the family whose switch is smoothed (the car-car one), -1 if none
    has_hess: NDArray[np.bool_]  # (F,)
    hess: FloatArray  # (n_con, WIDTH, WIDTH) κ-scaled constant Hessians, 0 elsewhere
    pair: tuple[IntArray, IntArray, FloatArray]
    obstacle: tuple[IntArray, FloatArray, FloatArray]
    road: tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]
    bound_source: IntArray  # (F,) 0 state, 1 control (bounds families only)
    bound_component: IntArray
    bound_lo: FloatArray
    bound_hi: FloatArray

    def kernel_arguments(self) -> tuple[object, ...]:
        """The family arguments of `compiled.evaluate_all`, in its order."""
        return (
            self.kinds,
            self.starts,
            self.widths,
            self.kappas,
            self.deps,
            *self.pair,
            *self.obstacle,
            *self.road,
            self.bound_source,
            self.bound_component,
            self.bound_lo,
            self.bound_hi,
        )


def fuse_families(
    families: list[Family], con_slices: list[slice], scaled_hessians: dict[int, FloatArray]
) -> FusedFamilies | None:
    """The families in the fused kernels' form, or None when one of them is of a kind they do
    not know (or a kind other than bounds appears twice): the per-family path then runs."""
    kinds = [_KINDS.get(type(f), -1) for f in families]
    if -1 in kinds or any(kinds.count(k) > 1 for k in (0, 1, 2)):
        return None
    n_con = sum(f.size for f in families)
    count = len(families)
    deps = np.zeros((n_con, WIDTH), dtype=np.int64)
    hess = np.zeros((n_con, WIDTH, WIDTH))
    widths = np.zeros(count, dtype=np.int64)
    has_hess = np.zeros(count, dtype=np.bool_)
    source = np.zeros(count, dtype=np.int64)
    component = np.zeros(count, dtype=np.int64)
    lo, hi = np.zeros(count), np.zeros(count)
    empty_i, empty_f = np.zeros(0, dtype=np.int64), np.zeros(0)
    pair: tuple[IntArray, IntArray, FloatArray] = (empty_i, empty_i, empty_f)
    obstacle: tuple[IntArray, FloatArray, FloatArray] = (empty_i, np.zeros((0, 2)), empty_f)
    flat = np.zeros(1)
    road = (flat, flat, flat, flat, empty_f)
    smooth = -1
    for number, (fam, sl) in enumerate(zip(families, con_slices, strict=True)):
        width = fam.deps.shape[1]
        widths[number] = width
        deps[sl, :width] = fam.deps
        if number in scaled_hessians:
            has_hess[number] = True
            hess[sl, :width, :width] = scaled_hessians[number]
        if isinstance(fam, PairCollision):
            pair = (_ints(fam.pi), _ints(fam.pj), _floats(fam.R[:, 0]))
            smooth = number
        elif isinstance(fam, ObstacleAvoidance):
            obstacle = (_ints(fam.player), _floats(fam.centre), _floats(fam.R[:, 0]))
        elif isinstance(fam, RoadEdges):
            (lo_xs, lo_ys), (hi_xs, hi_ys) = fam.lower, fam.upper
            road = tuple(_floats(a) for a in (lo_xs, lo_ys, hi_xs, hi_ys, fam.r[:, 0]))  # type: ignore[assignment]
        elif isinstance(fam, Bounds):
            source[number] = 0 if fam.source == "x" else 1
            component[number] = fam.component
            lo[number], hi[number] = fam.lo, fam.hi
    starts = np.array([sl.start for sl in con_slices] + [n_con], dtype=np.int64)
    return FusedFamilies(
        kinds=np.array(kinds, dtype=np.int64),
        starts=starts,
        widths=widths,
        kappas=np.array([f.kappa for f in families], dtype=float),
        deps=deps,
        smooth=smooth,
        has_hess=has_hess,
        hess=hess,
        pair=pair,
        obstacle=obstacle,
        road=road,
        bound_source=source,
        bound_component=component,
        bound_lo=lo,
        bound_hi=hi,
    )


def _ints(values: object) -> IntArray:
    return np.ascontiguousarray(values, dtype=np.int64)


def _floats(values: object) -> FloatArray:
    return np.ascontiguousarray(values, dtype=np.float64)
