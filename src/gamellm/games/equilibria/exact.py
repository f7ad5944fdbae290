"""Exact two-player equilibria over the rationals: integer pivoting, no tolerance anywhere.

Each player's payoffs (`NormalFormGame.exact_payoffs`, fractions) are turned into positive
integers by a positive affine map — a common denominator, a shift, a common factor — which keeps
every equilibrium. The best-response polytopes

    P = {x ≥ 0 : Bᵀx ≤ 1}    labels: i where x_i = 0, m+j where (Bᵀx)_j = 1
    Q = {y ≥ 0 : Ay ≤ 1}      labels: i where (Ay)_i = 1, m+j where y_j = 0

are handled as integer tableaux with one common denominator (*integer pivoting*: every entry
stays an integer, a minor of the original matrix, and each update divides exactly), so each
ratio test, tie and zero is decided exactly.

Vertex enumeration visits every lexicographically feasible basis of a polytope by breadth-first
search over lexicographic pivots. Those bases are the vertices of the polytope with its
right-hand side perturbed to 1 + (ε, ε², ...), which is simple, so its graph is connected and the
search reaches all of them; every vertex of the unperturbed polytope carries at least one such
basis (the lexicographic simplex method ends at it for an objective it alone maximises). Each
vertex's complete label set is then read exactly, also at degenerate vertices, and the
completely labelled pairs are the extreme equilibria.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Iterator, Sequence
from fractions import Fraction
from typing import Any

import numpy as np

IntMatrix = list[list[int]]


def integer_payoffs(values: np.ndarray) -> tuple[IntMatrix, Fraction, Fraction]:
    """Positive integers with the same best responses, and the map back.

    Returns `(ints, low, unit)` with `value = low + (int - 1) * unit` for every entry: the values
    are shifted to 0, multiplied by their common denominator, divided by their common factor and
    raised by 1, so the integers stay as small as the game allows.
    """
    rows = [[Fraction(v) for v in row] for row in np.asarray(values, dtype=object).tolist()]
    low = min(min(row) for row in rows)
    shifted = [[v - low for v in row] for row in rows]
    denominator = math.lcm(*(v.denominator for row in shifted for v in row))
    ints = [[int(v * denominator) for v in row] for row in shifted]
    factor = math.gcd(*(v for row in ints for v in row)) or 1
    return [[v // factor + 1 for v in row] for row in ints], low, Fraction(factor, denominator)


def transpose(matrix: IntMatrix) -> IntMatrix:
    """The transposed integer matrix."""
    return [list(col) for col in zip(*matrix, strict=True)]


class IntegerTableau:
    """The system `C z + w = 1`, `z, w ≥ 0`, as an integer tableau with denominator `det`.

    Columns: 0 is the right-hand side, 1..r the slacks' columns (det times B⁻¹, which the
    lexicographic rule reads), then the d structural variables. Variables are numbered
    structural first (0..d-1), then slacks (d..d+r-1); `basis[i]` is row i's basic variable,
    whose value is `rows[i][0] / det`.
    """

    __slots__ = ("basis", "d", "det", "r", "rows")

    def __init__(self, c: IntMatrix) -> None:
        self.r, self.d = len(c), len(c[0])
        r = self.r
        self.rows = [[1] + [int(k == i) for k in range(r)] + list(c[i]) for i in range(r)]
        self.det = 1
        self.basis = [self.d + i for i in range(r)]

    def copy(self) -> IntegerTableau:
        new = IntegerTableau.__new__(IntegerTableau)
        new.r, new.d, new.det = self.r, self.d, self.det
        new.rows = [row[:] for row in self.rows]
        new.basis = self.basis[:]
        return new

    def column(self, var: int) -> int:
        """Tableau column of variable `var`."""
        return 1 + self.r + var if var < self.d else 1 + (var - self.d)

    def leaving_row(self, col: int) -> int | None:
        """Row of the lexicographic minimum ratio for entering column `col` (None: unbounded).

        Rows (rhs, B⁻¹) / entry are compared by cross-multiplication; B⁻¹ has full rank, so the
        minimum is unique and the pivot keeps the basis lexicographically feasible.
        """
        best = None
        rows, width = self.rows, self.r + 1
        for i, row in enumerate(rows):
            a = row[col]
            if a <= 0:
                continue
            if best is None:
                best = i
                continue
            best_row = rows[best]
            b = best_row[col]
            for j in range(width):
                lhs, rhs = row[j] * b, best_row[j] * a
                if lhs != rhs:
                    if lhs < rhs:
                        best = i
                    break
        return best

    def pivot(self, row_index: int, col: int, var: int) -> int:
        """Pivot `var` (in column `col`) into row `row_index`; returns the leaving variable."""
        rows = self.rows
        prow = rows[row_index]
        p, det = prow[col], self.det
        for i, row in enumerate(rows):
            if i == row_index:
                continue
            f = row[col]
            if f:
                rows[i] = [(x * p - f * y) // det for x, y in zip(row, prow, strict=True)]
            elif p != det:
                rows[i] = [x * p // det for x in row]
        self.det = p
        leaving = self.basis[row_index]
        self.basis[row_index] = var
        return leaving

    def structural(self) -> list[int]:
        """Numerators (over `det`) of the structural variables."""
        z = [0] * self.d
        for i, var in enumerate(self.basis):
            if var < self.d:
                z[var] = self.rows[i][0]
        return z

    def zero_mask(self) -> int:
        """Bit v set where variable v is zero (nonbasic, or basic at value 0)."""
        mask = (1 << (self.d + self.r)) - 1
        for i, var in enumerate(self.basis):
            if self.rows[i][0]:
                mask &= ~(1 << var)
        return mask


def _canonical(numerators: list[int]) -> tuple[int, ...]:
    """A vertex's coordinates up to their common denominator (the vertex's unique key)."""
    g = math.gcd(*numerators)
    return tuple(v // g for v in numerators) if g else tuple(numerators)


class TooManyBases(ArithmeticError):
    """The search met more lexicographic bases than its budget allows."""


def polytope_vertices(
    c: IntMatrix, max_bases: int | None = None
) -> dict[tuple[int, ...], tuple[list[int], int, int]]:
    """Every vertex of {z ≥ 0 : C z ≤ 1} (C positive integers), the origin included.

    Returns {key: (numerators, denominator, zero mask)}: the vertex is `numerators / denominator`
    and bit v of the mask is set where variable v (structural, then slack) is zero. Raises
    `TooManyBases` past `max_bases` bases.
    """
    start = IntegerTableau(c)
    n_vars = start.d + start.r
    seen = {sum(1 << v for v in start.basis)}
    queue = deque([start])
    vertices: dict[tuple[int, ...], tuple[list[int], int, int]] = {}
    while queue:
        tab = queue.popleft()
        z = tab.structural()
        key = _canonical([*z, tab.det])
        if key not in vertices:
            vertices[key] = (z, tab.det, tab.zero_mask())
        basic = sum(1 << v for v in tab.basis)
        for var in range(n_vars):
            if basic >> var & 1:
                continue
            col = tab.column(var)
            row = tab.leaving_row(col)
            if row is None:
                continue
            neighbour = basic ^ (1 << tab.basis[row]) ^ (1 << var)
            if neighbour in seen:
                continue
            seen.add(neighbour)
            if max_bases is not None and len(seen) > max_bases:
                raise TooManyBases(f"more than {max_bases} bases")
            new = tab.copy()
            new.pivot(row, col, var)
            queue.append(new)
    return vertices


def _labels_q(zero_mask: int, m: int, n: int) -> int:
    """Q's variable mask (y_j bits 0..n-1, slack bits n..n+m-1) as labels (rows 0..m-1 first)."""
    return (zero_mask >> n) | ((zero_mask & ((1 << n) - 1)) << m)


def complete_pairs(
    x_labels: Sequence[int], y_labels: Sequence[int], n_labels: int
) -> list[tuple[int, int]]:
    """Index pairs (i, j) whose label masks together hold all `n_labels` labels.

    Vertices are grouped by mask first (degenerate games repeat masks), and the x masks are
    compared against the y masks in blocks, so memory stays small for thousands of vertices.
    """
    full = (1 << n_labels) - 1
    by_mask: dict[int, list[int]] = {}
    for j, mask in enumerate(y_labels):
        by_mask.setdefault(mask, []).append(j)
    masks = list(by_mask)
    hits: list[tuple[int, int]] = []
    if not masks or not x_labels:
        return hits
    if n_labels <= 62:
        ly = np.array(masks, dtype=np.int64)
        lx = np.array(x_labels, dtype=np.int64)
        block = max(1, 2_000_000 // len(ly))
        for start in range(0, len(lx), block):
            for i, k in np.argwhere((lx[start : start + block, None] | ly[None, :]) == full):
                hits.extend((start + int(i), j) for j in by_mask[masks[int(k)]])
    else:
        for i, p in enumerate(x_labels):
            for q in masks:
                if p | q == full:
                    hits.extend((i, j) for j in by_mask[q])
    return sorted(hits)


def vertex_pairs(
    a: IntMatrix, b: IntMatrix, max_bases: int | None = None
) -> list[tuple[list[int], list[int]]]:
    """Integer numerators (x, y) of every extreme equilibrium of the positive game (a, b)."""
    m, n = len(a), len(a[0])
    xs = [(z, mask) for z, _, mask in polytope_vertices(transpose(b), max_bases).values() if any(z)]
    ys = [
        (z, _labels_q(mask, m, n))
        for z, _, mask in polytope_vertices(a, max_bases).values()
        if any(z)
    ]
    pairs = complete_pairs([mask for _, mask in xs], [mask for _, mask in ys], m + n)
    return [(xs[i][0], ys[j][0]) for i, j in pairs]


# ------------------------------------------------------------------------------- Lemke–Howson
def lemke_howson_pair(
    a: IntMatrix, b: IntMatrix, initial_label: int, max_pivots: int
) -> tuple[list[int], list[int]]:
    """Lemke–Howson with exact lexicographic pivoting; returns numerators of (x, y)."""
    m, n = len(a), len(a[0])
    tab_y = IntegerTableau(a)  # y_j: label m+j, slack r_i: label i
    tab_x = IntegerTableau(transpose(b))  # x_i: label i, slack s_j: label m+j
    label_y = [m + j for j in range(n)] + list(range(m))
    label_x = list(range(m)) + [m + j for j in range(n)]
    var_y = {lab: v for v, lab in enumerate(label_y)}
    var_x = {lab: v for v, lab in enumerate(label_x)}
    entering = initial_label
    in_x = initial_label < m
    for _ in range(max_pivots):
        tab, var_of, label_of = (tab_x, var_x, label_x) if in_x else (tab_y, var_y, label_y)
        var = var_of[entering]
        col = tab.column(var)
        row = tab.leaving_row(col)
        if row is None:
            raise ArithmeticError("unbounded ray: no leaving variable")
        leaving = label_of[tab.pivot(row, col, var)]
        if leaving == initial_label:
            return tab_x.structural(), tab_y.structural()
        entering = leaving
        in_x = not in_x
    raise ArithmeticError(f"no equilibrium after {max_pivots} pivots")


# ------------------------------------------------------------------------- support enumeration
def _solve(matrix: list[list[Fraction]], rhs: list[Fraction]) -> list[Fraction] | None:
    """The unique solution of a square system, or None if it is singular (Gauss, exact)."""
    k = len(matrix)
    rows = [[*matrix[i], rhs[i]] for i in range(k)]
    for col in range(k):
        pivot = next((i for i in range(col, k) if rows[i][col] != 0), None)
        if pivot is None:
            return None
        rows[col], rows[pivot] = rows[pivot], rows[col]
        prow = rows[col]
        inv = 1 / prow[col]
        prow[:] = [v * inv for v in prow]
        for i in range(k):
            if i != col and rows[i][col] != 0:
                f = rows[i][col]
                rows[i] = [v - f * w for v, w in zip(rows[i], prow, strict=True)]
    return [rows[i][k] for i in range(k)]


def _indifferent_mix(
    mat: IntMatrix, rows: Sequence[int], cols: Sequence[int]
) -> list[Fraction] | None:
    """Mix over `cols` that makes `rows` of `mat` indifferent (probabilities ≥ 0), or None."""
    s = len(cols)
    system = [[Fraction(mat[i][j]) for j in cols] + [Fraction(-1)] for i in rows]
    system.append([Fraction(1)] * s + [Fraction(0)])
    solution = _solve(system, [Fraction(0)] * s + [Fraction(1)])
    if solution is None or any(p < 0 for p in solution[:s]):
        return None
    return solution


def support_pairs(a: IntMatrix, b: IntMatrix) -> Iterator[tuple[list[Fraction], list[Fraction]]]:
    """Exact equilibria (x, y) with equal-size supports (all of them in nondegenerate games)."""
    m, n = len(a), len(a[0])
    bt = transpose(b)
    for s in range(1, min(m, n) + 1):
        for rows in itertools.combinations(range(m), s):
            for cols in itertools.combinations(range(n), s):
                ysol = _indifferent_mix(a, rows, cols)
                if ysol is None:
                    continue
                xsol = _indifferent_mix(bt, cols, rows)
                if xsol is None:
                    continue
                y = [Fraction(0)] * n
                x = [Fraction(0)] * m
                for j, p in zip(cols, ysol, strict=False):
                    y[j] = p
                for i, p in zip(rows, xsol, strict=False):
                    x[i] = p
                if max(_values(a, y)) == ysol[s] and max(_values(bt, x)) == xsol[s]:
                    yield x, y


# ------------------------------------------------------------------------------ verification
def _values(mat: Sequence[Sequence[int]], strategy: Sequence[Fraction | int]) -> list[Any]:
    """Each row's value `mat[i] · strategy` (exact for integer or fraction entries)."""
    return [sum(v * p for v, p in zip(row, strategy, strict=True) if p) for row in mat]


def verify(
    a: IntMatrix, b: IntMatrix, x: Sequence[int], y: Sequence[int]
) -> tuple[list[Fraction], list[Fraction]]:
    """Exact regrets and payoffs of (x/Σx, y/Σy) in the units of the integer matrices (a, b).

    `x` and `y` are nonnegative integer numerators; everything is computed with integers and
    divided once at the end.
    """
    sx, sy = sum(x), sum(y)
    row_values = _values(a, y)  # times sy
    col_values = _values(transpose(b), x)  # times sx
    pay_x = sum(p * v for p, v in zip(x, row_values, strict=True) if p)  # times sx * sy
    pay_y = sum(p * v for p, v in zip(y, col_values, strict=True) if p)
    regrets = [
        Fraction(max(row_values) * sx - pay_x, sx * sy),
        Fraction(max(col_values) * sy - pay_y, sx * sy),
    ]
    return regrets, [Fraction(pay_x, sx * sy), Fraction(pay_y, sx * sy)]


def numerators(strategy: Sequence[Fraction]) -> list[int]:
    """Integer numerators of a fraction vector over its common denominator."""
    denominator = math.lcm(*(p.denominator for p in strategy))
    return [int(p * denominator) for p in strategy]


def normalise(values: Sequence[int | Fraction]) -> tuple[Fraction, ...]:
    """A nonnegative vector scaled to sum 1, exactly."""
    total = sum(values)
    return tuple(Fraction(v) / total for v in values)
