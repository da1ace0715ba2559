r"""Exact linear bottleneck assignment (paper eq. 20) for rectangular matrices, and its tie-breaks.

.. math::

    \min_{X} \max_{i, j} c_{ij} x_{ij} \quad \text{s.t. every pursuer (of the smaller side) is
    assigned once and every evader at most once} \qquad (20)

The solver is a threshold method whose matching is grown, never recomputed (Gross 1959; Burkard,
Dell'Amico and Martello, "Assignment Problems", 2009, section 6.2): the threshold ``t`` starts at
the lower bound ``max_i min_j c_ij`` (for square matrices also ``max_j min_i c_ij``), a greedy
matching within ``c <= t`` is built, and each still-free row ``r`` is matched by one breadth-first
alternating search over the edges ``c <= t``. When that search is stuck, its tree is a Hall
violator: its rows need one more column than the tree holds, so every complete assignment uses an
edge leaving the tree and the optimum is at least the cheapest such edge. ``t`` is raised to it
(kept per column as a slack, like the Hungarian method's) and the same search goes on. Each column
is labelled at most once per search, so one search is O(rows visited x E); the final ``t`` is the
bottleneck value. This replaces scipy's Hopcroft-Karp matcher, which is exponential on the layered
threshold graphs of time-to-capture matrices (notes/paper-errata.md section 7).

Tie-breaks among the bottleneck-optimal assignments (``tie_break``):

* ``"none"``: the solver's own assignment (the fastest);
* ``"min-sum"``: the least total among them, one ``linear_sum_assignment`` with every entry above
  the bottleneck value set to ``inf`` (errata 7);
* ``"lexicographic"``: least largest, then least second largest, ... (see
  :mod:`pegsn.assignment.lexicographic`).
"""

from __future__ import annotations

from typing import Literal

import numba
import numpy as np
from numpy.typing import ArrayLike

from pegsn.assignment.base import Assignment, cost_matrix, empty, fewest_unreachable, min_sum, sorted_by_row
from pegsn.errors import PegsnError

TieBreak = Literal["none", "min-sum", "lexicographic"]
TIE_BREAKS = ("none", "min-sum", "lexicographic")


@numba.njit(cache=True)
def _edges_within(c, cap):  # pragma: no cover - compiled
    """The entries ``c <= cap`` of (n, m) ``c`` as CSR arrays ``(indptr, cols, values)``."""
    n, m = c.shape
    indptr = np.zeros(n + 1, np.int64)
    for i in range(n):
        count = 0
        for j in range(m):
            count += c[i, j] <= cap
        indptr[i + 1] = indptr[i] + count
    cols = np.empty(indptr[n], np.int64)
    values = np.empty(indptr[n])
    for i in range(n):
        k = indptr[i]
        for j in range(m):
            if c[i, j] <= cap:
                cols[k], values[k] = j, c[i, j]
                k += 1
    return indptr, cols, values


@numba.njit(cache=True)
def _threshold_match(c):  # pragma: no cover - compiled; exercised through solve_bottleneck
    """c : (n, m) float64, n <= m, entries finite, +inf (no edge) or -inf (an edge that never counts).

    Returns ``(col_of_row (n,), t, ok)``: a matching of every row within ``c <= t`` with ``t``
    the least possible, or ``ok = False`` when no complete matching avoids ``+inf``. The searches
    read only the entries ``<= cap`` (CSR), ``cap`` grown by doubling steps over the span of the
    finite entries whenever a search needs an exit above it; below ``cap`` they are exact.
    """
    n, m = c.shape
    col_of_row = np.full(n, -1, np.int64)
    row_of_col = np.full(m, -1, np.int64)
    argmin = np.empty(n, np.int64)
    t, low, top = -np.inf, np.inf, -np.inf  # t: lower bound; low, top: least, largest finite
    for i in range(n):
        best, best_j = np.inf, 0
        for j in range(m):
            cij = c[i, j]
            if cij < best:
                best, best_j = cij, j
            if -np.inf < cij < np.inf:
                low, top = min(low, cij), max(top, cij)
        argmin[i] = best_j
        t = max(t, best)
    if n == m:  # every column is matched too
        for j in range(m):
            best = np.inf
            for i in range(n):
                best = min(best, c[i, j])
            t = max(t, best)
    if t == np.inf:
        return col_of_row, t, False
    for i in range(n):  # greedy start: each row's cheapest column, then any free column <= t
        j = argmin[i]
        if row_of_col[j] < 0:
            col_of_row[i], row_of_col[j] = j, i
    for i in range(n):
        if col_of_row[i] < 0:
            for j in range(m):
                if row_of_col[j] < 0 and c[i, j] <= t:
                    col_of_row[i], row_of_col[j] = j, i
                    break
    base = max(t, low)
    step = (top - base) / 64.0 if top > base else 1.0
    cap = min(base + step, top)  # -inf when there is no finite entry: then every edge is read
    indptr, cols, values = _edges_within(c, cap)
    label = np.zeros(m, np.int64)  # label[j] == stamp: column j is in the current search tree
    parent = np.empty(m, np.int64)  # the tree row column j was reached from
    slack = np.empty(m)  # cheapest edge from the tree's rows to column j (j outside the tree)
    slack_row = np.empty(m, np.int64)
    queue = np.empty(n, np.int64)
    stamp = 0
    r = 0
    while r < n:
        if col_of_row[r] >= 0:
            r += 1
            continue
        stamp += 1
        slack[:] = np.inf
        queue[0], head, tail, found = r, 0, 1, -1
        rebuild = False
        while found < 0:
            while head < tail and found < 0:
                i = queue[head]
                head += 1
                for k in range(indptr[i], indptr[i + 1]):
                    j = cols[k]
                    if label[j] == stamp:
                        continue
                    cij = values[k]
                    if cij <= t:
                        label[j], parent[j] = stamp, i
                        if row_of_col[j] < 0:
                            found = j
                            break
                        queue[tail] = row_of_col[j]
                        tail += 1
                    elif cij < slack[j]:
                        slack[j], slack_row[j] = cij, i
            if found >= 0:
                break
            raised = np.inf  # stuck: the tree is a Hall violator; raise t to its cheapest exit
            for j in range(m):
                if label[j] != stamp and slack[j] < raised:
                    raised = slack[j]
            if raised > cap and cap < top:  # an exit above cap may be missing: read more entries
                rebuild = True
                break
            if raised == np.inf:
                return col_of_row, raised, False
            t = raised
            for j in range(m):
                if label[j] != stamp and slack[j] <= t:
                    label[j], parent[j] = stamp, slack_row[j]
                    if row_of_col[j] < 0:
                        found = j
                        break
                    queue[tail] = row_of_col[j]
                    tail += 1
        if rebuild:
            step *= 2.0
            cap = min(cap + step, top)
            indptr, cols, values = _edges_within(c, cap)
            continue  # search again from the same row, the matching kept
        j = found
        while True:  # flip the alternating path back to r
            i = parent[j]
            next_j = col_of_row[i]
            col_of_row[i], row_of_col[j] = j, i
            if i == r:
                break
            j = next_j
        r += 1
    return col_of_row, t, True


#: the compiled kernel the assigners call, loaded before a game (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = (_threshold_match,)


def solve_bottleneck(c: np.ndarray) -> tuple[np.ndarray, float] | None:
    """The raw solver on a validated (P, E) matrix (``-inf`` allowed: an edge that never counts).

    Returns ``(cols_of_rows, value)`` for the smaller side as rows, i.e. ``cols[k]`` is the column
    of row ``k`` when P <= E and the row of column ``k`` otherwise, or None when no complete
    assignment avoids ``inf``.
    """
    square = c if c.shape[0] <= c.shape[1] else c.T
    col_of_row, t, ok = _threshold_match(np.ascontiguousarray(square, dtype=np.float64))
    return (col_of_row.astype(np.intp), float(t)) if ok else None


def _as_assignment(c: np.ndarray, matched: np.ndarray) -> Assignment:
    k = np.arange(matched.size, dtype=np.intp)
    return (k, matched) if c.shape[0] <= c.shape[1] else sorted_by_row(matched, k)


def bottleneck(cost: ArrayLike, tie_break: TieBreak = "none") -> Assignment:
    """Exact linear bottleneck assignment (20): minimise the largest assigned cost.

    cost : (P, E) [s], rectangular allowed, ``inf`` marking unreachable pairs.
    tie_break : which bottleneck-optimal assignment, ``"none"``, ``"min-sum"`` or
        ``"lexicographic"`` (module docstring).
    Returns ``(rows, cols)`` like ``linear_sum_assignment``: ``min(P, E)`` pairs, rows sorted,
    whose largest cost is the least possible. For P < E this is the subset of P evaders whose
    capture ends soonest. Where no complete assignment avoids ``inf`` every assignment has
    bottleneck ``inf``; then the one with the fewest ``inf`` pairs and, among those, the least
    finite sum is returned, whatever the tie-break.
    """
    if tie_break not in TIE_BREAKS:
        raise PegsnError(f"tie_break: must be one of {', '.join(TIE_BREAKS)}, got {tie_break!r}")
    c = cost_matrix(cost)
    if min(c.shape) == 0:
        return empty()
    solved = solve_bottleneck(c)
    if solved is None:
        return fewest_unreachable(c)
    matched, value = solved
    if tie_break == "min-sum":
        return min_sum(np.where(c <= value, c, np.inf))
    if tie_break == "lexicographic":
        from pegsn.assignment.lexicographic import lexicographic_within

        return lexicographic_within(c, value)
    return _as_assignment(c, matched)
