"""The planner's engine, chosen on evidence: one single-source solve per engine on the same array,
and the paper benchmark's planning (many 15 × 15 maps) per engine.

Part 1 (``solve``): for each map size and connectivity, one Dijkstra from a corner over the
same float64 cost array by

- ``c``: affordnav's C kernel (``planning/_kernel.c``, the engine the planner uses);
- ``scipy``: ``scipy.sparse.csgraph.dijkstra`` on a prebuilt CSR graph (search only);
- ``scipy+csr``: the same with its CSR build (the unit of the Dijkstra-equivalents tables);
- ``numba``: an array-based indexed binary-heap Dijkstra compiled with numba (only if numba
  is installed; its import and first-call compile times are reported apart);
- ``heapq``: pure-Python heapq Dijkstra on a flat list (sizes up to ``--heapq-max``).

Every engine's distances are checked equal to scipy's before timing. Times are CPU seconds
(``time.process_time``) of interleaved rounds, median per engine; the last column is the C
kernel's time over the best other engine's (≤ 1 means the kernel is the fastest).

Part 2 (``paper``): the planning of ``affordnav bench --profile paper``'s main experiment per
environment: the baseline cost C0 and the route cost after each unmet affordance's change, on
the paper's 15 × 15 maps (``bench.paper.make_environment``). Compared:

- ``heapq reference``: the reference script's algorithm (a pure-Python heapq Dijkstra over a
  dict grid, replanned for every change), written here from docs/results.md;
- ``affordnav``: today's bench call pattern, ``shortest_path(...).cost`` + ``evaluate(...)``;
- ``affordnav (one Baseline)``: ``Baseline.plan`` (both fields in one call), ``c0``,
  ``evaluate_on``;
- ``affordnav (evaluate_many)``: all environments in one call (the batch API);
- ``C replanning (route_costs)``: the reference's algorithm (a fresh search per changed map,
  stopping at the goal) on the C kernel, all maps in one call — what an independent oracle
  can use (the changed maps are built before timing);
- ``python engine``: the same through the pure-Python/scipy fallback.

All outputs are checked equal (rtol 1e-9) before the ratios are printed.

Part 3 (``relax``): why the C engine sends every change to the re-search: on the same
Baseline (C fields), ``evaluate_on`` (the C re-search for every change that lowers a cell)
against the fallback's ``noop/relax/search`` split (numpy closed form for small footprints,
the Python re-search for the rest), on random maps with K random 1×1–2×2 footprints.

    python benchmarks/bench_planner.py [--sizes 15,100,300,1000,2000] [--rounds 5]
        [--seeds 1000] [--json out.json] [--only solve|paper|relax]
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy
from scipy.sparse.csgraph import dijkstra

SQRT2 = math.sqrt(2.0)
MOVES4 = ((0, -1), (-1, 0), (1, 0), (0, 1))
MOVES8 = ((-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1))


# ---------------------------------------------------------------------------- maps


def make_map(size: int, kind: str, seed: int = 1) -> np.ndarray:
    """``walls``: bench_size's map (a wall every 50 rows with one gap, all floor cost 1);
    ``random``: 15 % walls, costs 1–5 (costs 1, 1, 1, 2, 5 drawn uniformly)."""
    rng = np.random.default_rng(seed)
    if kind == "walls":
        c = np.ones((size, size))
        step = 50 if size > 100 else max(3, size // 3)
        c[::step, :] = np.inf
        c[::step, size // 2] = 1.0
        c[0, :] = 1.0
    else:
        c = rng.choice([1.0, 1.0, 1.0, 2.0, 5.0], size=(size, size))
        c[rng.random((size, size)) < 0.15] = np.inf
    c[0, 0] = c[-1, -1] = 1.0
    return c


# ---------------------------------------------------------------------------- engines


def scipy_unit(costs: np.ndarray, source: int, conn: int) -> np.ndarray:
    """One scipy Dijkstra including its CSR build: the unit the tables count in."""
    from affordnav.planning.grid import csr_graph

    return np.asarray(dijkstra(csr_graph(costs, conn), indices=source))


def heapq_flat(costs: list[float], width: int, source: int, conn: int) -> list[float]:
    """Pure-Python Dijkstra on a flat list (heapq, lazy deletion)."""
    n = len(costs)
    height = n // width
    inf = math.inf
    dist = [inf] * n
    dist[source] = 0.0
    moves = [(dx, dy, SQRT2 if dx and dy else 1.0) for dx, dy in (MOVES8 if conn == 8 else MOVES4)]
    heap = [(0.0, source)]
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist[v]:
            continue
        y, x = divmod(v, width)
        for dx, dy, f in moves:
            tx, ty = x + dx, y + dy
            if not (0 <= tx < width and 0 <= ty < height):
                continue
            t = ty * width + tx
            ct = costs[t]
            if ct == inf:
                continue
            if dx and dy:
                if costs[y * width + tx] == inf or costs[ty * width + x] == inf:
                    continue
                ct = ct * f
            nd = d + ct
            if nd < dist[t]:
                dist[t] = nd
                heapq.heappush(heap, (nd, t))
    return dist


NUMBA_SOURCE = '''
import numpy as np
from numba import njit

@njit(cache=True)
def dijkstra_numba(costs, width, source, conn, out):
    """Indexed binary heap with decrease-key; keys inline; the entered cell's cost."""
    n = costs.size
    h = n // width
    sq2 = np.sqrt(2.0)
    for i in range(n):
        out[i] = np.inf
    hk = np.empty(n, np.float64)
    hv = np.empty(n, np.int64)
    pos = np.zeros(n, np.int64)
    dxs = np.array([-1, 0, 1, -1, 1, -1, 0, 1]) if conn == 8 else np.array([0, -1, 1, 0])
    dys = np.array([-1, -1, -1, 0, 0, 1, 1, 1]) if conn == 8 else np.array([-1, 0, 0, 1])
    out[source] = 0.0
    hk[0] = 0.0
    hv[0] = source
    pos[source] = 1
    size = 1
    while size > 0:
        v = hv[0]
        d = hk[0]
        pos[v] = 0
        size -= 1
        if size > 0:
            lk = hk[size]
            lv = hv[size]
            i = 0
            while True:
                c = 2 * i + 1
                if c >= size:
                    break
                if c + 1 < size and hk[c + 1] < hk[c]:
                    c += 1
                if hk[c] >= lk:
                    break
                hk[i] = hk[c]
                hv[i] = hv[c]
                pos[hv[i]] = i + 1
                i = c
            hk[i] = lk
            hv[i] = lv
            pos[lv] = i + 1
        y = v // width
        x = v - y * width
        for k in range(dxs.size):
            tx = x + dxs[k]
            ty = y + dys[k]
            if tx < 0 or tx >= width or ty < 0 or ty >= h:
                continue
            t = ty * width + tx
            ct = costs[t]
            if ct == np.inf:
                continue
            if dxs[k] != 0 and dys[k] != 0:
                if costs[y * width + tx] == np.inf or costs[ty * width + x] == np.inf:
                    continue
                ct = ct * sq2
            nd = d + ct
            if nd < out[t]:
                out[t] = nd
                p = pos[t]
                if p == 0:
                    i = size
                    size += 1
                else:
                    i = p - 1
                while i > 0:
                    par = (i - 1) // 2
                    if hk[par] <= nd:
                        break
                    hk[i] = hk[par]
                    hv[i] = hv[par]
                    pos[hv[i]] = i + 1
                    i = par
                hk[i] = nd
                hv[i] = t
                pos[t] = i + 1
    return out
'''


def load_numba(folder: str) -> tuple[Callable[..., Any] | None, dict[str, float]]:
    """The numba solver (compiled into ``folder``), with its import and compile times."""
    info: dict[str, float] = {}
    try:
        t = time.perf_counter()
        import numba  # noqa: F401
    except ImportError:
        return None, info
    info["import_s_in_process"] = time.perf_counter() - t
    path = os.path.join(folder, "numba_dijkstra.py")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(NUMBA_SOURCE)
    sys.path.insert(0, folder)
    import numba_dijkstra

    out = np.empty(4)
    t = time.perf_counter()
    numba_dijkstra.dijkstra_numba(np.ones(4), 2, 0, 4, out)
    numba_dijkstra.dijkstra_numba(np.ones(4), 2, 0, 8, out)
    info["first_call_compile_s"] = time.perf_counter() - t
    fn: Callable[..., Any] = numba_dijkstra.dijkstra_numba
    return fn, info


def cold_import_s(module: str, repeats: int = 3) -> float:
    """Median wall time of ``python -c 'import module'`` over a bare interpreter."""
    def run(code: str) -> float:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
        return time.perf_counter() - t

    bare = statistics.median(run("pass") for _ in range(repeats))
    return statistics.median(run(f"import {module}") for _ in range(repeats)) - bare


# ---------------------------------------------------------------------------- part 1


def make_solvers(
    c_engine: Any, numba_fn: Callable[..., Any] | None, costs: np.ndarray, graph: Any,
    conn: int, with_heapq: bool,
) -> dict[str, Callable[[], Any]]:
    """One single-source solve from cell 0 per engine, on the same array."""
    flat = costs.ravel()
    size = costs.shape[1]
    solvers: dict[str, Callable[[], Any]] = {
        "c": lambda: c_engine.distances(flat, size, 0, conn),
        "scipy": lambda: dijkstra(graph, indices=0),
        "scipy+csr": lambda: scipy_unit(costs, 0, conn),
    }
    if numba_fn is not None:
        out = np.empty(flat.size)
        solvers["numba"] = lambda: numba_fn(flat, size, 0, conn, out)
    if with_heapq:
        listed = flat.tolist()
        solvers["heapq"] = lambda: heapq_flat(listed, size, 0, conn)
    return solvers


def bench_solves(args: argparse.Namespace) -> list[dict[str, Any]]:
    from affordnav.planning import engine
    from affordnav.planning.grid import csr_graph

    c_engine = engine.compiled()
    if c_engine is None:
        raise SystemExit(f"the C kernel is unavailable: {engine.describe()}")
    folder = tempfile.mkdtemp(prefix="bench-numba-")
    os.environ.setdefault("NUMBA_CACHE_DIR", folder)
    numba_fn, numba_info = load_numba(folder)
    if numba_fn is not None:
        numba_info["cold_import_s"] = cold_import_s("numba")
        print(f"numba: cold import {numba_info['cold_import_s']:.2f} s over a bare interpreter, "
              f"first-call compile {numba_info['first_call_compile_s']:.2f} s (one-off, cached)")
    else:
        print("numba: not installed (pip install numba to include it)")
    rows = []
    header = (f"{'map':>14} {'conn':>4} {'c':>9} {'scipy':>9} {'scipy+csr':>10} "
              f"{'numba':>9} {'heapq':>9}  {'c / best other':>14}")
    print("CPU ms per single-source solve (median of interleaved rounds)")
    print(header)
    print("-" * len(header))
    for size in args.sizes:
        for kind in ("walls", "random"):
            costs = make_map(size, kind)
            for conn in (4, 8):
                graph = csr_graph(costs, conn)
                solvers = make_solvers(c_engine, numba_fn, costs, graph, conn,
                                       size <= args.heapq_max)
                reference = np.asarray(dijkstra(graph, indices=0))
                for name, fn in solvers.items():  # identical distances before any timing
                    got = np.asarray(fn(), dtype=np.float64)
                    if not np.array_equal(got, reference):
                        raise SystemExit(f"{name} differs from scipy on {size} {kind} {conn}")
                times: dict[str, list[float]] = {name: [] for name in solvers}
                rounds = args.rounds if size <= 1000 else max(3, args.rounds // 2)
                inner = max(1, int(200_000 / (size * size)))
                for _ in range(rounds):
                    for name, fn in solvers.items():
                        reps = inner if name != "heapq" else max(1, inner // 20)
                        t = time.process_time()
                        for _ in range(reps):
                            fn()
                        times[name].append((time.process_time() - t) / reps)
                med = {name: statistics.median(v) for name, v in times.items()}
                others = min(v for k, v in med.items() if k != "c")
                row = {"size": size, "map": kind, "connectivity": conn,
                       "ms": {k: v * 1e3 for k, v in med.items()},
                       "c_over_best_other": med["c"] / others}
                rows.append(row)
                cells = " ".join(
                    f"{med[k] * 1e3:>{9 if k != 'scipy+csr' else 10}.3f}" if k in med
                    else f"{'-':>{9 if k != 'scipy+csr' else 10}}"
                    for k in ("c", "scipy", "scipy+csr", "numba", "heapq")
                )
                print(f"{f'{size}x{size} {kind}':>14} {conn:>4} {cells}  "
                      f"{med['c'] / others:>14.2f}", flush=True)
    return [{"numba": numba_info}, *rows]


# ---------------------------------------------------------------------------- part 2


def reference_cost(costs: dict[tuple[int, int], float], start: tuple[int, int],
                   goal: tuple[int, int]) -> float:
    """The reference script's planner: heapq Dijkstra over a dict grid of (row, col) cells."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, cell = heapq.heappop(heap)
        if cell == goal:
            return d
        if d > dist[cell]:
            continue
        r, c = cell
        for nb in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            w = costs.get(nb)
            if w is None or w == math.inf:
                continue
            nd = d + w
            if nd < dist.get(nb, math.inf):
                dist[nb] = nd
                heapq.heappush(heap, (nd, nb))
    return math.inf


def bench_paper(args: argparse.Namespace) -> dict[str, Any]:
    from affordnav.bench.methods import interventions
    from affordnav.bench.paper import cost_array, make_environment
    from affordnav.bench.profiles import PAPER
    from affordnav.planning import engine
    from affordnav.planning.baseline import Baseline
    from affordnav.planning.counterfactual import (
        evaluate,
        evaluate_fast,
        evaluate_many,
        evaluate_on,
    )
    from affordnav.planning.grid import GridGraph, route_costs, shortest_path

    envs = []
    for seed in range(args.seeds):
        env = make_environment(seed, PAPER)
        costs = cost_array(env, PAPER)
        _, changes = interventions(env, PAPER)
        envs.append((costs, env.start, env.goal, changes))
    n_changes = sum(len(e[3]) for e in envs)
    py = engine.python()

    def reference() -> list[list[float]]:
        out = []
        for costs, (sx, sy), (gx, gy), changes in envs:
            h, w = costs.shape
            grid = {(y, x): float(costs[y, x]) for y in range(h) for x in range(w)}
            row = [reference_cost(grid, (sy, sx), (gy, gx))]
            for change in changes:
                changed = dict(grid)
                for (x, y), v in zip(change.cells, change.new_costs, strict=True):
                    changed[(y, x)] = v
                row.append(reference_cost(changed, (sy, sx), (gy, gx)))
            out.append(row)
        return out

    def affordnav_calls() -> list[list[float]]:
        return [[shortest_path(c, s, g).cost, *evaluate(c, s, g, ch)] for c, s, g, ch in envs]

    def one_baseline() -> list[list[float]]:
        out = []
        for c, s, g, ch in envs:
            base = Baseline.plan(c, s, g)
            out.append([base.c0, *evaluate_on(base, ch)[0]])
        return out

    def many() -> list[list[float]]:
        return [[c0, *after] for c0, after in evaluate_many(envs)]

    replans = [[(c, s, g), *((ch.apply(c), s, g) for ch in chs)] for c, s, g, chs in envs]

    def replanning() -> list[list[float]]:
        flat = route_costs([p for env in replans for p in env])
        out, i = [], 0
        for env in replans:
            out.append(flat[i:i + len(env)])
            i += len(env)
        return out

    def python_engine() -> list[list[float]]:
        return [[GridGraph(c, 4, py).cost(s, g), *evaluate_fast(c, s, g, ch, engine=py)[0]]
                for c, s, g, ch in envs]

    methods = {"heapq reference": reference, "affordnav": affordnav_calls,
               "affordnav (one Baseline)": one_baseline, "affordnav (evaluate_many)": many,
               "C replanning (route_costs)": replanning, "python engine": python_engine}
    results = {name: fn() for name, fn in methods.items()}
    ref = results["heapq reference"]
    for name, got in results.items():
        for a, b in zip(got, ref, strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-9, err_msg=name)
    times: dict[str, list[float]] = {name: [] for name in methods}
    for _ in range(args.rounds):
        for name, fn in methods.items():
            t = time.process_time()
            fn()
            times[name].append(time.process_time() - t)
    med = {name: statistics.median(v) for name, v in times.items()}
    print(f"\npaper main experiment planning: {args.seeds} environments (15x15), "
          f"{n_changes} changes; CPU, median of {args.rounds} interleaved rounds; "
          "identical costs checked")
    print(f"{'method':<28}{'total s':>10}{'per env us':>12}{'reference / method':>20}")
    for name, v in med.items():
        print(f"{name:<28}{v:>10.3f}{v / args.seeds * 1e6:>12.1f}"
              f"{med['heapq reference'] / v:>20.1f}")
    return {"seeds": args.seeds, "changes": n_changes, "cpu_s": med}


def bench_relax(args: argparse.Namespace) -> list[dict[str, Any]]:
    from affordnav.planning import engine
    from affordnav.planning.baseline import Baseline
    from affordnav.planning.counterfactual import Change, _evaluate_relaxing, evaluate_on

    c_engine = engine.compiled()
    rng = np.random.default_rng(0)
    rows = []
    print("\ncounterfactuals on one Baseline: C re-search for all vs numpy relax + Python "
          "search (CPU ms per evaluation, median)")
    print(f"{'map':>10} {'K':>5} {'C search':>10} {'relax/py':>10} {'ratio':>7}")
    for size in (15, 100, 300):
        costs = rng.choice([1.0, 1.0, 1.0, 2.0, 40.0, np.inf], size=(size, size))
        costs[0, 0] = costs[-1, -1] = 1.0
        base = Baseline.plan(costs, (0, 0), (size - 1, size - 1), 4, c_engine)
        for k in (10, 100, 500):
            changes = []
            for _ in range(k):
                x, y = int(rng.integers(size - 1)), int(rng.integers(size - 1))
                side = int(rng.integers(1, 3))
                cells = [(x + i, y + j) for i in range(side) for j in range(side)]
                changes.append(Change(tuple(cells), tuple(min(1.0, costs[b, a])
                                                          for a, b in cells)))
            a, b = evaluate_on(base, changes)[0], _evaluate_relaxing(base, changes)[0]
            assert (np.isinf(a) == np.isinf(b)).all()
            np.testing.assert_allclose(a[np.isfinite(a)], b[np.isfinite(b)], rtol=1e-9)
            reps = max(3, 3000 // k)
            times: dict[str, list[float]] = {"c": [], "relax": []}
            for _ in range(args.rounds):
                for name, fn in (("c", evaluate_on), ("relax", _evaluate_relaxing)):
                    t = time.process_time()
                    for _ in range(reps):
                        fn(base, changes)
                    times[name].append((time.process_time() - t) / reps)
            med = {n: statistics.median(v) * 1e3 for n, v in times.items()}
            rows.append({"size": size, "k": k, "ms": med})
            print(f"{f'{size}x{size}':>10} {k:>5} {med['c']:>10.3f} {med['relax']:>10.3f} "
                  f"{med['relax'] / med['c']:>7.1f}", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="15,100,300,1000,2000")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--heapq-max", type=int, default=300)
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--only", choices=["solve", "paper", "relax"], default=None)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    args.sizes = [int(s) for s in args.sizes.split(",")]
    from affordnav.planning import engine

    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}  {platform.platform()}  "
          f"{os.cpu_count()} CPUs  load {os.getloadavg()[0]:.2f}")
    print(f"python {platform.python_version()}  numpy {np.__version__}  scipy {scipy.__version__}"
          f"  planner engine: {engine.describe()}")
    out: dict[str, Any] = {}
    if args.only in (None, "solve"):
        out["solve"] = bench_solves(args)
    if args.only in (None, "paper"):
        out["paper"] = bench_paper(args)
    if args.only in (None, "relax"):
        out["relax"] = bench_relax(args)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
