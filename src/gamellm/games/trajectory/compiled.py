"""Compiled kernels of the solver's hot path (numba), switched on with ``GAMELLM_JIT=1``.

The Newton iteration of a small game spends most of its time outside the factorisation, in
many small numpy operations on (players, knots) arrays. Here each of them is one compiled loop
over players and knots that computes what the numpy code computes, in the same order (the
tests hold the two to round-off): the unicycle's step and Jacobians and its multiplier-weighted
Hessian, the stationarity residual, the car-car, obstacle and road-edge constraints, the
penalty force and the summing of the Jacobian's entries into their sparse slots.

They are off unless ``GAMELLM_JIT=1`` and numba is installed (``pip install 'gamellm[jit]'``):
importing numba and loading the cached kernels costs about 1.5 s per process (the first
compilation on a machine about 10 s, then cached on disk), which one solve never wins back; a
long receding-horizon loop or a benchmark does. Without them the numpy code runs.
"""

from __future__ import annotations

import os
from functools import cache
from types import SimpleNamespace
from typing import Any

ENV = "GAMELLM_JIT"


def requested() -> bool:
    """Whether ``GAMELLM_JIT=1`` asks for the compiled kernels."""
    return os.environ.get(ENV, "") == "1"


_active: bool | None = None


def refresh() -> bool:
    """Read ``GAMELLM_JIT`` again (`solve_game` does at its start) and say whether the kernels
    now run; between refreshes `enabled` answers from memory, since the hot path asks it
    thousands of times per solve."""
    global _active
    _active = requested() and kernels() is not None
    return _active


def enabled() -> bool:
    """Whether the compiled kernels run: asked for (`requested`) and numba is installed, as of
    the last `refresh`."""
    return refresh() if _active is None else _active


def status() -> str:
    """ "on", "off" (not asked for) or "unavailable" (asked for, numba is not installed)."""
    if not requested():
        return "off"
    return "on" if kernels() is not None else "unavailable"


@cache
def kernels() -> Any:
    """The compiled kernels (compiled on first call, cached on disk), or None without numba."""
    try:
        import numba
        import numpy as np
    except ImportError:
        return None

    jit = numba.njit(cache=True, fastmath=False, nogil=True)

    @jit
    def unicycle_jacobians(x, u, dt):  # type: ignore[no-untyped-def]
        m, t = x.shape[0], x.shape[1]
        nxt = np.empty((m, t, 4))
        a = np.zeros((m, t, 4, 4))
        b = np.zeros((m, t, 4, 2))
        alpha = (0.0, 0.5 * dt, dt)
        weight = (dt / 6.0, 4.0 * dt / 6.0, dt / 6.0)
        for i in range(m):
            for k in range(t):
                th, v = x[i, k, 2], x[i, k, 3]
                om, ac = u[i, k, 0], u[i, k, 1]
                sc = ss = wc = ws = asc = ass = awc = aws = 0.0
                for j in range(3):
                    s = v + alpha[j] * ac
                    phi = th + alpha[j] * om
                    c, sn = np.cos(phi), np.sin(phi)
                    sc += weight[j] * s * c
                    ss += weight[j] * s * sn
                    wc += weight[j] * c
                    ws += weight[j] * sn
                    asc += weight[j] * s * c * alpha[j]
                    ass += weight[j] * s * sn * alpha[j]
                    awc += weight[j] * c * alpha[j]
                    aws += weight[j] * sn * alpha[j]
                nxt[i, k, 0] = x[i, k, 0] + sc
                nxt[i, k, 1] = x[i, k, 1] + ss
                nxt[i, k, 2] = th + dt * om
                nxt[i, k, 3] = v + dt * ac
                a[i, k, 0, 0] = 1.0
                a[i, k, 1, 1] = 1.0
                a[i, k, 2, 2] = 1.0
                a[i, k, 3, 3] = 1.0
                a[i, k, 0, 2] = -ss
                a[i, k, 0, 3] = wc
                a[i, k, 1, 2] = sc
                a[i, k, 1, 3] = ws
                b[i, k, 0, 0] = -ass
                b[i, k, 0, 1] = awc
                b[i, k, 1, 0] = asc
                b[i, k, 1, 1] = aws
                b[i, k, 2, 0] = dt
                b[i, k, 3, 1] = dt
        return nxt, a, b

    @jit
    def unicycle_weighted_hessian(x, u, nu, dt):  # type: ignore[no-untyped-def]
        m, t = x.shape[0], x.shape[1]
        h = np.zeros((m, t, 6, 6))
        alpha = (0.0, 0.5 * dt, dt)
        weight = (dt / 6.0, 4.0 * dt / 6.0, dt / 6.0)
        for i in range(m):
            for k in range(t):
                th, v = x[i, k, 2], x[i, k, 3]
                om, ac = u[i, k, 0], u[i, k, 1]
                n_px, n_py = nu[i, k, 0], nu[i, k, 1]
                h_tt = h_to = h_oo = h_tv = h_ta = h_oa = 0.0
                for j in range(3):
                    s = v + alpha[j] * ac
                    phi = th + alpha[j] * om
                    c, sn = np.cos(phi), np.sin(phi)
                    cross = weight[j] * (-n_px * sn + n_py * c)
                    curv = weight[j] * s * (-n_px * c - n_py * sn)
                    h_tt += curv
                    h_to += alpha[j] * curv
                    h_oo += alpha[j] * alpha[j] * curv
                    h_tv += cross
                    h_ta += alpha[j] * cross
                    h_oa += alpha[j] * alpha[j] * cross
                h[i, k, 2, 2] = h_tt
                h[i, k, 2, 4] = h_to
                h[i, k, 4, 2] = h_to
                h[i, k, 4, 4] = h_oo
                h[i, k, 2, 3] = h_tv
                h[i, k, 3, 2] = h_tv
                h[i, k, 2, 5] = h_ta
                h[i, k, 5, 2] = h_ta
                h[i, k, 3, 4] = h_ta
                h[i, k, 4, 3] = h_ta
                h[i, k, 4, 5] = h_oa
                h[i, k, 5, 4] = h_oa
        return h

    @jit
    def stationarity(x, u, nu, a, b, q, qf, r, x_goal, idx_x, idx_u, idx_nu, dyn_next, n):  # type: ignore[no-untyped-def]
        # every player's ∇_{x,u} of its cost plus νᵀ(dynamics), and the dynamics defects
        m, t_count, nx = nu.shape[0], nu.shape[1], nu.shape[2]
        nu_count = u.shape[2]
        res = np.zeros(n)
        dyn = np.empty((m, t_count, nx))
        for i in range(m):
            for t in range(t_count):
                last = t == t_count - 1
                for c in range(nx):
                    e = x[i, t + 1, c] - x_goal[i, c]
                    g = (qf[i, c] if last else q[i, c]) * e + nu[i, t, c]
                    if not last:
                        for k in range(nx):
                            g -= a[i, t + 1, k, c] * nu[i, t + 1, k]
                    res[idx_x[i, t + 1, c]] = g
                    d = x[i, t + 1, c] - dyn_next[i, t, c]
                    dyn[i, t, c] = d
                    res[idx_nu[i, t, c]] = d
                for c in range(nu_count):
                    g = r[i, c] * u[i, t, c]
                    for k in range(nx):
                        g -= b[i, t, k, c] * nu[i, t, k]
                    res[idx_u[i, t, c]] = g
        return res, dyn

    @jit
    def pair_collision(x, pi, pj, radius):  # type: ignore[no-untyped-def]
        # (R² − ‖p_i − p_j‖²)/(2R) at knots 1..N−1 of every pair, and its gradient
        pairs, t_count = pi.shape[0], x.shape[1] - 1
        c = np.empty(pairs * t_count)
        g = np.empty((pairs * t_count, 4))
        for p in range(pairs):
            big_r = radius[p]
            inv = 1.0 / big_r
            for t in range(t_count):
                dx = x[pi[p], t + 1, 0] - x[pj[p], t + 1, 0]
                dy = x[pi[p], t + 1, 1] - x[pj[p], t + 1, 1]
                row = p * t_count + t
                c[row] = (big_r * big_r - dx * dx - dy * dy) / (2.0 * big_r)
                g[row, 0] = -dx * inv
                g[row, 1] = -dy * inv
                g[row, 2] = dx * inv
                g[row, 3] = dy * inv
        return c, g

    @jit
    def obstacle_avoidance(x, player, centre, radius):  # type: ignore[no-untyped-def]
        rows, t_count = player.shape[0], x.shape[1] - 1
        c = np.empty(rows * t_count)
        g = np.empty((rows * t_count, 2))
        for o in range(rows):
            big_r = radius[o]
            for t in range(t_count):
                dx = x[player[o], t + 1, 0] - centre[o, 0]
                dy = x[player[o], t + 1, 1] - centre[o, 1]
                row = o * t_count + t
                c[row] = (big_r * big_r - dx * dx - dy * dy) / (2.0 * big_r)
                g[row, 0] = -dx / big_r
                g[row, 1] = -dy / big_r
        return c, g

    @jit
    def penalty(c, g, deps, lam, rho, eps, res, shifted, lam_hat, active):  # type: ignore[no-untyped-def]
        # one family's shifted constraints λ + ρc, the multiplier estimate max(0, ·) (smoothed
        # with eps > 0) and its slope, and the penalty force Σ λ̂ ∇c added into res
        for j in range(c.shape[0]):
            s = lam[j] + rho * c[j]
            shifted[j] = s
            if eps > 0.0:
                root = np.sqrt(s * s + eps * eps)
                lh = 0.5 * (s + root)
                active[j] = 0.5 * (1.0 + s / root)
            else:
                lh = s if s > 0.0 else 0.0
                active[j] = 1.0 if s > 0.0 else 0.0
            lam_hat[j] = lh
            if lh != 0.0:
                for k in range(deps.shape[1]):
                    res[deps[j, k]] += lh * g[j, k]

    @jit
    def scatter(out, inverse, offset, values):  # type: ignore[no-untyped-def]
        # out[inverse[offset + k]] += values[k]: one part of the Jacobian's entries summed into
        # its CSC slots
        for k in range(values.shape[0]):
            out[inverse[offset + k]] += values[k]

    @jit
    def curvature(out, inverse, offset, g, act, lam_hat, hess, rho):  # type: ignore[no-untyped-def]
        # one family's ρ·active·∇c∇cᵀ (+ λ̂∇²c when hess has rows), summed into its CSC slots
        d = g.shape[1]
        pos = offset
        with_hess = hess.shape[0] > 0
        for j in range(g.shape[0]):
            ra = rho * act[j]
            for a in range(d):
                for b in range(d):
                    v = ra * g[j, a] * g[j, b]
                    if with_hess:
                        v += lam_hat[j] * hess[j, a, b]
                    out[inverse[pos]] += v
                    pos += 1

    @jit
    def edge_at(px, xs, ys):  # type: ignore[no-untyped-def]
        # the edge polyline's y at px and its slope (0 outside the polyline, as np.interp holds
        # the end values there)
        n = xs.shape[0]
        if n == 1 or px < xs[0]:
            return ys[0], 0.0
        if px > xs[n - 1]:
            return ys[n - 1], 0.0
        seg = min(max(np.searchsorted(xs, px) - 1, 0), n - 2)
        slope = (ys[seg + 1] - ys[seg]) / (xs[seg + 1] - xs[seg])
        return ys[seg] + slope * (px - xs[seg]), slope

    @jit
    def road_edges(x, lo_xs, lo_ys, hi_xs, hi_ys, radius):  # type: ignore[no-untyped-def]
        # every car's clearance above the lower edge, then below the upper edge, at knots 1..
        m, t_count = x.shape[0], x.shape[1] - 1
        c = np.empty(2 * m * t_count)
        g = np.empty((2 * m * t_count, 2))
        for i in range(m):
            for t in range(t_count):
                px, py = x[i, t + 1, 0], x[i, t + 1, 1]
                y_lo, s_lo = edge_at(px, lo_xs, lo_ys)
                y_hi, s_hi = edge_at(px, hi_xs, hi_ys)
                low = i * t_count + t
                high = (m + i) * t_count + t
                c[low] = y_lo + radius[i] - py
                g[low, 0] = s_lo
                g[low, 1] = -1.0
                c[high] = py + radius[i] - y_hi
                g[high, 0] = -s_hi
                g[high, 1] = 1.0
        return c, g

    @jit
    def unicycle_step(x, u, dt):  # type: ignore[no-untyped-def]
        m, t = x.shape[0], x.shape[1]
        out = np.empty((m, t, 4))
        alpha = (0.0, 0.5 * dt, dt)
        weight = (dt / 6.0, 4.0 * dt / 6.0, dt / 6.0)
        for i in range(m):
            for k in range(t):
                th, v = x[i, k, 2], x[i, k, 3]
                om, ac = u[i, k, 0], u[i, k, 1]
                sc = ss = 0.0
                for j in range(3):
                    s = v + alpha[j] * ac
                    phi = th + alpha[j] * om
                    sc += weight[j] * s * np.cos(phi)
                    ss += weight[j] * s * np.sin(phi)
                out[i, k, 0] = x[i, k, 0] + sc
                out[i, k, 1] = x[i, k, 1] + ss
                out[i, k, 2] = th + dt * om
                out[i, k, 3] = v + dt * ac
        return out

    @jit
    def cold_start(x0, y_goal, v_goal, radii, dt, t_count, slo, shi, lo, hi):  # type: ignore[no-untyped-def]
        # `solver.cold_start`'s guess for unicycles, step for step the same arithmetic
        m = x0.shape[0]
        state = x0.copy()
        controls = np.zeros((m, t_count, 2))
        states = np.empty((m, t_count + 1, 4))
        states[:, 0] = x0
        steer = np.empty(m)
        accel = np.empty(m)
        for t in range(t_count):
            for i in range(m):
                px, py, th, v = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
                wanted = min(max(3.0 * (y_goal[i] - py), -0.25), 0.25)
                steer[i] = min(max((wanted - th) / (4.0 * dt), slo), shi)
                a = min(max(v_goal[i] - v, -1.0), 1.0)
                for j in range(m):
                    qx, qy, w = state[j, 0], state[j, 1], state[j, 3]
                    reach = radii[i] + radii[j]
                    if j != i and qx > px and abs(qy - py) < reach and v > w:
                        gap = max(qx - px - 1.25 * reach, 1e-3)
                        a = min(a, -((v - w) ** 2) / (2.0 * gap))
                accel[i] = max(min(max(a, lo), hi), -v / dt)
            for i in range(m):
                px, py, th, v = state[i, 0], state[i, 1], state[i, 2], state[i, 3]
                w_, a_ = steer[i], accel[i]
                s1, s2 = v + 0.5 * dt * a_, v + dt * a_
                p1, p2 = th + 0.5 * dt * w_, th + dt * w_
                state[i, 0] = px + dt / 6.0 * (
                    v * np.cos(th) + 4.0 * s1 * np.cos(p1) + s2 * np.cos(p2)
                )
                state[i, 1] = py + dt / 6.0 * (
                    v * np.sin(th) + 4.0 * s1 * np.sin(p1) + s2 * np.sin(p2)
                )
                state[i, 2] = p2
                state[i, 3] = s2
                controls[i, t, 0] = w_
                controls[i, t, 1] = a_
                states[i, t + 1] = state[i]
        return states, controls

    @jit
    def bounds(z, lo, hi):  # type: ignore[no-untyped-def]
        m, t = z.shape[0], z.shape[1]
        c = np.empty(2 * m * t)
        for i in range(m):
            for k in range(t):
                c[i * t + k] = lo - z[i, k]
                c[(m + i) * t + k] = z[i, k] - hi
        return c

    @jit
    def passes_through(x_old, x_new, pi, pj, reach):  # type: ignore[no-untyped-def]
        for p in range(pi.shape[0]):
            for t in range(1, x_old.shape[1]):
                dx_old = x_old[pi[p], t, 0] - x_old[pj[p], t, 0]
                dx_new = x_new[pi[p], t, 0] - x_new[pj[p], t, 0]
                if dx_old * dx_new < 0.0:
                    dy_old = abs(x_old[pi[p], t, 1] - x_old[pj[p], t, 1])
                    dy_new = abs(x_new[pi[p], t, 1] - x_new[pj[p], t, 1])
                    if dy_old < reach[p] and dy_new < reach[p]:
                        return True
        return False

    return SimpleNamespace(
        bounds=bounds,
        cold_start=cold_start,
        passes_through=passes_through,
        unicycle_step=unicycle_step,
        curvature=curvature,
        road_edges=road_edges,
        obstacle_avoidance=obstacle_avoidance,
        penalty=penalty,
        scatter=scatter,
        pair_collision=pair_collision,
        stationarity=stationarity,
        unicycle_jacobians=unicycle_jacobians,
        unicycle_weighted_hessian=unicycle_weighted_hessian,
    )
