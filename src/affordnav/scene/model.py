"""The scene model: one timestep O_t as frozen dataclasses.

Coordinates are ``(x, y)`` cells: ``x`` the column, ``y`` the row counted from the top
(image / MiniGrid convention). Arrays derived from a map are indexed ``[y, x]``.

The model knows no engine (no RDF, no planner); object types and affordances are plain
names (``"door"``, ``"openable"``) whose meaning lives in the TBox. Content the model cannot
hold (a fractional coordinate, an object without cells, a state that is no boolean) raises
:class:`affordnav.errors.InvalidScene`, a ``SceneError`` that is also a ``ValueError``.
"""

from __future__ import annotations

import enum
import math
import numbers
import weakref
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Any

import numpy as np

from affordnav.errors import InvalidScene, UnknownName

Cell = tuple[int, int]

#: the map-row characters as bytes: ``#`` a wall, ``.`` a free cell (and the row separator)
_WALL, _FREE, _NEWLINE = np.uint8(ord("#")), np.uint8(ord(".")), np.uint8(ord("\n"))


#: id(scene) -> (a weak reference to the scene, its objects by id); an entry goes when its
#: scene does (the weak reference's callback), so a later scene with the same id() never
#: sees it (the ``is`` check in :func:`_objects_by_id` guards that as well)
_BY_ID: dict[int, tuple[weakref.ref[Scene], dict[str, SceneObject]]] = {}


def _objects_by_id(scene: Scene) -> dict[str, SceneObject]:
    """``scene``'s objects by id, built once per scene (the scene is frozen: its objects
    never change). Ids are unique (``Scene.__post_init__``)."""
    key = id(scene)
    entry = _BY_ID.get(key)
    if entry is not None and entry[0]() is scene:
        return entry[1]
    index = {o.id: o for o in scene.objects}
    _BY_ID[key] = (weakref.ref(scene, partial(_drop, key)), index)
    return index


def _drop(key: int, ref: weakref.ref[Scene]) -> None:
    entry = _BY_ID.get(key)
    if entry is not None and entry[0] is ref:
        del _BY_ID[key]


def _invalid(reason: str) -> InvalidScene:
    """Content the model cannot hold (a SceneError and a ValueError)."""
    return InvalidScene("scene", reason)


def _cell(value: Iterable[object]) -> Cell:
    """A cell as a pair of plain ints; numpy integers and integral floats are accepted,
    anything else (a fraction, a string, a bool, a triple) refused."""
    try:
        x, y = value
    except (TypeError, ValueError):  # not iterable, or not two items
        raise _invalid(f"a cell is a pair (x, y) of integers, got {value!r}") from None
    return (_coord(x), _coord(y))


def _coord(value: object) -> int:
    if type(value) is int:  # the common case, without the ABC checks below
        return value
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool) \
            and float(value).is_integer():
        return int(float(value))
    raise _invalid(f"a cell coordinate must be an integer, got {value!r}")


def _shape(width: object, height: object) -> tuple[int, int]:
    """``(height, width)`` of a map built from its size; a size that is no integer >= 0 is
    refused here rather than by numpy ('negative dimensions are not allowed')."""
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise _invalid(f"a map {name} must be an integer >= 0, got {value!r}")
    return (int(height), int(width))  # type: ignore[call-overload]


class Heading(enum.Enum):
    """The robot's heading; ``vector`` is the unit step in ``(x, y)`` with y pointing down."""

    NORTH = "north"
    EAST = "east"
    SOUTH = "south"
    WEST = "west"

    @property
    def vector(self) -> tuple[int, int]:
        return _HEADING_VECTORS[self]


_HEADING_VECTORS = {
    Heading.NORTH: (0, -1),
    Heading.EAST: (1, 0),
    Heading.SOUTH: (0, 1),
    Heading.WEST: (-1, 0),
}


@dataclass(frozen=True, eq=False)
class GridMap:
    """The geometric map: a ``height × width`` grid of walls.

    ``walls`` is a read-only boolean array indexed ``[y, x]``. ``ros_map`` records the ROS
    map_server YAML the walls came from (as written in the scene), if any.

    ``base_costs`` (optional, read-only float array ``[y, x]``, every value finite and ≥ 1)
    is what entering each free cell costs, in units of the free-cell cost, instead of that
    constant: a Nav2 costmap's inflation read by ``affordnav.rosbag`` (docs/rosbag.md). A cell
    an object covers costs the higher of its base cost and the object's (docs/cost-semantics.md).
    The scene file formats do not carry base costs.
    """

    walls: np.ndarray
    ros_map: str | None = None
    base_costs: np.ndarray | None = None

    def __post_init__(self) -> None:
        walls = np.array(self.walls, dtype=bool, copy=True)
        if walls.ndim != 2:
            raise _invalid("a grid map must be two-dimensional")
        walls.setflags(write=False)
        object.__setattr__(self, "walls", walls)
        if self.base_costs is not None:
            base = np.array(self.base_costs, dtype=np.float64, copy=True)
            if base.shape != walls.shape:
                raise _invalid(f"base costs of shape {base.shape} for a map of {walls.shape}")
            if not (np.isfinite(base).all() and (base >= 1.0).all()):
                raise _invalid("base costs must be finite and >= 1")
            base.setflags(write=False)
            object.__setattr__(self, "base_costs", base)

    @property
    def height(self) -> int:
        return int(self.walls.shape[0])

    @property
    def width(self) -> int:
        return int(self.walls.shape[1])

    def contains(self, cell: Cell) -> bool:
        x, y = cell
        return 0 <= x < self.width and 0 <= y < self.height

    def is_wall(self, cell: Cell) -> bool:
        """Whether ``cell`` is a wall; an ``IndexError`` for a cell outside the map."""
        if not self.contains(cell):
            raise IndexError(f"cell {tuple(cell)} is outside the {self.width}x{self.height} map")
        x, y = cell
        return bool(self.walls[y, x])

    def rows(self) -> list[str]:
        """The map as strings, one per row from the top: ``#`` wall, ``.`` free."""
        text, step = self.rows_text(), self.width + 1
        return [text[start : start + step - 1] for start in range(0, self.height * step, step)]

    def rows_text(self) -> str:
        """:meth:`rows` joined by newlines (the an:occupancyRows literal), built in one
        vectorized step rather than a character per cell."""
        lines = np.full((self.height, self.width + 1), _NEWLINE, dtype=np.uint8)
        lines[:, : self.width] = np.where(self.walls, _WALL, _FREE)
        return lines.tobytes()[:-1].decode("ascii")

    @classmethod
    def from_rows(cls, rows: Iterable[str], ros_map: str | None = None) -> GridMap:
        rows = list(rows)
        if not rows or any(len(r) != len(rows[0]) for r in rows):
            raise _invalid("map rows must be non-empty strings of equal length")
        text = "".join(rows)
        if text.isascii():  # one byte per character: the whole map in one array
            codes = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
            walls = codes == _WALL
            if (walls | (codes == _FREE)).all():
                return cls(walls.reshape(len(rows), len(rows[0])), ros_map)
        bad = set(text) - {"#", "."}
        raise _invalid(f"map rows may hold only '#' and '.', found {sorted(bad)!r}")

    @classmethod
    def empty(cls, width: int, height: int) -> GridMap:
        return cls(np.zeros(_shape(width, height), dtype=bool))

    @classmethod
    def from_wall_cells(cls, width: int, height: int, walls: Iterable[Cell]) -> GridMap:
        grid = np.zeros(_shape(width, height), dtype=bool)
        for x, y in walls:
            # negative indices would silently wrap round to the far side of the map
            if not (0 <= x < width and 0 <= y < height):
                raise _invalid(f"wall cell {(x, y)} is outside the {width}x{height} map")
            grid[y, x] = True
        return cls(grid)

    def wall_cells(self) -> list[Cell]:
        ys, xs = np.nonzero(self.walls)
        return [(int(x), int(y)) for y, x in zip(ys, xs, strict=True)]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        if self is other:
            return True
        mine, theirs = self.base_costs, other.base_costs
        if mine is None or theirs is None:
            same_base = mine is None and theirs is None
        else:
            same_base = np.array_equal(mine, theirs)
        return same_base and self.ros_map == other.ros_map and np.array_equal(
            self.walls, other.walls
        )

    def __hash__(self) -> int:
        base = None if self.base_costs is None else self.base_costs.tobytes()
        return hash((self.walls.shape, self.walls.tobytes(), self.ros_map, base))

    def __reduce__(
        self,
    ) -> tuple[type[GridMap], tuple[np.ndarray, str | None, np.ndarray | None]]:
        # through __post_init__, so a pickled or deep-copied map keeps read-only arrays
        base = None if self.base_costs is None else np.array(self.base_costs)
        return (type(self), (np.array(self.walls), self.ros_map, base))

    def __repr__(self) -> str:
        src = f", ros_map={self.ros_map!r}" if self.ros_map else ""
        base = ", base costs" if self.base_costs is not None else ""
        return f"GridMap({self.width}x{self.height}, {int(self.walls.sum())} walls{src}{base})"


@dataclass(frozen=True)
class Robot:
    cell: Cell
    heading: Heading = Heading.EAST

    def __post_init__(self) -> None:
        object.__setattr__(self, "cell", _cell(self.cell))
        try:
            heading = Heading(self.heading)
        except ValueError:
            names = ", ".join(h.value for h in Heading)
            names = f"{names.rsplit(', ', 1)[0]} or {names.rsplit(', ', 1)[1]}"
            raise _invalid(f"a heading must be {names}, got {self.heading!r}") from None
        object.__setattr__(self, "heading", heading)


@dataclass(frozen=True)
class Task:
    """Navigate from ``start`` to ``goal``; ``goal_label`` names the landmark (e.g. bookshelf)."""

    start: Cell
    goal: Cell
    goal_label: str = "goal"

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _cell(self.start))
        object.__setattr__(self, "goal", _cell(self.goal))


@dataclass(frozen=True)
class SceneObject:
    """An object x with its type, the cells it covers and its affordance states σ(x).

    ``affordances`` maps affordance name to state (True = fulfilled). ``probabilities``
    optionally holds P(fulfilled) per affordance for uncertain perception.
    """

    id: str
    type: str
    cells: tuple[Cell, ...]
    affordances: Mapping[str, bool] = field(default_factory=dict)
    probabilities: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for what, value in (("id", self.id), ("type", self.type)):
            if not isinstance(value, str):  # an int id failed deep in the ABox writer
                raise _invalid(f"an object {what} must be a string, got {value!r}")
        for what, mapping in (("affordances", self.affordances),
                              ("probabilities", self.probabilities)):
            if not isinstance(mapping, Mapping):
                raise _invalid(f"{self.id}: {what} must map affordance names to values, got "
                               f"{mapping!r}")
        cells = tuple(_cell(c) for c in self.cells)
        if not cells:
            raise _invalid(f"object {self.id!r} must cover at least one cell")
        states = {}
        for name, state in dict(self.affordances).items():
            if isinstance(state, str) or state not in (0, 1):
                raise _invalid(f"{self.id}: state of {name!r} must be a boolean, got {state!r}")
            states[str(name)] = bool(state)
        probs = {}
        for name, given in dict(self.probabilities).items():
            if name not in states:
                raise _invalid(f"{self.id}: probability for unknown affordance {name!r}")
            p = float(given) if isinstance(given, numbers.Real) and \
                not isinstance(given, bool) else math.nan
            if not (math.isfinite(p) and 0.0 <= p <= 1.0):
                raise _invalid(f"{self.id}: P({name}) must lie in [0, 1], got {given!r}")
            probs[str(name)] = p
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "affordances", _FrozenDict(states))
        object.__setattr__(self, "probabilities", _FrozenDict(probs))

    def with_state(self, affordance: str, state: bool) -> SceneObject:
        """The object with ``affordance`` in ``state``, checked as the constructor checks it
        (``bool("false")`` is True: a string read from a config file is refused, not taken)."""
        if affordance not in self.affordances:
            raise UnknownName("affordance", f"{self.id} has no affordance {affordance!r} (it "
                              f"has: {', '.join(self.affordances) or 'none'})")
        states = dict(self.affordances)
        states[affordance] = state
        return replace(self, affordances=states)

    def unfulfilled(self) -> list[str]:
        return [a for a, s in self.affordances.items() if not s]


class _FrozenDict(dict[str, Any]):
    """A dict that refuses mutation and hashes by content, so frozen dataclasses stay hashable."""

    def _refuse(self, *args: object, **kwargs: object) -> None:
        raise TypeError("scene mappings are read-only; use the Scene/SceneObject methods")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]
    __ior__ = _refuse  # type: ignore[assignment]

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(tuple(sorted(self.items())))

    def __reduce__(self) -> tuple[type, tuple[dict[str, object]]]:
        # rebuild from a plain dict: the default protocol would refill it item by item
        # through the refused __setitem__, breaking pickle and copy.deepcopy
        return (type(self), (dict(self),))


def _quoted(value: object) -> str:
    text = repr(value)
    return f"{text[:60]}{'...' if len(text) > 60 else ''} ({type(value).__name__})"


@dataclass(frozen=True)
class Scene:
    """The local world O_t at one timestep."""

    map: GridMap
    robot: Robot
    task: Task
    objects: tuple[SceneObject, ...] = ()
    timestep: int = 0
    name: str = "scene"

    def __post_init__(self) -> None:
        for name, kind, how in _PARTS:
            value = getattr(self, name)
            if not isinstance(value, kind):
                raise _invalid(f"scene.{name} must be a {kind.__name__}{how}, got "
                               f"{_quoted(value)}")
        objects = tuple(self.objects)
        seen: set[str] = set()
        for i, o in enumerate(objects):  # one pass: a scan per id was quadratic
            if not isinstance(o, SceneObject):
                raise _invalid(f"scene.objects[{i}] must be a SceneObject, got {_quoted(o)}")
            if o.id in seen:
                raise InvalidScene(self.name, f"two objects share the id {o.id!r}")
            seen.add(o.id)
        object.__setattr__(self, "objects", objects)

    # -- lookup ---------------------------------------------------------------------------
    def object(self, object_id: str) -> SceneObject:
        """The object with this id, from an index by id built on the first call (a scan per
        call made every caller that asks once per object quadratic: ``info`` of 16 000
        objects took 10 s in this method). The index lives beside the scene, not in it, so
        ``vars(scene)`` stays the fields; see :func:`_objects_by_id`."""
        obj = _objects_by_id(self).get(object_id)
        if obj is None:
            raise UnknownName("object_id", f"no object {object_id!r} in scene {self.name!r}")
        return obj

    # -- changes (each returns a new Scene) ------------------------------------------------
    def with_object(self, obj: SceneObject) -> Scene:
        if any(o.id == obj.id for o in self.objects):
            raise _invalid(f"an object with id {obj.id!r} already exists")
        return replace(self, objects=self.objects + (obj,))

    def without_object(self, object_id: str) -> Scene:
        self.object(object_id)
        return replace(self, objects=tuple(o for o in self.objects if o.id != object_id))

    def replace_object(self, obj: SceneObject) -> Scene:
        self.object(obj.id)
        return replace(self, objects=tuple(obj if o.id == obj.id else o for o in self.objects))

    def move_object(self, object_id: str, cells: Iterable[Cell]) -> Scene:
        return self.replace_object(replace(self.object(object_id), cells=tuple(cells)))

    def with_state(self, object_id: str, affordance: str, state: bool) -> Scene:
        return self.replace_object(self.object(object_id).with_state(affordance, state))

    def with_robot(self, cell: Cell, heading: Heading | None = None) -> Scene:
        return replace(self, robot=Robot(cell, heading or self.robot.heading))

    # ``Any``, not ``object``: inside this class ``object`` names the method above
    def step(self, **changes: Any) -> Scene:
        """The scene at t+1, optionally with other fields replaced (not ``timestep``)."""
        if "timestep" in changes:
            raise TypeError("step() sets the timestep itself; use dataclasses.replace instead")
        return replace(self, timestep=self.timestep + 1, **changes)


#: the fields of a Scene and their types, checked when it is built (a tuple for a Robot was
#: an AttributeError deep inside the explainer)
_PARTS: tuple[tuple[str, type, str], ...] = (
    ("map", GridMap, " (GridMap.from_rows builds one)"), ("robot", Robot, ""), ("task", Task, ""),
)
