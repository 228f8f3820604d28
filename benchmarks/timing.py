"""Shared by the benchmark scripts: the median wall time of repeated calls, and the unit of
work the Dijkstra-equivalent tables count in."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_time(fn: Callable[[], object], repeats: int) -> float:
    """Median seconds of ``repeats`` calls of ``fn`` (at least one)."""
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def scipy_unit(costs: object, start: tuple[int, int]) -> object:
    """The unit of the Dijkstra-equivalent tables: one scipy Dijkstra from ``start`` including
    its CSR build (the planner before its C kernel, ``shortest_path`` without the path walk),
    so that tables from before and after the kernel compare."""
    from scipy.sparse.csgraph import dijkstra

    from affordnav.planning.grid import as_cost_array, csr_graph

    arr = as_cost_array(costs)  # type: ignore[arg-type]
    return dijkstra(csr_graph(arr, 4), indices=start[1] * arr.shape[1] + start[0],
                    return_predecessors=True)
