"""The numba kernels behind `compiled` (imported only when numba is installed and asked for).

Module-level functions, so that numba's on-disk cache finds them again in the next process:
kernels that call one another as closure variables were compiled anew in every process.
Each computes what the numpy code computes, in the same order (see `compiled`).
"""

from __future__ import annotations

import numba
import numpy as np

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
            state[i, 0] = px + dt / 6.0 * (v * np.cos(th) + 4.0 * s1 * np.cos(p1) + s2 * np.cos(p2))
            state[i, 1] = py + dt / 6.0 * (v * np.sin(th) + 4.0 * s1 * np.sin(p1) + s2 * np.sin(p2))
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


@jit
def evaluate_all(  # type: ignore[no-untyped-def]
    w, x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho, eps, smooth,
    kinds, starts, widths, kappas, deps, pair_i, pair_j, pair_r, obs_player, obs_centre,
    obs_r, lo_xs, lo_ys, hi_xs, hi_ys, road_r, bound_source, bound_component, bound_lo,
    bound_hi,
):  # fmt: skip
    # the whole residual in one call: the unknowns unpacked, the dynamics and their
    # Jacobians, the stationarity residual, then each constraint family (kinds: 0 car-car,
    # 1 obstacle, 2 road edges, 3 bounds) κ-scaled into c_all and grads (padded to 4 wide)
    # with its penalty force, family by family as `penalty` adds it
    m, n_knots, nx = idx_x.shape[0], idx_x.shape[1], idx_x.shape[2]
    t_count, n_u = idx_u.shape[1], idx_u.shape[2]
    x = np.empty((m, n_knots, nx))
    u = np.empty((m, t_count, n_u))
    nu = np.empty((m, t_count, nx))
    for i in range(m):
        for c in range(nx):
            x[i, 0, c] = x0[i, c]
        for t in range(t_count):
            for c in range(nx):
                x[i, t + 1, c] = w[idx_x[i, t + 1, c]]
                nu[i, t, c] = w[idx_nu[i, t, c]]
            for c in range(n_u):
                u[i, t, c] = w[idx_u[i, t, c]]
    nxt, a, b = unicycle_jacobians(x[:, :-1], u, dt)
    res, dyn = stationarity(x, u, nu, a, b, q, qf, r, x_goal, idx_x, idx_u, idx_nu, nxt, n)
    n_con = lam.shape[0]
    c_all = np.empty(n_con)
    grads = np.zeros((n_con, 4))
    shifted = np.empty(n_con)
    lam_hat = np.empty(n_con)
    active = np.empty(n_con)
    for f in range(kinds.shape[0]):
        kind = kinds[f]
        if kind == 0:
            c, g = pair_collision(x, pair_i, pair_j, pair_r)
        elif kind == 1:
            c, g = obstacle_avoidance(x, obs_player, obs_centre, obs_r)
        elif kind == 2:
            c, g = road_edges(x, lo_xs, lo_ys, hi_xs, hi_ys, road_r)
        else:
            z = (
                x[:, 1:, bound_component[f]]
                if bound_source[f] == 0
                else u[:, :, bound_component[f]]
            )
            c = bounds(z, bound_lo[f], bound_hi[f])
            g = np.empty((c.shape[0], 1))
            half = c.shape[0] // 2
            for j in range(c.shape[0]):
                g[j, 0] = -1.0 if j < half else 1.0
        k = kappas[f]
        start = starts[f]
        width = widths[f]
        e = eps if f == smooth else 0.0
        for j in range(c.shape[0]):
            row = start + j
            cj = k * c[j] if k != 1.0 else c[j]
            c_all[row] = cj
            s = lam[row] + rho * cj
            shifted[row] = s
            if e > 0.0:
                root = np.sqrt(s * s + e * e)
                lh = 0.5 * (s + root)
                active[row] = 0.5 * (1.0 + s / root)
            else:
                lh = s if s > 0.0 else 0.0
                active[row] = 1.0 if s > 0.0 else 0.0
            lam_hat[row] = lh
            for d in range(width):
                gd = k * g[j, d] if k != 1.0 else g[j, d]
                grads[row, d] = gd
                if lh != 0.0:
                    res[deps[row, d]] += lh * gd
    return res, x, u, nu, a, b, dyn, c_all, grads, shifted, lam_hat, active


@jit
def jacobian_all(  # type: ignore[no-untyped-def]
    nnz, inverse, part, q, qf, r, reg, dual_reg, x, u, nu, a, b, dt, hess_keep,
    grads, starts, widths, has_hess, hess, active, lam_hat, rho,
):  # fmt: skip
    # the Jacobian's nonzeros (CSC order) in one call
    out = np.zeros(nnz)
    jacobian_into(
        out, inverse, part, q, qf, r, reg, dual_reg, x, u, nu, a, b, dt, hess_keep, grads,
        starts, widths, has_hess, hess, active, lam_hat, rho,
    )  # fmt: skip
    return out


@jit
def jacobian_into(  # type: ignore[no-untyped-def]
    out, slots, part, q, qf, r, reg, dual_reg, x, u, nu, a, b, dt, hess_keep,
    grads, starts, widths, has_hess, hess, active, lam_hat, rho,
):  # fmt: skip
    # every entry of the Jacobian summed into out[slots[entry]] (CSC nonzeros or band
    # storage), part by part in the pattern's order: the cost diagonal (+ reg), the dual
    # regularisation, the identity blocks and their transposes, −A (twice), −B (twice),
    # −Σ ν ∇²f, then each family's ρ·active·∇c∇cᵀ + λ̂∇²c
    inverse = slots
    m, t_count, nx = nu.shape[0], nu.shape[1], nu.shape[2]
    n_u = u.shape[2]
    pos = part[0]
    for i in range(m):
        for t in range(t_count):
            for c in range(nx):
                value = qf[i, c] if t == t_count - 1 else q[i, c]
                out[inverse[pos]] += value + reg
                pos += 1
    for i in range(m):
        for _ in range(t_count):
            for c in range(n_u):
                out[inverse[pos]] += r[i, c] + reg
                pos += 1
    for k in range(part[1], part[2]):
        out[inverse[k]] += -dual_reg
    for k in range(part[2], part[4]):
        out[inverse[k]] += 1.0
    for copy in range(2):
        pos = part[4 + copy]
        for i in range(m):
            for t in range(1, t_count):
                for row in range(nx):
                    for col in range(nx):
                        out[inverse[pos]] += -a[i, t, row, col]
                        pos += 1
    for copy in range(2):
        pos = part[6 + copy]
        for i in range(m):
            for t in range(t_count):
                for row in range(nx):
                    for col in range(n_u):
                        out[inverse[pos]] += -b[i, t, row, col]
                        pos += 1
    weighted = unicycle_weighted_hessian(x[:, :-1], u, nu, dt)
    flat = weighted.ravel()
    pos = part[8]
    for k in range(flat.shape[0]):
        if hess_keep[k]:
            out[inverse[pos]] += -flat[k]
            pos += 1
    for f in range(starts.shape[0] - 1):
        width = widths[f]
        pos = part[9 + f]
        with_hess = has_hess[f]
        for j in range(starts[f], starts[f + 1]):
            ra = rho * active[j]
            for p in range(width):
                for s in range(width):
                    v = ra * grads[j, p] * grads[j, s]
                    if with_hess:
                        v += lam_hat[j] * hess[j, p, s]
                    out[inverse[pos]] += v
                    pos += 1


@jit
def fine_states(x, u, h, substeps):  # type: ignore[no-untyped-def]
    # the unicycle re-integrated with each step's control on `substeps` points per step,
    # then the last knot: (M, T*substeps + 1, 4), as `validate.fine_positions` computes it
    # (to round-off): `unicycle_step`'s three stages at headings θ, θ + ωh/2 and θ + ωh, whose
    # cosines and sines come by rotation from the previous substep's (the control, so the
    # rotation, is constant over a step): six trigonometric calls per step instead of six per
    # substep, the cost of this check
    m, t_count = u.shape[0], u.shape[1]
    out = np.empty((m, t_count * substeps + 1, 4))
    w0, w1, w2 = h / 6.0, 4.0 * h / 6.0, h / 6.0
    for i in range(m):
        for k in range(t_count):
            px, py, th, v = x[i, k, 0], x[i, k, 1], x[i, k, 2], x[i, k, 3]
            om, ac = u[i, k, 0], u[i, k, 1]
            c0, s0 = np.cos(th), np.sin(th)
            ch, sh = np.cos(0.5 * h * om), np.sin(0.5 * h * om)
            cf, sf = np.cos(h * om), np.sin(h * om)
            for s in range(substeps):
                row = k * substeps + s
                out[i, row, 0], out[i, row, 1], out[i, row, 2], out[i, row, 3] = px, py, th, v
                c1, s1 = c0 * ch - s0 * sh, s0 * ch + c0 * sh
                c2, s2 = c0 * cf - s0 * sf, s0 * cf + c0 * sf
                v1, v2 = v + 0.5 * h * ac, v + h * ac
                px += w0 * v * c0 + w1 * v1 * c1 + w2 * v2 * c2
                py += w0 * v * s0 + w1 * v1 * s1 + w2 * v2 * s2
                th, v = th + h * om, v + h * ac
                c0, s0 = c2, s2
    for i in range(m):
        for c in range(4):
            out[i, t_count * substeps, c] = x[i, t_count, c]
    return out


@jit
def pair_gaps(fine, pi, pj, reach):  # type: ignore[no-untyped-def]
    # each pair's smallest clearance ‖p_i − p_j‖ − reach on the fine grid and where it is
    pairs, points = pi.shape[0], fine.shape[1]
    gaps = np.empty(pairs)
    where = np.zeros(pairs, dtype=np.int64)
    for p in range(pairs):
        best = np.inf
        for k in range(points):
            dx = fine[pi[p], k, 0] - fine[pj[p], k, 0]
            dy = fine[pi[p], k, 1] - fine[pj[p], k, 1]
            d = np.hypot(dx, dy)
            gap = d - reach[p]
            if gap < best or (gap != gap and best == best):  # NaN first, as argmin
                best = gap
                where[p] = k
        gaps[p] = best
    return gaps, where


@jit
def block_abs_sum(a, start, count):  # type: ignore[no-untyped-def]
    # numpy's sum of a block of at most 128 values: 8 running sums, then the rest in turn
    if count < 8:
        total = 0.0
        for k in range(start, start + count):
            total += abs(a[k])
        return total
    r = np.empty(8)
    for j in range(8):
        r[j] = abs(a[start + j])
    k = 8
    while k < count - (count % 8):
        for j in range(8):
            r[j] += abs(a[start + k + j])
        k += 8
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while k < count:
        total += abs(a[start + k])
        k += 1
    return total


@jit
def pairwise_abs_sum(a, start, count):  # type: ignore[no-untyped-def]
    # Σ|a[start:start+count]| summed as numpy sums a contiguous float64 array (blocks of up to
    # 128 values, halved above that, the halves a multiple of 8 long), so that the merit, a
    # mean of this, is the numpy code's to the last bit; the halving walked with a stack of
    # its own (numba's disk cache loses recursive functions)
    starts = np.empty(64, dtype=np.int64)
    counts = np.empty(64, dtype=np.int64)
    stage = np.zeros(64, dtype=np.int64)  # 0 not split, 1 waiting for its left half, 2 right
    left = np.empty(64)
    top = 0
    starts[0], counts[0], stage[0] = start, count, 0
    while True:
        if stage[top] == 0 and counts[top] > 128:
            stage[top] = 1
            half = counts[top] // 2
            half -= half % 8
            starts[top + 1], counts[top + 1], stage[top + 1] = starts[top], half, 0
            top += 1
            continue
        value = block_abs_sum(a, starts[top], counts[top])
        top -= 1
        while top >= 0:
            if stage[top] == 1:
                left[top] = value
                stage[top] = 2
                half = counts[top] // 2
                half -= half % 8
                starts[top + 1] = starts[top] + half
                counts[top + 1] = counts[top] - half
                stage[top + 1] = 0
                top += 1
                break
            value = left[top] + value
            top -= 1
        if top < 0:
            return value


@jit
def mean_abs(a):  # type: ignore[no-untyped-def]
    return pairwise_abs_sum(a, 0, a.shape[0]) / a.shape[0]


@jit
def max_abs(a):  # type: ignore[no-untyped-def]
    top = 0.0
    for k in range(a.shape[0]):
        v = abs(a[k])
        if v > top or v != v:
            top = v
    return top


@jit
def newton_inner(  # type: ignore[no-untyped-def]
    w, ev, merit, x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho, eps, smooth,
    kinds, starts, widths, kappas, deps, pair_i, pair_j, pair_r, obs_player, obs_centre,
    obs_r, lo_xs, lo_ys, hi_xs, hi_ys, road_r, bound_source, bound_component, bound_lo,
    bound_hi, part, hess_keep, has_hess, hess, dual_reg, band_slots, band_size, lapack_ints,
    ipiv, dgbsv, regs, tol_inner, stall_window, stall_decrease, max_backtracks, armijo,
    tunnel,
):  # fmt: skip
    # one outer iteration's Newton loop, as `solver._attempt` runs it with the banded LU and
    # no active-set prediction: the stall and stationarity tests, the Jacobian summed
    # straight into LAPACK's band storage, dgbsv, and the backtracking line search on the
    # mean absolute residual that refuses steps tunnelling one car through another.
    # Returns the unknowns, the evaluation there, its merit, the Newton steps taken and
    # whether the Newton system failed (singular or not finite)
    merits = np.empty(regs.shape[0] + 1)
    steps = 0
    for inner in range(regs.shape[0]):
        merits[inner] = merit
        stalled = merit > (1.0 - stall_decrease) * merits[max(inner - stall_window, 0)]
        if inner + 1 > stall_window and stalled:
            break
        res = ev[0]
        if max_abs(res) < tol_inner:
            break
        x, u, nu, a, b = ev[1], ev[2], ev[3], ev[4], ev[5]
        grads, lam_hat, active = ev[8], ev[10], ev[11]
        ab = np.zeros(band_size)
        jacobian_into(
            ab, band_slots, part, q, qf, r, regs[inner], dual_reg, x, u, nu, a, b, dt,
            hess_keep, grads, starts, widths, has_hess, hess, active, lam_hat, rho,
        )  # fmt: skip
        step = -res
        lapack_ints[6] = 0
        dgbsv(
            lapack_ints[0:].ctypes, lapack_ints[1:].ctypes, lapack_ints[2:].ctypes,
            lapack_ints[3:].ctypes, ab.ctypes, lapack_ints[4:].ctypes, ipiv.ctypes,
            step.ctypes, lapack_ints[5:].ctypes, lapack_ints[6:].ctypes,
        )  # fmt: skip
        steps += 1
        if lapack_ints[6] != 0:
            return w, ev, merit, steps, True
        for k in range(step.shape[0]):
            if not np.isfinite(step[k]):
                return w, ev, merit, steps, True
        alpha = 1.0
        best, best_w, best_merit = ev, w, merit
        for _ in range(max_backtracks):
            w_trial = w + alpha * step
            trial = evaluate_all(
                w_trial, x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho, eps,
                smooth, kinds, starts, widths, kappas, deps, pair_i, pair_j, pair_r,
                obs_player, obs_centre, obs_r, lo_xs, lo_ys, hi_xs, hi_ys, road_r,
                bound_source, bound_component, bound_lo, bound_hi,
            )  # fmt: skip
            if tunnel and passes_through(x, trial[1], pair_i, pair_j, pair_r):
                alpha *= 0.5
                continue
            trial_merit = mean_abs(trial[0])
            if np.isfinite(trial_merit):
                best, best_w, best_merit = trial, w_trial, trial_merit
                if trial_merit <= (1.0 - armijo * alpha) * merit:
                    break
            alpha *= 0.5
        ev, w, merit = best, best_w, best_merit
    return w, ev, merit, steps, False


@jit
def between_knots(  # type: ignore[no-untyped-def]
    x, u, h, substeps, pair_i, pair_j, reach, radii, lo_xs, lo_ys, hi_xs, hi_ys, obstacles
):
    # the clearances `validate.check_between_knots` reports, on the fine re-integration: each
    # pair's smallest gap and where, each car's deepest reach past the lower and the upper
    # edge and where, and each car's smallest gap to each obstacle (x, y, radius) and where
    fine = fine_states(x, u, h, substeps)
    gaps, where = pair_gaps(fine, pair_i, pair_j, reach)
    m, points = fine.shape[0], fine.shape[1]
    count = obstacles.shape[0]
    edge_depth = np.empty((m, 2))
    edge_at_point = np.zeros((m, 2), dtype=np.int64)
    obstacle_gap = np.empty((m, count))
    obstacle_at = np.zeros((m, count), dtype=np.int64)
    for i in range(m):
        deep_lo, deep_hi = -np.inf, -np.inf
        for k in range(points):
            px, py = fine[i, k, 0], fine[i, k, 1]
            y_lo = edge_at(px, lo_xs, lo_ys)[0]
            y_hi = edge_at(px, hi_xs, hi_ys)[0]
            below = (y_lo + radii[i]) - py
            above = py - (y_hi - radii[i])
            if below > deep_lo or (below != below and deep_lo == deep_lo):
                deep_lo = below
                edge_at_point[i, 0] = k
            if above > deep_hi or (above != above and deep_hi == deep_hi):
                deep_hi = above
                edge_at_point[i, 1] = k
        edge_depth[i, 0], edge_depth[i, 1] = deep_lo, deep_hi
        for o in range(count):
            best = np.inf
            for k in range(points):
                d = np.hypot(fine[i, k, 0] - obstacles[o, 0], fine[i, k, 1] - obstacles[o, 1])
                gap = d - (radii[i] + obstacles[o, 2])
                if gap < best or (gap != gap and best == best):  # NaN first, as argmin
                    best = gap
                    obstacle_at[i, o] = k
            obstacle_gap[i, o] = best
    return gaps, where, edge_depth, edge_at_point, obstacle_gap, obstacle_at


@jit
def player_costs(x, u, q, qf, r, x_goal):  # type: ignore[no-untyped-def]
    # each player's cost of eq. (6): ½ Σ_t (e_tᵀQe_t + u_tᵀRu_t) + ½ e_Nᵀ Qf e_N, with the
    # error e in every state but px
    m, n_knots, nx = x.shape[0], x.shape[1], x.shape[2]
    out = np.zeros(m)
    for i in range(m):
        stage = 0.0
        for t in range(1, n_knots - 1):
            for c in range(1, nx):
                e = x[i, t, c] - x_goal[i, c]
                stage += q[i, c] * e * e
        final = 0.0
        for c in range(1, nx):
            e = x[i, n_knots - 1, c] - x_goal[i, c]
            final += qf[i, c] * e * e
        control = 0.0
        for t in range(u.shape[1]):
            for c in range(u.shape[2]):
                control += r[i, c] * u[i, t, c] * u[i, t, c]
        out[i] = 0.5 * (stage + final + control)
    return out


@jit
def violations(dyn, c_all, kappa, res, primal):  # type: ignore[no-untyped-def]
    # the largest dynamics defect, constraint value (natural units, 0 if none is positive) and
    # stationarity residual of the players' own unknowns
    flat = dyn.ravel()
    worst_dyn = 0.0
    for k in range(flat.shape[0]):
        worst_dyn = larger(worst_dyn, abs(flat[k]))
    worst_con = 0.0
    for k in range(c_all.shape[0]):
        worst_con = larger(worst_con, c_all[k] / kappa[k])
    worst_opt = 0.0
    for k in range(primal.shape[0]):
        worst_opt = larger(worst_opt, abs(res[primal[k]]))
    return worst_dyn, worst_con, worst_opt


@jit
def larger(worst, value):  # type: ignore[no-untyped-def]
    # the larger of the two, NaN once either is NaN (as numpy's max)
    if value > worst or value != value:
        return value
    return worst


@jit
def initial_state_fits(  # type: ignore[no-untyped-def]
    x0, pair_i, pair_j, reach, radii, lo_xs, lo_ys, hi_xs, hi_ys, obstacles, v_lo, v_hi, tol
):
    # whether the initial states pass every test of `validate.check_initial_state` (cars
    # apart, between the road edges, clear of obstacles, speeds within the limits, each up to
    # tol); the Python check words the first problem when one fails
    for p in range(pair_i.shape[0]):
        d = np.hypot(x0[pair_i[p], 0] - x0[pair_j[p], 0], x0[pair_i[p], 1] - x0[pair_j[p], 1])
        if not d >= reach[p] - tol:
            return False
    for i in range(x0.shape[0]):
        r = radii[i]
        y_lo = edge_at(x0[i, 0], lo_xs, lo_ys)[0]
        y_hi = edge_at(x0[i, 0], hi_xs, hi_ys)[0]
        if not (x0[i, 1] - r >= y_lo - tol and x0[i, 1] + r <= y_hi + tol):
            return False
        for o in range(obstacles.shape[0]):
            d = np.hypot(x0[i, 0] - obstacles[o, 0], x0[i, 1] - obstacles[o, 1])
            if not d >= r + obstacles[o, 2] - tol:
                return False
        if not (v_lo - tol <= x0[i, 3] <= v_hi + tol):
            return False
    return True


@jit
def newton_from(  # type: ignore[no-untyped-def]
    w, x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho, eps, smooth, kinds,
    starts, widths, kappas, deps, pair_i, pair_j, pair_r, obs_player, obs_centre, obs_r, lo_xs,
    lo_ys, hi_xs, hi_ys, road_r, bound_source, bound_component, bound_lo, bound_hi, part,
    hess_keep, has_hess, hess, dual_reg, band_slots, band_size, lapack_ints, ipiv, dgbsv,
    regs, tol_inner, stall_window, stall_decrease, max_backtracks, armijo, tunnel,
):  # fmt: skip
    # `newton_inner` from unknowns not yet evaluated (an attempt's start, or new multipliers)
    ev = evaluate_all(
        w, x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho, eps, smooth, kinds,
        starts, widths, kappas, deps, pair_i, pair_j, pair_r, obs_player, obs_centre, obs_r,
        lo_xs, lo_ys, hi_xs, hi_ys, road_r, bound_source, bound_component, bound_lo, bound_hi,
    )  # fmt: skip
    return newton_inner(
        w, ev, mean_abs(ev[0]), x0, idx_x, idx_u, idx_nu, dt, q, qf, r, x_goal, n, lam, rho,
        eps, smooth, kinds, starts, widths, kappas, deps, pair_i, pair_j, pair_r, obs_player,
        obs_centre, obs_r, lo_xs, lo_ys, hi_xs, hi_ys, road_r, bound_source, bound_component,
        bound_lo, bound_hi, part, hess_keep, has_hess, hess, dual_reg, band_slots, band_size,
        lapack_ints, ipiv, dgbsv, regs, tol_inner, stall_window, stall_decrease,
        max_backtracks, armijo, tunnel,
    )  # fmt: skip
