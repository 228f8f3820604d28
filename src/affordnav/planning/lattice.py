"""The grid as a graph: moves, cost-map checks, the CSR matrix, and the route result type.

Everything here is plain geometry on a cost map ``costs[y, x]`` (the cost of *entering* a
cell, ``inf`` impassable, every finite cost > 0; conventions in :mod:`affordnav.planning.grid`),
shared by the planning engines (``engine.py``, ``pyengine.py``), the exact re-search
(``research.py``) and the cell changes (``change.py``), none of which plans on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from affordnav.scene.model import Cell

if TYPE_CHECKING:
    import scipy.sparse as sp

SQRT2 = math.sqrt(2.0)

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Step:
    """One move ``(dx, dy)`` and its cost factor (1 orthogonal, √2 diagonal)."""

    dx: int
    dy: int
    factor: float

    @property
    def diagonal(self) -> bool:
        return self.dx != 0 and self.dy != 0


@lru_cache(maxsize=2)
def steps(connectivity: int) -> tuple[Step, ...]:
    """The moves of a 4- or 8-connected grid, ordered by flat offset ``dy * width + dx``.

    The order makes the column indices of every CSR row ascend without a sort.
    """
    if connectivity == 4:
        moves = [(0, -1), (-1, 0), (1, 0), (0, 1)]
    elif connectivity == 8:
        moves = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)]
    else:
        raise ValueError(f"connectivity must be 4 or 8, not {connectivity!r}")
    return tuple(Step(dx, dy, SQRT2 if dx and dy else 1.0) for dx, dy in moves)


def as_cost_array(costs: ArrayLike) -> FloatArray:
    """A validated read-only float64 copy of a cost map (2-D, no NaN, finite costs > 0)."""
    arr = np.array(costs, dtype=np.float64, copy=True)
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError("a cost map must be a non-empty two-dimensional array")
    if not (arr > 0).all():  # one pass; NaN fails it too
        if np.isnan(arr).any():
            raise ValueError("a cost map may not hold NaN")
        raise ValueError("costs must be > 0 (inf = impassable)")
    arr.setflags(write=False)
    return arr


def check_cell(cell: Cell, shape: tuple[int, ...]) -> Cell:
    """``cell`` as a plain ``(x, y)`` int tuple; ValueError if it lies outside ``shape``."""
    x, y = int(cell[0]), int(cell[1])
    if not (0 <= x < shape[1] and 0 <= y < shape[0]):
        raise ValueError(f"cell {(x, y)} lies outside the {shape[1]}x{shape[0]} map")
    return (x, y)


@dataclass(frozen=True)
class PathResult:
    """A planned route: its cost (``inf`` if none) and cells from start to goal (``()`` if none)."""

    cost: float
    path: tuple[Cell, ...]


def csr_graph(costs: FloatArray, connectivity: int) -> sp.csr_array:
    """The grid graph as scipy CSR, built with array operations only.

    Row ``r`` lists the edges ``r → n`` into passable neighbours ``n``, weighted
    ``f · cost[n]`` (``f`` = √2 for a diagonal step). An impassable ``r`` keeps its edges out:
    it can be a path's first cell, whose cost is never paid.
    """
    import scipy.sparse as sp

    h, w = costs.shape
    n = h * w
    padded = np.pad(costs, 1, constant_values=np.inf)
    passable = np.isfinite(padded)
    moves = steps(connectivity)
    valid = np.empty((n, len(moves)), dtype=bool)
    for k, m in enumerate(moves):
        nb = (slice(1 + m.dy, 1 + m.dy + h), slice(1 + m.dx, 1 + m.dx + w))
        ok = passable[nb]
        if m.diagonal:
            ok = ok & passable[1 : 1 + h, 1 + m.dx : 1 + m.dx + w]
            ok &= passable[1 + m.dy : 1 + m.dy + h, 1 : 1 + w]
        valid[:, k] = ok.ravel()
    offsets = np.array([m.dy * w + m.dx for m in moves], dtype=np.int64)
    factors = np.array([m.factor for m in moves])
    pos = np.flatnonzero(valid)
    rows, k_of = np.divmod(pos, len(moves))
    indices = rows + offsets[k_of]
    flat = costs.ravel()
    data = flat[indices]
    if connectivity == 8:
        data = data * factors[k_of]
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.count_nonzero(valid, axis=1), out=indptr[1:])
    return sp.csr_array((data, indices, indptr), shape=(h * w, h * w))


def leave_costs(
    costs: FloatArray, to_target: FloatArray, target: Cell, connectivity: int
) -> FloatArray:
    """Fill in the cost-to-target of impassable cells other than the target itself.

    Such a cell can only start a path, so its cost is the cheapest legal first step onto a
    passable cell plus that cell's cost-to-target.
    """
    blocked = ~np.isfinite(costs)
    blocked[target[1], target[0]] = False
    if not blocked.any():
        return to_target
    h, w = costs.shape
    out = to_target.copy()
    onward = np.pad(to_target, 1, constant_values=np.inf)
    entered = np.pad(costs, 1, constant_values=np.inf)
    passable = np.isfinite(entered)
    best = np.full((h, w), np.inf)
    for m in steps(connectivity):
        nb = (slice(1 + m.dy, 1 + m.dy + h), slice(1 + m.dx, 1 + m.dx + w))
        cand = onward[nb] + (entered[nb] * m.factor if m.diagonal else entered[nb])
        if m.diagonal:
            ok = passable[1 : 1 + h, 1 + m.dx : 1 + m.dx + w]
            ok = ok & passable[1 + m.dy : 1 + m.dy + h, 1 : 1 + w]
            cand = np.where(ok, cand, np.inf)
        np.minimum(best, cand, out=best)
    out[blocked] = best[blocked]
    return out
