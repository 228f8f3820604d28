"""One whole ``explain`` timestep, per stage, in units of one Dijkstra on the same map.

Builds a reproducible 100-object scene on a 100×100 map, runs ``explain`` warm (caches filled,
as on a robot re-explaining every timestep), and reports the median time of each stage and of
the whole call as a multiple of one Dijkstra measured in the same run (a unit is timed right
before every timed call and each ratio is the median of the per-call ratios, so that a load
that comes and goes on the shared machine cancels out). The unit is what the
tables have always used: one scipy ``csgraph.dijkstra`` from the start on that map, including
its CSR build (validation, ``planning.grid.csr_graph``, ``dijkstra(..., return_predecessors=
True)``) — the planner's own C kernel is not the unit, so numbers before and after compare.

Planning is then broken down stage by stage on the same scene, each stage called on its own
(``planning ·`` rows): both distance fields (``Baseline.plan``), the baseline route read off
them, the candidates' cell changes, their exact costs (``evaluate_on``), the top two factors'
routes (``route_after``). ``planning (explain)`` is the explainer's own planning share, the sum
of its ``baseline``, ``interventions`` and ``factors`` stages. Also reports the cold
command-line wall time of ``affordnav explain`` on the library example, the import cost of the
package, and of ``rdflib, numpy, scipy.sparse.csgraph, pyoxigraph`` for comparison.

    python benchmarks/bench_explain.py [--objects 100] [--size 100] [--repeats 9]
                                       [--before SRC [--rounds 6]]

``--before SRC`` compares this tree with another tree's ``src/`` (run with ``PYTHONPATH``):
each round runs the stage table once in each tree, in fresh processes, in the order
before-after then after-before (``timing.compare_trees``), and the report gives each stage's
median units over the rounds, their range, and after/before.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from timing import ROWS_JSON, compare_trees, median_time, scipy_unit  # beside this script

ROOT = Path(__file__).resolve().parent.parent


def make_scene(n_objects: int, size: int, seed: int = 1):  # type: ignore[no-untyped-def]
    from affordnav.knowledge.base import bundled
    from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task

    rnd = random.Random(seed)
    vocab = bundled().vocabulary
    walls = np.zeros((size, size), dtype=bool)
    for _ in range(int(0.15 * size * size)):
        walls[rnd.randrange(size), rnd.randrange(size)] = True
    start, goal = (0, size // 2), (size - 1, size // 2)
    for x, y in (start, goal):
        walls[y, x] = False
    used: set[tuple[int, int]] = {start, goal}
    objects = []
    types = sorted(vocab.types)
    while len(objects) < n_objects:
        cell = (rnd.randrange(size), rnd.randrange(size))
        if walls[cell[1], cell[0]] or cell in used:
            continue
        used.add(cell)
        kind = rnd.choice(types)
        states = {a: rnd.random() < 0.3 for a in vocab.types[kind].affordances}
        objects.append(SceneObject(f"{kind}_{len(objects)}", kind, (cell,), states))
    return Scene(GridMap(walls), Robot(start), Task(start, goal, "bookshelf"), tuple(objects),
                 0, "bench")




def planning_stages(scene, result):  # type: ignore[no-untyped-def]
    """Each planning stage of one explain, to be called on its own: (name, function)."""
    try:
        from affordnav.planning.baseline import Baseline
        from affordnav.planning.counterfactual import evaluate_on, route_after
    except ImportError:  # a tree from before the shared Baseline: no breakdown
        return []
    from affordnav.explanation.explainer import resolve_profile, scene_cost_map
    from affordnav.knowledge.base import bundled
    from affordnav.planning.counterfactual import Change
    from affordnav.reasoning.costs import cells_after_change
    from affordnav.reasoning.semantics import object_semantics

    profile = resolve_profile(None)
    semantics = object_semantics(bundled())
    base = scene_cost_map(scene, profile)
    start, goal = scene.robot.cell, scene.task.goal
    plan = Baseline.plan(base.costs, start, goal)
    pairs = [(c.object_id, c.affordance) for c in result.candidates]

    def changes() -> list[Change]:
        return [Change(*cells_after_change(scene, profile, base, o, a, semantics))
                for o, a in pairs]

    made = changes()
    top = [made[pairs.index((f.object_id, f.affordance))] for f in result.factors]
    return [
        ("fields (2 searches)", lambda: Baseline.plan(base.costs, start, goal)),
        ("baseline route", plan.route),
        (f"{len(made)} changes", changes),
        (f"{len(made)} counterfactuals", lambda: evaluate_on(plan, made)),
        (f"{len(top)} factor routes", lambda: [route_after(plan, c) for c in top]),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--size", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--before", type=Path, help="the src/ folder of an earlier tree")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument(ROWS_JSON, action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.before is not None:
        compare_trees(__file__, ["--objects", str(args.objects), "--size", str(args.size),
                                 "--repeats", str(args.repeats)], args.before, args.rounds,
                      f"{args.objects} objects on {args.size}x{args.size}, Dijkstra units")
        return

    from affordnav.explanation.explainer import explain, resolve_profile, scene_cost_map

    scene = make_scene(args.objects, args.size)
    costs = scene_cost_map(scene, resolve_profile(None)).costs
    start = scene.robot.cell

    def unit() -> float:  # measured right before each timed call: the machine is shared
        return median_time(lambda: scipy_unit(costs, start), 5)

    explain(scene)  # warm the caches (TBox, shapes, compiled rules, prepared queries)
    runs = []
    for _ in range(args.repeats):
        u = unit()
        t = time.perf_counter()
        result = explain(scene)
        runs.append((u, time.perf_counter() - t, result.timings))
    dijkstra = statistics.median(r[0] for r in runs)
    total = statistics.median(r[1] for r in runs)
    total_units = statistics.median(r[1] / r[0] for r in runs)
    stages = {k: statistics.median(r[2][k] for r in runs) for k in runs[0][2]}
    units = {k: statistics.median(r[2][k] / r[0] for r in runs) for k in runs[0][2]}

    def timed_in_units(fn: object, repeats: int) -> tuple[float, float]:
        pairs = []
        for _ in range(max(1, repeats)):
            u = unit()
            t = time.perf_counter()
            fn()  # type: ignore[operator]
            pairs.append((time.perf_counter() - t, u))
        return (statistics.median(p[0] for p in pairs),
                statistics.median(p[0] / p[1] for p in pairs))

    no_shacl, no_shacl_units = timed_in_units(lambda: explain(scene, validate=False),
                                              args.repeats)
    if args.rows_json:  # one tree's rows for --before
        print(json.dumps({**units, "explain": total_units, "no SHACL": no_shacl_units}))
        return
    brute, brute_units = timed_in_units(lambda: explain(scene, method="brute"),
                                        max(3, args.repeats // 3))

    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
          f"load {os.getloadavg()[0]:.2f}")
    print(f"scene: {args.objects} objects on {args.size}x{args.size}, "
          f"{len(result.candidates)} candidates, C0 = {result.baseline_cost:g}")
    print(f"one Dijkstra (unit, scipy with its CSR build): {dijkstra * 1e3:.2f} ms (median; "
          "each ratio below is the median of per-run ratios to a unit timed just before)")
    print(f"{'stage':<28}{'ms':>9}{'Dijkstras':>11}")
    for name, seconds in stages.items():
        print(f"{name:<28}{seconds * 1e3:>9.2f}{units[name]:>11.1f}")
    print(f"{'explain':<28}{total * 1e3:>9.2f}{total_units:>11.1f}")
    print(f"{'no SHACL':<28}{no_shacl * 1e3:>9.2f}{no_shacl_units:>11.1f}")
    print(f"{'brute method':<28}{brute * 1e3:>9.2f}{brute_units:>11.1f}")
    plan_keys = ("baseline", "interventions", "factors")
    planning = statistics.median(sum(r[2].get(k, 0.0) for k in plan_keys) for r in runs)
    planning_units = statistics.median(
        sum(r[2].get(k, 0.0) for k in plan_keys) / r[0] for r in runs)
    print(f"{'planning (explain)':<28}{planning * 1e3:>9.2f}{planning_units:>11.2f}"
          "   = baseline + interventions + factors")
    for name, fn in planning_stages(scene, result):
        seconds, in_units = timed_in_units(fn, max(25, args.repeats))
        print(f"{'planning · ' + name:<28}{seconds * 1e3:>9.2f}{in_units:>11.2f}")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")

    example = ROOT / "examples" / "library" / "scene_t000.owl"
    cli = median_time(
        lambda: subprocess.run([sys.executable, "-m", "affordnav", "explain", str(example)],
                               check=True, capture_output=True), 3)
    imp = median_time(
        lambda: subprocess.run([sys.executable, "-c", "import affordnav.explanation.explainer"],
                               check=True, capture_output=True), 3)
    bare = median_time(
        lambda: subprocess.run([sys.executable, "-c", "pass"], check=True, capture_output=True),
        3)
    deps = median_time(
        lambda: subprocess.run(
            [sys.executable, "-c", "import rdflib, numpy, scipy.sparse.csgraph, pyoxigraph"],
            check=True, capture_output=True), 3)
    print(f"cold CLI explain (library t0): {cli:.2f} s wall; "
          "import affordnav.explanation.explainer: "
          f"{imp - bare:.2f} s over a bare interpreter ({bare:.2f} s); "
          f"python -c 'import rdflib, numpy, scipy.sparse.csgraph, pyoxigraph': {deps:.2f} s "
          f"(CLI / that: {cli / deps:.2f})")


if __name__ == "__main__":
    main()
