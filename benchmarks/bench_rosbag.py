"""A 10-minute recorded run explained from its rosbag: faster than real time?

Run: python benchmarks/bench_rosbag.py [--minutes 10] [--size 400] [--objects 50]
                                       [--storage mcap] [--keep DIR] [--json OUT]

The run (seeded, written with ``affordnav.rosbag.writer`` into a temporary bag):

- a ``size``² Nav2-style costmap at 0.05 m (400² = 20 m × 20 m): outer walls, two interior
  walls with doorways, an inflation band (values 1–98) beside every wall;
- ``objects`` semantic objects with polygon footprints: a door in every doorway, people,
  chairs, carts and cabinets on free floor, published as one SemanticObjectArray at 10 Hz
  (6 000 snapshots in 10 minutes);
- the robot drives its errands at 0.5 m/s along the route affordnav plans for it, waits while
  the route is blocked, and its pose comes on ``/amcl_pose`` at AMCL's default update
  thresholds (every 0.25 m travelled or 0.2 rad turned); every 15 s something happens: a door
  opens or closes, a person steps aside, walks a metre or comes back; 5 s after reaching its
  goal the robot gets the next one (a new goal, so a new task), or with ``--goal-every S``
  every S seconds (the robot then waits at its goal).

It prints the bag's duration, the wall and CPU time of explaining it as ``explain_rosbag`` does
(reading, decoding, building every O_t, explaining each through ``Explainer.update``), the
ratios real time / wall time and real time / CPU time (goal ≥ 10; on a shared machine the CPU
ratio is the one that does not depend on the other jobs), and where the time went: reading and
converting the bag, updates that changed nothing but the time, updates that changed the world,
from-scratch rebuilds (new goals). The unit for the stream's cost is one
``planning.grid.shortest_path`` on the run's map, measured in the same run.
docs/performance.md ("Recorded runs") has the figures.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from affordnav.explanation.timeline import explain_timeline
from affordnav.knowledge.base import bundled
from affordnav.planning.grid import shortest_path
from affordnav.reasoning.costs import semantic_cost_map
from affordnav.reasoning.semantics import object_semantics
from affordnav.rosbag.scenes import ReadOptions, RunReader
from affordnav.rosbag.writer import BagWriter, ObjectRecord
from affordnav.scene.model import Cell, GridMap, Robot, Scene, SceneObject, Task

RES = 0.05
HZ = 10
SPEED = 0.5  # m/s
AMCL_D, AMCL_A = 0.25, 0.2  # AMCL's update_min_d (m) and update_min_a (rad)
EVENT_EVERY = 15.0  # s
DWELL = 5.0  # s at a goal before the next errand
NS = 1_000_000_000


# -- the world -----------------------------------------------------------------------------


def build_world(size: int, n_objects: int, seed: int) -> tuple[np.ndarray, list[dict]]:
    """Costmap values ``[y, x]`` (affordnav rows, top first) and the objects' initial state."""
    rng = random.Random(seed)
    lethal = np.zeros((size, size), dtype=bool)
    lethal[:4, :] = lethal[-4:, :] = lethal[:, :4] = lethal[:, -4:] = True
    doors: list[tuple[int, int, int, int]] = []  # x0, y0, x1, y1 (inclusive)
    for k in (1, 2):  # two vertical walls, three doorways each
        x = k * size // 3
        lethal[:, x - 2 : x + 2] = True
        for j in range(3):
            y = (2 * j + 1) * size // 6
            lethal[y - 10 : y + 10, x - 2 : x + 2] = False
            doors.append((x - 2, y - 10, x + 1, y + 9))
    # inflation: values fall off with the distance to the nearest lethal cell (Nav2-like)
    from scipy.ndimage import distance_transform_edt

    dist = distance_transform_edt(~lethal)
    values = np.where(lethal, 100, np.clip(98 * np.exp(-(dist - 1) / 3.0), 0, 98)).astype(np.int8)
    values[(dist > 12) & ~lethal] = 0
    objects: list[dict] = []
    for i, (x0, y0, x1, y1) in enumerate(doors):
        objects.append({"id": f"door_{i}", "type": "door", "rect": (x0, y0, x1, y1),
                        "states": {"openable": rng.random() < 0.5}})
    kinds = [("person", {"can_step_aside": False}, 10, 10), ("chair", {"movable": False}, 10, 10),
             ("cart", {"movable": False}, 16, 10), ("cabinet", {"movable": False,
                                                               "openable": False}, 20, 12)]
    taken = lethal.copy()
    while len(objects) < n_objects:
        typ, states, w, h = kinds[len(objects) % len(kinds)]
        x0, y0 = rng.randrange(8, size - 8 - w), rng.randrange(8, size - 8 - h)
        if taken[y0 - 6 : y0 + h + 6, x0 - 6 : x0 + w + 6].any():
            continue
        taken[y0 : y0 + h, x0 : x0 + w] = True
        objects.append({"id": f"{typ}_{len(objects)}", "type": typ,
                        "rect": (x0, y0, x0 + w - 1, y0 + h - 1),
                        "states": {a: rng.random() < 0.5 for a in states}})
    return values, objects


def polygon(rect: tuple[int, int, int, int], size: int) -> list[tuple[float, float]]:
    """A polygon (metres, map frame) covering exactly the cells of ``rect``."""
    x0, y0, x1, y1 = rect
    bottom, top = (size - 1 - y1) * RES, (size - y0) * RES
    d = 0.2 * RES
    return [(x0 * RES + d, bottom + d), ((x1 + 1) * RES - d, bottom + d),
            ((x1 + 1) * RES - d, top - d), (x0 * RES + d, top - d)]


def cells_of(rect: tuple[int, int, int, int]) -> tuple[Cell, ...]:
    x0, y0, x1, y1 = rect
    return tuple((x, y) for y in range(y0, y1 + 1) for x in range(x0, x1 + 1))


def free_cell(lethal: np.ndarray, rng: random.Random, avoid: np.ndarray) -> Cell:
    size = lethal.shape[0]
    while True:
        x, y = rng.randrange(10, size - 10), rng.randrange(10, size - 10)
        if not lethal[y, x] and not avoid[y, x]:
            return (x, y)


def write_run(path: Path, minutes: float, size: int, n_objects: int, storage: str,
              seed: int = 0, goal_every: float | None = None) -> dict:
    """Write the run's bag; return counts for the report."""
    rng = random.Random(seed)
    values, objects = build_world(size, n_objects, seed)
    lethal = values >= 100
    occupied = np.zeros_like(lethal)
    for o in objects:
        x0, y0, x1, y1 = o["rect"]
        occupied[max(0, y0 - 3) : y1 + 4, max(0, x0 - 3) : x1 + 4] = True
    duration = minutes * 60.0
    grid = GridMap(lethal)
    robot = free_cell(lethal, rng, occupied)
    goal = free_cell(lethal, rng, occupied)
    route: list[Cell] = []
    replan = True
    progress = 0.0
    pose_sent: tuple[float, float, float] | None = None
    n_pose = n_events = n_goals = 0
    with BagWriter(path, storage) as w:  # type: ignore[arg-type]
        w.map(0, np.flipud(values).ravel(), size, size, RES)
        next_event, next_goal = EVENT_EVERY, math.inf
        w.goal(1000, *centre(goal, size))
        n_goals += 1
        steps = int(duration * HZ)
        for k in range(steps + 1):
            t = k / HZ
            t_ns = round(t * NS)
            if goal_every is not None:
                if next_goal == math.inf:
                    next_goal = goal_every
            elif robot == goal and next_goal == math.inf:
                next_goal = t + DWELL
            if t >= next_goal:
                goal = free_cell(lethal, rng, occupied)
                w.goal(t_ns + 1000, *centre(goal, size))
                n_goals += 1
                next_goal = math.inf if goal_every is None else t + goal_every
                replan = True
            if t >= next_event:
                event(objects, rng, lethal, occupied)
                n_events += 1
                next_event += EVENT_EVERY
                replan = True
            # the robot follows the route affordnav plans on the current world (what Nav2 would
            # do with the same costs); a blocked route means waiting
            if replan:
                replan = False
                scene = world_scene(grid, robot, goal, objects)
                costs = world_costs(scene)
                result = shortest_path(costs, robot, goal)
                route = list(result.path[1:]) if math.isfinite(result.cost) else []
                progress = 0.0
            yaw = 0.0
            if route:
                progress += SPEED / HZ / RES
                while progress >= 1.0 and route:
                    nxt = route.pop(0)
                    yaw = math.atan2(-(nxt[1] - robot[1]), nxt[0] - robot[0])
                    robot = nxt
                    progress -= 1.0
            x, y = centre(robot, size)
            if pose_sent is None or math.hypot(x - pose_sent[0], y - pose_sent[1]) >= AMCL_D \
                    or abs(_angle(yaw - pose_sent[2])) >= AMCL_A and route:
                w.pose(t_ns + 2000, x, y, yaw)
                pose_sent = (x, y, yaw)
                n_pose += 1
            w.objects(t_ns + 5000, [ObjectRecord(o["id"], o["type"], polygon(o["rect"], size),
                                                 o["states"]) for o in objects])
    return {"snapshots": steps + 1, "poses": n_pose, "events": n_events, "goals": n_goals}


def world_costs(scene: Scene) -> np.ndarray:
    """The scene's cost map under the TBox's default profile (as the explainer builds it)."""
    kb = bundled()
    return semantic_cost_map(scene, kb.profile(), object_semantics(kb)).costs


def _angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def centre(cell: Cell, size: int) -> tuple[float, float]:
    return ((cell[0] + 0.5) * RES, (size - 1 - cell[1] + 0.5) * RES)


def world_scene(grid: GridMap, robot: Cell, goal: Cell, objects: list[dict]) -> Scene:
    objs = tuple(SceneObject(o["id"], o["type"], cells_of(o["rect"]), o["states"])
                 for o in objects)
    return Scene(grid, Robot(robot), Task(robot, goal, "goal"), objs)


def event(objects: list[dict], rng: random.Random, lethal: np.ndarray,
          occupied: np.ndarray) -> None:
    """Something happens: a door opens or closes, a person steps aside or walks a metre."""
    o = rng.choice([o for o in objects if o["type"] in ("door", "person")])
    if o["type"] == "door":
        o["states"] = {"openable": not o["states"]["openable"]}
        return
    if rng.random() < 0.5:
        o["states"] = {"can_step_aside": not o["states"]["can_step_aside"]}
        return
    x0, y0, x1, y1 = o["rect"]
    for _ in range(20):
        dx, dy = rng.randint(-20, 20), rng.randint(-20, 20)
        rect = (x0 + dx, y0 + dy, x1 + dx, y1 + dy)
        if (rect[0] >= 6 and rect[1] >= 6 and rect[2] < lethal.shape[1] - 6
                and rect[3] < lethal.shape[0] - 6
                and not lethal[rect[1] : rect[3] + 1, rect[0] : rect[2] + 1].any()):
            o["rect"] = rect
            return


# -- measuring -----------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--size", type=int, default=400)
    ap.add_argument("--objects", type=int, default=50)
    ap.add_argument("--storage", choices=("sqlite3", "mcap"), default="mcap")
    ap.add_argument("--goal-every", type=float, default=None, metavar="S",
                    help="a new goal every S seconds instead of 5 s after each arrival")
    ap.add_argument("--costmap-costs", action="store_true")
    ap.add_argument("--keep", default=None, metavar="DIR", help="write the bag here and keep it")
    ap.add_argument("--json", default=None, metavar="OUT")
    args = ap.parse_args(argv)

    tmp = Path(tempfile.mkdtemp(prefix="bench_rosbag."))
    bag = Path(args.keep) if args.keep else tmp / "run"
    try:
        t0 = time.perf_counter()
        if not bag.exists():
            counts = write_run(bag, args.minutes, args.size, args.objects, args.storage,
                               goal_every=args.goal_every)
        else:
            counts = {}
        written = time.perf_counter() - t0
        size_mb = sum(f.stat().st_size for f in bag.rglob("*") if f.is_file()) / 1e6
        print(f"bag: {bag} ({args.storage}, {size_mb:.1f} MB, written in {written:.1f} s) "
              f"{counts}", flush=True)
        read = ReadOptions(costmap_costs=args.costmap_costs)
        # reading and converting alone
        w0, c0 = time.perf_counter(), time.process_time()
        scenes = list(RunReader(bag, read))
        read_wall, read_cpu = time.perf_counter() - w0, time.process_time() - c0
        # the unit: one Dijkstra on the run's map (median of 5)
        base = world_costs(scenes[0].scene)
        units = []
        for _ in range(5):
            c = time.process_time()
            shortest_path(base, scenes[0].scene.robot.cell, scenes[0].scene.task.goal)
            units.append(time.process_time() - c)
        unit = statistics.median(units)
        # the whole run, as explain_rosbag does it, with the stream's time per kind of step
        kinds: dict[str, list[float]] = {"same": [], "changed": [], "rebuilt": []}
        w0, c0 = time.perf_counter(), time.process_time()
        last = c0
        n = 0
        for step in explain_timeline(RunReader(bag, read)):
            now = time.process_time()
            kind = "rebuilt" if step.rebuilt else ("changed" if step.changes else "same")
            kinds[kind].append(now - last)
            last = now
            n += 1
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        real = args.minutes * 60.0
        load = os.getloadavg()
        report = {
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_average": [round(x, 2) for x in load],
            "python": sys.version.split()[0], "size": args.size, "objects": args.objects,
            "storage": args.storage, "timesteps": n, "bag_seconds": real,
            "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "faster_than_real_time": round(real / wall, 2),
            "faster_than_real_time_cpu": round(real / cpu, 2),
            "read_and_convert_wall_s": round(read_wall, 2),
            "read_and_convert_cpu_s": round(read_cpu, 2),
            "dijkstra_unit_ms": round(unit * 1000, 2),
        }
        for kind, times in kinds.items():
            report[f"{kind}_steps"] = len(times)
            report[f"{kind}_cpu_s"] = round(sum(times), 2)
            if times:
                report[f"{kind}_median_ms"] = round(statistics.median(times) * 1000, 2)
                report[f"{kind}_median_dijkstras"] = round(statistics.median(times) / unit, 2)
        print(f"{n} timesteps from {real:.0f} s of bag: wall {wall:.1f} s, CPU {cpu:.1f} s: "
              f"{real / wall:.1f}x faster than real time in wall time, {real / cpu:.1f}x in CPU "
              f"time (goal >= 10x); load {load[0]:.2f}")
        print(f"  reading and converting the bag alone: wall {read_wall:.1f} s, "
              f"CPU {read_cpu:.1f} s")
        print(f"  one Dijkstra on this map (the unit): {unit * 1000:.1f} ms CPU")
        for kind, label in (("same", "nothing changed but the time"),
                            ("changed", "the world changed (Explainer.update)"),
                            ("rebuilt", "from scratch (first step, new goal)")):
            times = kinds[kind]
            if times:
                med = statistics.median(times)
                print(f"  {label}: {len(times)} steps, {sum(times):.1f} s CPU, median "
                      f"{med * 1000:.1f} ms = {med / unit:.1f} Dijkstras")
        if args.json:
            Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
