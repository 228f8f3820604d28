"""Shortest paths on a grid cost map.

A cost map ``costs[y, x]`` (float64) holds the cost of *entering* a cell: ``inf`` means
impassable, every finite cost is > 0. A path's cost is the sum of the costs of the cells it
enters (the start is not paid, the goal is). On 8-connected grids a diagonal step costs
√2 × the entered cell's cost and is forbidden when either orthogonal cell it passes is
impassable (no corner cutting). Edges leave every cell, impassable ones included, but only
enter passable cells: so a start inside an impassable object can leave it, nothing else can
enter it, and an impassable goal is unreachable (cost ``inf``) unless it is the start itself
(cost 0, nothing is entered).

The searches run on the cost array itself, in the planning engine
(:mod:`affordnav.planning.engine`: a compiled C kernel, or scipy where none can be built;
docs/planner.md). The same graph as a directed CSR matrix, whose edge ``u → v`` weighs what
entering ``v`` costs, is :func:`csr_graph` (``GridGraph.graph``): the scipy engine searches it
and the tests compare the kernel with scipy on it. It stores only finite, strictly positive
weights and at most one entry per ``(u, v)``, because scipy sums duplicate entries and treats
an explicit 0 as an edge.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from affordnav.planning.lattice import (
    SQRT2,
    FloatArray,
    PathResult,
    Step,
    as_cost_array,
    check_cell,
    csr_graph,
    leave_costs,
    steps,
)
from affordnav.scene.model import Cell

if TYPE_CHECKING:
    import scipy.sparse as sp

    from affordnav.planning.engine import Engine

__all__ = [
    "SQRT2", "FloatArray", "GridGraph", "PathResult", "Step", "as_cost_array", "check_cell",
    "csr_graph", "leave_costs", "route_costs", "shortest_path", "steps",
]

class GridGraph:
    """The directed grid graph of one cost map, built once and queried many times.

    Searches run in ``engine`` (default: :func:`affordnav.planning.engine.default`) on the
    cost array; the CSR matrix (``graph``, ``transposed``) is built only when asked for.
    """

    def __init__(
        self, costs: ArrayLike, connectivity: int = 4, engine: Engine | None = None
    ) -> None:
        steps(connectivity)
        self.costs = as_cost_array(costs)
        self.connectivity = connectivity
        if engine is None:
            from affordnav.planning.engine import default

            engine = default()
        self.engine = engine
        self.flat = self.costs.ravel()

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.costs.shape[0]), int(self.costs.shape[1]))

    @cached_property
    def graph(self) -> sp.csr_array:
        """The graph as a scipy CSR matrix (:func:`csr_graph`)."""
        return csr_graph(self.costs, self.connectivity)

    @cached_property
    def transposed(self) -> sp.csr_array:
        """The edges reversed: Dijkstra on it gives costs *to* a target.

        Transposing the forward CSR is about six times cheaper than building the reverse
        graph from the cost map. It also keeps the forward edges that leave an impassable
        cell; reversed they only lead *into* such cells, which have no edges out in the
        reverse graph, so they change no label of a passable cell, and the labels they give
        impassable cells are the one-step-out costs ``leave_costs`` computes anyway.
        """
        return self.graph.T.tocsr()

    def index(self, cell: Cell) -> int:
        x, y = check_cell(cell, self.shape)
        return y * self.shape[1] + x

    def cell(self, index: int) -> Cell:
        y, x = divmod(int(index), self.shape[1])
        return (x, y)

    def distances_from(self, cell: Cell) -> FloatArray:
        """``d[y, x]`` = cost of the cheapest path from ``cell`` to ``(x, y)``."""
        d = self.engine.distances(self.flat, self.shape[1], self.index(cell), self.connectivity)
        return d.reshape(self.shape)

    def distances_to(self, cell: Cell) -> FloatArray:
        """``d[y, x]`` = cost of the cheapest path from ``(x, y)`` to ``cell``.

        The cost of ``(x, y)`` itself is not included (it is that path's start), so an
        impassable cell has a finite distance if it can step out onto a route.
        """
        d = self.engine.distances(
            self.flat, self.shape[1], self.index(cell), self.connectivity, reverse=True
        )
        return d.reshape(self.shape)

    def distance_fields(self, start: Cell, goal: Cell) -> tuple[FloatArray, FloatArray]:
        """``(distances_from(start), distances_to(goal))``, in one engine call."""
        d_s, d_g = self.engine.fields(
            self.flat, self.shape[1], self.index(start), self.index(goal), self.connectivity
        )
        return d_s.reshape(self.shape), d_g.reshape(self.shape)

    def cost(self, start: Cell, goal: Cell) -> float:
        """The cheapest path cost from ``start`` to ``goal`` (``inf`` if unreachable)."""
        s, g = self.index(start), self.index(goal)
        return float(self.engine.distances(self.flat, self.shape[1], s, self.connectivity,
                                           target=g)[g])

    def shortest_path(self, start: Cell, goal: Cell) -> PathResult:
        """The cheapest path from ``start`` to ``goal`` and its cost."""
        s, g = self.index(start), self.index(goal)
        w = self.shape[1]
        dist = self.engine.distances(self.flat, w, s, self.connectivity, target=g)
        return self.route(dist, s, g)

    def route(self, dist: FloatArray, s: int, g: int) -> PathResult:
        """The route to ``g`` read off ``dist``, a field from ``s`` (settled up to ``g``)."""
        if not math.isfinite(dist[g]):
            return PathResult(math.inf, ())
        w = self.shape[1]
        cells = self.engine.walk(dist, self.flat, w, s, g, self.connectivity, False)
        if cells is None:  # labels that absorbed a weight (costs 1e16 apart): predecessors
            cells = [self.cell(i) for i in self._predecessor_route(s, g)]
        return PathResult(float(dist[g]), tuple(cells))

    def _predecessor_route(self, s: int, g: int) -> list[int]:
        from scipy.sparse.csgraph import dijkstra

        _, pred = dijkstra(self.graph, indices=s, return_predecessors=True)
        nodes = [g]
        while nodes[-1] != s:
            nodes.append(int(pred[nodes[-1]]))
        return nodes[::-1]


def shortest_path(costs: ArrayLike, start: Cell, goal: Cell, connectivity: int = 4) -> PathResult:
    """The cheapest path from ``start`` to ``goal`` on the cost map ``costs[y, x]``."""
    return GridGraph(costs, connectivity).shortest_path(start, goal)


def route_costs(
    problems: Iterable[tuple[ArrayLike, Cell, Cell]],
    connectivity: int = 4,
    engine: Engine | None = None,
) -> list[float]:
    """The cheapest route cost of each ``(costs, start, goal)``, ``inf`` where unreachable.

    Each is a plain search from the start that stops at the goal (equal to
    ``shortest_path(...).cost``); with the C engine all maps are one call, for callers that
    replan thousands of small maps on their own (an independent oracle).
    """
    steps(connectivity)
    if engine is None:
        from affordnav.planning.engine import default

        engine = default()
    specs = [(np.ascontiguousarray(c, dtype=np.float64), s, g) for c, s, g in problems]
    return engine.route_costs(specs, connectivity)
