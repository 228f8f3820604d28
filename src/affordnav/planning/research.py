"""Bounded decrease-only re-search: the exact fallback for any footprint.

Labels start at the original distances ``d_s`` (still valid upper bounds after costs drop).
The changed edges are relaxed from those labels; then only *decreases* propagate, best
first by ``label + h(v)``, where ``h`` is a lower bound on the changed map's cost-to-goal:
a route from ``v`` either uses no changed edge (cost ≥ ``d_g(v)``) or, after its last
changed edge into a head cell ``c``, follows an unchanged route (cost ≥ ``d_g(c)``), so

    h(v) = min(d_g(v), min_c  c_min · steps(v, c) + d_g(c)).

A node is expanded only while its key is below the best route found so far; each improved
label ``D(v)`` offers the route ``D(v) + d_g(v)`` (new prefix, old suffix) as a new bound.
docs/counterfactual.md proves the result equals replanning.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Mapping, Sequence

from affordnav.planning.lattice import Step


class Searcher:
    """Shared read-only inputs of all re-searches on one baseline, as Python lists for speed."""

    def __init__(
        self,
        *,
        costs: Sequence[float],
        d_s: Sequence[float],
        d_g: Sequence[float],
        min_cost: float,
        width: int,
        height: int,
        start: int,
        steps: Sequence[Step],
    ) -> None:
        self.costs = costs
        self.d_s = d_s
        self.d_g = d_g
        self.min_cost = min_cost
        self.width = width
        self.height = height
        self.start = start
        self.steps = tuple((s.dx, s.dy, s.factor, s.diagonal) for s in steps)
        self.diagonal = any(s.diagonal for s in steps)

    def cost(self, changed: Mapping[int, float], best: float) -> float:
        """The exact route cost with cell costs ``changed`` (flat index → new cost).

        ``best`` must be the cost of some route on the changed map (C0 always qualifies).
        """
        costs, d_s, d_g = self.costs, self.d_s, self.d_g
        w, hgt = self.width, self.height
        inf = float("inf")

        def cost_of(i: int) -> float:
            c = changed.get(i)
            return costs[i] if c is None else c

        heads = set(changed)
        if self.diagonal:
            # a cell that becomes passable may legalise diagonals between its neighbours
            for i in changed:
                if costs[i] == inf:
                    y, x = divmod(i, w)
                    for nx, ny in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
                        if 0 <= nx < w and 0 <= ny < hgt:
                            heads.add(ny * w + nx)

        heads = {v for v in heads if cost_of(v) < inf}
        h = self._heuristic(heads, min(self.min_cost, min(changed.values(), default=inf)))

        label: dict[int, float] = {self.start: 0.0}
        heap: list[tuple[float, float, int]] = []

        def improve(v: int, d: float) -> None:
            nonlocal best
            if d >= label.get(v, d_s[v]):
                return
            label[v] = d
            bound = d + d_g[v]
            if bound < best:
                best = bound
            key = d + h(v)
            if key < best:
                heapq.heappush(heap, (key, d, v))

        for v in heads:
            cv = cost_of(v)
            y, x = divmod(v, w)
            for dx, dy, factor, diag in self.steps:
                ux, uy = x - dx, y - dy
                if not (0 <= ux < w and 0 <= uy < hgt):
                    continue
                if diag and (cost_of(y * w + ux) == inf or cost_of(uy * w + x) == inf):
                    continue
                du = d_s[uy * w + ux]
                if du < inf:
                    improve(v, du + factor * cv)

        while heap:
            key, d, v = heapq.heappop(heap)
            if key >= best:
                break
            if d > label[v]:
                continue
            y, x = divmod(v, w)
            for dx, dy, factor, diag in self.steps:
                tx, ty = x + dx, y + dy
                if not (0 <= tx < w and 0 <= ty < hgt):
                    continue
                t = ty * w + tx
                ct = cost_of(t)
                if ct == inf:
                    continue
                if diag and (cost_of(y * w + tx) == inf or cost_of(ty * w + x) == inf):
                    continue
                improve(t, d + factor * ct)
        return best

    def _heuristic(self, heads: set[int], c_min: float) -> Callable[[int], float]:
        """``h(v)``: a lower bound on the cost from ``v`` to the goal on the changed map."""
        d_g, w = self.d_g, self.width
        exits = [(v % w, v // w, d_g[v]) for v in heads if d_g[v] < float("inf")]
        chebyshev = self.diagonal
        if len(exits) > 24:  # one box around all heads keeps h O(1) per node
            x0, x1 = min(e[0] for e in exits), max(e[0] for e in exits)
            y0, y1 = min(e[1] for e in exits), max(e[1] for e in exits)
            floor = min(e[2] for e in exits)

            def boxed(v: int) -> float:
                y, x = divmod(v, w)
                ex = max(x0 - x, 0, x - x1)
                ey = max(y0 - y, 0, y - y1)
                far = max(ex, ey) if chebyshev else ex + ey
                return min(d_g[v], c_min * far + floor)

            return boxed

        def per_head(v: int) -> float:
            y, x = divmod(v, w)
            best = d_g[v]
            for cx, cy, rest in exits:
                ex, ey = abs(x - cx), abs(y - cy)
                bound = c_min * (max(ex, ey) if chebyshev else ex + ey) + rest
                if bound < best:
                    best = bound
            return best

        return per_head
