"""Build the rosbag example: the series example's thirteen timesteps as a recorded ROS 2 run.

Writes ``library_run/`` (a rosbag2 directory, MCAP storage) beside this script, what a Nav2
robot with an ``affordnav_msgs`` perception node would record with

    ros2 bag record -s mcap /map /amcl_pose /goal_pose /semantic_objects

- ``/map``: the library map as a ``nav_msgs/OccupancyGrid`` (0.5 m cells, origin (-3, -1.5) m);
- ``/goal_pose``: the bookshelf, once at the start;
- ``/amcl_pose``: the robot's pose whenever it changed (AMCL publishes on movement);
- ``/semantic_objects``: a ``SemanticObjectArray`` at 5 Hz; the world changes every 2 s, in
  the order of ``examples/series`` (the cabinet is opened, a person steps in and aside, ...).

Run ``python examples/rosbag/build_rosbag.py`` to rebuild it (the old bag is replaced), then

    affordnav explain --rosbag examples/rosbag/library_run --topics examples/rosbag/topics.yaml
"""

from __future__ import annotations

import importlib.util
import math
import shutil
import sys
from pathlib import Path
from types import ModuleType

from affordnav.rosbag.topics import read_topics
from affordnav.rosbag.writer import BagWriter, ObjectRecord, occupancy_values
from affordnav.scene.model import Heading, Scene

HERE = Path(__file__).resolve().parent
BAG = HERE / "library_run"
RESOLUTION = 0.5
ORIGIN = (-3.0, -1.5)
SECONDS_PER_STEP = 2.0
OBJECTS_HZ = 5
NS = 1_000_000_000
YAW = {Heading.EAST: 0.0, Heading.NORTH: math.pi / 2, Heading.WEST: math.pi,
       Heading.SOUTH: -math.pi / 2}


def series() -> list[Scene]:
    path = HERE.parent / "series" / "build_series.py"
    spec = importlib.util.spec_from_file_location("build_series", path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module: ModuleType = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return list(module.timesteps())


def metres(cell: tuple[int, int], height: int) -> tuple[float, float]:
    """The centre of an affordnav cell in the map frame."""
    x, y = cell
    return (ORIGIN[0] + (x + 0.5) * RESOLUTION, ORIGIN[1] + (height - 1 - y + 0.5) * RESOLUTION)


def outline(cell: tuple[int, int], height: int) -> list[tuple[float, float]]:
    """A 0.4 m square around the cell's centre: the object covers exactly that cell."""
    cx, cy = metres(cell, height)
    d = 0.2
    return [(cx - d, cy - d), (cx + d, cy - d), (cx + d, cy + d), (cx - d, cy + d)]


def build(target: Path = BAG) -> Path:
    scenes = series()
    grid = scenes[0].map
    h = grid.height
    if target.exists():
        shutil.rmtree(target)
    with BagWriter(target, "mcap", read_topics(HERE / "topics.yaml")) as w:
        w.map(0, occupancy_values(grid), grid.width, h, RESOLUTION, ORIGIN)
        w.goal(1_000_000, *metres(scenes[0].task.goal, h))
        robot = None
        per_step = round(SECONDS_PER_STEP * OBJECTS_HZ)
        for k, scene in enumerate(scenes):
            for i in range(per_step):
                t_ns = round((k * SECONDS_PER_STEP + i / OBJECTS_HZ) * NS)
                if scene.robot != robot:
                    robot = scene.robot
                    w.pose(t_ns + 2_000_000, *metres(robot.cell, h), YAW[robot.heading])
                w.objects(t_ns + 5_000_000, [
                    ObjectRecord(o.id, o.type, outline(o.cells[0], h), dict(o.affordances))
                    for o in scene.objects])
    return target


if __name__ == "__main__":
    out = build()
    size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
    print(f"wrote {out} ({size} bytes)", file=sys.stderr)
