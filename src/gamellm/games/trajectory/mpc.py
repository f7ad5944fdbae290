"""Receding-horizon (MPC) closed loop: re-solve every step from the shifted previous solution."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory.game import TrajectoryGame
from gamellm.games.trajectory.options import SolverOptions
from gamellm.games.trajectory.solver import (
    TrajectoryResult,
    WarmStart,
    shift_warm_start,
    solve_resolved,
)

FloatArray = NDArray[np.float64]


@dataclass
class MPCResult:
    """Executed closed-loop trajectories plus per-step solver statistics."""

    success: bool
    message: str
    steps: int
    players: list[str]
    dt: float
    states: dict[str, FloatArray]  # (steps + 1, 4) executed states
    controls: dict[str, FloatArray]  # (steps, 2) applied controls
    solve_ms: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    step_success: list[bool] = field(default_factory=list)
    max_violation: float = 0.0
    params: dict[str, dict[str, Any]] = field(default_factory=dict)
    wall_s: float = 0.0

    @property
    def rate_hz(self) -> float:
        """Re-solves per second of solver time."""
        total = sum(self.solve_ms) / 1000.0
        return float(len(self.solve_ms) / total) if total > 0 else float("inf")

    def as_trajectory_result(self) -> TrajectoryResult:
        """The executed motion as a TrajectoryResult (for the behaviour summary and plots)."""
        return TrajectoryResult(
            success=self.success,
            status="converged" if self.success else "mpc_step_failed",
            message=self.message,
            outer_iterations=0,
            inner_iterations=int(sum(self.iterations)),
            dynamics_violation=0.0,
            constraint_violation=0.0,
            optimality_violation=self.max_violation,
            solve_ms=float(sum(self.solve_ms)),
            players=list(self.players),
            dt=self.dt,
            states=self.states,
            controls=self.controls,
            costs={},
            params=self.params,
        )


def simulate_mpc(
    game: TrajectoryGame,
    params: Any = None,
    steps: int = 20,
    *,
    options: SolverOptions | None = None,
) -> MPCResult:
    """Run the receding-horizon loop for ``steps`` steps, applying each solution's first control.

    Each re-solve starts from the previous solution shifted by one step (primal and multipliers).
    The game's set-up (`TrajectoryGame.prepare`) runs before the first step; ``solve_ms`` times
    the solves and ``wall_s`` the whole loop.
    A step whose solve fails still applies its best iterate's first control (as a vehicle must
    act), and the failure is reported in ``step_success`` and ``success``.
    """
    started = time.perf_counter()
    full = game.resolve_params(params)
    costs = game.cost_arrays(full)
    opts = options or SolverOptions.from_mapping(game.scenario.solver)
    game.prepare(opts)  # the game's one-off set-up is done before the first step's clock
    x = game.x0.copy()
    exec_x = [x.copy()]
    exec_u = []
    times: list[float] = []
    iters: list[int] = []
    oks: list[bool] = []
    worst = 0.0
    warm: WarmStart | None = None
    message = ""
    for k in range(steps):
        res = solve_resolved(game, full, costs, opts, warm, x0=x)
        times.append(res.solve_ms)
        iters.append(res.inner_iterations)
        oks.append(res.success)
        if res.status == "infeasible_start":
            message = f"step {k}: {res.message}"
            break
        if np.isfinite(res.max_violation):
            worst = max(worst, res.max_violation)
        if not res.success and not message:
            message = f"step {k}: {res.message}"
        u = np.stack([res.controls[p][0] for p in game.players])
        x = game.dynamics.step(x, u, game.dt)
        exec_u.append(u)
        exec_x.append(x.copy())
        warm = shift_warm_start(game, res.warm, 1) if res.warm is not None else None
    X = np.stack(exec_x, axis=1)
    U = np.stack(exec_u, axis=1) if exec_u else np.zeros((game.M, 0, game.nu))
    success = bool(oks) and all(oks) and len(exec_u) == steps
    if success:
        message = f"{steps} receding-horizon steps, every re-solve converged"
    return MPCResult(
        success=success,
        message=message,
        steps=len(exec_u),
        players=list(game.players),
        dt=game.dt,
        states={p: X[i] for i, p in enumerate(game.players)},
        controls={p: U[i] for i, p in enumerate(game.players)},
        solve_ms=times,
        iterations=iters,
        step_success=oks,
        max_violation=worst,
        params=full,
        wall_s=time.perf_counter() - started,
    )
