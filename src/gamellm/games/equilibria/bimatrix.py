"""Two-player mixed Nash equilibria: vertex enumeration, support enumeration, Lemke–Howson.

All three work on the best-response polytopes of the bimatrix game (A, B):

    P = {x ∈ R^m : x ≥ 0, Bᵀx ≤ 1}    labels: i where x_i = 0, m+j where (Bᵀx)_j = 1
    Q = {y ∈ R^n : Ay ≤ 1, y ≥ 0}      labels: i where (Ay)_i = 1, m+j where y_j = 0

A pair (x, y) ≠ (0, 0) whose labels cover all of 0..m+n-1 is a Nash equilibrium after
normalisation, and the pairs of *vertices* so labelled are exactly the extreme equilibria — also
in degenerate games, where a vertex can carry more labels than its dimension. That is why vertex
enumeration is the exhaustive method here: coarse integer payoffs from a language model tie
everywhere, and support enumeration with equal-size supports misses equilibria of such games.
Lemke–Howson uses lexicographic minimum-ratio pivoting, which cannot cycle on degenerate games.

Answers do not depend on the payoff scale. In float mode each player's payoffs are first mapped
affinely onto [1, 2] (a positive affine map of one player's payoffs keeps every equilibrium), so
every tolerance is relative to that player's payoff range; a linear system counts as singular by
its condition number, not by its size. With `exact=True` the same methods run in exact rational
arithmetic (`exact`: integer pivoting, fractions): every equilibrium comes back as fractions,
verified exactly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games.equilibria import exact as ex
from gamellm.games.equilibria.result import Equilibrium, exact_equilibrium, make_equilibrium
from gamellm.games.normal_form import NormalFormGame

# Float vertex enumeration solves one small linear system per subset of constraints, C(m+n, m)
# per polytope: above AUTO_VERTEX_SUBSETS float "auto" switches to Lemke–Howson, above MAX it is
# refused. Exact vertex enumeration visits at most C(m+n, m) bases per polytope (far fewer in
# practice): up to AUTO_EXACT_SUBSETS (8x8) it takes at most tens of milliseconds, so there
# "auto" enumerates exactly; it stops past MAX_EXACT_BASES bases.
AUTO_VERTEX_SUBSETS = 3_500
MAX_VERTEX_SUBSETS = 3_000_000
AUTO_EXACT_SUBSETS = 12_870
MAX_EXACT_BASES = 300_000
_CHUNK = 20_000
_FEAS_TOL = 1e-9  # on payoffs mapped onto [1, 2]: relative to the payoff range
_RCOND = 1e-12  # a system with smaller reciprocal condition number counts as singular


def _require_two(game: NormalFormGame, what: str) -> None:
    if game.n_players != 2:
        raise InputError(f"method {what}: needs a 2-player game, this one has {game.n_players}")


def _unit_range(u: np.ndarray) -> np.ndarray:
    """`u` mapped affinely onto [1, 2] (all ones for a constant payoff)."""
    low, span = float(u.min()), float(np.ptp(u))
    return np.ones_like(u) if span == 0 else 1.0 + (u - low) / span


def _require_bimatrix(game: NormalFormGame, what: str) -> tuple[np.ndarray, np.ndarray]:
    """Both payoff matrices mapped onto [1, 2], each by its own positive affine map."""
    _require_two(game, what)
    return _unit_range(np.asarray(game.payoffs[0])), _unit_range(np.asarray(game.payoffs[1]))


def _integer_bimatrix(
    game: NormalFormGame, what: str
) -> tuple[ex.IntMatrix, ex.IntMatrix, list[Any]]:
    """Both exact payoff matrices as positive integers, and each one's map back (low, unit)."""
    _require_two(game, what)
    a, low_a, unit_a = ex.integer_payoffs(game.exact_payoffs[0])
    b, low_b, unit_b = ex.integer_payoffs(game.exact_payoffs[1])
    return a, b, [(low_a, unit_a), (low_b, unit_b)]


def _exact_equilibria(
    game: NormalFormGame, pairs: Sequence[tuple[Sequence[Any], Sequence[Any]]], what: str
) -> list[Equilibrium]:
    """Exactly verified `Equilibrium` objects for integer (or fraction) strategy pairs."""
    a, b, maps = _integer_bimatrix(game, what)
    out: dict[tuple[Fraction, ...], Equilibrium] = {}
    for x_raw, y_raw in pairs:
        x, y = ex.normalise(x_raw), ex.normalise(y_raw)
        key = x + y
        if key in out:
            continue
        regrets, payoffs = ex.verify(a, b, ex.numerators(x), ex.numerators(y))
        # Back to the game's own units: value = low + (integer value - 1) * unit.
        pays = tuple(low + (v - 1) * unit for v, (low, unit) in zip(payoffs, maps, strict=True))
        regs = tuple(r * unit for r, (_, unit) in zip(regrets, maps, strict=True))
        out[key] = exact_equilibrium((x, y), pays, regs)
    return list(out.values())


def vertex_subsets(game: NormalFormGame) -> int:
    """Number of constraint subsets float vertex enumeration examines per polytope."""
    m, n = game.shape[:2]
    return math.comb(m + n, m)


def vertex_enumeration_feasible(game: NormalFormGame, limit: int = AUTO_VERTEX_SUBSETS) -> bool:
    """True if the game is 2-player and small enough for "auto" to enumerate all equilibria."""
    return game.n_players == 2 and vertex_subsets(game) <= limit


def exact_by_default(game: NormalFormGame) -> bool:
    """True where exact arithmetic is cheap: 2 players, C(m+n, m) ≤ `AUTO_EXACT_SUBSETS`."""
    return vertex_enumeration_feasible(game, AUTO_EXACT_SUBSETS)


# --------------------------------------------------------------------------- vertex enumeration
def _combinations(n: int, k: int) -> np.ndarray:
    """All k-subsets of range(n) as a (C(n, k), k) array, in lexicographic order."""
    flat = np.fromiter(itertools.chain.from_iterable(itertools.combinations(range(n), k)), np.int64)
    return flat.reshape(-1, k)


def _best_response_vertices(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nonzero vertices of {z ≥ 0 : c z ≤ 1} (c in [1, 2], shape (r, d)).

    A vertex with support I (|I| = k) makes k constraints T tight with `c[T, I]` invertible, so
    it is found by solving one k×k system per pair (I, T) — small systems, batched per k. A
    system counts as singular when its reciprocal condition number is below `_RCOND` (a test on
    the determinant's size would reject well-posed systems of near-degenerate games).
    Returns the vertices (V, d), which coordinates are zero (V, d) and which constraints are
    tight (V, r), both with tolerance.
    """
    r, d = c.shape
    found: list[np.ndarray] = []
    for k in range(1, min(r, d) + 1):
        supports, tights = _combinations(d, k), _combinations(r, k)
        step = max(1, _CHUNK // len(tights))
        for start in range(0, len(supports), step):
            sup = supports[start : start + step]
            si = np.repeat(sup, len(tights), axis=0)  # (K, k)
            ti = np.tile(tights, (len(sup), 1))
            mats = c[ti[:, :, None], si[:, None, :]]  # (K, k, k)
            if k == 1:
                ok = np.ones(len(mats), dtype=bool)
            else:
                sv = np.linalg.svd(mats, compute_uv=False)
                ok = sv[:, -1] > _RCOND * sv[:, 0]
            if not np.any(ok):
                continue
            vals = np.linalg.solve(mats[ok], np.ones((int(ok.sum()), k, 1)))[..., 0]
            z = np.zeros((len(vals), d))
            np.put_along_axis(z, si[ok], vals, axis=1)
            feasible = np.all(z > -_FEAS_TOL, axis=1) & np.all(z @ c.T <= 1 + _FEAS_TOL, axis=1)
            found.append(np.clip(z[feasible], 0.0, None))
    if not found:
        return np.empty((0, d)), np.empty((0, d), bool), np.empty((0, r), bool)
    verts = np.concatenate(found)
    _, first = np.unique(np.round(verts, 9), axis=0, return_index=True)
    verts = verts[np.sort(first)]
    return verts, verts <= _FEAS_TOL, np.abs(verts @ c.T - 1.0) <= _FEAS_TOL


def _bitmask(flags: np.ndarray) -> list[int]:
    """Rows of booleans (labels 0..L-1) as integer bitmasks."""
    weights = [1 << k for k in range(flags.shape[1])]
    return [sum(w for w, f in zip(weights, row, strict=True) if f) for row in flags.tolist()]


def _too_large(game: NormalFormGame, what: str, detail: str) -> InputError:
    m, n = game.shape
    return InputError(
        f"method {what}: a {m}x{n} game is too large to enumerate ({detail}); "
        "use --method lemke-howson"
    )


def vertex_enumeration(
    game: NormalFormGame, max_subsets: int = MAX_VERTEX_SUBSETS, *, exact: bool = False
) -> list[Equilibrium]:
    """All extreme Nash equilibria of a 2-player game (correct on degenerate games).

    With `exact=True` they are found and verified in exact rational arithmetic (every one
    carries `exact_strategies`); the float mode is bounded by `max_subsets` linear systems per
    polytope, the exact one by `MAX_EXACT_BASES` bases.
    """
    what = "vertex-enumeration"
    if exact:
        a_int, b_int, _ = _integer_bimatrix(game, what)
        try:
            pairs = ex.vertex_pairs(a_int, b_int, MAX_EXACT_BASES)
        except ex.TooManyBases:
            raise _too_large(game, what, f"more than {MAX_EXACT_BASES} bases") from None
        return _exact_equilibria(game, pairs, what)
    a, b = _require_bimatrix(game, what)
    m, n = a.shape
    if vertex_subsets(game) > max_subsets:
        raise _too_large(game, what, f"{vertex_subsets(game)} subsets")
    # P = {x ≥ 0 : Bᵀx ≤ 1}: labels i (x_i = 0) then m+j (column j tight).
    xs, x_zero, x_tight = _best_response_vertices(b.T.copy())
    # Q = {y ≥ 0 : Ay ≤ 1}: labels i (row i tight) then m+j (y_j = 0).
    ys, y_zero, y_tight = _best_response_vertices(a)
    lx = _bitmask(np.hstack([x_zero, x_tight]))
    ly = _bitmask(np.hstack([y_tight, y_zero]))
    out = []
    for i, j in ex.complete_pairs(lx, ly, m + n):
        x, y = xs[i], ys[j]
        out.append(make_equilibrium(game, (x / x.sum(), y / y.sum())))
    return out


# --------------------------------------------------------------------------- support enumeration
def _indifferent(mat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batch-solve `mat[k] z = v 1, sum z = 1` for z (and v); mat has shape (K, s, s)."""
    k, s, _ = mat.shape
    system = np.zeros((k, s + 1, s + 1))
    system[:, :s, :s] = mat
    system[:, :s, s] = -1.0
    system[:, s, :s] = 1.0
    rhs = np.zeros((k, s + 1))
    rhs[:, s] = 1.0
    sv = np.linalg.svd(system, compute_uv=False)
    ok = sv[:, -1] > _RCOND * sv[:, 0]
    z = np.full((k, s + 1), np.nan)
    if np.any(ok):
        z[ok] = np.linalg.solve(system[ok], rhs[ok][..., None])[..., 0]
    return z[:, :s], ok


def support_enumeration(
    game: NormalFormGame, max_pairs: int = MAX_VERTEX_SUBSETS, *, exact: bool = False
) -> list[Equilibrium]:
    """Equilibria whose two supports have equal size (all of them in a nondegenerate game).

    Degenerate games can have equilibria with supports of different sizes, which this misses;
    `vertex_enumeration` finds those too. `exact=True` solves every support's equations in
    fractions and verifies each answer exactly.
    """
    what = "support-enumeration"
    _require_two(game, what)
    m, n = game.shape
    if vertex_subsets(game) > max_pairs:
        raise InputError(
            f"method {what}: a {m}x{n} game has too many supports; use --method lemke-howson"
        )
    if exact:
        a_int, b_int, _ = _integer_bimatrix(game, what)
        pairs = [(list(x), list(y)) for x, y in ex.support_pairs(a_int, b_int)]
        return _exact_equilibria(game, pairs, what)
    a, b = _require_bimatrix(game, what)
    found: list[tuple[np.ndarray, np.ndarray]] = []
    for s in range(1, min(m, n) + 1):
        rows = np.array(list(itertools.combinations(range(m), s)))
        cols = np.array(list(itertools.combinations(range(n), s)))
        ri = np.repeat(rows, len(cols), axis=0)  # (K, s)
        cj = np.tile(cols, (len(rows), 1))
        sub_a = a[ri[:, :, None], cj[:, None, :]]  # (K, s, s)
        sub_b = b[ri[:, :, None], cj[:, None, :]]
        y_s, ok_y = _indifferent(sub_a)  # column mix making rows in I indifferent
        x_s, ok_x = _indifferent(np.transpose(sub_b, (0, 2, 1)))
        ok = ok_x & ok_y
        ok &= np.all(x_s > -_FEAS_TOL, axis=1) & np.all(y_s > -_FEAS_TOL, axis=1)
        for k in np.flatnonzero(ok):
            x = np.zeros(m)
            y = np.zeros(n)
            x[ri[k]] = np.clip(x_s[k], 0, None)
            y[cj[k]] = np.clip(y_s[k], 0, None)
            row_vals = a @ y
            col_vals = x @ b
            if (
                row_vals.max() <= row_vals[ri[k]].min() + _FEAS_TOL
                and col_vals.max() <= col_vals[cj[k]].min() + _FEAS_TOL
            ):
                found.append((x / x.sum(), y / y.sum()))
    unique: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray]] = {}
    for x, y in found:
        unique.setdefault(tuple(np.round(np.concatenate([x, y]), 9)), (x, y))
    return [make_equilibrium(game, xy) for xy in unique.values()]


# --------------------------------------------------------------------------- Lemke–Howson
class _Tableau:
    """One half of the LH system, `C z + I w = 1`, kept as `T = B⁻¹ [1 | I | C]`.

    Columns: 0 is the right-hand side, 1..rows hold B⁻¹ (the slacks' columns, which the
    lexicographic rule reads), then the structural variables. Variable k (structural first, then
    slacks) carries label `labels[k]`.
    """

    def __init__(self, c: np.ndarray, labels_z: np.ndarray, labels_w: np.ndarray) -> None:
        from scipy.linalg import blas  # in-place rank-1 update: ~10x cheaper than numpy's outer

        rows, cols = c.shape
        self.rows = rows
        # Fortran order so that BLAS dger updates the tableau in place.
        self.t = np.asfortranarray(np.hstack([np.ones((rows, 1)), np.eye(rows), c]))
        self._rank1 = blas.dger
        self.n_struct = cols
        self.labels = np.concatenate([labels_z, labels_w])
        self.var_of_label = np.empty(len(self.labels), dtype=np.int64)
        self.var_of_label[self.labels] = np.arange(len(self.labels))
        self.basis = list(range(cols, cols + rows))  # slack variables start basic
        self._ratios = np.empty(rows)

    def _column(self, var: int) -> int:
        """Tableau column of variable `var`."""
        return int(1 + self.rows + var if var < self.n_struct else 1 + (var - self.n_struct))

    def pivot_label(self, label: int) -> int:
        """Enter the variable carrying `label` (lexicographic ratio test); return leaving label."""
        var = int(self.var_of_label[label])
        t = self.t
        column = t[:, self._column(var)].copy()
        positive = column > 1e-12
        if not positive.any():
            raise ArithmeticError("unbounded ray: no leaving variable")
        ratios = self._ratios
        ratios.fill(np.inf)
        np.divide(t[:, 0], column, out=ratios, where=positive)
        row = int(ratios.argmin())
        best = ratios[row]
        tied = np.flatnonzero(ratios <= best + 1e-12 * max(1.0, abs(best)))
        if len(tied) > 1:
            # Lexicographic minimum of the rows (rhs, B⁻¹) / pivot entry: unique, no cycling.
            lex = t[tied, : self.rows + 1] / column[tied, None]
            best_row, row = lex[0], int(tied[0])
            for k in range(1, len(tied)):
                diff = lex[k] - best_row
                big = np.flatnonzero(np.abs(diff) > 1e-12)
                if len(big) and diff[big[0]] < 0:
                    best_row, row = lex[k], int(tied[k])
        pivot_row = t[row] / column[row]
        column[row] = 0.0
        self._rank1(-1.0, column, pivot_row, a=t, overwrite_a=True)  # t -= column ⊗ pivot_row
        t[row] = pivot_row
        leaving = self.basis[row]
        self.basis[row] = var
        return int(self.labels[leaving])

    def structural_values(self) -> np.ndarray:
        z = np.zeros(self.n_struct)
        rhs = self.t[:, 0]
        for row, var in enumerate(self.basis):
            if var < self.n_struct:
                z[var] = max(0.0, rhs[row])
        return z


def _lemke_howson_path(
    a: np.ndarray, b: np.ndarray, k: int, max_pivots: int
) -> tuple[np.ndarray, np.ndarray]:
    m, n = a.shape
    # tab_y: A y + r = 1 (y labels m..m+n-1, r labels 0..m-1); tab_x: Bᵀ x + s = 1.
    tab_y = _Tableau(a, np.arange(m, m + n), np.arange(m))
    tab_x = _Tableau(b.T.copy(), np.arange(m), np.arange(m, m + n))
    entering = k
    tab = tab_x if k < m else tab_y
    for _ in range(max_pivots):
        leaving = tab.pivot_label(entering)  # each tableau has one variable per label
        if leaving == k:
            return tab_x.structural_values(), tab_y.structural_values()
        entering = leaving
        tab = tab_y if tab is tab_x else tab_x
    raise ArithmeticError(f"no equilibrium after {max_pivots} pivots")


def _polish(game: NormalFormGame, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Re-solve the indifference equations on the found supports to remove round-off."""
    a, b = np.asarray(game.payoffs[0]), np.asarray(game.payoffs[1])
    si, sj = np.flatnonzero(x > 1e-12), np.flatnonzero(y > 1e-12)

    def solve_mix(mat: np.ndarray) -> np.ndarray | None:
        r, c = mat.shape
        system = np.zeros((r + 1, c + 1))
        system[:r, :c] = mat
        system[:r, c] = -1.0
        system[r, :c] = 1.0
        rhs = np.zeros(r + 1)
        rhs[r] = 1.0
        z, *_ = np.linalg.lstsq(system, rhs, rcond=None)
        z = z[:c]
        return z if np.all(z > -1e-12) else None

    y_new, x_new = solve_mix(a[np.ix_(si, sj)]), solve_mix(b[np.ix_(si, sj)].T)
    if y_new is None or x_new is None:
        return x, y
    xp, yp = np.zeros_like(x), np.zeros_like(y)
    xp[si], yp[sj] = np.clip(x_new, 0, None), np.clip(y_new, 0, None)
    return xp / xp.sum(), yp / yp.sum()


def lemke_howson(
    game: NormalFormGame,
    initial_label: int = 0,
    max_pivots: int | None = None,
    *,
    exact: bool = False,
) -> Equilibrium:
    """One Nash equilibrium by Lemke–Howson from `initial_label` (0..m+n-1).

    The float answer is polished on its support; with `exact=True` the pivoting is exact
    (integer tableaux) and the answer is fractions, verified exactly.
    """
    what = "lemke-howson"
    _require_two(game, what)
    m, n = game.shape
    if not 0 <= initial_label < m + n:
        raise InputError(f"initial_label: expected 0..{m + n - 1}, got {initial_label}")
    max_pivots = max_pivots or 50 * (m + n) + 1000
    if exact:
        a_int, b_int, _ = _integer_bimatrix(game, what)
        pair = ex.lemke_howson_pair(a_int, b_int, initial_label, max_pivots)
        return _exact_equilibria(game, [pair], what)[0]
    a, b = _require_bimatrix(game, what)
    x, y = _lemke_howson_path(a, b, initial_label, max_pivots)
    x, y = x / x.sum(), y / y.sum()
    raw = make_equilibrium(game, (x, y))
    if np.all(raw.regrets <= game.regret_tolerance(1e-13)):
        return raw
    xp, yp = _polish(game, x, y)
    polished = make_equilibrium(game, (xp, yp))
    return polished if polished.max_regret <= raw.max_regret else raw


def lemke_howson_robust(
    game: NormalFormGame, tol: float = 1e-6, exact: bool = False
) -> tuple[list[Equilibrium], bool, str]:
    """One verified equilibrium: LH from each initial label in turn, then vertex enumeration.

    An answer is accepted when every player's regret is at most `tol` times that player's payoff
    range. Returns (equilibria, exhaustive, message) for `solve`.
    """
    _require_two(game, "lemke-howson")
    m, n = game.shape
    limit = game.regret_tolerance(tol)
    best: Equilibrium | None = None
    failures = 0
    for k in range(m + n):
        try:
            eq = lemke_howson(game, initial_label=k, exact=exact)
        except (ArithmeticError, np.linalg.LinAlgError):
            failures += 1
            continue
        if np.all(eq.regrets <= limit):
            note = f"initial label {k}" if k else ""
            return [eq], False, note
        if best is None or eq.max_regret < best.max_regret:
            best = eq
    if vertex_enumeration_feasible(game, MAX_VERTEX_SUBSETS // 10):
        eqs = vertex_enumeration(game, exact=exact)
        return eqs[:1], False, "fell back to vertex enumeration"
    return ([best] if best is not None else []), False, f"{failures} LH paths failed"
