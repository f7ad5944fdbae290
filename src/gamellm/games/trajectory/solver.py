"""ALGAMES-style solver: augmented-Lagrangian outer loop, Newton on the stacked KKT residual.

Outer loop (at most ``max_outer``): solve the KKT system of every player's augmented Lagrangian
for fixed (λ, ρ), then λ ← clamp(λ + ρc, 0, 1e7), ρ ← min(10ρ, 1e7) from ρ = 1. Inner loop (at
most ``max_inner``): Newton steps on the residual with the Jacobian assembled sparsely
(`kkt.py`) and factorised as a band matrix (LAPACK dgbsv) or by SuperLU, primal regularisation
growing with the inner iteration, backtracking line search on the mean absolute residual that
refuses steps moving one car through another. Converged when the dynamics, constraint and
optimality violations are all below ``tol`` (1e-3). A failed attempt is retried from a cold start
with the options in ``retries``. Failure is a result with success=False and a message, never an
exception; only invalid inputs raise `InputError`. Set GAMELLM_TRAJ_DEBUG=1 to trace iterations.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory import compiled
from gamellm.games.trajectory.constraints import PairCollision
from gamellm.games.trajectory.dynamics import Unicycle
from gamellm.games.trajectory.game import CostArrays, TrajectoryGame
from gamellm.games.trajectory.options import SolverOptions
from gamellm.games.trajectory.pairs import (
    MAX_WIDENINGS,
    clearance_violation,
    near_pairs,
    violated_pairs,
)
from gamellm.games.trajectory.validate import check_between_knots, check_initial_state

FloatArray = NDArray[np.float64]

_DEBUG = bool(os.environ.get("GAMELLM_TRAJ_DEBUG"))
LAMBDA_MAX = 1e7
RHO_MAX = 1e7


@dataclass
class WarmStart:
    """Primal-dual point to start from: unknown vector, constraint multipliers, penalty."""

    w: FloatArray
    lam: FloatArray
    rho: float
    #: the car pairs the multipliers ``lam`` belong to (None: every pair, in order)
    pairs: tuple[tuple[int, int], ...] | None = None


@dataclass
class TrajectoryResult:
    """Outcome of one solve, in the spirit of scipy's OptimizeResult."""

    success: bool
    status: str
    message: str
    outer_iterations: int
    inner_iterations: int  # Newton iterations, summed over all attempts
    dynamics_violation: float
    constraint_violation: float
    optimality_violation: float
    solve_ms: float
    players: list[str]
    dt: float
    states: dict[str, FloatArray]
    controls: dict[str, FloatArray]
    costs: dict[str, float]
    between_knots: dict[str, Any] = field(default_factory=dict)
    warm: WarmStart | None = None
    params: dict[str, dict[str, Any]] = field(default_factory=dict)
    attempts: int = 1  # solver attempts run (fallbacks after a failed first attempt)
    #: car pairs held apart by constraints when some were left out (`pairs.py`), else None
    pairs_kept: int | None = None

    @property
    def max_violation(self) -> float:
        """Largest of the dynamics, constraint and optimality violations."""
        return float(
            max(self.dynamics_violation, self.constraint_violation, self.optimality_violation)
        )

    @property
    def iterations(self) -> int:
        """Total Newton (inner) iterations."""
        return self.inner_iterations

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary including the trajectories."""
        return {
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "outer_iterations": self.outer_iterations,
            "inner_iterations": self.inner_iterations,
            "iterations": self.inner_iterations,
            "attempts": self.attempts,
            "dynamics_violation": self.dynamics_violation,
            "constraint_violation": self.constraint_violation,
            "optimality_violation": self.optimality_violation,
            "max_violation": self.max_violation,
            "solve_ms": self.solve_ms,
            "costs": dict(self.costs),
            "between_knots": self.between_knots,
            "pairs_kept": self.pairs_kept,
            "trajectories": {
                name: {
                    "t": [round(k * self.dt, 10) for k in range(self.states[name].shape[0])],
                    "states": self.states[name].tolist(),
                    "controls": self.controls[name].tolist(),
                }
                for name in self.players
            },
        }


def cold_start(game: TrajectoryGame, x0: FloatArray, costs: CostArrays | None = None) -> FloatArray:
    """Initial guess: each car steers smoothly to its target lane and speed, braking behind
    a slower car in its way; zero multipliers.

    A constant-speed guess lets a faster car run *through* a slower one in the same lane (the
    collision is only imposed at knots), and Newton then converges to that crossed order. The
    follower therefore brakes just enough to reach its leader's speed before the gap closes, and
    drifts towards its own target lane (so an overtake starts from a lane change, not a tunnel).
    """
    M, T, dt = game.M, game.T, game.dt
    slo, shi = game.scenario.control_bounds[game.dynamics.control_names[0]]
    lo, hi = game.scenario.control_bounds[game.dynamics.control_names[1]]
    y_goal = (x0[:, 1] if costs is None else costs.x_goal[:, 1]).tolist()
    v_goal = (x0[:, 3] if costs is None else costs.x_goal[:, 3]).tolist()
    radii = game.radii.tolist()
    if isinstance(game.dynamics, Unicycle) and compiled.enabled():
        states, controls = compiled.kernels().cold_start(
            np.ascontiguousarray(x0, dtype=float),
            np.asarray(y_goal, dtype=float),
            np.asarray(v_goal, dtype=float),
            np.asarray(radii, dtype=float),
            float(dt), int(T), float(slo), float(shi), float(lo), float(hi),
        )  # fmt: skip
        return game.pack(states, controls)
    # plain floats: M cars over T steps is a few hundred scalar updates, far cheaper than
    # numpy calls on tiny arrays (this guess is written for the unicycle's state layout)
    state = [list(map(float, row)) for row in x0]
    controls = np.zeros((M, T, game.nu))
    states = np.empty((M, game.N, game.nx))
    states[:, 0] = x0
    for t in range(T):
        steer = [0.0] * M
        accel = [0.0] * M
        for i in range(M):
            px, py, th, v = state[i]
            wanted = min(max(3.0 * (y_goal[i] - py), -0.25), 0.25)
            steer[i] = min(max((wanted - th) / (4.0 * dt), slo), shi)
            a = min(max(v_goal[i] - v, -1.0), 1.0)
            for j in range(M):
                qx, qy, _, w = state[j]
                reach = radii[i] + radii[j]
                if j != i and qx > px and abs(qy - py) < reach and v > w:
                    gap = max(qx - px - 1.25 * reach, 1e-3)
                    a = min(a, -((v - w) ** 2) / (2.0 * gap))
            accel[i] = max(min(max(a, lo), hi), -v / dt)  # never reverse
        for i in range(M):
            px, py, th, v = state[i]
            w_, a_ = steer[i], accel[i]
            # the unicycle's RK4 step in closed form (see dynamics.Unicycle)
            s1, s2 = v + 0.5 * dt * a_, v + dt * a_
            p1, p2 = th + 0.5 * dt * w_, th + dt * w_
            state[i] = [
                px + dt / 6.0 * (v * math.cos(th) + 4.0 * s1 * math.cos(p1) + s2 * math.cos(p2)),
                py + dt / 6.0 * (v * math.sin(th) + 4.0 * s1 * math.sin(p1) + s2 * math.sin(p2)),
                p2,
                s2,
            ]
            controls[i, t, 0] = w_
            controls[i, t, 1] = a_
            states[i, t + 1] = state[i]
    if not isinstance(game.dynamics, Unicycle):
        states = game.rollout(x0, controls)
    return game.pack(states, controls)


def shift_warm_start(game: TrajectoryGame, warm: WarmStart, steps: int = 1) -> WarmStart:
    """Receding-horizon warm start: drop the first ``steps`` blocks, repeat the last one.

    The repeated tail keeps the last control and extrapolates the state through the dynamics;
    constraint multipliers are shifted along their knot axis the same way.
    """
    if steps <= 0:
        return warm
    steps = min(steps, game.T - 1)
    T = game.T
    own = game.with_pairs(warm.pairs)  # the game the multipliers belong to
    X, U, NU = game.unpack(warm.w, game.x0)
    U = np.concatenate([U[:, steps:], np.repeat(U[:, -1:], steps, axis=1)], axis=1)
    NU = np.concatenate([NU[:, steps:], np.repeat(NU[:, -1:], steps, axis=1)], axis=1)
    Xs = np.concatenate([X[:, steps:], np.repeat(X[:, -1:], steps, axis=1)], axis=1)
    for k in range(game.N - steps, game.N):  # extrapolate the tail with the last control
        Xs[:, k] = game.dynamics.step(Xs[:, k - 1], U[:, k - 1], game.dt)
    lam_parts = []
    for fam, sl in zip(own.families, own.con_slices, strict=True):
        lam_f = warm.lam[sl].reshape(fam.groups, T)
        lam_parts.append(
            np.concatenate(
                [lam_f[:, steps:], np.repeat(lam_f[:, -1:], steps, axis=1)], axis=1
            ).ravel()
        )
    lam = np.concatenate(lam_parts) if lam_parts else np.zeros(0)
    return WarmStart(game.pack(Xs, U, NU), lam, warm.rho, warm.pairs)


def _as_warm(game: TrajectoryGame, warm_start: Any) -> WarmStart | None:
    """The warm start given (a result or a `WarmStart`), checked against ``game``'s size."""
    if warm_start is None:
        return None
    if isinstance(warm_start, TrajectoryResult):
        warm_start = warm_start.warm
        if warm_start is None:
            return None
    if isinstance(warm_start, WarmStart):
        own = game.with_pairs(warm_start.pairs)
        if warm_start.w.shape != (game.n,) or warm_start.lam.shape != (own.n_con,):
            raise ValueError("warm start does not match this game's size")
        return warm_start
    raise TypeError("warm_start must be a TrajectoryResult, a WarmStart or None")


def _warm_for(game: TrajectoryGame, warm: WarmStart | None) -> WarmStart | None:
    """``warm`` with its multipliers carried over to ``game``'s car pairs: a pair both know
    keeps its multipliers, a new pair starts at zero; the other families are the same."""
    if warm is None or warm.pairs == game.pair_subset:
        return warm
    source = game.with_pairs(warm.pairs)
    old_pairs = game.pairs if warm.pairs is None else warm.pairs
    new_pairs = game.pairs if game.pair_subset is None else game.pair_subset
    old_by_name = {
        fam.name: (fam, warm.lam[sl])
        for fam, sl in zip(source.families, source.con_slices, strict=True)
    }
    parts = []
    for fam in game.families:
        old_fam, old = old_by_name.get(fam.name, (None, np.zeros(fam.size)))
        if not isinstance(fam, PairCollision) or not isinstance(old_fam, PairCollision):
            parts.append(old if old.size == fam.size else np.zeros(fam.size))
            continue
        old_rows = old.reshape(-1, game.T)
        where = {pair: k for k, pair in enumerate(old_pairs)}
        rows = np.zeros((fam.groups, game.T))
        for k, pair in enumerate(new_pairs):
            if pair in where:
                rows[k] = old_rows[where[pair]]
        parts.append(rows.ravel())
    lam = np.concatenate(parts) if parts else np.zeros(0)
    return WarmStart(warm.w, lam, warm.rho, game.pair_subset)


def solve_game(
    game: TrajectoryGame,
    params: Any = None,
    warm_start: Any = None,
    *,
    x0: FloatArray | None = None,
    options: SolverOptions | None = None,
) -> TrajectoryResult:
    """Solve the open-loop generalized Nash equilibrium for parameters θ (validated here).

    ``params``: None (scenario values), partial overrides or complete parameters
    {player: {field: value}}; ``warm_start``: a previous result or `WarmStart`; ``x0``: initial
    states (M, 4) overriding the scenario's (receding horizon).
    """
    start = time.perf_counter()
    full_params = game.resolve_params(params)
    costs = game.cost_arrays(full_params)
    opts = options or SolverOptions.from_mapping(game.scenario.solver)
    return solve_resolved(game, full_params, costs, opts, warm_start, x0=x0, start=start)


def solve_resolved(
    game: TrajectoryGame,
    full_params: dict[str, Any],
    costs: CostArrays,
    opts: SolverOptions,
    warm_start: Any = None,
    *,
    x0: FloatArray | None = None,
    start: float | None = None,
) -> TrajectoryResult:
    """`solve_game` for parameters already validated (`game.resolve_params`) and turned into
    ``costs``: a receding-horizon loop validates once, not at every step. ``start`` is when
    the solve began, for `TrajectoryResult.solve_ms`."""
    if start is None:
        start = time.perf_counter()
    compiled.refresh()
    x0_arr = game.x0 if x0 is None else np.asarray(x0, dtype=float).reshape(game.M, game.nx)
    warm = _as_warm(game, warm_start)
    if game.prunes_pairs(opts):
        return _solve_near_pairs(game, full_params, costs, opts, warm, x0_arr, start)
    return _solve_fixed_pairs(game, full_params, costs, opts, _warm_for(game, warm), x0_arr, start)


def _solve_near_pairs(
    game: TrajectoryGame,
    full_params: dict[str, Any],
    costs: CostArrays,
    opts: SolverOptions,
    warm: WarmStart | None,
    x0_arr: FloatArray,
    start: float,
) -> TrajectoryResult:
    """Solve with car-car constraints on the pairs that come near, widened until the
    solution violates none of the pairs left out (`pairs.py`)."""
    # without a warm start, every round starts from the one cold start (the same guess that
    # `_attempt` would compute for each, with zero multipliers and ρ₀)
    cold: FloatArray | None = None
    if warm is None:
        cold = cold_start(game, x0_arr, costs)
        guess = game.unpack(cold, x0_arr)[0]
    else:
        guess = game.unpack(warm.w, x0_arr)[0]
    margin = opts.pair_margin
    kept = near_pairs(game, guess, margin)
    if warm is not None and warm.pairs is not None:
        kept = tuple(sorted(set(kept) | set(warm.pairs)))
    newton = 0
    for widening in range(MAX_WIDENINGS + 1):
        sub = game.with_pairs(kept)
        if cold is None:
            sub_warm = _warm_for(sub, warm)
        else:
            sub_warm = WarmStart(cold, np.zeros(sub.n_con), opts.rho0, sub.pair_subset)
        res = _solve_fixed_pairs(sub, full_params, costs, opts, sub_warm, x0_arr, start)
        newton += res.inner_iterations
        if res.status == "infeasible_start" or res.warm is None:
            return res
        X = np.stack([res.states[name] for name in game.players])
        bad = violated_pairs(game, X, kept, opts.tol, res.between_knots)
        if not bad or len(kept) == len(game.pairs):
            break
        margin *= 2.0
        grown = set(kept) | set(bad) | set(near_pairs(game, X, margin))
        kept = tuple(game.pairs) if widening == MAX_WIDENINGS - 1 else tuple(sorted(grown))
    left_out = tuple(sorted(set(game.pairs) - set(kept)))
    con = max(res.constraint_violation, clearance_violation(game, X, left_out))
    message = res.message
    if left_out:
        message += f" (car-car constraints on {len(kept)} of {len(game.pairs)} pairs)"
    return replace(
        res,
        message=message,
        inner_iterations=newton,
        constraint_violation=con,
        solve_ms=(time.perf_counter() - start) * 1000.0,
        pairs_kept=len(kept),
    )


def _solve_fixed_pairs(
    game: TrajectoryGame,
    full_params: dict[str, Any],
    costs: CostArrays,
    opts: SolverOptions,
    warm: WarmStart | None,
    x0_arr: FloatArray,
    start: float,
) -> TrajectoryResult:
    """The augmented-Lagrangian solve of ``game`` with its own car pairs, and its fallbacks."""
    problem = check_initial_state(game, x0_arr, opts.tol)
    if problem:
        U = np.zeros((game.M, game.T, game.nu))
        X = game.rollout(x0_arr, U)
        return _result(
            game,
            costs,
            full_params,
            X,
            U,
            False,
            "infeasible_start",
            f"initial state violates a constraint: {problem}",
            0,
            0,
            np.inf,
            np.inf,
            np.inf,
            start,
            None,
            opts,
            check=False,
        )
    attempts = 1 + len(opts.retries)
    best: _Attempt | None = None
    newton_total = 0
    for k in range(attempts):
        if k == 0:
            got = _attempt(game, costs, x0_arr, opts, warm)
        else:  # a fallback starts cold with different globalisation
            changes: dict[str, Any] = dict(opts.retries[k - 1])
            got = _attempt(game, costs, x0_arr, replace(opts, retries=(), **changes), None)
        got.number = k
        newton_total += got.inner
        if best is None or got.success or got.score < best.score:
            best = got
        if got.success:
            break
    assert best is not None
    message = best.message
    tried = min(attempts, (best.number + 1) if best.success else attempts)
    if best.number > 0:
        retry = dict(opts.retries[best.number - 1])
        message += f" (attempt {best.number + 1} of {attempts}: {retry})"
    return _result(
        game,
        costs,
        full_params,
        best.ev.X,
        best.ev.U,
        best.success,
        best.status,
        message,
        best.outer,
        newton_total,
        best.dyn,
        best.con,
        best.opt,
        start,
        best.warm,
        opts,
        check=True,
        attempts=tried,
    )


@dataclass
class _Attempt:
    """One run of the augmented-Lagrangian loop from one starting point and option set."""

    ev: Any
    success: bool
    status: str
    message: str
    outer: int
    inner: int
    dyn: float
    con: float
    opt: float
    warm: WarmStart
    number: int = 0

    @property
    def score(self) -> float:
        return max(self.dyn, self.con, self.opt)


def _attempt(
    game: TrajectoryGame,
    costs: CostArrays,
    x0_arr: FloatArray,
    opts: SolverOptions,
    warm: WarmStart | None,
) -> _Attempt:
    if warm is None:
        w = cold_start(game, x0_arr, costs)
        lam = np.zeros(game.n_con)
        rho = opts.rho0
    else:
        w, lam, rho = warm.w.copy(), warm.lam.copy(), opts.rho0
    pattern = game.pattern
    outer = inner_total = 0
    status, message = "max_iterations", ""
    eps = opts.smoothing0
    in_one_call = pattern.compiled_loop(opts) and not _DEBUG
    # the compiled loop evaluates where it starts itself (None: not evaluated yet)
    ev = None if in_one_call else pattern.evaluate(w, x0_arr, costs, lam, rho, eps)
    for outer in range(1, opts.max_outer + 1):
        tol_inner = max(opts.tol, opts.inner_tol0 * 0.1 ** (outer - 1))
        if in_one_call:  # the same loop, compiled (kkt.KKTPattern.newton_loop)
            ev, w, steps, failed = pattern.newton_loop(
                w, x0_arr, costs, lam, rho, eps, opts, tol_inner
            )
        else:
            assert ev is not None
            ev, w, steps, failed = _newton_loop(
                pattern, game, ev, w, x0_arr, costs, lam, rho, eps, opts, tol_inner
            )
        inner_total += steps
        if failed:
            status = "numerical_failure"
            message = "the Newton system was singular or produced NaN"
            break
        dyn_v, con_v, opt_v = _violations(ev, game)
        if _DEBUG:
            print(f"outer {outer} rho {rho:.0e} {inner_total} {dyn_v:.1e} {con_v:.1e} {opt_v:.1e}")
        if dyn_v < opts.tol and con_v < opts.tol and opt_v < opts.tol:
            status = "converged"
            break
        lam = np.minimum(np.maximum(lam + rho * ev.c_all, 0.0), LAMBDA_MAX)
        rho = min(rho * opts.rho_growth, RHO_MAX)
        eps *= opts.smoothing_decay
        ev = None if in_one_call else pattern.evaluate(w, x0_arr, costs, lam, rho, eps)
    if ev is None:
        ev = pattern.evaluate(w, x0_arr, costs, lam, rho, eps)
    dyn_v, con_v, opt_v = _violations(ev, game)
    success = status == "converged"
    if status == "max_iterations":
        message = (
            f"not converged after {outer} outer / {inner_total} Newton iterations: dynamics "
            f"{dyn_v:.2e}, constraints {con_v:.2e}, optimality {opt_v:.2e} (tolerance {opts.tol:g})"
        )
        if con_v >= opts.tol:
            message += "; the constraints may be infeasible for this set-up"
    elif success:
        message = f"converged in {outer} outer / {inner_total} Newton iterations"
    return _Attempt(
        ev,
        success,
        status,
        message,
        outer,
        inner_total,
        dyn_v,
        con_v,
        opt_v,
        WarmStart(w, lam, rho, game.pair_subset),
    )


def _newton_loop(
    pattern: Any,
    game: TrajectoryGame,
    ev: Any,
    w: FloatArray,
    x0: FloatArray,
    costs: CostArrays,
    lam: FloatArray,
    rho: float,
    eps: float,
    opts: SolverOptions,
    tol_inner: float,
) -> tuple[Any, FloatArray, int, bool]:
    """One outer iteration's Newton steps for fixed (λ, ρ): until stationary to ``tol_inner``,
    stalled, or out of steps. Returns the evaluation reached, its unknowns, the steps taken and
    whether the Newton system failed (singular or not finite)."""
    merits: list[float] = []
    steps = 0
    for inner in range(opts.max_inner):
        merits.append(ev.merit)
        window = opts.stall_window
        if len(merits) > window and merits[-1] > (1.0 - opts.stall_decrease) * merits[-1 - window]:
            break  # stalled: update the multipliers instead of crawling
        if _stationary_enough(ev, game, tol_inner):
            break
        reg = opts.reg0 * opts.reg_growth**inner
        step = _newton_step(pattern, ev, w, x0, costs, lam, rho, reg, opts)
        steps += 1
        if step is None:  # singular, or not finite (checked by _newton_step)
            return ev, w, steps, True
        ev, w = _line_search(pattern, ev, w, step, x0, costs, lam, rho, eps, opts)
        if _DEBUG:
            print(f"   inner {inner} merit {ev.merit:.3e} active {int(ev.active.sum())}")
    return ev, w, steps, False


def _newton_step(
    pattern: Any,
    ev: Any,
    w: FloatArray,
    x0: FloatArray,
    costs: CostArrays,
    lam: FloatArray,
    rho: float,
    reg: float,
    opts: SolverOptions,
) -> FloatArray | None:
    """Newton direction; re-solved with the constraints a full step would newly activate.

    The augmented Lagrangian is blind to inactive constraints, so a plain Newton step can jump
    far past a bound or into another car, and backtracking then crawls. Adding the predicted
    active set to the model (at most ``active_predictions`` times) fixes that at the cost of one
    more factorisation on the iterations where the active set grows.
    """
    active = ev.active
    rhs = -ev.residual
    step = None
    for _ in range(opts.active_predictions + 1):
        data = pattern.jacobian(ev, costs, rho, reg, active=active)
        try:
            step = pattern.solve(data, rhs, opts.linear_solver)
        except np.linalg.LinAlgError:  # exactly singular factor
            return None
        if not np.all(np.isfinite(step)):
            return None
        if opts.active_predictions == 0:
            break
        predicted = (pattern.linear_shift(ev, step, rho) > 0.0).astype(float)
        if np.array_equal(predicted, active):
            break
        active = predicted
        # linearised penalty of the model-active set: (s + ρκ∇cᵀΔ)κ∇c where s = λ + ρκc;
        # the residual already holds s·κ∇c for today's active set, so correct the difference
        correction = np.where(active > 0.0, ev.shifted, 0.0) - ev.lam_hat
        rhs = -ev.residual - pattern.penalty_force(ev, correction)
    return step


def _line_search(
    pattern: Any,
    ev: Any,
    w: FloatArray,
    step: FloatArray,
    x0: FloatArray,
    costs: CostArrays,
    lam: FloatArray,
    rho: float,
    eps: float,
    opts: SolverOptions,
) -> tuple[Any, FloatArray]:
    """Backtracking on the mean absolute residual; takes the last finite trial if none decreases."""
    merit0 = ev.merit
    alpha = 1.0
    best = (ev, w)
    for _ in range(opts.max_backtracks):
        w_trial = w + alpha * step
        trial = pattern.evaluate(w_trial, x0, costs, lam, rho, eps)
        if _passes_through(pattern.families[0], ev.X, trial.X):
            alpha *= 0.5
            continue
        merit = trial.merit
        if np.isfinite(merit):
            best = (trial, w_trial)
            if merit <= (1.0 - opts.armijo * alpha) * merit0:
                if _DEBUG:
                    print(f"      alpha {alpha:.3g}")
                return trial, w_trial
        alpha *= 0.5
    return best


def _passes_through(fam: Any, X_old: FloatArray, X_new: FloatArray) -> bool:
    """True if a step moves one car *through* another: at some knot the two overlap laterally
    before and after, yet their longitudinal order flips. Overtaking needs a lateral move first;
    the augmented Lagrangian alone would happily tunnel (cheap at small ρ, then locked in).
    ``fam`` is the first constraint family, the car–car one when there are several cars."""
    if not isinstance(fam, PairCollision):
        return False
    if compiled.enabled():
        return bool(compiled.kernels().passes_through(X_old, X_new, fam.pi, fam.pj, fam.R[:, 0]))
    reach = fam.R  # (P, 1)
    dx_old = X_old[fam.pi, 1:, 0] - X_old[fam.pj, 1:, 0]
    dx_new = X_new[fam.pi, 1:, 0] - X_new[fam.pj, 1:, 0]
    dy_old = np.abs(X_old[fam.pi, 1:, 1] - X_old[fam.pj, 1:, 1])
    dy_new = np.abs(X_new[fam.pi, 1:, 1] - X_new[fam.pj, 1:, 1])
    flip = (dx_old * dx_new < 0) & (dy_old < reach) & (dy_new < reach)
    return bool(flip.any())


def _stationary_enough(ev: Any, game: TrajectoryGame, tol: float) -> bool:
    return float(np.abs(ev.residual).max()) < tol


def _violations(ev: Any, game: TrajectoryGame) -> tuple[float, float, float]:
    if compiled.enabled():
        found: tuple[float, float, float] = compiled.kernels().violations(
            ev.dyn, ev.c_all, game.kappa, ev.residual, game.primal_index
        )
        return found
    dyn = float(np.abs(ev.dyn).max())
    con = float(max((ev.c_all / game.kappa).max(initial=0.0), 0.0))
    opt = float(np.abs(ev.residual[game.primal_mask]).max())
    return dyn, con, opt


def _result(
    game: TrajectoryGame,
    costs: CostArrays,
    params: dict[str, Any],
    X: FloatArray,
    U: FloatArray,
    success: bool,
    status: str,
    message: str,
    outer: int,
    inner: int,
    dyn_v: float,
    con_v: float,
    opt_v: float,
    start: float,
    warm: WarmStart | None,
    opts: SolverOptions,
    *,
    check: bool,
    attempts: int = 1,
) -> TrajectoryResult:
    between: dict[str, Any] = {}
    if check:
        between = check_between_knots(game, X, U, opts.between_knot_substeps, opts.between_knot_tol)
        if success and between["collisions"]:
            first = between["collisions"][0]
            success = False
            status = "collision_between_knots"
            message = (
                f"constraints hold at the knots but {first['players'][0]} and "
                f"{first['players'][1]} "
                f"overlap by {first['overlap']:.3f} m between knots at t = {first['t']:.2f} s"
            )
    J = game.player_costs(costs, X, U)
    result = TrajectoryResult(
        success=success,
        status=status,
        message=message,
        outer_iterations=outer,
        inner_iterations=inner,
        dynamics_violation=float(dyn_v),
        constraint_violation=float(con_v),
        optimality_violation=float(opt_v),
        solve_ms=(time.perf_counter() - start) * 1000.0,
        players=list(game.players),
        dt=game.dt,
        states={name: X[i].copy() for i, name in enumerate(game.players)},
        controls={name: U[i].copy() for i, name in enumerate(game.players)},
        costs={name: float(J[i]) for i, name in enumerate(game.players)},
        between_knots=between,
        warm=warm,
        params=params,
        attempts=attempts,
    )
    return result


__all__ = [
    "TrajectoryResult",
    "WarmStart",
    "shift_warm_start",
    "solve_game",
]
