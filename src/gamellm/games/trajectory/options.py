"""Options of the trajectory-game solver: tolerances, iteration limits, globalisation, fallbacks."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from gamellm.errors import InputError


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
        defaults; each must be a positive number."""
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
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not np.isfinite(value)
                or value <= 0
            ):
                raise InputError(f"solver.{key}: expected a positive number, got {value!r}")
        typed = {
            k: (int(v) if isinstance(getattr(defaults, k), int) else float(v))
            for k, v in data.items()
        }
        return cls(**cast(dict[str, Any], typed))
