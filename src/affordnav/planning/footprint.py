"""Closed-form counterfactual costs for small footprints, vectorised over many changes.

For a footprint F whose changes only lower the weights of edges *into* F (always true on
4-connected grids; on 8-connected grids when no cell of F turns from impassable to passable),
every route either avoids F (cost ≥ C0) or, if it visits F in one contiguous block, costs

    d_s(u) + w'(u → a) + dist_F(a, b) + d_g(b)

for some entry ``u → a`` and exit cell ``b``: seeds ``S(a) = min_u d_s(u) + w'(u → a)``,
an all-pairs relaxation inside F (Floyd–Warshall on ≤ 16 cells) and the exit ``d_g(b)``.
A route that leaves F and re-enters it is never needed when every inside distance is at
most the cheapest conceivable excursion between the same two cells; ``certified`` reports
that test per change. docs/counterfactual.md proves both claims.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from affordnav.planning.baseline import Baseline
from affordnav.planning.lattice import FloatArray

INF = np.inf


@dataclass(frozen=True)
class Relaxed:
    """Per change: the relaxed cost (an upper bound, exact where ``certified``)."""

    cost: FloatArray
    certified: NDArray[np.bool_]


def relax(base: Baseline, cells: NDArray[np.int64], new: FloatArray) -> Relaxed:
    """Relax ``K`` footprints of ``m`` cells each at once.

    ``cells[k, i]`` is a flat cell index and ``new[k, i]`` its new cost; a padding slot has
    ``cells == -1``. No footprint may repeat a cell.
    """
    k_count, m = cells.shape
    real = cells >= 0
    flat = np.where(real, cells, 0)
    ys, xs = np.divmod(flat, base.width)
    new = np.where(real, new, INF)
    seeds = _seeds(base, xs, ys, new)
    seeds[real & (flat == base.start)] = 0.0

    dx = xs[:, None, :] - xs[:, :, None]  # [k, i, j] = step i → j
    dy = ys[:, None, :] - ys[:, :, None]
    adx, ady = np.abs(dx), np.abs(dy)
    pair = real[:, :, None] & real[:, None, :]
    dist = np.where(pair & (adx + ady == 1), new[:, None, :], INF)
    if base.connectivity == 8:
        corner_a = base.passable[ys[:, :, None] * base.width + xs[:, None, :]]
        corner_b = base.passable[ys[:, None, :] * base.width + xs[:, :, None]]
        diagonal = pair & (adx == 1) & (ady == 1) & corner_a & corner_b
        dist = np.where(diagonal, np.sqrt(2.0) * new[:, None, :], dist)
    eye = np.eye(m, dtype=bool)[None, :, :] & pair
    dist = np.where(eye, 0.0, dist)
    for p in range(m):
        dist = np.minimum(dist, dist[:, :, p, None] + dist[:, None, p, :])

    reach = np.min(seeds[:, :, None] + dist, axis=1)  # cheapest arrival at each cell
    exits = np.where(real, reach + base.d_g[flat], INF)
    cost = np.minimum(base.c0, exits.min(axis=1)) if m else np.full(k_count, base.c0)

    if base.connectivity == 4:
        moves = adx + ady
        extra = np.maximum(moves - 1, 1)
        extra = extra + ((extra + 1 - moves) % 2)  # a 4-connected walk keeps the parity
    else:
        extra = np.maximum(np.maximum(adx, ady) - 1, 1)
    excursion = extra * base.min_cost + new[:, None, :]
    ok = ~pair | eye | (dist <= excursion)
    return Relaxed(cost, ok.all(axis=(1, 2)))


def _seeds(
    base: Baseline, xs: NDArray[np.int64], ys: NDArray[np.int64], new: FloatArray
) -> FloatArray:
    """``S[k, i]`` = cheapest arrival in cell ``i`` by one step from a cell at its d_s."""
    h, w = base.height, base.width
    seeds = np.full(xs.shape, INF)
    for st in base.steps:
        ux, uy = xs - st.dx, ys - st.dy
        ok = (ux >= 0) & (ux < w) & (uy >= 0) & (uy < h)
        u = np.where(ok, uy * w + ux, 0)
        if st.diagonal:
            ok &= base.passable[np.where(ok, ys * w + ux, 0)]
            ok &= base.passable[np.where(ok, uy * w + xs, 0)]
        cand = np.where(ok, base.d_s[u], INF) + st.factor * new
        np.minimum(seeds, cand, out=seeds)
    return seeds
