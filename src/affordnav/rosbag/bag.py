"""Reading a rosbag2 (sqlite3 or MCAP) into the messages affordnav explains from.

:class:`Bag` opens a bag directory (``metadata.yaml`` + storage files) or a single ``.mcap`` /
``.db3`` file with ``rosbags`` (no ROS installation), checks that the configured topics exist
with the expected types, and yields their messages in time order, decoded into small frozen
values (:class:`GridMsg`, :class:`PoseMsg`, :class:`TfMsg`, :class:`ObjectsMsg`). Every
failure of the bag itself — missing, truncated or corrupt, a missing topic (the message lists
the bag's topics), a type affordnav does not read — is a one-line :class:`SceneError`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Literal

import numpy as np

from affordnav.errors import SceneError
from affordnav.rosbag import messages as m
from affordnav.rosbag.geometry import GeometryError, MapFrame, Quaternion, Transform
from affordnav.rosbag.topics import Topics

#: a single message larger than this is refused before it is decoded (a 2000 x 2000 grid is
#: 4 MB; a snapshot of 10 000 objects with 20-vertex outlines ≈ 2 MB)
MAX_MESSAGE_BYTES = 32 * 1024 * 1024
#: a bag's metadata.yaml larger than this is refused unread
MAX_METADATA_BYTES = 16 * 1024 * 1024
#: objects in one snapshot, vertices per outline, affordances per object
MAX_OBJECTS = 10_000
MAX_AFFORDANCES = 64
#: where TF messages come from when the pose topic is ``/tf``
TF_STATIC = "/tf_static"

Role = Literal["map", "pose", "goal", "objects", "tf"]


# -- decoded messages ----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class GridMsg:
    """An OccupancyGrid: where it lies and its cell values (row-major from the origin)."""

    frame: MapFrame
    values: np.ndarray


@dataclass(frozen=True)
class PoseMsg:
    """A pose in ``frame_id``: position (m) and yaw (rad)."""

    frame_id: str
    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class TfMsg:
    """TF edges ``parent → child``."""

    transforms: tuple[tuple[str, str, Transform], ...]


@dataclass(frozen=True)
class RawObject:
    """One ``affordnav_msgs/SemanticObject`` as recorded (metres, names, states)."""

    id: str
    type: str
    footprint: tuple[tuple[float, float], ...]
    states: tuple[tuple[str, bool, float | None], ...]  # (affordance, fulfilled, P or None)


@dataclass(frozen=True)
class ObjectsMsg:
    frame_id: str
    objects: tuple[RawObject, ...]


Body = GridMsg | PoseMsg | TfMsg | ObjectsMsg


@dataclass(frozen=True)
class Message:
    role: Role
    topic: str
    time_ns: int
    body: Body


# -- the bag -------------------------------------------------------------------------------


class Bag:
    """An open bag with the topics of ``topics`` checked; use as a context manager."""

    def __init__(self, path: str | Path, topics: Topics) -> None:
        self.path = Path(path)
        self.name = str(path)
        self.topics = topics
        self._reader: Any = None

    def __enter__(self) -> Bag:
        self.open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # -- opening --------------------------------------------------------------------------
    def open(self) -> None:
        from rosbags.rosbag2 import Reader

        if not self.path.exists():
            raise SceneError(self.name, "bag not found")
        if self.path.is_dir():
            meta = self.path / "metadata.yaml"
            if not meta.is_file():
                raise SceneError(self.name, "not a rosbag2 directory (no metadata.yaml)")
            if meta.stat().st_size > MAX_METADATA_BYTES:
                raise SceneError(self.name, f"metadata.yaml exceeds {MAX_METADATA_BYTES} bytes")
            _check_metadata(meta)
        elif self.path.suffix not in (".mcap", ".db3"):
            raise SceneError(self.name, "not a rosbag2 bag (a directory, .mcap or .db3 file)")
        try:
            reader = Reader(self.path)
            reader.open()
        except Exception as exc:  # noqa: BLE001 - anything rosbags raises on a bad bag
            raise SceneError(self.name, f"cannot read the bag: {_why(exc)}") from None
        self._reader = reader
        try:
            self._connections = self._check_topics()
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        reader, self._reader = self._reader, None
        if reader is not None:
            try:
                reader.close()
            except Exception:  # noqa: BLE001, S110 - closing a corrupt bag may fail too
                pass

    @property
    def uses_tf(self) -> bool:
        """Whether the robot pose comes from TF (the pose topic is a TFMessage topic)."""
        return any(role == "tf" for role, _ in self._connections.values())

    @property
    def start_ns(self) -> int:
        return int(self._reader.start_time) if self._reader.message_count else 0

    @property
    def duration_ns(self) -> int:
        return int(self._reader.duration)

    def topic_types(self) -> dict[str, str]:
        """Every topic of the bag and its message type."""
        return {c.topic: c.msgtype for c in self._reader.connections}

    def _check_topics(self) -> dict[int, tuple[Role, Any]]:
        have = self.topic_types()
        t = self.topics
        tf = _is_tf(t.pose, have)
        wanted: list[tuple[Role, str, tuple[str, ...]]] = [
            ("map", t.map, (m.OCCUPANCY_GRID,)),
            ("tf" if tf else "pose", t.pose, (m.TF_MESSAGE,) if tf else (m.POSE_WITH_COVARIANCE,)),
            ("goal", t.goal, (m.POSE_STAMPED,)),
            ("objects", t.objects, (m.OBJECT_ARRAY,)),
        ]
        if tf and TF_STATIC in have and TF_STATIC != t.pose:
            wanted.append(("tf", TF_STATIC, (m.TF_MESSAGE,)))
        listing = ", ".join(f"{k} ({v})" for k, v in sorted(have.items())) or "none"
        store = m.typestore()
        chosen: dict[int, tuple[Role, Any]] = {}
        for role, topic, types in wanted:
            if topic not in have:
                raise SceneError(self.name, f"no topic {topic!r} for the {_ROLE_NAMES[role]}; "
                                 f"the bag has: {listing}")
            for conn in self._reader.connections:
                if conn.topic != topic:
                    continue
                if conn.msgtype not in types:
                    known = ("" if conn.msgtype in store.types
                             else ", a type affordnav does not know")
                    raise SceneError(self.name, f"topic {topic!r} has type {conn.msgtype}{known} "
                                     f"(expected {' or '.join(types)})")
                _check_digest(self.name, store, conn)
                chosen[conn.id] = (role, conn)
        return chosen

    # -- messages -------------------------------------------------------------------------
    def messages(self) -> Iterator[Message]:
        """Every message of the checked topics in time order, decoded."""
        store = m.typestore()
        conns = [c for _, c in self._connections.values()]
        try:
            stream = self._reader.messages(connections=conns)
        except Exception as exc:  # noqa: BLE001
            raise SceneError(self.name, f"cannot read the bag: {_why(exc)}") from None
        # a message whose bytes after its header stamp equal the previous one's on the same
        # topic decodes to the same value: perception republishes unchanged snapshots at 10 Hz
        last: dict[int, tuple[bytes, Body]] = {}
        latest: int | None = None  # the latest time read so far
        while True:
            try:
                item = next(stream, None)
            except Exception as exc:  # noqa: BLE001 - truncated or corrupt storage
                raise SceneError(self.name, f"cannot read the bag (truncated or corrupt?): "
                                 f"{_why(exc)}") from None
            if item is None:
                return
            conn, time_ns, raw = item
            role = self._connections[conn.id][0]
            where = f"{conn.topic} at {self.seconds(time_ns):.3f} s"
            if latest is not None and time_ns < latest:
                # rosbags reads a bag's storage files one after another, each in time order:
                # files that overlap in time, or are listed out of order, would replay the
                # world backwards
                raise SceneError(self.name, f"{where}: comes after a message at "
                                 f"{self.seconds(latest):.3f} s; the bag's storage files "
                                 "overlap in time or metadata.yaml lists them out of order")
            latest = int(time_ns)
            if len(raw) > MAX_MESSAGE_BYTES:
                raise SceneError(self.name, f"{where}: message of {len(raw)} bytes exceeds the "
                                 f"limit of {MAX_MESSAGE_BYTES}")
            stamped = conn.msgtype in _STAMPED
            if stamped:
                # CDR: 4 bytes of encapsulation, then std_msgs/Header's stamp (2 x 4 bytes)
                rest = bytes(raw[_STAMP_END:])
                seen = last.get(conn.id)
                if seen is not None and seen[0] == rest:
                    yield Message(role, conn.topic, int(time_ns), seen[1])
                    continue
            try:
                msg = store.deserialize_cdr(raw, conn.msgtype)
            except Exception as exc:  # noqa: BLE001 - rosbags' SerdeError and the like
                raise SceneError(self.name, f"{where}: cannot decode {conn.msgtype}: "
                                 f"{_why(exc)}") from None
            try:
                body = _decode(role, msg)
            except GeometryError as exc:
                raise SceneError(self.name, f"{where}: {exc}") from None
            if stamped:
                last[conn.id] = (rest, body)
            yield Message(role, conn.topic, int(time_ns), body)

    def seconds(self, time_ns: int) -> float:
        """Seconds since the bag's first message."""
        return (time_ns - self.start_ns) / 1e9


#: the types read here that begin with a std_msgs/Header, and where its stamp ends in CDR
_STAMPED = frozenset({m.OCCUPANCY_GRID, m.POSE_WITH_COVARIANCE, m.POSE_STAMPED, m.OBJECT_ARRAY})
_STAMP_END = 12

_ROLE_NAMES = {"map": "map (nav_msgs/msg/OccupancyGrid)",
               "pose": "robot pose (geometry_msgs/msg/PoseWithCovarianceStamped)",
               "tf": "robot pose (tf2_msgs/msg/TFMessage)",
               "goal": "goal (geometry_msgs/msg/PoseStamped)",
               "objects": "semantic objects (affordnav_msgs/msg/SemanticObjectArray)"}


def _is_tf(topic: str, have: dict[str, str]) -> bool:
    return have.get(topic) == m.TF_MESSAGE or (topic not in have and topic in ("/tf",))


def _check_digest(name: str, store: Any, conn: Any) -> None:
    """Refuse an affordnav_msgs topic recorded with another definition of the messages."""
    if not conn.msgtype.startswith(m.PACKAGE + "/"):
        return
    digest = str(conn.digest or "")
    if not digest.startswith("RIHS01_"):
        return  # older bags record no type hash
    ours = store.hash_rihs01(conn.msgtype)
    if digest != ours and not _same_definition(store, conn):
        raise SceneError(name, f"topic {conn.topic!r}: {conn.msgtype} was recorded with another "
                         f"definition (type hash {digest[:19]}…, this affordnav's is "
                         f"{ours[:19]}…); rebuild the recorder with ros/affordnav_msgs")


def _same_definition(store: Any, conn: Any) -> bool:
    """Whether the definition the bag carries (MCAP schemas, newer sqlite3 bags) has the fields
    of ours for every affordnav_msgs type it names: then a differing hash is the recorder's
    way of hashing, not another message."""
    from rosbags.typesys import get_types_from_msg

    text = getattr(conn.msgdef, "data", "") or ""
    if not text or "IDL:" in text[:100]:
        return False
    try:
        theirs = get_types_from_msg(text, conn.msgtype)
    except Exception:  # noqa: BLE001 - an unparsable definition is another definition
        return False
    if conn.msgtype not in theirs:
        return False
    for name, (_, fields) in theirs.items():
        if name.startswith(m.PACKAGE + "/"):
            have = store.fielddefs.get(name)
            if have is None or [(f[0].lower(), f[1]) for f in have[1]] != [
                    (f[0].lower(), f[1]) for f in fields]:
                return False
    return True


def _check_metadata(meta: Path) -> None:
    """Read ``metadata.yaml`` with affordnav's bounded YAML loader before rosbags does, so
    that a corrupt file is one line naming it, the line and column and the reason (rosbags
    quoted PyYAML's multi-line message, which reached the terminal as literal ``\\n``), and
    an alias bomb is refused instead of expanded."""
    from affordnav.inputs.files import read_input_text
    from affordnav.inputs.yaml_safe import load_yaml

    source = str(meta)
    data = load_yaml(read_input_text(meta, limit=MAX_METADATA_BYTES,
                                     what="rosbag2 metadata.yaml", source=source), source)
    if not isinstance(data, dict) or not isinstance(data.get("rosbag2_bagfile_information"),
                                                     dict):
        raise SceneError(source, "not rosbag2 metadata (no rosbag2_bagfile_information "
                         "mapping at the top level)")


def _why(exc: BaseException) -> str:
    text = str(exc).strip().rstrip(".") or type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "…"


# -- decoding ------------------------------------------------------------------------------


def _decode(role: Role, msg: Any) -> Body:
    if role == "map":
        info = msg.info
        frame = MapFrame.of(
            msg.header.frame_id, int(info.width), int(info.height), float(info.resolution),
            (float(info.origin.position.x), float(info.origin.position.y)),
            _quaternion(info.origin.orientation),
        )
        from affordnav.scene.ros_map import MAX_CELLS

        if frame.width * frame.height > MAX_CELLS:
            raise GeometryError(f"map {frame.width}x{frame.height} exceeds the limit of "
                                f"{MAX_CELLS} cells")
        values = np.asarray(msg.data, dtype=np.int8)
        if values.size != frame.width * frame.height:
            raise GeometryError(f"map data holds {values.size} cells, info says "
                                f"{frame.width}x{frame.height}")
        return GridMsg(frame, values)
    if role == "pose":
        return _pose(msg.header.frame_id, msg.pose.pose)
    if role == "goal":
        return _pose(msg.header.frame_id, msg.pose)
    if role == "tf":
        return TfMsg(tuple(
            (_frame(t.header.frame_id), _frame(t.child_frame_id), Transform(
                (float(t.transform.translation.x), float(t.transform.translation.y),
                 float(t.transform.translation.z)),
                _quaternion(t.transform.rotation).normalised()))
            for t in msg.transforms))
    if len(msg.objects) > MAX_OBJECTS:
        raise GeometryError(f"{len(msg.objects)} objects in one message (limit {MAX_OBJECTS})")
    objects = []
    for o in msg.objects:
        if len(o.affordances) > MAX_AFFORDANCES:
            raise GeometryError(f"object {o.id!r} has {len(o.affordances)} affordances")
        states = tuple(
            (str(a.name), bool(a.fulfilled),
             None if math.isnan(float(a.probability)) else float(a.probability))
            for a in o.affordances)
        footprint = tuple((float(p.x), float(p.y)) for p in o.footprint.points)
        objects.append(RawObject(str(o.id), str(o.type), footprint, states))
    return ObjectsMsg(msg.header.frame_id, tuple(objects))


def _pose(frame_id: str, pose: Any) -> PoseMsg:
    x, y = float(pose.position.x), float(pose.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise GeometryError(f"pose ({x!r}, {y!r}) is not finite")
    return PoseMsg(frame_id, x, y, _quaternion(pose.orientation).yaw())


def _quaternion(q: Any) -> Quaternion:
    return Quaternion(float(q.x), float(q.y), float(q.z), float(q.w))


def _frame(name: str) -> str:
    """A TF frame id without the leading slash ROS 1 used (``/map`` and ``map`` are one)."""
    return name[1:] if name.startswith("/") else name


__all__ = [
    "MAX_MESSAGE_BYTES",
    "Bag",
    "GridMsg",
    "Message",
    "ObjectsMsg",
    "PoseMsg",
    "RawObject",
    "TfMsg",
]
