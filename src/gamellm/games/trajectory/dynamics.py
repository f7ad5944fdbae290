"""Discrete-time vehicle dynamics with derivatives, batched over players and time steps.

A dynamics model maps a batch of states ``x`` (..., n_x) and controls ``u`` (..., n_u) to the next
states over one step ``dt``; the solver also needs the Jacobians (A = ∂f/∂x, B = ∂f/∂u) and the
multiplier-weighted second derivatives Σ_k ν_k ∇²f_k over (x, u). `Dynamics` gives a generic
classical Runge–Kutta 4 discretisation of any continuous model with finite-difference
derivatives, so a new model only has to supply its continuous right-hand side; `Unicycle`
overrides everything with closed forms (exact RK4, analytic first and second derivatives), which
is what the hot path of the solver uses.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gamellm.games.trajectory import compiled

FloatArray = NDArray[np.float64]


class Dynamics:
    """Base class: RK4 of a continuous model ``xdot = rhs(x, u)``, batched over leading axes."""

    n_x: int = 0
    n_u: int = 0
    state_names: tuple[str, ...] = ()
    control_names: tuple[str, ...] = ()

    def rhs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """Continuous-time right-hand side; subclasses implement it."""
        raise NotImplementedError

    def step(self, x: FloatArray, u: FloatArray, dt: float) -> FloatArray:
        """One classical Runge–Kutta 4 step with the control held constant."""
        k1 = self.rhs(x, u)
        k2 = self.rhs(x + 0.5 * dt * k1, u)
        k3 = self.rhs(x + 0.5 * dt * k2, u)
        k4 = self.rhs(x + dt * k3, u)
        return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def jacobians(
        self, x: FloatArray, u: FloatArray, dt: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Next state, A (..., n_x, n_x) and B (..., n_x, n_u) by central differences."""
        eps = 1e-6
        nxt = self.step(x, u, dt)
        y = np.concatenate([x, u], axis=-1)
        jac = np.empty((*x.shape[:-1], self.n_x, self.n_x + self.n_u))
        for j in range(self.n_x + self.n_u):
            yp = y.copy()
            ym = y.copy()
            yp[..., j] += eps
            ym[..., j] -= eps
            fp = self.step(yp[..., : self.n_x], yp[..., self.n_x :], dt)
            fm = self.step(ym[..., : self.n_x], ym[..., self.n_x :], dt)
            jac[..., j] = (fp - fm) / (2.0 * eps)
        return nxt, jac[..., : self.n_x], jac[..., self.n_x :]

    def weighted_hessian(
        self, x: FloatArray, u: FloatArray, nu: FloatArray, dt: float
    ) -> FloatArray:
        """Σ_k nu_k ∇²f_k over y = (x, u): (..., n_x+n_u, n_x+n_u), by differences of ∇(νᵀf)."""
        eps = 1e-5
        n = self.n_x + self.n_u
        y = np.concatenate([x, u], axis=-1)
        out = np.empty((*x.shape[:-1], n, n))

        def grad(yy: FloatArray) -> FloatArray:
            _, a, b = self.jacobians(yy[..., : self.n_x], yy[..., self.n_x :], dt)
            jac = np.concatenate([a, b], axis=-1)
            return np.asarray(np.einsum("...k,...kj->...j", nu, jac), dtype=float)

        for j in range(n):
            yp = y.copy()
            ym = y.copy()
            yp[..., j] += eps
            ym[..., j] -= eps
            out[..., j] = (grad(yp) - grad(ym)) / (2.0 * eps)
        return 0.5 * (out + np.swapaxes(out, -1, -2))

    # Index helpers the game uses to find positions, heading and speed in a state.
    px_index: int = 0
    py_index: int = 1
    heading_index: int = 2
    speed_index: int = 3


class Unicycle(Dynamics):
    """Unicycle: state (px, py, heading, speed), control (angular velocity, acceleration).

    Under a constant control over a step, heading and speed change linearly, so RK4's four stages
    collapse to a closed form: with s_j = v + α_j a and φ_j = θ + α_j ω, α = (0, dt/2, dt) and
    weights dt/6·(1, 4, 1), px' = px + Σ w_j s_j cos φ_j and py' = py + Σ w_j s_j sin φ_j.
    This is exactly the classical RK4 step (checked against `Dynamics.step` in the tests), with
    analytic first and second derivatives.
    """

    n_x = 4
    n_u = 2
    state_names = ("px", "py", "heading", "speed")
    control_names = ("steer", "accel")

    def rhs(self, x: FloatArray, u: FloatArray) -> FloatArray:
        theta = x[..., 2]
        v = x[..., 3]
        return np.stack([v * np.cos(theta), v * np.sin(theta), u[..., 0], u[..., 1]], axis=-1)

    @staticmethod
    def _stages(
        x: FloatArray, u: FloatArray, dt: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        alpha = np.array([0.0, 0.5 * dt, dt])
        weight = np.array([dt / 6.0, 4.0 * dt / 6.0, dt / 6.0])
        s = x[..., 3, None] + alpha * u[..., 1, None]
        phi = x[..., 2, None] + alpha * u[..., 0, None]
        return alpha, weight, s, np.cos(phi), np.sin(phi)

    def step(self, x: FloatArray, u: FloatArray, dt: float) -> FloatArray:
        if x.ndim == 3 and u.ndim == 3 and x.shape[:2] == u.shape[:2] and compiled.enabled():
            stepped: FloatArray = compiled.kernels().unicycle_step(x, u, float(dt))
            return stepped
        _, w, s, c, sn = self._stages(x, u, dt)
        out = np.empty(np.broadcast_shapes(x.shape, (*u.shape[:-1], 4)))
        out[..., 0] = x[..., 0] + (w * s * c).sum(-1)
        out[..., 1] = x[..., 1] + (w * s * sn).sum(-1)
        out[..., 2] = x[..., 2] + dt * u[..., 0]
        out[..., 3] = x[..., 3] + dt * u[..., 1]
        return out

    def jacobians(
        self, x: FloatArray, u: FloatArray, dt: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        if x.ndim == 3 and u.ndim == 3 and compiled.enabled():
            out: tuple[FloatArray, FloatArray, FloatArray] = compiled.kernels().unicycle_jacobians(
                x, u, float(dt)
            )
            return out
        alpha, w, s, c, sn = self._stages(x, u, dt)
        batch = x.shape[:-1]
        nxt = np.empty((*batch, 4))
        ws_c = w * s * c
        ws_s = w * s * sn
        nxt[..., 0] = x[..., 0] + ws_c.sum(-1)
        nxt[..., 1] = x[..., 1] + ws_s.sum(-1)
        nxt[..., 2] = x[..., 2] + dt * u[..., 0]
        nxt[..., 3] = x[..., 3] + dt * u[..., 1]
        a = np.zeros((*batch, 4, 4))
        a[..., 0, 0] = 1.0
        a[..., 1, 1] = 1.0
        a[..., 2, 2] = 1.0
        a[..., 3, 3] = 1.0
        a[..., 0, 2] = -ws_s.sum(-1)
        a[..., 0, 3] = (w * c).sum(-1)
        a[..., 1, 2] = ws_c.sum(-1)
        a[..., 1, 3] = (w * sn).sum(-1)
        b = np.zeros((*batch, 4, 2))
        b[..., 0, 0] = -(ws_s * alpha).sum(-1)
        b[..., 0, 1] = (w * c * alpha).sum(-1)
        b[..., 1, 0] = (ws_c * alpha).sum(-1)
        b[..., 1, 1] = (w * sn * alpha).sum(-1)
        b[..., 2, 0] = dt
        b[..., 3, 1] = dt
        return nxt, a, b

    def weighted_hessian(
        self, x: FloatArray, u: FloatArray, nu: FloatArray, dt: float
    ) -> FloatArray:
        """Closed-form Σ ν_k ∇²f_k over (px, py, θ, v, ω, a); only (θ, v, ω, a) is nonzero."""
        if x.ndim == 3 and u.ndim == 3 and nu.ndim == 3 and compiled.enabled():
            hessian: FloatArray = compiled.kernels().unicycle_weighted_hessian(x, u, nu, float(dt))
            return hessian
        alpha, w, s, c, sn = self._stages(x, u, dt)
        n_px = nu[..., 0, None]
        n_py = nu[..., 1, None]
        # coefficient of sym(∇s ∇φᵀ) and of ∇φ ∇φᵀ for each stage
        cross = w * (-n_px * sn + n_py * c)
        curv = w * s * (-n_px * c - n_py * sn)
        h = np.zeros((*x.shape[:-1], 6, 6))
        th, v, om, ac = 2, 3, 4, 5
        h_tt = curv.sum(-1)
        h_to = (alpha * curv).sum(-1)
        h_oo = (alpha**2 * curv).sum(-1)
        h_tv = cross.sum(-1)
        h_ta = (alpha * cross).sum(-1)
        h_vo = h_ta
        h_oa = (alpha**2 * cross).sum(-1)
        h[..., th, th] = h_tt
        h[..., th, om] = h[..., om, th] = h_to
        h[..., om, om] = h_oo
        h[..., th, v] = h[..., v, th] = h_tv
        h[..., th, ac] = h[..., ac, th] = h_ta
        h[..., v, om] = h[..., om, v] = h_vo
        h[..., om, ac] = h[..., ac, om] = h_oa
        return h


DYNAMICS: dict[str, type[Dynamics]] = {"unicycle": Unicycle}
