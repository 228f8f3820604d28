"""The pure-Python/scipy planning engine: the fallback where the C kernel cannot be built.

Distances come from scipy's ``csgraph.dijkstra`` on the CSR grid graph (planning.grid), the
re-search from :class:`affordnav.planning.research.Searcher`, routes after a change from a
fresh scipy search on the changed map. Same interface and results as the C engine
(:mod:`affordnav.planning.engine`); slower, most of all on small maps, where building the
CSR graph costs more than the search.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from affordnav.planning.change import Change, footprints
from affordnav.planning.lattice import as_cost_array, check_cell, csr_graph, leave_costs, steps
from affordnav.planning.protocol import ChangeSpec, FloatArray, Many, Problem, Route
from affordnav.planning.research import Searcher


def _cell(index: int, width: int) -> tuple[int, int]:
    y, x = divmod(index, width)
    return (x, y)


class PyEngine:
    """scipy for distance fields, Python for walks and re-searches."""

    name = "python"

    def distances(
        self, costs: FloatArray, width: int, source: int, connectivity: int,
        reverse: bool = False, target: int = -1,
    ) -> FloatArray:
        from scipy.sparse.csgraph import dijkstra

        grid = costs.reshape(-1, width)
        graph = csr_graph(grid, connectivity)
        if not reverse:
            return np.asarray(dijkstra(graph, indices=source), dtype=np.float64)
        d = np.asarray(dijkstra(graph.T.tocsr(), indices=source), dtype=np.float64)
        return leave_costs(grid, d.reshape(grid.shape), _cell(source, width), connectivity).ravel()

    def fields(
        self, costs: FloatArray, width: int, start: int, goal: int, connectivity: int
    ) -> tuple[FloatArray, FloatArray]:
        from scipy.sparse.csgraph import dijkstra

        grid = costs.reshape(-1, width)
        graph = csr_graph(grid, connectivity)
        d_s = np.asarray(dijkstra(graph, indices=start), dtype=np.float64)
        d_g = np.asarray(dijkstra(graph.T.tocsr(), indices=goal), dtype=np.float64)
        d_g = leave_costs(grid, d_g.reshape(grid.shape), _cell(goal, width), connectivity)
        return d_s, d_g.ravel()

    def walk(
        self, dist: FloatArray, costs: FloatArray, width: int, source: int, end: int,
        connectivity: int, reverse: bool,
    ) -> Route | None:
        if math.isinf(dist[end]):
            return []
        d, c = dist.tolist(), costs.tolist()
        height = len(c) // width
        moves = [(s.dx, s.dy, s.factor, s.diagonal) for s in steps(connectivity)]
        inf = math.inf
        route = [end]
        v = end
        while v != source:
            y, x = divmod(v, width)
            nxt = -1
            for dx, dy, f, diag in moves:
                if reverse:  # step on: v -> t along the to-target field
                    tx, ty = x + dx, y + dy
                    if not (0 <= tx < width and 0 <= ty < height):
                        continue
                    t = ty * width + tx
                    if c[t] == inf:
                        continue
                    if diag and (c[y * width + tx] == inf or c[ty * width + x] == inf):
                        continue
                    wgt = c[t] * f if diag else c[t]
                    if d[t] < d[v] and wgt + d[t] == d[v]:
                        nxt = t
                        break
                else:  # step back: u -> v along the from-source field
                    ux, uy = x - dx, y - dy
                    if not (0 <= ux < width and 0 <= uy < height):
                        continue
                    u = uy * width + ux
                    if diag and (c[uy * width + x] == inf or c[y * width + ux] == inf):
                        continue
                    wgt = c[v] * f if diag else c[v]
                    if d[u] < d[v] and d[u] + wgt == d[v]:
                        nxt = u
                        break
            if nxt < 0 or len(route) > len(d):
                return None
            route.append(nxt)
            v = nxt
        return [_cell(i, width) for i in (route if reverse else route[::-1])]

    def search(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        connectivity: int, min_cost: float, changes: Sequence[ChangeSpec], best: float,
    ) -> tuple[FloatArray, str]:
        grid = costs.reshape(-1, width)
        fps = footprints([Change(tuple(c), tuple(v)) for c, v in changes], grid)
        out = np.full(len(changes), best)
        kinds = []
        searcher = None
        for k in range(len(changes)):
            cells_k, new_k = fps.of(k)
            if cells_k.size == 0:
                kinds.append("n")
                continue
            if searcher is None:
                searcher = Searcher(
                    costs=costs.tolist(), d_s=d_s.tolist(), d_g=d_g.tolist(), min_cost=min_cost,
                    width=width, height=grid.shape[0], start=start, steps=steps(connectivity),
                )
            changed = dict(zip(cells_k.tolist(), new_k.tolist(), strict=True))
            out[k] = searcher.cost(changed, best)
            kinds.append("s")
        return out, "".join(kinds)

    def search_path(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        goal: int, connectivity: int, min_cost: float, change: ChangeSpec, best: float,
    ) -> tuple[float, Route | None]:
        """Replans on the changed map (the fallback needs no path bookkeeping)."""
        grid = costs.reshape(-1, width)
        changed = Change(tuple(change[0]), tuple(change[1]))
        fps = footprints([changed], grid)
        if fps.size[0] == 0:
            return best, None
        after = changed.apply(grid).ravel()
        dist = self.distances(after, width, start, connectivity)
        if not dist[goal] < best:
            return best, None
        return float(dist[goal]), self.walk(dist, after, width, start, goal, connectivity, False)

    def evaluate_many(self, problems: Sequence[Problem], connectivity: int) -> Many:
        out: Many = []
        for costs, start, goal, changes in problems:
            grid = as_cost_array(costs)
            (sx, sy), (gx, gy) = check_cell(start, grid.shape), check_cell(goal, grid.shape)
            w = grid.shape[1]
            flat = grid.ravel()
            d_s, d_g = self.fields(flat, w, sy * w + sx, gy * w + gx, connectivity)
            c0 = float(d_s[gy * w + gx])
            got, _ = self.search(flat, d_s, d_g, w, sy * w + sx, connectivity,
                                 float(flat.min()), changes, c0)
            out.append((c0, tuple(float(c) for c in got)))
        return out

    def route_costs(
        self, problems: Sequence[tuple[FloatArray, tuple[int, int], tuple[int, int]]],
        connectivity: int,
    ) -> list[float]:
        out = []
        for costs, start, goal in problems:
            grid = as_cost_array(costs)
            (sx, sy), (gx, gy) = check_cell(start, grid.shape), check_cell(goal, grid.shape)
            w = grid.shape[1]
            d = self.distances(grid.ravel(), w, sy * w + sx, connectivity, target=gy * w + gx)
            out.append(float(d[gy * w + gx]))
        return out

    def replan_many(self, problems: Sequence[Problem], connectivity: int) -> Many:
        out: Many = []
        for costs, start, goal, changes in problems:
            grid = as_cost_array(costs)
            maps = [grid]
            for cells, new_costs in changes:
                if len(cells) != len(new_costs):
                    raise ValueError("a change needs exactly one new cost per cell")
                rebuilt = grid.copy()
                for cell, c in zip(cells, new_costs, strict=True):
                    (x, y) = check_cell(cell, grid.shape)
                    rebuilt[y, x] = c
                maps.append(as_cost_array(rebuilt))
            found = self.route_costs([(m, start, goal) for m in maps], connectivity)
            out.append((found[0], tuple(found[1:])))
        return out
