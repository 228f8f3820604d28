"""Shared by the benchmark scripts: the median wall time of repeated calls, the unit of
work the Dijkstra-equivalent tables count in, and the comparison of two trees (``--before``)."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the hidden option a script answers ``compare_trees`` with: one JSON line {row: value}
ROWS_JSON = "--rows-json"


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


def compare_trees(script: str, argv: Sequence[str], before: Path, rounds: int,
                  what: str) -> None:
    """Run ``script argv --rows-json`` in this tree and in ``before`` (an earlier tree's
    ``src/``, through ``PYTHONPATH``), fresh processes, ``rounds`` times, in the order
    before-after then after-before (a drift of the shared machine's speed within a round
    cancels out), and print each row's median over the rounds, its range and after/before.
    ``what`` names the rows' unit."""
    if not (before / "affordnav" / "__init__.py").is_file():
        # a PYTHONPATH without the package would silently measure the installed one twice
        print(f"{Path(script).name}: --before {before}: no affordnav package there (give an "
              "earlier tree's src/ folder)", file=sys.stderr)
        raise SystemExit(2)
    trees = {"before": str(before.resolve()), "after": str(ROOT / "src")}
    rows: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
    for r in range(rounds):
        for name in (list(trees) if r % 2 == 0 else list(reversed(trees))):
            out = subprocess.run([sys.executable, script, *argv, ROWS_JSON],
                                 env=dict(os.environ, PYTHONPATH=trees[name]), check=True,
                                 capture_output=True, text=True).stdout
            rows[name].append(json.loads(out.strip().splitlines()[-1]))
    print(f"{rounds} rounds (before = {before}), {what}, median (range) over the rounds; "
          f"load at the end {os.getloadavg()[0]:.2f}")
    width = max(len(k) for k in rows["after"][0])
    print(f"{'':<{width}}{'before':>24}{'after':>24}{'after/before':>14}")
    for key in rows["after"][0]:
        cells = []
        for name in trees:
            values = [row.get(key, float("nan")) for row in rows[name]]
            cells.append((statistics.median(values), min(values), max(values)))
        ratio = cells[1][0] / cells[0][0] if cells[0][0] else float("nan")
        print(f"{key:<{width}}" + "".join(f"{m:.2f} ({lo:.2f}-{hi:.2f})".rjust(24)
                                          for m, lo, hi in cells) + f"{ratio:>14.2f}")
