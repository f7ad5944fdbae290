"""Options of the trajectory-game solver: tolerances, iteration limits, globalisation, fallbacks."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import Field, create_model

from gamellm.typed import Number, Strict, Whole, parse


@dataclass(frozen=True)
class Range:
    """The values a numeric solver option may take (`low` < value, or <= with `low_closed`)."""

    low: float
    high: float = math.inf
    low_closed: bool = False
    high_closed: bool = False

    def holds(self, value: float) -> bool:
        above = value >= self.low if self.low_closed else value > self.low
        below = value <= self.high if self.high_closed else value < self.high
        return above and below

    def words(self) -> str:
        left = "[" if self.low_closed else "("
        right = "]" if self.high_closed else ")"
        high = "inf" if math.isinf(self.high) else f"{self.high:g}"
        return f"{left}{self.low:g}, {high}{right}"


POSITIVE = Range(0.0)
AT_LEAST_ZERO = Range(0.0, low_closed=True)
AT_LEAST_ONE = Range(1.0, low_closed=True)
ABOVE_ONE = Range(1.0)
FRACTION = Range(0.0, 1.0)
#: what each option a scenario may set can be (integers are whole numbers within the range)
OPTION_RANGES: dict[str, Range] = {
    "tol": POSITIVE,
    "max_outer": AT_LEAST_ONE,
    "max_inner": AT_LEAST_ONE,
    "rho0": POSITIVE,
    "rho_growth": ABOVE_ONE,
    "reg0": POSITIVE,
    "reg_growth": AT_LEAST_ONE,
    "max_backtracks": AT_LEAST_ZERO,
    "active_predictions": AT_LEAST_ZERO,
    "smoothing0": AT_LEAST_ZERO,
    "smoothing_decay": Range(0.0, 1.0, high_closed=True),
    "armijo": FRACTION,
    "stall_window": AT_LEAST_ONE,
    "stall_decrease": FRACTION,
    "inner_tol0": POSITIVE,
    "between_knot_substeps": AT_LEAST_ONE,
    "between_knot_tol": AT_LEAST_ZERO,
    "prune_pairs_from": AT_LEAST_ZERO,
    "pair_margin": POSITIVE,
}


@dataclass(frozen=True)
class SolverOptions:
    """Tolerances and iteration limits (ALGAMES's scheme; 40 inner iterations instead of 20)."""

    tol: float = 1e-3
    max_outer: int = 7
    max_inner: int = 40
    rho0: float = 1.0
    rho_growth: float = 10.0
    reg0: float = 1e-4
    reg_growth: float = 1.6
    max_backtracks: int = 12
    #: re-solve the Newton system up to this many times with the constraints a full step would
    #: switch on (primal-dual active-set prediction); off by default, it did not pay off here
    active_predictions: int = 0
    smoothing0: float = 0.0  # ε of the smoothed penalty switch at the first outer iteration
    smoothing_decay: float = 0.1
    #: option overrides tried in turn, each from a cold start, when an attempt fails
    retries: tuple[tuple[tuple[str, float], ...], ...] = (
        (("smoothing0", 0.1), ("stall_window", 1000)),
        (("smoothing0", 0.3), ("stall_window", 1000)),
    )
    #: "auto" (banded LU while the band is narrow, SuperLU past it: many cars), "banded"
    #: (LAPACK's banded LU) or "splu" (SuperLU on the CSC matrix)
    linear_solver: str = "auto"
    armijo: float = 1e-4
    #: the inner loop stops early when the merit fell by less than stall_decrease (relative)
    #: over the last stall_window Newton steps
    stall_window: int = 12
    stall_decrease: float = 0.01
    #: inner-loop residual tolerance at the first outer iteration, ×0.1 per outer, ≥ tol
    inner_tol0: float = 1e-3
    between_knot_substeps: int = 10
    between_knot_tol: float = 5e-3  # metres of overlap tolerated between knots
    #: from this many cars on, car-car constraints are kept only for pairs that come near
    #: (`pairs.py`); 0 keeps every pair always
    prune_pairs_from: int = 6
    #: a pair is kept when the boxes the two sweep over the starting trajectory, widened by this
    #: many times each car's radius, overlap (doubled each time the solution proves it small)
    pair_margin: float = 1.0

    @classmethod
    def scenario_fields(cls) -> dict[str, int | float]:
        """The options a scenario's ``solver`` section may set (the numeric ones), with their
        defaults; `OPTION_RANGES` says what each may be."""
        defaults = cls()
        return {
            k: v
            for k in cls.__dataclass_fields__
            if isinstance(v := getattr(defaults, k), int | float) and not isinstance(v, bool)
        }

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any] | None) -> SolverOptions:
        """Options from a scenario's ``solver`` section (unknown keys are an InputError)."""
        if not data:
            return cls()
        chosen = parse(SolverFile, dict(data), "solver").model_dump(exclude_unset=True)
        return cls(**chosen)


SOLVER_DESCRIPTIONS: dict[str, str] = {
    "tol": "Tolerance on the dynamics, constraint and optimality residuals.",
    "max_outer": "Most outer (augmented Lagrangian) iterations.",
    "max_inner": "Most Newton steps per outer iteration.",
    "rho0": "Penalty weight at the first outer iteration.",
    "rho_growth": "Factor the penalty weight grows by at each outer iteration.",
    "reg0": "Regularisation of the Newton system at the first inner step.",
    "reg_growth": "Factor the regularisation grows by at each inner step.",
    "max_backtracks": "Most line-search halvings of a Newton step.",
    "active_predictions": "Re-solves of the Newton system with the constraints a full step "
    "would switch on (0, the default, turns this off).",
    "smoothing0": "Smoothing of the penalty switch at the first outer iteration (0, the "
    "default: none).",
    "smoothing_decay": "Factor the smoothing shrinks by at each outer iteration.",
    "armijo": "Sufficient-decrease constant of the line search.",
    "stall_window": "Newton steps over which the inner loop looks for progress.",
    "stall_decrease": "Relative merit decrease below which the inner loop counts as stalled.",
    "inner_tol0": "Inner-loop residual tolerance at the first outer iteration (times 0.1 per "
    "outer iteration, never below tol).",
    "between_knot_substeps": "Points per step of the fine re-integration that checks for "
    "overlaps between knots.",
    "between_knot_tol": "Metres of overlap tolerated between knots.",
    "prune_pairs_from": "From this many cars on, car-car constraints are imposed only on the "
    "pairs that come near; every pair left out is checked on the solution (0: every pair, "
    "always).",
    "pair_margin": "A pair of cars is constrained when the boxes they sweep over the starting "
    "trajectory, widened by this many times each car's radius, overlap; doubled while the "
    "solution violates a pair left out.",
}


def _option_field(name: str, default: int | float) -> Any:
    allowed = OPTION_RANGES[name]
    limits: dict[str, float] = {("ge" if allowed.low_closed else "gt"): allowed.low}
    if math.isfinite(allowed.high):
        limits["le" if allowed.high_closed else "lt"] = allowed.high
    kind = Whole if isinstance(default, int) else Number
    text = f"{SOLVER_DESCRIPTIONS[name]} In {allowed.words()}."
    return (kind, Field(default=default, description=text, **limits))  # type: ignore[call-overload]


SolverFile: type[Strict] = create_model(
    "SolverFile",
    __base__=Strict,
    __doc__="Options of the trajectory-game solver; an option left out keeps its default.",
    **{name: _option_field(name, value) for name, value in SolverOptions.scenario_fields().items()},
)
"""The ``solver:`` section of a scenario: the numeric `SolverOptions`, each in its range."""
