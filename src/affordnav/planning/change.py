"""A hypothetical intervention on a cost map and the cells it really lowers."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from affordnav.planning.lattice import FloatArray, check_cell
from affordnav.scene.model import Cell


@dataclass(frozen=True)
class Change:
    """A hypothetical intervention: each cell in ``cells`` gets the matching new cost."""

    cells: tuple[Cell, ...]
    new_costs: tuple[float, ...]

    def __post_init__(self) -> None:
        cells = tuple((int(x), int(y)) for x, y in self.cells)
        new_costs = tuple(float(c) for c in self.new_costs)
        if len(cells) != len(new_costs):
            raise ValueError("a change needs exactly one new cost per cell")
        if len(set(cells)) != len(cells):
            raise ValueError("a change may name each cell only once")
        if any(math.isnan(c) or c <= 0 for c in new_costs):
            raise ValueError("new costs must be > 0 (inf = impassable)")
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "new_costs", new_costs)

    def apply(self, costs: FloatArray) -> FloatArray:
        """A copy of ``costs`` with this change applied."""
        out = np.array(costs, dtype=np.float64, copy=True)
        for (x, y), c in zip(self.cells, self.new_costs, strict=True):
            out[y, x] = c
        return out


@dataclass(frozen=True)
class Footprints:
    """The cells each change really lowers, for many changes at once.

    Change ``k`` lowers ``cells[first[k] : first[k] + size[k]]`` (flat indices, in the order
    given) to ``new[...]``; ``opens[k]`` says whether one of them was impassable.
    """

    cells: NDArray[np.int64]
    new: FloatArray
    first: NDArray[np.int64]
    size: NDArray[np.int64]
    opens: NDArray[np.bool_]

    def of(self, k: int) -> tuple[NDArray[np.int64], FloatArray]:
        lo, hi = int(self.first[k]), int(self.first[k] + self.size[k])
        return self.cells[lo:hi], self.new[lo:hi]


def footprints(changes: Sequence[Change], costs: FloatArray) -> Footprints:
    """The changes' effective footprints; ValueError if a change leaves the map or raises a cost."""
    h, w = costs.shape
    counts = np.fromiter((len(c.cells) for c in changes), dtype=np.int64, count=len(changes))
    total = int(counts.sum())
    xy = np.fromiter(
        (v for c in changes for cell in c.cells for v in cell), dtype=np.int64, count=2 * total
    ).reshape(total, 2)
    new = np.fromiter((v for c in changes for v in c.new_costs), dtype=np.float64, count=total)
    outside = (xy[:, 0] < 0) | (xy[:, 0] >= w) | (xy[:, 1] < 0) | (xy[:, 1] >= h)
    if outside.any():
        check_cell(tuple(xy[int(np.argmax(outside))]), (h, w))  # raises
    idx = xy[:, 1] * w + xy[:, 0]
    old = costs.ravel()[idx]
    if (new > old).any():
        x, y = (int(v) for v in xy[int(np.argmax(new > old))])
        raise ValueError(f"a change may only lower costs; it raises the cost of cell {(x, y)}")
    lower = new < old
    owner = np.repeat(np.arange(len(changes)), counts)[lower]
    size = np.bincount(owner, minlength=len(changes)).astype(np.int64)
    first = np.cumsum(size) - size
    opens = np.bincount(owner, weights=np.isinf(old[lower]), minlength=len(changes)) > 0
    return Footprints(idx[lower], new[lower], first, size, opens)
