"""A recorded run as a sequence of timed scenes O_t, one per semantic update (or per period).

The latest map, robot pose, goal and object snapshot at each moment make one
:class:`~affordnav.scene.model.Scene` (docs/rosbag.md):

- **when**: at every message of the objects topic (a semantic update), or with ``every`` at
  ``start + k · every`` seconds; a moment before the map, the pose, the goal and the objects
  have all been seen is skipped (counted in :attr:`RunReader.skipped`);
- **map**: cells of value ≥ ``lethal`` (Nav2's 100 by default) and unknown cells (−1) are walls,
  except cells a semantic object covers at that moment: a costmap's obstacle layer marks the very
  objects the semantic layer names, and their cost is the TBox's. With ``costmap_costs`` the other
  values give base costs ``1 + costmap_scale · v / 100`` (``GridMap.base_costs``);
- **robot**: the cell and the nearest heading of the pose (``PoseWithCovarianceStamped``, or TF
  ``map → … → base_frame``); **task**: from the robot's cell at the first timestep after the
  goal arrived, to the goal;
- **objects**: every object of the latest snapshot, footprints rasterised (geometry.py), type and
  affordances checked against the TBox.

Messages in another frame than the map's, a pose or object off the map, a type or affordance the
TBox does not know: a one-line :class:`SceneError` naming the bag, the topic and the time.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from affordnav import arguments
from affordnav.errors import SceneError
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.rosbag.bag import Bag, GridMsg, Message, ObjectsMsg, PoseMsg, RawObject, TfMsg
from affordnav.rosbag.geometry import (
    GeometryError,
    MapFrame,
    Quaternion,
    Transform,
    occupancy_base_costs,
    occupancy_walls,
)
from affordnav.rosbag.topics import Topics
from affordnav.scene.model import Cell, GridMap, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import MAX_STATEMENTS

#: Nav2's costmap_2d lethal_cost_threshold (static layer): occupancy ≥ 100 is lethal
NAV2_LETHAL = 100
#: --costmap-costs: a cell just below lethal costs ≈ 5 free cells, the ratio of Nav2's NavFn
#: planner (neutral cost 50, cost factor 0.8: (50 + 0.8 · 252) / 50 ≈ 5)
DEFAULT_COSTMAP_SCALE = 4.0
#: with ``every``, at most this many timesteps (a 10-minute run at 1 kHz)
MAX_TICKS = 600_000
#: ``costmap_scale`` at most this: a cell just below lethal then costs a million free cells.
#: Far larger scales overflowed: ``scale · v`` became inf (a bare ValueError) or route sums
#: did, and a route of finite cell costs was reported as none
MAX_COSTMAP_SCALE = 1e6


class TooManyTicks(SceneError):
    """``every`` seconds over the bag would give more than :data:`MAX_TICKS` timesteps. The
    message names the option as ``ReadOptions.every``; the command line words it with its
    ``--every`` (:meth:`reason_naming`)."""

    def __init__(self, source: str, every: float, ticks: int, seconds: float) -> None:
        self.every, self.ticks, self.seconds = every, ticks, seconds
        super().__init__(source, self.reason_naming("ReadOptions.every ="))

    def reason_naming(self, option: str) -> str:
        """The reason, ``option`` naming the period's setting (``--every`` on the CLI)."""
        return (f"{option} {self.every:g} s gives {self.ticks} timesteps over "
                f"{self.seconds:.1f} s of bag (limit {MAX_TICKS})")

    def __reduce__(self) -> tuple[type[TooManyTicks], tuple[str, float, int, float]]:  # type: ignore[override]
        return (type(self), (self.source, self.every, self.ticks, self.seconds))


@dataclass(frozen=True)
class ReadOptions:
    """How a bag becomes scenes (docs/rosbag.md)."""

    topics: Topics = field(default_factory=Topics)
    every: float | None = None
    lethal: int = NAV2_LETHAL
    costmap_costs: bool = False
    costmap_scale: float = DEFAULT_COSTMAP_SCALE
    name: str | None = None

    def __post_init__(self) -> None:
        """The ranges ``explain --rosbag`` checks for its options, as ArgumentErrors."""
        arguments.instance("topics", self.topics, Topics, "a Topics")
        if self.every is not None:
            arguments.number("every", self.every, 0.0, low_open=True)
        arguments.integer("lethal", self.lethal, 1, 100)
        arguments.number("costmap_scale", self.costmap_scale, 0.0, MAX_COSTMAP_SCALE)


@dataclass(frozen=True)
class TimedScene:
    """One O_t: the scene, the bag time it stands for and seconds since the bag's start."""

    time_ns: int
    seconds: float
    scene: Scene


class RunReader:
    """Iterates a bag's timed scenes; ``skipped`` counts moments before all inputs arrived."""

    def __init__(self, path: str | Path, options: ReadOptions | None = None,
                 kb: KnowledgeBase | None = None) -> None:
        self.path = Path(path)
        self.options = options or ReadOptions()
        self.name = self.options.name or _scene_name(self.path)
        self._vocab = (kb or bundled()).vocabulary  # types and affordances the TBox knows
        self._reset()

    def _reset(self) -> None:
        """Nothing seen yet (each iteration reads the bag from its start)."""
        self.skipped = 0
        self.start_ns = 0
        self.duration_ns = 0
        self._grid: GridMsg | None = None
        self._walls: np.ndarray | None = None
        self._base: GridMap | None = None
        self._maps: dict[frozenset[Cell], GridMap] = {}
        self._pose: Message | None = None
        self._use_tf = False
        self._tf: dict[str, tuple[str, Transform]] = {}
        self._goal: Message | None = None
        self._task: Task | None = None
        self._objects: Message | None = None
        # per object id: the last message, its scene object, its cells on the grid's walls
        self._converted: dict[str, tuple[RawObject, SceneObject, tuple[Cell, ...]]] = {}
        self._footprints: dict[tuple[tuple[float, float], ...], tuple[Cell, ...]] = {}
        self._seen: dict[str, int] = {}  # role -> the time of its first message

    def __iter__(self) -> Iterator[TimedScene]:
        self._reset()
        with Bag(self.path, self.options.topics) as bag:
            self._use_tf = bag.uses_tf
            self.start_ns, self.duration_ns = bag.start_ns, bag.duration_ns
            yield from self._run(bag)

    # -- the run --------------------------------------------------------------------------
    def _run(self, bag: Bag) -> Iterator[TimedScene]:
        every = self.options.every
        # (a period beyond 2**62 ns, 146 years, is longer than any bag: every * 1e9 may be inf)
        period = None if every is None else max(1, round(min(every * 1e9, 2.0**62)))
        if every is not None and period is not None and bag.duration_ns // period > MAX_TICKS:
            raise TooManyTicks(str(self.path), every, bag.duration_ns // period + 1,
                               bag.duration_ns / 1e9)
        next_tick = bag.start_ns
        last = bag.start_ns
        emitted = 0
        # objects messages of the instant being read: each is a timestep once every message
        # of that instant is in, so that a map, pose or goal stored after them at the same
        # time counts as received at or before it (the storage order of one timestamp's
        # messages is the recorder's, not the world's)
        pending: list[Message] = []
        for msg in bag.messages():
            if pending and msg.time_ns != pending[0].time_ns:
                for update in self._semantic_updates(pending, emitted):
                    emitted += 1
                    yield update
            if every is not None and period is not None:
                # the check above trusts metadata.yaml's duration; a message past it (a file
                # edited, or written by another tool) must not run the ticks on unbounded
                ticks = (msg.time_ns - bag.start_ns) // period + 1
                if ticks > MAX_TICKS:
                    raise TooManyTicks(str(self.path), every, ticks,
                                       (msg.time_ns - bag.start_ns) / 1e9)
                while next_tick < msg.time_ns:
                    ts = self._snapshot(next_tick, emitted)
                    if ts is not None:
                        emitted += 1
                        yield ts
                    next_tick += period
            last = msg.time_ns
            if period is None and msg.role == "objects":
                pending.append(msg)
            else:
                self._take(msg)
        for update in self._semantic_updates(pending, emitted):
            emitted += 1
            yield update
        if period is not None:
            while next_tick <= last:
                ts = self._snapshot(next_tick, emitted)
                if ts is not None:
                    emitted += 1
                    yield ts
                next_tick += period
        if emitted == 0:
            missing = [r for r in ("map", "pose", "goal", "objects") if r not in self._seen]
            t = self.options.topics
            topic = {"map": t.map, "pose": t.pose, "goal": t.goal, "objects": t.objects}
            if missing:
                what = ", ".join(f"{r} ({topic[r]})" for r in missing)
                raise SceneError(str(self.path), f"no timestep to explain: no message for the "
                                 f"{what}")
            if self._use_tf and self._tf_pose() is None:
                raise SceneError(str(self.path), f"no timestep to explain: no transform from "
                                 f"{self._map_frame()!r} to {t.base_frame!r} in {t.pose}")
            ready = self._s(max(self._seen.values()))
            if every is None:
                raise SceneError(str(self.path), f"no timestep to explain: no message on "
                                 f"{t.objects} at or after {ready}, when the map, pose, goal "
                                 "and objects had all arrived")
            raise SceneError(str(self.path), f"no timestep to explain: one every {every:g} s "
                             f"from the bag's start gives none at or after {ready}, when the "
                             "map, pose, goal and objects had all arrived")

    def _semantic_updates(self, pending: list[Message], emitted: int) -> Iterator[TimedScene]:
        """One timestep per objects message of one instant, in the bag's order (emptying
        ``pending``)."""
        for msg in pending:
            self._take(msg)
            ts = self._snapshot(msg.time_ns, emitted)
            if ts is not None:
                emitted += 1
                yield ts
        pending.clear()

    def _take(self, msg: Message) -> None:
        """Keep the latest value of each input (checked against the map's frame)."""
        body = msg.body
        if msg.role == "tf":
            assert isinstance(body, TfMsg)
            for parent, child, transform in body.transforms:
                self._tf[child] = (parent, transform)
            self._seen.setdefault("pose", msg.time_ns)
            return
        self._seen.setdefault(msg.role, msg.time_ns)
        if isinstance(body, GridMsg):
            if self._grid is None or not _same_grid(self._grid, body):
                self._set_grid(msg, body)
        elif msg.role == "pose":
            self._pose = msg
        elif msg.role == "goal":
            if self._goal is None or self._goal.body != body:
                self._goal, self._task = msg, None
        else:
            self._objects = msg

    def _set_grid(self, msg: Message, grid: GridMsg) -> None:
        o = self.options
        f = grid.frame
        try:
            walls = occupancy_walls(grid.values, f.width, f.height, o.lethal)
            base = (occupancy_base_costs(grid.values, f.width, f.height, o.lethal,
                                         o.costmap_scale) if o.costmap_costs else None)
        except GeometryError as exc:
            raise SceneError(str(self.path), f"{msg.topic} at {self._s(msg.time_ns)}: {exc}"
                             ) from None
        if self._grid is not None and self._grid.frame != f:
            self._task = None  # cells moved: the task is re-derived from the metres
            self._footprints.clear()
        self._converted.clear()  # each object's wall cells depend on the walls
        self._grid, self._walls = grid, walls
        self._base = GridMap(walls, base_costs=base)
        self._maps = {frozenset(): self._base}

    # -- one moment -----------------------------------------------------------------------
    def _snapshot(self, time_ns: int, timestep: int) -> TimedScene | None:
        if self._grid is None or self._goal is None or self._objects is None:
            self.skipped += 1
            return None
        frame = self._grid.frame
        if self._use_tf:
            pose = self._tf_pose()
            pose_where = f"{self.options.topics.pose} at {self._s(time_ns)}"
        elif self._pose is not None:
            assert isinstance(self._pose.body, PoseMsg)
            pose, pose_where = self._pose.body, self._at(self._pose)
            self._check_frame(self._pose, pose.frame_id)
        else:
            pose = None
        if pose is None:
            self.skipped += 1
            return None
        goal, snapshot = self._goal.body, self._objects.body
        assert isinstance(goal, PoseMsg) and isinstance(snapshot, ObjectsMsg)
        self._check_frame(self._goal, goal.frame_id)
        self._check_frame(self._objects, snapshot.frame_id)
        robot_cell = self._cell(frame, pose, f"{pose_where}: robot pose")
        robot = Robot(robot_cell, frame.heading_of(pose.yaw))
        if self._task is None:
            goal_cell = self._cell(frame, goal, f"{self._at(self._goal)}: goal")
            self._task = Task(robot_cell, goal_cell, self.options.topics.goal_label)
        where = f"at {self._s(self._objects.time_ns)}"
        converted = []
        covered = 0  # cells the footprints cover, each at least one statement of the ABox
        for o in snapshot.objects:
            converted.append(self._object(frame, o, where))
            covered += len(converted[-1][1].cells)
            if covered > MAX_STATEMENTS:  # refused before the next footprint is rasterised
                raise SceneError(str(self.path), f"{self.options.topics.objects} {where}: the "
                                 f"footprints cover more than {MAX_STATEMENTS} cells together "
                                 f"(up to object {o.id!r}), more than a scene's ABox may hold "
                                 "statements")
        objects = tuple(c[1] for c in converted)
        freed = frozenset(cell for c in converted for cell in c[2])
        try:
            scene = Scene(self._map_for(freed), robot, self._task, objects, timestep,
                          self.name)
        except ValueError as exc:
            raise SceneError(str(self.path), f"{self._at(self._objects)}: {exc}") from None
        return TimedScene(time_ns, self._s_float(time_ns), scene)

    def _map_for(self, freed: frozenset[Cell]) -> GridMap:
        """The map of this moment: the grid's walls less ``freed``, the wall cells that objects
        cover."""
        assert self._walls is not None and self._base is not None
        walls = self._walls
        grid = self._maps.get(freed)
        if grid is None:
            if len(self._maps) > 64:  # objects keep moving over walls: keep the cache small
                self._maps = {frozenset(): self._base}
            w = walls.copy()
            for x, y in freed:
                w[y, x] = False
            grid = GridMap(w, base_costs=self._base.base_costs)
            self._maps[freed] = grid
        return grid

    def _object(self, frame: MapFrame, raw: RawObject, where: str
                ) -> tuple[RawObject, SceneObject, tuple[Cell, ...]]:
        """The scene object of a recorded one, and its cells that are walls of the grid."""
        hit = self._converted.get(raw.id)
        if hit is not None and (hit[0] is raw or hit[0] == raw):
            return hit
        topic = self.options.topics.objects
        info = self._vocab.types.get(raw.type)
        if info is None:
            known = ", ".join(sorted(self._vocab.types))
            raise SceneError(str(self.path), f"{topic} {where}: object {raw.id!r} has type "
                             f"{raw.type!r}, which the TBox does not know (known: {known})")
        names = [s[0] for s in raw.states]
        if not names:
            raise SceneError(str(self.path), f"{topic} {where}: object {raw.id!r} lists no "
                             f"affordance state")
        for n in names:
            if names.count(n) > 1:
                raise SceneError(str(self.path), f"{topic} {where}: object {raw.id!r} lists "
                                 f"affordance {n!r} twice")
            if n not in info.affordances:
                raise SceneError(str(self.path), f"{topic} {where}: object {raw.id!r} "
                                 f"({raw.type}) has affordance {n!r}; the TBox admits "
                                 f"{', '.join(info.affordances)}")
        cells = self._footprints.get(raw.footprint)
        if cells is None:
            try:
                cells = frame.footprint_cells(raw.footprint, MAX_STATEMENTS)
            except GeometryError as exc:
                raise SceneError(str(self.path), f"{topic} {where}: object {raw.id!r}: {exc}"
                                 ) from None
            if len(self._footprints) > 100_000:
                self._footprints.clear()
            self._footprints[raw.footprint] = cells
        try:
            obj = SceneObject(raw.id, raw.type, cells, {n: s for n, s, _ in raw.states},
                              {n: p for n, _, p in raw.states if p is not None})
        except ValueError as exc:
            raise SceneError(str(self.path), f"{topic} {where}: {exc}") from None
        assert self._walls is not None
        on_walls = tuple(c for c in obj.cells if self._walls[c[1], c[0]])
        entry = (raw, obj, on_walls)
        self._converted[raw.id] = entry
        return entry

    # -- frames and poses -----------------------------------------------------------------
    def _map_frame(self) -> str:
        return _norm(self._grid.frame.frame_id) if self._grid is not None else "map"

    def _check_frame(self, msg: Message, frame_id: str) -> None:
        if _norm(frame_id) != self._map_frame():
            raise SceneError(str(self.path), f"{msg.topic} at {self._s(msg.time_ns)}: frame "
                             f"{frame_id!r} is not the map's frame {self._map_frame()!r}")

    def _tf_pose(self) -> PoseMsg | None:
        """The base frame's pose in the map frame, composed along the TF tree (None if the
        chain is not complete yet)."""
        target = self._map_frame()
        frame = _norm(self.options.topics.base_frame)
        chain = Transform((0.0, 0.0, 0.0), _IDENTITY)
        for _ in range(64):  # TF trees are shallow; a cycle ends here
            if frame == target:
                x, y, _z = chain.translation
                return PoseMsg(target, x, y, chain.rotation.yaw())
            edge = self._tf.get(frame)
            if edge is None:
                return None
            parent, transform = edge
            chain = transform.compose(chain)
            frame = parent
        return None

    def _at(self, msg: Message) -> str:
        return f"{msg.topic} at {self._s(msg.time_ns)}"

    def _cell(self, frame: MapFrame, pose: PoseMsg, what: str) -> Cell:
        try:
            return frame.cell_of(pose.x, pose.y)
        except GeometryError as exc:
            raise SceneError(str(self.path), f"{what} {exc}") from None

    def _s_float(self, time_ns: int) -> float:
        return (time_ns - self.start_ns) / 1e9

    def _s(self, time_ns: int) -> str:
        return f"{self._s_float(time_ns):.3f} s"


def read_scenes(path: str | Path, options: ReadOptions | None = None,
                kb: KnowledgeBase | None = None) -> Iterator[TimedScene]:
    """The timed scenes of a bag (see :class:`RunReader`)."""
    return iter(RunReader(path, options, kb))


def _same_grid(a: GridMsg, b: GridMsg) -> bool:
    return a is b or (a.frame == b.frame and np.array_equal(a.values, b.values))


def _norm(frame_id: str) -> str:
    return frame_id[1:] if frame_id.startswith("/") else frame_id


def _scene_name(path: Path) -> str:
    stem = path.name if path.is_dir() else path.stem
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", stem).strip("._-")
    return name or "rosbag"


_IDENTITY = Quaternion(0.0, 0.0, 0.0, 1.0)

__all__ = ["DEFAULT_COSTMAP_SCALE", "MAX_COSTMAP_SCALE", "NAV2_LETHAL", "ReadOptions",
           "RunReader", "TimedScene", "read_scenes"]
