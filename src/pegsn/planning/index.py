r"""A spatial index over frozen paths, per time step: which frozen segments can come within the clearance.

The planner's searches test every step they try against the paths frozen before them; tested against
all ``O`` of them, a search costs ``O(O)`` per node and a scan ``O(P^2)``. The index files segment ``k``
of each frozen path under the grid cells of side ``size`` [m] that its bounding box, widened by
``pad`` (the largest clearance asked for), overlaps, keyed by ``(k, cell)`` in an open-addressing hash
table with chained entries. A step ``k`` of a search is then tested only against the segments filed
under the cells its own bounding box overlaps: two segments whose widened boxes do not overlap are
farther apart than ``pad`` at every instant of the step, so the answer is the one the full test gives,
at a cost that follows the local density instead of ``O``.

Paths are frozen one at a time (:meth:`FrozenIndex.freeze`), as the sequential planner fixes them, and
released by ending their obligation (``until[o] = 0``); a segment binds while ``k < until[o]``.

Shapes: ``F`` frozen paths (rows), ``S`` samples each, ``(F, S, 2)`` positions [m].
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _slot(keys, k, cx, cy):
    """The table slot of key ``(k, cx, cy)`` in ``keys`` (M, 3) (M a power of two): where it is, or the
    empty slot (``k = -1``) where it would go."""
    mask = len(keys) - 1
    s = ((k * 73856093) ^ (cx * 19349663) ^ (cy * 83492791)) & mask
    while keys[s, 0] != -1 and not (keys[s, 0] == k and keys[s, 1] == cx and keys[s, 2] == cy):
        s = (s + 1) & mask
    return s


@numba.njit(cache=True)
def _span(lo, hi, size):
    """The first and last cell of side ``size`` along an axis that ``[lo, hi]`` overlaps."""
    return np.int64(np.floor(lo / size)), np.int64(np.floor(hi / size))


@numba.njit(cache=True)
def _cells(path, first, last, pad, size):
    """How many (step, cell) entries segments ``first .. last - 1`` of ``path`` (S, 2) take."""
    total = 0
    for k in range(first, last):
        x0, x1 = _span(min(path[k, 0], path[k + 1, 0]) - pad, max(path[k, 0], path[k + 1, 0]) + pad, size)
        y0, y1 = _span(min(path[k, 1], path[k + 1, 1]) - pad, max(path[k, 1], path[k + 1, 1]) + pad, size)
        total += (x1 - x0 + 1) * (y1 - y0 + 1)
    return total


@numba.njit(cache=True)
def _file(keys, head, entries, count, k, cx, cy, owner):
    """Files entry ``count`` (owner, step, cx, cy) under its key; returns whether the key was new."""
    s = _slot(keys, k, cx, cy)
    new = keys[s, 0] == -1
    if new:
        keys[s, 0], keys[s, 1], keys[s, 2], head[s] = k, cx, cy, -1
    entries[count, 0], entries[count, 1], entries[count, 2], entries[count, 3] = owner, k, cx, cy
    entries[count, 4] = head[s]
    head[s] = count
    return new


@numba.njit(cache=True)
def _insert(keys, head, entries, count, used, path, owner, first, last, pad, size):
    """Files segments ``first .. last - 1`` of ``path`` (S, 2) as ``owner``; returns the new entry and
    key counts."""
    for k in range(first, last):
        x0, x1 = _span(min(path[k, 0], path[k + 1, 0]) - pad, max(path[k, 0], path[k + 1, 0]) + pad, size)
        y0, y1 = _span(min(path[k, 1], path[k + 1, 1]) - pad, max(path[k, 1], path[k + 1, 1]) + pad, size)
        for cx in range(x0, x1 + 1):
            for cy in range(y0, y1 + 1):
                used += _file(keys, head, entries, count, k, cx, cy, owner)
                count += 1
    return count, used


@numba.njit(cache=True)
def _refile(keys, head, entries, count):
    """Rebuilds the (emptied) table from the first ``count`` entries; returns the key count."""
    used = 0
    for e in range(count):
        used += _file(keys, head, entries, e, entries[e, 1], entries[e, 2], entries[e, 3], entries[e, 0])
    return used


class FrozenIndex:
    """Frozen paths (F, S, 2) and their obligations ``until`` (F,) (segment ``k`` of row ``o`` binds while
    ``k < until[o]``; 0: released), filed per step under grid cells of ``size`` [m] widened by ``pad`` [m]
    (see the module docstring). Rows start released, at the origin."""

    def __init__(self, rows: int, samples: int, pad: float, size: float) -> None:
        self.paths = np.zeros((rows, samples, 2))
        self.until = np.zeros(rows, dtype=np.int64)
        self.pad, self.size = float(pad), float(size)
        self._keys = np.full((64, 3), -1, dtype=np.int64)
        self._head = np.full(64, -1, dtype=np.int64)
        self._entries = np.empty((32, 5), dtype=np.int64)
        self._count = self._used = 0

    @classmethod
    def of(cls, paths: np.ndarray, until: np.ndarray | None, pad: float, size: float | None = None) -> FrozenIndex:
        """All of ``paths`` (F, S, 2) frozen at once, each up to ``until`` (F,) (None: their whole length).
        ``size`` defaults to ``2 pad`` plus the longest segment."""
        paths = np.asarray(paths, dtype=float)
        rows, samples = paths.shape[:2]
        if size is None:
            step = np.linalg.norm(np.diff(paths, axis=1), axis=-1).max(initial=0.0)
            size = 2 * pad + step
        index = cls(rows, samples, pad, max(size, 1e-6))
        for o in range(rows):
            index.freeze(o, paths[o], samples if until is None else int(until[o]))
        return index

    @property
    def arrays(self) -> tuple:
        """What the compiled tests take: (keys, head, entries, (size,))."""
        return self._keys, self._head, self._entries, np.array([self.size])

    def freeze(self, row: int, path: np.ndarray, until: int) -> None:
        """Freezes ``path`` (K <= S, 2) in ``row`` (resting at its last sample past its end), binding its
        segments before ``until``."""
        self.paths[row, : len(path)] = path
        self.paths[row, len(path) :] = path[-1]
        last = min(int(until), self.paths.shape[1] - 1)
        self.until[row] = until
        if last <= 0:
            return
        need = _cells(self.paths[row], 0, last, self.pad, self.size)
        if self._count + need > len(self._entries) or 2 * (self._used + need) > len(self._keys):
            self._grow(self._count + need)
        self._count, self._used = _insert(self._keys, self._head, self._entries, self._count, self._used,
                                          self.paths[row], row, 0, last, self.pad, self.size)

    def release(self, row: int) -> None:
        """Ends the obligation of ``row`` (its entries stay filed and are skipped)."""
        self.until[row] = 0

    def _grow(self, entries: int) -> None:
        capacity = max(2 * len(self._entries), entries)
        grown = np.empty((capacity, 5), dtype=np.int64)
        grown[: self._count] = self._entries[: self._count]
        self._entries = grown
        slots = len(self._keys)
        while slots < 2 * capacity:
            slots *= 2
        self._keys = np.full((slots, 3), -1, dtype=np.int64)
        self._head = np.full(slots, -1, dtype=np.int64)
        self._used = _refile(self._keys, self._head, self._entries, self._count)
