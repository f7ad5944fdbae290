"""Options of the trajectory-game solver: tolerances, iteration limits, globalisation, fallbacks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

from gamellm.errors import InputError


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
    linear_solver: str = "banded"  # or "splu" (SuperLU on the CSC matrix)
    armijo: float = 1e-4
    #: the inner loop stops early when the merit fell by less than stall_decrease (relative)
    #: over the last stall_window Newton steps
    stall_window: int = 12
    stall_decrease: float = 0.01
    #: inner-loop residual tolerance at the first outer iteration, ×0.1 per outer, ≥ tol
    inner_tol0: float = 1e-3
    between_knot_substeps: int = 10
    between_knot_tol: float = 5e-3  # metres of overlap tolerated between knots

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
    def from_mapping(cls, data: dict[str, Any] | None) -> SolverOptions:
        """Options from a scenario's ``solver`` section (unknown keys are an InputError)."""
        if not data:
            return cls()
        defaults = cls()
        known = cls.scenario_fields()
        for key, value in data.items():
            if key not in known:
                raise InputError(
                    f"solver.{key}: unknown solver option (known: {', '.join(sorted(known))})"
                )
            whole = isinstance(known[key], int)
            wanted = "a whole number" if whole else "a number"
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"solver.{key}: expected {wanted}, got {value!r}")
            if whole and isinstance(value, float) and not value.is_integer():
                raise InputError(f"solver.{key}: expected {wanted}, got {value!r}")
            allowed = OPTION_RANGES[key]
            if not whole and abs(value) > 1e300:
                raise InputError(f"solver.{key}: too large for a float")
            if not allowed.holds(value):
                raise InputError(f"solver.{key}: must be in {allowed.words()}, got {value!r}")
        typed = {
            k: (int(v) if isinstance(getattr(defaults, k), int) else float(v))
            for k, v in data.items()
        }
        return cls(**cast(dict[str, Any], typed))
