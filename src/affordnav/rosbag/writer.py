"""Writing rosbag2 files of the topics affordnav reads, without ROS (tests, examples, benchmarks).

:class:`BagWriter` records what a Nav2 robot with an ``affordnav_msgs`` perception node would:
an OccupancyGrid, the robot pose (``PoseWithCovarianceStamped`` or TF), a goal
(``PoseStamped``) and ``SemanticObjectArray`` snapshots, in either storage format (``sqlite3``,
``mcap``), serialised by ``rosbags`` with the same typestore the reader uses.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, Literal

import numpy as np

from affordnav.rosbag import messages as m
from affordnav.rosbag.topics import Topics
from affordnav.scene.model import GridMap

Storage = Literal["sqlite3", "mcap"]
Point = tuple[float, float]


@dataclass(frozen=True)
class ObjectRecord:
    """A semantic object to record: outline in metres (map frame), states, probabilities."""

    id: str
    type: str
    footprint: Sequence[Point]
    states: Mapping[str, bool]
    probabilities: Mapping[str, float] = field(default_factory=dict)


def occupancy_values(grid: GridMap) -> np.ndarray:
    """An affordnav map as OccupancyGrid ``data`` (walls 100, free 0), rows from the bottom."""
    return np.flipud(np.where(grid.walls, 100, 0)).astype(np.int8).ravel()


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of a rotation by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def cell_square(col: int, row: int, height: int, resolution: float,
                origin: Point = (0.0, 0.0), margin: float = 0.25) -> list[Point]:
    """The outline (metres) of affordnav cell ``(col, row)``, shrunk by ``margin`` cells on each
    side, on an unrotated grid of ``height`` rows: it covers exactly that cell."""
    j = height - 1 - row
    x0, y0 = origin[0] + (col + margin) * resolution, origin[1] + (j + margin) * resolution
    x1, y1 = origin[0] + (col + 1 - margin) * resolution, origin[1] + (j + 1 - margin) * resolution
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def cell_centre(col: int, row: int, height: int, resolution: float,
                origin: Point = (0.0, 0.0)) -> Point:
    """The centre (metres) of affordnav cell ``(col, row)`` on an unrotated grid."""
    j = height - 1 - row
    return (origin[0] + (col + 0.5) * resolution, origin[1] + (j + 0.5) * resolution)


class BagWriter:
    """A new bag at ``path`` (which must not exist); a context manager."""

    def __init__(self, path: str | Path, storage: Storage = "sqlite3",
                 topics: Topics | None = None, *, pose_type: Literal["pose", "tf"] = "pose"
                 ) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        self.topics = topics or Topics()
        self.store = m.typestore()
        self._writer = Writer(Path(path), version=9, storage_plugin=plugin)
        self._pose_type = pose_type
        self._conns: dict[str, Any] = {}
        self._t = self.store.types

    def __enter__(self) -> BagWriter:
        self._writer.open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._writer.close()

    def _conn(self, topic: str, msgtype: str) -> Any:
        if topic not in self._conns:
            self._conns[topic] = self._writer.add_connection(topic, msgtype, typestore=self.store)
        return self._conns[topic]

    def write(self, topic: str, msgtype: str, time_ns: int, msg: object) -> None:
        """Any message of a type the typestore knows."""
        data = self.store.serialize_cdr(msg, msgtype)
        self._writer.write(self._conn(topic, msgtype), int(time_ns), data)

    def write_raw(self, topic: str, msgtype: str, time_ns: int, data: bytes) -> None:
        """Bytes as they are (for tests of corrupt messages)."""
        self._writer.write(self._conn(topic, msgtype), int(time_ns), data)

    # -- message builders -----------------------------------------------------------------
    def _header(self, time_ns: int, frame: str) -> Any:
        t = self._t
        stamp = t["builtin_interfaces/msg/Time"](sec=int(time_ns // 1_000_000_000),
                                                 nanosec=int(time_ns % 1_000_000_000))
        return t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def _pose(self, x: float, y: float, yaw: float) -> Any:
        t = self._t
        qx, qy, qz, qw = yaw_quaternion(yaw)
        return t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))

    def map(self, time_ns: int, values: np.ndarray, width: int, height: int,
            resolution: float, origin: Point = (0.0, 0.0), origin_yaw: float = 0.0,
            frame: str = "map", topic: str | None = None) -> None:
        """An OccupancyGrid (``values``: ``width × height`` int8, rows from the origin)."""
        t = self._t
        info = t["nav_msgs/msg/MapMetaData"](
            map_load_time=self._header(time_ns, frame).stamp, resolution=float(resolution),
            width=int(width), height=int(height),
            origin=self._pose(origin[0], origin[1], origin_yaw))
        msg = t[m.OCCUPANCY_GRID](header=self._header(time_ns, frame), info=info,
                                  data=np.asarray(values, dtype=np.int8).ravel())
        self.write(topic or self.topics.map, m.OCCUPANCY_GRID, time_ns, msg)

    def grid(self, time_ns: int, grid: GridMap, resolution: float,
             origin: Point = (0.0, 0.0)) -> None:
        """An affordnav map as an OccupancyGrid (walls lethal)."""
        self.map(time_ns, occupancy_values(grid), grid.width, grid.height, resolution, origin)

    def pose(self, time_ns: int, x: float, y: float, yaw: float, frame: str = "map") -> None:
        """The robot pose: a PoseWithCovarianceStamped, or with ``pose_type="tf"`` the TF
        edges ``map → odom`` (at the pose) and ``odom → base_link`` (identity)."""
        t = self._t
        if self._pose_type == "tf":
            self.tf(time_ns, [(frame, "odom", x, y, yaw),
                              ("odom", self.topics.base_frame, 0.0, 0.0, 0.0)])
            return
        cov = np.zeros(36, dtype=np.float64)
        msg = t[m.POSE_WITH_COVARIANCE](
            header=self._header(time_ns, frame),
            pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=self._pose(x, y, yaw),
                                                           covariance=cov))
        self.write(self.topics.pose, m.POSE_WITH_COVARIANCE, time_ns, msg)

    def tf(self, time_ns: int, edges: Iterable[tuple[str, str, float, float, float]],
           topic: str = "/tf") -> None:
        """TF edges ``(parent, child, x, y, yaw)``."""
        t = self._t
        transforms = []
        for parent, child, x, y, yaw in edges:
            qx, qy, qz, qw = yaw_quaternion(yaw)
            transforms.append(t["geometry_msgs/msg/TransformStamped"](
                header=self._header(time_ns, parent), child_frame_id=child,
                transform=t["geometry_msgs/msg/Transform"](
                    translation=t["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=0.0),
                    rotation=t["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))))
        self.write(topic, m.TF_MESSAGE, time_ns, t[m.TF_MESSAGE](transforms=transforms))

    def goal(self, time_ns: int, x: float, y: float, yaw: float = 0.0,
             frame: str = "map") -> None:
        t = self._t
        msg = t[m.POSE_STAMPED](header=self._header(time_ns, frame), pose=self._pose(x, y, yaw))
        self.write(self.topics.goal, m.POSE_STAMPED, time_ns, msg)

    def objects(self, time_ns: int, objects: Iterable[ObjectRecord],
                frame: str = "map") -> None:
        """One SemanticObjectArray snapshot."""
        t = self._t
        out = []
        for o in objects:
            polygon = t["geometry_msgs/msg/Polygon"](points=[
                t["geometry_msgs/msg/Point32"](x=float(x), y=float(y), z=0.0)
                for x, y in o.footprint])
            states = [t[f"{m.PACKAGE}/msg/AffordanceState"](
                name=a, fulfilled=bool(s), probability=float(o.probabilities.get(a, math.nan)))
                for a, s in o.states.items()]
            out.append(t[f"{m.PACKAGE}/msg/SemanticObject"](
                id=o.id, type=o.type, footprint=polygon, affordances=states))
        msg = t[m.OBJECT_ARRAY](header=self._header(time_ns, frame), objects=out)
        self.write(self.topics.objects, m.OBJECT_ARRAY, time_ns, msg)


__all__ = ["BagWriter", "ObjectRecord", "Storage", "cell_centre", "cell_square",
           "occupancy_values", "yaw_quaternion"]
