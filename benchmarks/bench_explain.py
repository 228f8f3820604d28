"""One whole ``explain`` timestep, per stage, in units of one Dijkstra on the same map.

Builds a reproducible 100-object scene on a 100×100 map, runs ``explain`` warm (caches filled,
as on a robot re-explaining every timestep), and reports the median time of each stage and of
the whole call as a multiple of one baseline Dijkstra measured in the same run. Also reports the
cold command-line wall time of ``affordnav explain`` on the library example and the import
cost of the package.

    python benchmarks/bench_explain.py [--objects 100] [--size 100] [--repeats 9]
"""

from __future__ import annotations

import argparse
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
from timing import median_time  # benchmarks/timing.py, beside this script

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




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--size", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()

    from affordnav.explanation.explainer import explain, resolve_profile, scene_cost_map
    from affordnav.planning.grid import shortest_path

    scene = make_scene(args.objects, args.size)
    costs = scene_cost_map(scene, resolve_profile(None)).costs
    start, goal = scene.robot.cell, scene.task.goal
    dijkstra = median_time(lambda: shortest_path(costs, start, goal), max(25, args.repeats))

    explain(scene)  # warm the caches (TBox, shapes, compiled rules, prepared queries)
    runs = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        result = explain(scene)
        runs.append((time.perf_counter() - t, result.timings))
    total = statistics.median(r[0] for r in runs)
    stages = {k: statistics.median(r[1][k] for r in runs) for k in runs[0][1]}
    brute = median_time(lambda: explain(scene, method="brute"), max(3, args.repeats // 3))
    no_shacl = median_time(lambda: explain(scene, validate=False), args.repeats)

    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"scene: {args.objects} objects on {args.size}x{args.size}, "
          f"{len(result.candidates)} candidates, C0 = {result.baseline_cost:g}")
    print(f"one Dijkstra (unit): {dijkstra * 1e3:.2f} ms")
    print(f"{'stage':<14}{'ms':>9}{'Dijkstras':>11}")
    for name, seconds in stages.items():
        print(f"{name:<14}{seconds * 1e3:>9.2f}{seconds / dijkstra:>11.1f}")
    print(f"{'explain':<14}{total * 1e3:>9.2f}{total / dijkstra:>11.1f}")
    print(f"{'no SHACL':<14}{no_shacl * 1e3:>9.2f}{no_shacl / dijkstra:>11.1f}")
    print(f"{'brute method':<14}{brute * 1e3:>9.2f}{brute / dijkstra:>11.1f}")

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
    print(f"cold CLI explain (library t0): {cli:.2f} s wall; "
          "import affordnav.explanation.explainer: "
          f"{imp - bare:.2f} s over a bare interpreter ({bare:.2f} s)")


if __name__ == "__main__":
    main()
