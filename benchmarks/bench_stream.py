"""Stream update vs from-scratch explain, in units of one Dijkstra on the same map.

Run: python benchmarks/bench_stream.py [--objects 100] [--size 100] [--repeat 9]
                                       [--before SRC [--rounds 6]]

The scene: a ``size``² grid with four walls across it (four gaps each), ``objects`` objects
of every TBox type on random free cells with random states (seeded). One update step changes
one object's state (a person opens a cabinet, ...), cycling through the objects; a second
series moves the robot one cell. The unit is one scipy ``csgraph.dijkstra`` with its CSR
build (``timing.scipy_unit``, the planner before its C kernel) on the scene's cost map,
measured in the same run.
Times are CPU time of this process (``time.process_time``; wall time is shown too): each step is
timed right after one Dijkstra (the better of two) and the median ratio over ``repeat`` runs
is reported, so other processes on the machine do not distort the figures.
docs/performance.md ("Stream update") has the figures. ``--before SRC`` runs the table in this
tree and in another tree's ``src/``, interleaved round by round (``timing.compare_trees``),
and reports each row's median Dijkstra units over the rounds and after/before.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import time
from collections.abc import Callable, Iterator
from functools import partial
from pathlib import Path

import numpy as np
from timing import ROWS_JSON, compare_trees, scipy_unit  # beside this script

from affordnav.explanation.explainer import explain, resolve_profile, scene_cost_map
from affordnav.explanation.stream import Explainer, MoveRobot, SetState
from affordnav.knowledge.base import bundled
from affordnav.scene.model import Cell, GridMap, Heading, Robot, Scene, SceneObject, Task


def make_scene(n_objects: int, size: int, seed: int = 0) -> Scene:
    rng = random.Random(seed)
    walls = np.zeros((size, size), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    for k in range(1, 5):
        row = k * size // 5
        walls[row, :] = True
        for gap in rng.sample(range(1, size - 1), 4):
            walls[row, gap] = False
    start, goal = (1, 1), (size - 2, size - 2)
    free = [(x, y) for y in range(size) for x in range(size)
            if not walls[y, x] and (x, y) not in (start, goal)]
    v = bundled().vocabulary
    types = sorted(v.types)
    objects = []
    for i, cell in enumerate(rng.sample(free, n_objects)):
        t = types[i % len(types)]
        states = {a: rng.random() < 0.5 for a in v.types[t].affordances}
        objects.append(SceneObject(f"{t}_{i}", t, (cell,), states))
    return Scene(GridMap(walls), Robot(start, Heading.EAST), Task(start, goal, "bookshelf"),
                 tuple(objects), 0, "bench")


def timed(fn: Callable[[], object]) -> tuple[float, float]:
    """Wall-clock and CPU seconds of one call (CPU time is robust to other processes)."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def interleaved(step: Callable[[], object], unit: Callable[[], object], repeat: int
                ) -> tuple[float, float, float]:
    """Median wall ms and CPU ms of ``step``, and the median CPU ratio step / unit.

    Each step is timed right after one unit (the better of two), so that drift in machine
    speed shifts both alike.
    """
    wall, cpu, ratios = [], [], []
    for _ in range(repeat):
        u = min(timed(unit)[1], timed(unit)[1])
        w, c = timed(step)
        wall.append(w * 1000)
        cpu.append(c * 1000)
        ratios.append(c / u)
    return statistics.median(wall), statistics.median(cpu), statistics.median(ratios)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--size", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--before", type=Path, help="the src/ folder of an earlier tree")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument(ROWS_JSON, action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.before is not None:
        compare_trees(__file__, ["--objects", str(args.objects), "--size", str(args.size),
                                 "--repeat", str(args.repeat)], args.before, args.rounds,
                      f"{args.objects} objects on {args.size}x{args.size}, Dijkstra units")
        return
    scene = make_scene(args.objects, args.size)
    costs = scene_cost_map(scene, resolve_profile(None)).costs
    start = scene.robot.cell

    def dijkstra() -> object:
        return scipy_unit(costs, start)

    dijkstra()
    unit_ms = statistics.median(timed(dijkstra)[1] * 1000 for _ in range(21))

    rows: list[tuple[str, float, float, float]] = []
    stage_rows: dict[str, float] = {}
    free = [(x, y) for y in range(args.size) for x in range(args.size)
            if not scene.map.walls[y, x]]
    for validate in (False, True):
        ex = Explainer(scene, validate=validate)
        objs = list(scene.objects)
        k = [0]

        def flip(ex: Explainer = ex, objs: list[SceneObject] = objs,
                 k: list[int] = k) -> object:
            obj = objs[k[0] % len(objs)]
            k[0] += 1
            a = sorted(obj.affordances)[0]
            return ex.update([SetState(obj.id, a, not ex.scene.object(obj.id).affordances[a])])

        flip()
        suffix = "with SHACL of the changed individuals" if validate else "without SHACL"
        rows.append((f"update: one object's state changed, {suffix}",
                     *interleaved(flip, dijkstra, args.repeat)))
        if not validate:
            stages: dict[str, list[float]] = {}
            for _ in range(args.repeat):
                flip()
                for name, sec in ex.explanation.timings.items():
                    stages.setdefault(name, []).append(sec * 1000)
            stage_rows = {n: statistics.median(v) for n, v in stages.items()}
        cells = iter(free[1:])

        def move(ex: Explainer = ex, cells: Iterator[Cell] = cells) -> object:
            return ex.update([MoveRobot(next(cells))])

        rows.append((f"update: robot moved one cell, {suffix}",
                     *interleaved(move, dijkstra, args.repeat)))
        label = "with SHACL" if validate else "without SHACL"
        rows.append((f"from-scratch explain, {label}",
                     *interleaved(partial(explain, ex.scene, validate=validate), dijkstra,
                                  max(3, args.repeat // 3))))

    if args.rows_json:  # one tree's rows for --before
        print(json.dumps({name: ratio for name, _wall, _cpu, ratio in rows}))
        return
    print(f"scene: {args.objects} objects, {args.size}x{args.size} map; "
          f"one Dijkstra (scipy csgraph with its CSR build) = {unit_ms:.2f} ms CPU (median)")
    print(f"{'step':70} {'wall ms':>8} {'CPU ms':>8} {'Dijkstras':>10}")
    for name, wall, cpu, ratio in rows:
        print(f"{name:70} {wall:8.2f} {cpu:8.2f} {ratio:10.2f}")
    print("update stages (one object's state, without SHACL), median ms: "
          + ", ".join(f"{n} {t:.2f}" for n, t in stage_rows.items()))


if __name__ == "__main__":
    main()
