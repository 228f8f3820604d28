"""Counterfactual route costs: what would the route cost if these cells were cheaper?

``evaluate`` returns, for each ``Change``, the cost of the shortest route on the cost map
with that change applied, exactly as replanning would (``method="brute"`` does replan).
The fast method plans once on the original map (fields ``d_s``, ``d_g``) and then picks per
change the cheapest method that is provably exact for it:

- ``noop``: no cell gets cheaper → C0;
- ``relax``: the changed cells only make edges *into* them cheaper and the footprint is
  small (≤ ``MAX_RELAX`` cells) → closed form over the footprint, vectorised over all such
  changes; kept where the no-excursion certificate holds;
- ``search``: everything else, and every uncertified relaxation → bounded decrease-only
  re-search seeded at the footprint.

With the compiled engine every change that lowers a cell goes straight to the re-search,
in C: exact for any footprint (Theorem 3), and on every measured size cheaper than the
vectorised relaxation's numpy overhead (docs/planner.md). The pure-Python fallback keeps the
``relax`` closed form, which saves it most Python-level searches.

:func:`evaluate_on` evaluates on a :class:`Baseline` planned once (the explainer shares it
between the baseline route, the candidates and the factors' routes, :func:`route_after`).
See docs/counterfactual.md for the proofs and the float tolerance.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from affordnav.planning.baseline import Baseline
from affordnav.planning.brute import evaluate_brute
from affordnav.planning.change import Change, Footprints, footprints
from affordnav.planning.engine import Engine, default
from affordnav.planning.footprint import relax
from affordnav.planning.grid import FloatArray, GridGraph, PathResult, steps
from affordnav.planning.research import Searcher
from affordnav.scene.model import Cell

__all__ = [
    "Baseline",
    "Change",
    "Method",
    "evaluate",
    "evaluate_fast",
    "evaluate_many",
    "evaluate_on",
    "methods_for",
    "route_after",
]

MAX_RELAX = 16
Method = Literal["noop", "relax", "search"]


def methods_for(fps: Footprints, connectivity: int) -> list[Method]:
    """Per change, the cheapest method that is exact for it (before certification)."""
    search = fps.size > MAX_RELAX
    if connectivity == 8:
        search |= fps.opens  # a newly passable cell may legalise diagonals around it
    kinds = np.where(fps.size == 0, "noop", np.where(search, "search", "relax"))
    return cast(list[Method], kinds.tolist())


def evaluate(
    costs: ArrayLike,
    start: Cell,
    goal: Cell,
    changes: Sequence[Change],
    connectivity: int = 4,
    method: Literal["fast", "brute"] = "fast",
) -> FloatArray:
    """Route cost from ``start`` to ``goal`` with each change applied, one per change."""
    if method == "brute":
        return evaluate_brute(costs, start, goal, changes, connectivity)
    if method != "fast":
        raise ValueError(f"method must be 'fast' or 'brute', not {method!r}")
    return evaluate_fast(costs, start, goal, changes, connectivity)[0]


def evaluate_fast(
    costs: ArrayLike,
    start: Cell,
    goal: Cell,
    changes: Sequence[Change],
    connectivity: int = 4,
    engine: Engine | None = None,
) -> tuple[FloatArray, list[Method]]:
    """The fast evaluation and the method that decided each change (``engine``: default
    :func:`affordnav.planning.engine.default`)."""
    return evaluate_on(Baseline.plan(costs, start, goal, connectivity, engine), changes)


def evaluate_on(
    base: Baseline, changes: Sequence[Change]
) -> tuple[FloatArray, list[Method]]:
    """Every change's exact route cost on the baseline's map, and the method used."""
    if base.engine.name == "c":
        out, kinds = base.engine.search(
            base.costs, base.d_s, base.d_g, base.width, base.start, base.connectivity,
            base.min_cost, [(c.cells, c.new_costs) for c in changes], base.c0,
        )
        return out, ["noop" if k == "n" else "search" for k in kinds]
    return _evaluate_relaxing(base, changes)


def evaluate_many(
    problems: Iterable[tuple[ArrayLike, Cell, Cell, Sequence[Change]]],
    connectivity: int = 4,
    engine: Engine | None = None,
) -> list[tuple[float, tuple[float, ...]]]:
    """For many maps at once: each problem's C0 and every change's exact route cost.

    A problem is ``(costs, start, goal, changes)`` as for :func:`evaluate`; the result per
    problem is ``(C0, (cost after change 0, …))``, equal to ``evaluate``'s. With the C
    engine the whole list is one call: no Python runs between two maps, which is what the
    paper benchmark's thousands of 15 × 15 maps need (docs/planner.md).
    """
    steps(connectivity)
    specs = [
        (np.ascontiguousarray(costs, dtype=np.float64), start, goal,
         [(c.cells, c.new_costs) for c in changes])
        for costs, start, goal, changes in problems
    ]
    return (engine or default()).evaluate_many(specs, connectivity)


def route_after(base: Baseline, change: Change) -> PathResult:
    """The cheapest route with ``change`` applied, read off the baseline's fields.

    The re-search that costs the change also leaves its route: the improved labels back to
    the original ``d_s`` field, then the original ``d_g`` field to the goal (both walks are
    routes on the changed map too, since costs only drop). A change that improves nothing
    keeps the baseline route.
    """
    cost, cells = base.engine.search_path(
        base.costs, base.d_s, base.d_g, base.width, base.start, base.goal, base.connectivity,
        base.min_cost, (change.cells, change.new_costs), base.c0,
    )
    if cells is not None:
        return PathResult(cost, tuple(cells))
    if cost < base.c0:  # labels that absorbed a weight: replan on the changed map
        return GridGraph(change.apply(base.grid), base.connectivity, base.engine).shortest_path(
            base.cell(base.start), base.cell(base.goal)
        )
    return base.route()


def _evaluate_relaxing(
    base: Baseline, changes: Sequence[Change]
) -> tuple[FloatArray, list[Method]]:
    """noop / relax / search, with the relaxation vectorised in numpy (fallback engine)."""
    fps = footprints(changes, base.grid)
    methods = methods_for(fps, base.connectivity)
    out = np.full(len(changes), base.c0)

    relaxing = np.flatnonzero(np.array(methods) == "relax")
    bucket = np.ceil(np.log2(np.maximum(fps.size[relaxing], 1))).astype(np.int64)
    for b in np.unique(bucket):  # sizes 1, 2, 3–4, 5–8, 9–16: little padding
        group = relaxing[bucket == b]
        cells, new = _padded(fps, group)
        relaxed = relax(base, cells, new)
        out[group] = relaxed.cost
        for k in group[~relaxed.certified].tolist():
            methods[k] = "search"

    searching = [k for k, m in enumerate(methods) if m == "search"]
    if searching:
        searcher = _searcher(base)
        for k in searching:
            cells_k, new_k = fps.of(k)
            changed = dict(zip(cells_k.tolist(), new_k.tolist(), strict=True))
            out[k] = searcher.cost(changed, float(out[k]))
    return out, methods


def _padded(fps: Footprints, group: NDArray[np.int64]) -> tuple[NDArray[np.int64], FloatArray]:
    """The footprints of ``group`` as rows of a ``-1``-padded cell matrix and cost matrix."""
    sizes = fps.size[group]
    row = np.repeat(np.arange(group.size), sizes)
    pos = np.arange(row.size) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    src = np.repeat(fps.first[group], sizes) + pos
    cells = np.full((group.size, int(sizes.max())), -1, dtype=np.int64)
    new = np.full(cells.shape, np.inf)
    cells[row, pos] = fps.cells[src]
    new[row, pos] = fps.new[src]
    return cells, new


def _searcher(base: Baseline) -> Searcher:
    return Searcher(
        costs=base.costs.tolist(),
        d_s=base.d_s.tolist(),
        d_g=base.d_g.tolist(),
        min_cost=base.min_cost,
        width=base.width,
        height=base.height,
        start=base.start,
        steps=base.steps,
    )
