"""Fast vs brute-force counterfactual evaluation of all K candidate changes.

Builds random 300×300 office-like cost maps (rooms behind walls, closed doors, persons,
furniture, clutter), draws K candidate interventions (doors opened, persons stepping aside,
furniture moved, several objects at once), and times ``evaluate(method="fast")`` against
``evaluate(method="brute")`` in the same run. Prints a table with medians over repeats, the
speedup, and whether the results agree. Brute force replans with the planner's engine (the C
kernel, stopping at the goal); ``scipy brute`` is the same replanning on the pure-Python/scipy
engine (CSR build + scipy Dijkstra per change), the reference of the tables before the kernel.

    python3 benchmarks/bench_counterfactual.py [--size 300] [--ks 20 100 500] [--repeats 3]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
from collections import Counter
from datetime import date
from functools import partial

import numpy as np
import scipy
from timing import median_time  # benchmarks/timing.py, beside this script

from affordnav.planning import engine
from affordnav.planning.brute import evaluate_brute
from affordnav.planning.counterfactual import Change, evaluate, evaluate_fast
from affordnav.planning.grid import GridGraph

INF = math.inf


def office(size: int, rng: np.random.Generator) -> tuple[np.ndarray, list[list[tuple[int, int]]]]:
    """A cost map with a grid of rooms; returns it and the door footprints in the walls."""
    costs = rng.choice([1.0, 1.0, 1.0, 2.0], size=(size, size))
    doors: list[list[tuple[int, int]]] = []
    room = 30
    for wall in range(room, size, room):
        costs[wall, :] = INF
        costs[:, wall] = INF
    for wall in range(room, size, room):
        for lo in range(0, size, room):
            hi = min(lo + room, size)
            for vertical in (False, True):
                if rng.random() < 0.3:
                    continue  # no door in this stretch of wall
                width = int(rng.integers(1, 4))
                at = int(rng.integers(lo + 1, max(lo + 2, hi - width)))
                cells = [(wall, at + i) if vertical else (at + i, wall) for i in range(width)]
                cells = [(x, y) for x, y in cells if x < size and y < size]
                for x, y in cells:
                    costs[y, x] = INF if rng.random() < 0.5 else 40.0  # closed door
                doors.append(cells)
    clutter = rng.random((size, size)) < 0.08
    costs[clutter] = INF
    return costs, doors


def candidates(
    costs: np.ndarray, doors: list[list[tuple[int, int]]], k: int, rng: np.random.Generator
) -> list[Change]:
    """K interventions: doors, persons, furniture blocks, U-shapes and object pairs."""
    size = costs.shape[0]
    out: list[Change] = []
    while len(out) < k:
        kind = rng.random()
        if kind < 0.35 and doors:
            cells = doors[int(rng.integers(len(doors)))]
        elif kind < 0.65:
            cells = [(int(rng.integers(size)), int(rng.integers(size)))]  # a person
        elif kind < 0.85:
            x, y = rng.integers(0, size - 3, 2)
            w, h = rng.integers(1, 4, 2)
            cells = [(int(x + i), int(y + j)) for i in range(w) for j in range(h)]
        elif kind < 0.93:
            x, y = rng.integers(0, size - 4, 2)
            cells = [(int(x), int(y + j)) for j in range(3)] + [(int(x + 1), int(y + 2))]
            cells += [(int(x + 2), int(y + j)) for j in range(3)]  # a U-shaped sofa
        else:
            a = doors[int(rng.integers(len(doors)))] if doors else []
            b = doors[int(rng.integers(len(doors)))] if doors else []
            cells = list(dict.fromkeys(a + b))  # two doors opened at once
        new = [min(float(costs[y, x]), 1.0) for x, y in cells]
        out.append(Change(tuple(cells), tuple(new)))
    return out




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=300)
    ap.add_argument("--ks", type=int, nargs="+", default=[20, 100, 500])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--maps", type=int, default=3, help="random maps per K")
    ap.add_argument("--connectivity", type=int, default=4, choices=[4, 8])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    print(f"date {date.today().isoformat()}  {platform.platform()}  {platform.processor()}")
    print(
        f"python {platform.python_version()}  cpus {os.cpu_count()}  numpy {np.__version__}"
        f"  scipy {scipy.__version__}  load {os.getloadavg()[0]:.2f}"
    )
    # AFFORDNAV_PLANNER=python measures the pure-Python/scipy fallback engine instead
    print(f"planner engine: {engine.describe()}")
    rng = np.random.default_rng(args.seed)
    small, _ = office(100, rng)
    g = GridGraph(small)
    unit = median_time(lambda: g.cost((0, 0), (99, 99)), 21) * 1e3
    replan = median_time(lambda: GridGraph(small).cost((0, 0), (99, 99)), 21) * 1e3
    print(f"unit: one Dijkstra on 100x100 (4-conn, prebuilt graph) {unit:.2f} ms; ", end="")
    print(f"build + Dijkstra {replan:.2f} ms")
    print(
        f"\n{args.size}x{args.size}, {args.connectivity}-connected, {args.maps} maps per K, "
        f"median of {args.repeats} repeats per map"
    )
    header = (f"{'K':>5} {'brute s':>9} {'fast s':>8} {'speedup':>8} {'K/3':>6} "
              f"{'scipy brute s':>14} {'speedup':>8} {'same':>5}  methods")
    print(header)
    print("-" * len(header))
    for k in args.ks:
        brute_t, fast_t, same, methods = 0.0, 0.0, True, Counter[str]()
        scipy_t = 0.0
        for _ in range(args.maps):
            costs, doors = office(args.size, rng)
            free = np.argwhere(np.isfinite(costs))
            (sy, sx), (gy, gx) = free[rng.integers(len(free), size=2)]
            start, goal = (int(sx), int(sy)), (int(gx), int(gy))
            changes = candidates(costs, doors, k, rng)
            conn = args.connectivity
            fast = evaluate(costs, start, goal, changes, conn, method="fast")
            brute = evaluate(costs, start, goal, changes, conn, method="brute")
            same &= bool(np.allclose(fast, brute, rtol=1e-9, atol=0.0, equal_nan=False))
            same &= bool((np.isinf(fast) == np.isinf(brute)).all())
            methods.update(evaluate_fast(costs, start, goal, changes, conn)[1])
            run = partial(evaluate, costs, start, goal, changes, conn)
            fast_t += median_time(run, args.repeats)
            brute_t += median_time(partial(run, method="brute"), max(1, args.repeats // 3))
            scipy_t += median_time(
                partial(evaluate_brute, costs, start, goal, changes, conn, engine.python()), 1)
        mix = " ".join(f"{m}={n}" for m, n in sorted(methods.items()))
        print(
            f"{k:>5} {brute_t / args.maps:>9.3f} {fast_t / args.maps:>8.4f} "
            f"{brute_t / fast_t:>8.1f} {k / 3:>6.1f} {scipy_t / args.maps:>14.3f} "
            f"{scipy_t / fast_t:>8.1f} {'yes' if same else 'NO':>5}  {mix}"
        )


if __name__ == "__main__":
    main()
