"""The stacked KKT residual of all players and its sparse Jacobian.

Player i's Lagrangian is L_i = J_i(x^i, u^i) + P(X; λ, ρ) + ν_iᵀ D_i, where D_i stacks its
dynamics x_{t+1} − f(x_t, u_t) and P is the augmented-Lagrangian term of the shared inequality
constraints, P = Σ_j [max(0, λ_j + ρ c_j)² − λ_j²] / (2ρ), with one multiplier per constraint
shared by the players it involves (ALGAMES's choice). The residual stacks, for every player,
∇_{x^i, u^i} L_i and D_i. Its Jacobian has a fixed sparsity pattern, computed once in
`KKTPattern`; each Newton step fills the nonzeros with one vectorised pass and `np.bincount`
(no Python loop over knots); the time-major layout makes the matrix banded, so `solve` factorises
it with LAPACK's banded LU (O(n·b²), b ≈ 15 for two cars) or, on request, SuperLU on the CSC
matrix — never a dense solve. The penalty weight κ of each family scales its constraints, and a
smoothing ε > 0 can replace the max(0, ·) switch of the car–car constraints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, partial
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory import compiled, lapack
from gamellm.games.trajectory.constraints import Family, PairCollision
from gamellm.games.trajectory.dynamics import Unicycle
from gamellm.games.trajectory.fused import FusedFamilies, fuse_families
from gamellm.games.trajectory.layout import CostArrays, GameLayout

FloatArray = NDArray[np.float64]
LINEAR_SOLVERS = ("auto", "banded", "splu")
#: "auto" factorises with the banded LU up to this lower bandwidth (6M + 3: 14 cars), with SuperLU
#: past it: the band's cost grows with its width squared, while the car-car coupling stays
#: sparse inside it
BANDED_MAX_KL = 90

if TYPE_CHECKING:  # SciPy's sparse matrices are imported where they are used: the banded path
    import scipy.sparse  # (every game up to 14 cars) never needs them


@dataclass
class Evaluation:
    """Everything one residual evaluation computed, reused to build the Jacobian."""

    residual: FloatArray
    X: FloatArray
    U: FloatArray
    NU: FloatArray
    A: FloatArray
    B: FloatArray
    dyn: FloatArray  # (M, T, 4) dynamics defects
    given_cons: list[tuple[FloatArray, FloatArray, FloatArray | None]] | None
    c_all: FloatArray
    lam_hat: FloatArray
    active: FloatArray
    shifted: FloatArray  # λ + ρκc: the penalty acts where positive
    #: every family's κ-scaled gradients padded to 4 wide and the unknowns they act on (the
    #: fused compiled path; None on the per-family paths)
    grads: FloatArray | None = None
    deps: NDArray[np.int64] | None = None
    #: builds `cons` on first use where the evaluation did not (the fused path)
    cons_views: Callable[[], list[tuple[FloatArray, FloatArray, FloatArray | None]]] | None = None

    @cached_property
    def cons(self) -> list[tuple[FloatArray, FloatArray, FloatArray | None]]:
        """Each family's κ-scaled values, gradients and Hessian (None for linear families)."""
        if self.given_cons is not None:
            return self.given_cons
        assert self.cons_views is not None
        return self.cons_views()

    @cached_property
    def merit(self) -> float:
        """Mean absolute residual (ALGAMES's line-search merit)."""
        return float(np.abs(self.residual).mean())


class KKTPattern:
    """Fixed sparsity pattern of the KKT Jacobian and the map from entry groups to CSC slots."""

    def __init__(self, layout: GameLayout, families: list[Family], con_slices: list[slice]) -> None:
        self.layout = layout
        self.families = families
        self.con_slices = con_slices
        self.kappa = np.concatenate([np.full(f.size, f.kappa) for f in families])
        g = layout
        M, T, nx = g.M, g.T, g.nx
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []

        def add(r: np.ndarray, c: np.ndarray, symmetric: bool = False) -> None:
            r, c = np.broadcast_arrays(r, c)
            rows.append(r.ravel())
            cols.append(c.ravel())
            if symmetric:
                rows.append(c.ravel())
                cols.append(r.ravel())

        self.primal_idx = np.concatenate([g.idx_x[:, 1:].ravel(), g.idx_u.ravel()])
        add(self.primal_idx, self.primal_idx)  # cost Hessian diagonal + regularisation
        add(g.idx_nu.ravel(), g.idx_nu.ravel())  # dual regularisation
        add(g.idx_nu, g.idx_x[:, 1:], symmetric=True)  # ∂D/∂x_{t+1} = I
        add(g.idx_nu[:, 1:, :, None], g.idx_x[:, 1:-1, None, :], symmetric=True)  # −A_t, t ≥ 1
        add(g.idx_nu[:, :, :, None], g.idx_u[:, :, None, :], symmetric=True)  # −B_t
        y_idx = np.concatenate([g.idx_x[:, :-1], g.idx_u], axis=-1)  # (M, T, 6): (x_t, u_t)
        hr = np.broadcast_to(y_idx[:, :, :, None], (M, T, nx + g.nu, nx + g.nu))
        hc = np.broadcast_to(y_idx[:, :, None, :], (M, T, nx + g.nu, nx + g.nu))
        self.hess_keep = ((hr >= 0) & (hc >= 0)).ravel()
        add(hr.ravel()[self.hess_keep], hc.ravel()[self.hess_keep])  # −Σ ν ∇²f
        for fam in self.families:
            d = fam.deps
            add(d[:, :, None], d[:, None, :])  # constraint curvature ρ g gᵀ + λ̂ ∇²c
        all_r = np.concatenate(rows)
        all_c = np.concatenate(cols)
        n = g.n
        lin = all_c.astype(np.int64) * n + all_r
        uniq, inverse = np.unique(lin, return_inverse=True)
        self.inverse = inverse
        self.nnz = uniq.size
        self.indices = (uniq % n).astype(np.int32)
        col_of = uniq // n
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(col_of, minlength=n))]).astype(
            np.int32
        )
        self.smooth_slice = next(
            (
                sl
                for f, sl in zip(self.families, self.con_slices, strict=True)
                if f.name == "collision"
            ),
            slice(0, 0),
        )
        #: κ times the constant Hessian of each family that has one (the fused compiled path)
        self._scaled_hessians: dict[int, FloatArray] = {}
        X0 = np.zeros((M, g.N, nx))
        U0 = np.zeros((M, T, g.nu))
        for number, fam in enumerate(self.families):
            hess = fam.evaluate(X0, U0)[2]
            if hess is not None:
                self._scaled_hessians[number] = fam.kappa * hess
        # where each part of the Jacobian's entries starts in `inverse` (see `jacobian`)
        sizes = [r.size for r in rows]
        self.part_offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.n_dyn_I = g.idx_nu.size
        self.all_deps = np.concatenate([fam.deps.ravel() for fam in self.families])
        self.constant_parts = [
            np.full(g.idx_nu.size, -1e-10),  # dual regularisation
            np.ones(2 * self.n_dyn_I),  # ∂D/∂x_{t+1} = I and its transpose
        ]
        self.n_entries = all_r.size
        # band storage for LAPACK's banded LU (dgbsv): row kl + ku + i − j of column j
        rows_nz = self.indices.astype(np.int64)
        cols_nz = col_of.astype(np.int64)
        self.kl = int((rows_nz - cols_nz).max(initial=0))
        self.ku = int((cols_nz - rows_nz).max(initial=0))
        self.band_rows = 2 * self.kl + self.ku + 1
        #: where each nonzero goes in LAPACK's band storage, column-major (band_rows, n)
        self.band_flat = cols_nz * self.band_rows + (self.kl + self.ku + rows_nz - cols_nz)
        #: the same for each entry of the Jacobian before duplicates are summed (compiled path)
        self.band_entry = self.band_flat[inverse]
        self._regs: dict[tuple[float, float, int], FloatArray] = {}

    # ------------------------------------------------------------------------------ residual
    def evaluate(
        self,
        w: FloatArray,
        x0: FloatArray,
        costs: CostArrays,
        lam: FloatArray,
        rho: float,
        smoothing: float = 0.0,
    ) -> Evaluation:
        """Residual of every player's stationarity plus the dynamics at unknowns w.

        ``smoothing`` ε > 0 replaces max(0, s) in the penalty gradient by ½(s + √(s² + ε²)), so
        that Newton does not stall on the kink where a constraint switches on (ε → 0 over the
        outer iterations recovers the exact augmented Lagrangian)."""
        g = self.layout
        if compiled.enabled() and self.fused is not None:
            return self._evaluate_fused(w, x0, costs, lam, rho, smoothing, self.fused)
        X, U, NU = g.unpack(w, x0)
        F, A, B = g.dynamics.jacobians(X[:, :-1], U, g.dt)
        dyn = X[:, 1:] - F
        e = X[:, 1:] - costs.x_goal[:, None, :]
        gx = costs.q[:, None, :] * e
        gx[:, -1] = costs.qf * e[:, -1]
        gx += NU
        gx[:, :-1] -= (A[:, 1:] * NU[:, 1:, :, None]).sum(axis=-2)
        gu = costs.r[:, None, :] * U - (B * NU[:, :, :, None]).sum(axis=-2)
        res = np.zeros(g.n)
        res[g.idx_x[:, 1:]] = gx
        res[g.idx_u] = gu
        cons = []
        c_parts = []
        for fam in self.families:
            c, grad, hess = fam.evaluate(X, U)
            k = fam.kappa
            cons.append((k * c, k * grad, None if hess is None else k * hess))
            c_parts.append(cons[-1][0])
        c_all = np.concatenate(c_parts)  # scaled: κ·c
        shifted = lam + rho * c_all
        lam_hat = np.maximum(shifted, 0.0)
        active = (shifted > 0.0).astype(float)
        if smoothing > 0.0:  # smoothed switch on the car-car constraints only
            sl = self.smooth_slice
            s_c = shifted[sl]
            root = np.sqrt(s_c * s_c + smoothing * smoothing)
            lam_hat[sl] = 0.5 * (s_c + root)
            active[sl] = 0.5 * (1.0 + s_c / root)  # d lam_hat / d shifted, in (0, 1)
        weights = [
            (lam_hat[sl, None] * grad).ravel()
            for (_, grad, _), sl in zip(cons, self.con_slices, strict=True)
        ]
        res += np.bincount(self.all_deps, weights=np.concatenate(weights), minlength=g.n)
        res[g.idx_nu] = dyn
        return Evaluation(res, X, U, NU, A, B, dyn, cons, c_all, lam_hat, active, shifted)

    @cached_property
    def fused(self) -> FusedFamilies | None:
        """The families as the fused compiled kernels read them, or None where they cannot
        (another dynamics or an unknown family kind): the numpy assembly then runs."""
        if not isinstance(self.layout.dynamics, Unicycle):
            return None
        return fuse_families(self.families, self.con_slices, self._scaled_hessians)

    def _evaluate_fused(
        self,
        w: FloatArray,
        x0: FloatArray,
        costs: CostArrays,
        lam: FloatArray,
        rho: float,
        smoothing: float,
        fused: FusedFamilies,
    ) -> Evaluation:
        """`evaluate` in one compiled call (`compiled.evaluate_all`), the same arithmetic."""
        arguments = self._evaluate_arguments(x0, costs, lam, rho, smoothing, fused)
        return self._from_kernel(compiled.kernels().evaluate_all(w, *arguments), fused)

    def _evaluate_arguments(
        self,
        x0: FloatArray,
        costs: CostArrays,
        lam: FloatArray,
        rho: float,
        smoothing: float,
        fused: FusedFamilies,
    ) -> tuple[object, ...]:
        """The arguments of `numba_kernels.evaluate_all` after the unknowns, in its order."""
        g = self.layout
        return (
            np.ascontiguousarray(x0, dtype=np.float64), g.idx_x, g.idx_u, g.idx_nu, g.dt,
            costs.q, costs.qf, costs.r, costs.x_goal, g.n, lam, float(rho), float(smoothing),
            fused.smooth, *fused.kernel_arguments(),
        )  # fmt: skip

    def _from_kernel(self, out: tuple[FloatArray, ...], fused: FusedFamilies) -> Evaluation:
        """The Evaluation of the arrays a fused kernel returned (`numba_kernels.evaluate_all`)."""
        res, X, U, NU, A, B, dyn, c_all, grads, shifted, lam_hat, active = out
        views = partial(self._fused_cons, c_all, grads, fused)
        return Evaluation(
            res, X, U, NU, A, B, dyn, None, c_all, lam_hat, active, shifted, grads, fused.deps,
            views,
        )  # fmt: skip

    def newton_loop(
        self,
        w: FloatArray,
        x0: FloatArray,
        costs: CostArrays,
        lam: FloatArray,
        rho: float,
        smoothing: float,
        opts: Any,
        tol_inner: float,
    ) -> tuple[Evaluation, FloatArray, int, bool]:
        """One outer iteration's Newton steps from unknowns ``w`` in one compiled call
        (`numba_kernels.newton_from`: the evaluation at ``w``, then the same tests, Jacobian,
        banded LU and line search as `solver._newton_loop`), where `compiled_loop` allows it.
        Returns the evaluation reached, its unknowns, the Newton steps taken and whether the
        Newton system failed."""
        fused = self.fused
        assert fused is not None
        n = self.layout.n
        ints = np.array([n, self.kl, self.ku, 1, self.band_rows, n, 0], dtype=np.int32)
        regs = self._regularisations(float(opts.reg0), float(opts.reg_growth), opts.max_inner)
        evaluate_args = self._evaluate_arguments(x0, costs, lam, rho, smoothing, fused)
        loop_args = (
            self.part_offsets, self.hess_keep, fused.has_hess, fused.hess, 1e-10,
            self.band_entry, self.band_rows * n, ints, np.zeros(n, dtype=np.int32),
            compiled.dgbsv(), regs, float(tol_inner), int(opts.stall_window),
            float(opts.stall_decrease), int(opts.max_backtracks), float(opts.armijo),
            isinstance(self.families[0], PairCollision),
        )  # fmt: skip
        found = compiled.kernels().newton_from(w, *evaluate_args, *loop_args)
        w_out, out, merit, steps, failed = found
        reached = self._from_kernel(out, fused)
        reached.__dict__["merit"] = float(merit)
        return reached, w_out, int(steps), bool(failed)

    def _regularisations(self, reg0: float, growth: float, count: int) -> FloatArray:
        """reg0·growth^k for each inner step k, as the Python loop computes them."""
        key = (reg0, growth, count)
        cached = self._regs.get(key)
        if cached is None:
            cached = np.array([reg0 * growth**k for k in range(count)], dtype=np.float64)
            self._regs[key] = cached
        return cached

    def compiled_loop(self, opts: Any) -> bool:
        """Whether `newton_loop` can run the Newton steps: compiled kernels on, the fused
        families, the banded LU and no active-set prediction."""
        return (
            compiled.enabled()
            and self.fused is not None
            and self.method_for(opts.linear_solver) == "banded"
            and opts.active_predictions == 0
        )

    def _fused_cons(
        self, c_all: FloatArray, grads: FloatArray, fused: FusedFamilies
    ) -> list[tuple[FloatArray, FloatArray, FloatArray | None]]:
        """A fused evaluation's `Evaluation.cons`: views of its values and gradients."""
        return [
            (c_all[sl], grads[sl, :width], self._scaled_hessians[number] if has else None)
            for number, (sl, width, has) in enumerate(
                zip(self.con_slices, fused.widths, fused.has_hess, strict=True)
            )
        ]

    # ------------------------------------------------------------------------------ Jacobian
    def linear_shift(self, ev: Evaluation, step: FloatArray, rho: float) -> FloatArray:
        """λ + ρκ(c + ∇cᵀ·step): the shifted constraints predicted by linearisation."""
        if ev.grads is not None and ev.deps is not None:
            return _floats(ev.shifted + rho * np.sum(ev.grads * step[ev.deps], axis=1))
        parts: list[FloatArray] = [
            np.sum(grad * step[fam.deps], axis=1)
            for fam, (_, grad, _) in zip(self.families, ev.cons, strict=True)
        ]
        predicted: FloatArray = np.concatenate(parts)
        return ev.shifted + rho * predicted

    def penalty_force(self, ev: Evaluation, weights: FloatArray) -> FloatArray:
        """Σ_j weights_j κ∇c_j scattered into the unknown vector."""
        g = self.layout
        if ev.grads is not None and ev.deps is not None:
            vals_all = weights[:, None] * ev.grads
            return _floats(np.bincount(ev.deps.ravel(), weights=vals_all.ravel(), minlength=g.n))
        deps, vals = [], []
        for fam, (_, grad, _), sl in zip(self.families, ev.cons, self.con_slices, strict=True):
            wj = weights[sl]
            if not wj.any():
                continue
            deps.append(fam.deps.ravel())
            vals.append((wj[:, None] * grad).ravel())
        if not deps:
            return np.zeros(g.n)
        return _floats(
            np.bincount(np.concatenate(deps), weights=np.concatenate(vals), minlength=g.n)
        )

    def shifted_constraints(
        self, w: FloatArray, x0: FloatArray, lam: FloatArray, rho: float
    ) -> FloatArray:
        """λ + ρκc at unknowns w (positive = the penalty acts), without the rest of the residual."""
        g = self.layout
        X, U, _ = g.unpack(w, x0)
        c = np.concatenate([fam.evaluate(X, U)[0] for fam in self.families])
        return _floats(lam + rho * self.kappa * c)

    def method_for(self, method: str) -> str:
        """The factorisation `method` stands for here: "auto" is "banded" while the lower
        bandwidth is at most BANDED_MAX_KL, else "splu"."""
        if method not in LINEAR_SOLVERS:
            raise ValueError(
                f"linear_solver: expected one of {', '.join(LINEAR_SOLVERS)}, got {method!r}"
            )
        if method == "auto":
            return "banded" if self.kl <= BANDED_MAX_KL else "splu"
        return method

    def solve(self, data: FloatArray, rhs: FloatArray, method: str = "auto") -> FloatArray:
        """Solve J·x = rhs for Jacobian nonzeros ``data``: banded LU (LAPACK dgbsv, O(n·b²)) or
        SuperLU on the CSC matrix; "auto" picks by bandwidth (`method_for`). Raises
        np.linalg.LinAlgError on a singular matrix."""
        n = self.layout.n
        if self.method_for(method) == "splu":
            import scipy.sparse as sp
            import scipy.sparse.linalg as spla

            mat = sp.csc_matrix((data, self.indices, self.indptr), shape=(n, n))
            try:
                return _floats(spla.splu(mat, permc_spec="NATURAL").solve(rhs))
            except RuntimeError as exc:
                raise np.linalg.LinAlgError(str(exc)) from None
        ab = np.zeros(self.band_rows * n)
        ab[self.band_flat] = data
        band = ab.reshape(n, self.band_rows).T  # column-major, as LAPACK reads it: no copy
        _, _, x, info = lapack.dgbsv()(self.kl, self.ku, band, rhs, overwrite_ab=1, overwrite_b=0)
        if info != 0:
            raise np.linalg.LinAlgError(f"banded LU failed (info = {info})")
        return _floats(x)

    def jacobian(
        self,
        ev: Evaluation,
        costs: CostArrays,
        rho: float,
        reg: float,
        dual_reg: float = 1e-10,
        active: FloatArray | None = None,
    ) -> FloatArray:
        """Nonzeros (CSC order) of the residual's Jacobian, with primal regularisation ``reg``.

        ``active`` overrides which constraints contribute penalty curvature ρκ²∇c∇cᵀ (used by the
        optional active-set prediction, so that Newton "sees" constraints a full step would hit).
        """
        active_all = ev.active if active is None else active
        if ev.grads is not None and self.fused is not None:
            return _floats(
                compiled.kernels().jacobian_all(
                    self.nnz, self.inverse, self.part_offsets, costs.q, costs.qf, costs.r,
                    float(reg), float(dual_reg), ev.X, ev.U, ev.NU, ev.A, ev.B, self.layout.dt,
                    self.hess_keep, ev.grads, self.fused.starts, self.fused.widths,
                    self.fused.has_hess, self.fused.hess, active_all, ev.lam_hat, float(rho),
                )
            )  # fmt: skip
        diag, dual, vA, vB, curvature = self._model_parts(ev, costs, reg, dual_reg)
        parts = [diag, dual, self.constant_parts[1], vA, vA, vB, vB, curvature]
        for (_, grad, hess), sl in zip(ev.cons, self.con_slices, strict=True):
            act = active_all[sl]
            block = (rho * act)[:, None, None] * grad[:, :, None] * grad[:, None, :]
            if hess is not None:
                block = block + ev.lam_hat[sl, None, None] * hess
            parts.append(block.ravel())
        vals = np.concatenate(parts)
        return _floats(np.bincount(self.inverse, weights=vals, minlength=self.nnz))

    def _model_parts(
        self, ev: Evaluation, costs: CostArrays, reg: float, dual_reg: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The Jacobian's entries that do not come from the constraints: the cost diagonal
        (+ reg), the dual regularisation, −A, −B and −Σ ν ∇²f, each in the pattern's order."""
        g = self.layout
        hx = np.broadcast_to(costs.q[:, None, :], (g.M, g.T, g.nx)).copy()
        hx[:, -1] = costs.qf
        hu = np.broadcast_to(costs.r[:, None, :], (g.M, g.T, g.nu))
        diag = np.concatenate([hx.ravel(), hu.ravel()]) + reg
        W = g.dynamics.weighted_hessian(ev.X[:, :-1], ev.U, ev.NU, g.dt)
        dual = self.constant_parts[0] if dual_reg == 1e-10 else np.full(g.idx_nu.size, -dual_reg)
        return diag, dual, -ev.A[:, 1:].ravel(), -ev.B.ravel(), -W.ravel()[self.hess_keep]

    def jacobian_matrix(self, *args: Any, **kwargs: Any) -> scipy.sparse.csc_matrix:
        """The Jacobian as a scipy CSC matrix (same arguments as `jacobian`)."""
        import scipy.sparse as sp

        data = self.jacobian(*args, **kwargs)
        n = self.layout.n
        return sp.csc_matrix((data, self.indices, self.indptr), shape=(n, n))


def _floats(values: Any) -> FloatArray:
    """`values` as a float64 array (numpy's stubs type bincount and LAPACK results loosely)."""
    return np.asarray(values, dtype=np.float64)
