"""The JSON interchange format ``affordnav-scene/1`` for perception pipelines and simulators.

Shape (see docs/json-format.md)::

    {"format": "affordnav-scene/1", "timestep": 0, "name": "library",
     "map": {"width": W, "height": H, "walls": [[x, y], ...]}   # or {"rows": [...]}
                                                                # or {"ros_map": "map.yaml"}
     "robot": {"cell": [x, y], "heading": "east"},
     "task": {"start": [x, y], "goal": [x, y], "goal_label": "bookshelf"},
     "objects": [{"id": "door_3", "type": "door", "cells": [[x, y]],
                  "affordances": {"openable": false},
                  "probabilities": {"openable": 0.3}}]}             # optional

Every structural error is a one-line :class:`SceneError` naming the file, the JSON location
and the reason. Whether a type affords an affordance is the SHACL shapes' job.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from affordnav.errors import InvalidScene, SceneError
from affordnav.inputs.files import read_input
from affordnav.scene.model import Cell, GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.ros_map import MAX_CELLS, load_ros_map

FORMAT = "affordnav-scene/1"
MAX_BYTES = 64 * 1024 * 1024
#: characters of a JSON integer (a 64-bit value has at most 20)
MAX_INTEGER_CHARS = 32
#: the largest integer a scene value may be: the .owl form holds it as an xsd:integer, which
#: the RDF/XML reader refuses beyond 64 bits (``inputs.rdfxml.MAX_INTEGER``)
MAX_INTEGER = 2**63 - 1

_TOP_KEYS = {"format", "timestep", "name", "map", "robot", "task", "objects"}


class _Reader:
    """Checks one JSON document, raising SceneError with the location of the first problem."""

    def __init__(self, source: str, base_dir: Path | None) -> None:
        self.source = source
        self.base_dir = base_dir

    def fail(self, where: str, reason: str) -> SceneError:
        return SceneError(self.source, f"{where or '(top level)'}: {reason}")

    def obj(self, value: Any, where: str, required: set[str], allowed: set[str]) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected an object, got {_kind(value)}")
        missing = sorted(required - value.keys())
        if missing:
            raise self.fail(where, f"missing key {missing[0]!r}")
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise self.fail(where, f"unknown key {unknown[0]!r}")
        return value

    def integer(self, value: Any, where: str, minimum: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"expected an integer, got {_kind(value)} {_show(value)}")
        if minimum is not None and value < minimum:
            raise self.fail(where, f"must be at least {minimum}, got {value}")
        if value > MAX_INTEGER:
            raise self.fail(where, f"must be at most {MAX_INTEGER} (64 bits), got {value}")
        return value

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value:
            got = "an empty string" if value == "" else _kind(value)
            raise self.fail(where, f"expected a non-empty string, got {got}")
        if not _is_text(value):
            raise self.fail(where, "string holds an unpaired surrogate (not Unicode text)")
        return value

    def name(self, value: str, where: str) -> str:
        """An affordance name used as a JSON key."""
        if not value or not _is_text(value):
            raise self.fail(where, "expected a non-empty affordance name")
        return value

    def cell(self, value: Any, where: str, grid: GridMap | None = None) -> Cell:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(where, f"expected a cell [x, y], got {_show(value)}")
        x = self.integer(value[0], f"{where}[0]", minimum=0)
        y = self.integer(value[1], f"{where}[1]", minimum=0)
        if grid is not None and not grid.contains((x, y)):
            raise self.fail(
                where, f"cell [{x}, {y}] is outside the {grid.width}x{grid.height} map"
            )
        return (x, y)

    def grid(self, value: Any) -> GridMap:
        if not isinstance(value, dict):
            raise self.fail("map", f"expected an object, got {_kind(value)}")
        if "ros_map" in value:
            self.obj(value, "map", {"ros_map"}, {"ros_map"})
            ref = self.string(value["ros_map"], "map.ros_map")
            base = self.base_dir if self.base_dir is not None else Path.cwd()
            try:
                return load_ros_map(base / ref, as_written=ref)
            except SceneError as exc:
                raise self.fail("map.ros_map", str(exc)) from None
        if "rows" in value:
            self.obj(value, "map", {"rows"}, {"rows", "width", "height"})
            rows = value["rows"]
            if not isinstance(rows, list) or not rows:
                raise self.fail("map.rows", "expected a non-empty list of strings")
            if isinstance(rows[0], str) and len(rows) * len(rows[0]) > MAX_CELLS:
                raise self.fail(
                    "map",
                    f"{len(rows[0])}x{len(rows)} exceeds the limit of {MAX_CELLS} cells",
                )
            width = len(rows[0]) if isinstance(rows[0], str) else 0
            grid = None
            if width and all(isinstance(r, str) and len(r) == width for r in rows):
                try:  # every row's characters checked at once, vectorized
                    grid = GridMap.from_rows(rows)
                except InvalidScene:
                    pass
            if grid is None:  # the first bad row, named as the row-by-row reading finds it
                self._check_rows(rows)
                grid = GridMap.from_rows(rows)
            for key, actual in (("width", grid.width), ("height", grid.height)):
                if key in value and self.integer(value[key], f"map.{key}") != actual:
                    raise self.fail(f"map.{key}", f"is {value[key]} but the rows give {actual}")
            return grid
        self.obj(value, "map", {"width", "height"}, {"width", "height", "walls"})
        width = self.integer(value["width"], "map.width", minimum=1)
        height = self.integer(value["height"], "map.height", minimum=1)
        if width * height > MAX_CELLS:
            raise self.fail("map", f"{width}x{height} exceeds the limit of {MAX_CELLS} cells")
        walls_raw = value.get("walls", [])
        if not isinstance(walls_raw, list):
            raise self.fail("map.walls", f"expected a list of cells, got {_kind(walls_raw)}")
        walls = []
        for i, c in enumerate(walls_raw):
            cell = self.cell(c, f"map.walls[{i}]")
            if cell[0] >= width or cell[1] >= height:
                raise self.fail(f"map.walls[{i}]", f"cell {list(cell)} is outside the map")
            walls.append(cell)
        return GridMap.from_wall_cells(width, height, walls)

    def _check_rows(self, rows: list[Any]) -> None:
        """Raise for the first row that is no string, is empty, is of another length or
        holds a character other than ``#`` and ``.``."""
        for i, r in enumerate(rows):
            if not isinstance(r, str) or not r:
                raise self.fail(f"map.rows[{i}]", "expected a non-empty string")
            if len(r) != len(rows[0]):
                raise self.fail(f"map.rows[{i}]", "rows must all have the same length")
            bad = set(r) - {"#", "."}
            if bad:
                raise self.fail(f"map.rows[{i}]", f"unknown map character {min(bad)!r}")

    def scene_object(self, value: Any, where: str, grid: GridMap) -> SceneObject:
        keys = {"id", "type", "cells", "affordances"}
        self.obj(value, where, keys, keys | {"probabilities"})
        object_id = self.string(value["id"], f"{where}.id")
        kind = self.string(value["type"], f"{where}.type")
        cells_raw = value["cells"]
        if not isinstance(cells_raw, list) or not cells_raw:
            raise self.fail(f"{where}.cells", "expected a non-empty list of cells")
        cells = tuple(
            self.cell(c, f"{where}.cells[{i}]", grid) for i, c in enumerate(cells_raw)
        )
        if len(set(cells)) != len(cells):
            raise self.fail(f"{where}.cells", "lists a cell twice")
        states = value["affordances"]
        if not isinstance(states, dict) or not states:
            raise self.fail(f"{where}.affordances", "expected a non-empty object of booleans")
        for name, state in states.items():
            at = _join(f"{where}.affordances", name)
            self.name(name, at)
            if not isinstance(state, bool):
                raise self.fail(at, f"expected true or false, got {_show(state)}")
        probs = value.get("probabilities", {})
        if not isinstance(probs, dict):
            raise self.fail(f"{where}.probabilities", f"expected an object, got {_kind(probs)}")
        for name, p in probs.items():
            at = _join(f"{where}.probabilities", name)
            if name not in states:
                raise self.fail(at, "names no affordance of the object")
            if isinstance(p, bool) or not isinstance(p, int | float) or not 0.0 <= p <= 1.0:
                raise self.fail(at, f"expected a number in [0, 1], got {_show(p)}")
        return SceneObject(
            object_id, kind, cells, dict(states), {k: float(v) for k, v in probs.items()}
        )

    def scene(self, doc: Any, default_name: str) -> Scene:
        # the format tag first: a JSON file that is no scene at all should say so
        if isinstance(doc, dict) and "format" in doc and doc["format"] != FORMAT:
            raise self.fail("format", f"expected {FORMAT!r}, got {_show(doc['format'])}")
        doc = self.obj(doc, "", {"format", "map", "robot", "task", "objects"}, _TOP_KEYS)
        timestep = self.integer(doc.get("timestep", 0), "timestep", minimum=0)
        name = self.string(doc.get("name", default_name), "name")
        grid = self.grid(doc["map"])
        robot_doc = self.obj(doc["robot"], "robot", {"cell"}, {"cell", "heading"})
        heading_text = robot_doc.get("heading", "east")
        try:
            heading = Heading(heading_text)
        except ValueError:
            choices = ", ".join(h.value for h in Heading)
            raise self.fail(
                "robot.heading", f"expected one of {choices}, got {_show(heading_text)}"
            ) from None
        robot = Robot(self.cell(robot_doc["cell"], "robot.cell", grid), heading)
        task_doc = self.obj(doc["task"], "task", {"start", "goal"}, {"start", "goal", "goal_label"})
        task = Task(
            self.cell(task_doc["start"], "task.start", grid),
            self.cell(task_doc["goal"], "task.goal", grid),
            self.string(task_doc.get("goal_label", "goal"), "task.goal_label"),
        )
        if not isinstance(doc["objects"], list):
            raise self.fail("objects", f"expected a list, got {_kind(doc['objects'])}")
        objects = []
        seen: set[str] = set()
        for i, o in enumerate(doc["objects"]):
            obj = self.scene_object(o, f"objects[{i}]", grid)
            if obj.id in seen:
                raise self.fail(f"objects[{i}].id", f"duplicate object id {obj.id!r}")
            seen.add(obj.id)
            objects.append(obj)
        scene = Scene(grid, robot, task, tuple(objects), timestep, name)
        from affordnav.scene.owl_io import check_abox_size

        try:  # the RDF/XML statement limit bounds a JSON scene's memory as well
            check_abox_size(scene)
        except SceneError as exc:
            raise self.fail("objects", exc.reason) from None
        return scene


def _kind(value: Any) -> str:
    return {
        dict: "an object", list: "a list", str: "a string", bool: "a boolean",
        int: "an integer", float: "a number", type(None): "null",
    }.get(type(value), type(value).__name__)


def _show(value: Any) -> str:
    """A short one-line rendering of a JSON value for an error message."""
    if isinstance(value, dict | list) and value:
        # never serialise a whole (possibly huge or deeply nested) container
        return _kind(value)
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


_PLAIN_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _join(where: str, key: str) -> str:
    """The location of ``key`` inside ``where``: ``a.b`` or, for an odd key, ``a["b c"]``."""
    if _PLAIN_KEY.match(key):
        return f"{where}.{key}" if where else key
    return f"{where}[{json.dumps(key)}]"


def _is_text(value: str) -> bool:
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


class _Constant:
    """Stands in for NaN / Infinity / -Infinity while parsing, so they can be located."""

    def __init__(self, name: str) -> None:
        self.name = name


def _locate(doc: Any, target: object) -> str | None:
    """The location (as the reader spells it) of the object ``target`` inside ``doc``."""
    stack: list[tuple[Any, str]] = [(doc, "")]
    while stack:
        value, where = stack.pop()
        if value is target:
            return where or "(top level)"
        if isinstance(value, dict):
            stack.extend((v, _join(where, k)) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((v, f"{where}[{i}]") for i, v in enumerate(value))
    return None


def _parse(text: str, source: str) -> Any:
    duplicates: list[tuple[dict[str, Any], str]] = []
    constants: list[_Constant] = []

    def pairs_hook(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out and len(duplicates) < 16:
                duplicates.append((out, key))
            out[key] = value
        return out

    def constant(name: str) -> _Constant:
        c = _Constant(name)
        constants.append(c)
        return c

    def integer(digits: str) -> int:
        if len(digits) > MAX_INTEGER_CHARS:
            raise SceneError(source, f"not valid JSON here: an integer of {len(digits)} "
                                     f"characters (at most {MAX_INTEGER_CHARS}; no scene value "
                                     "needs more)")
        return int(digits)

    try:
        doc = json.loads(text, object_pairs_hook=pairs_hook, parse_constant=constant,
                         parse_int=integer)
    except json.JSONDecodeError as exc:
        raise SceneError(
            source, f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
        ) from None
    except RecursionError:
        raise SceneError(source, "(top level): JSON nested too deeply") from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise SceneError(source, f"not valid JSON ({exc})") from None
    if constants:
        where = _locate(doc, constants[0]) or "(top level)"
        raise SceneError(source, f"{where}: {constants[0].name} is not a valid JSON number")
    if duplicates:
        # a dict with a duplicate may itself have been dropped by an outer duplicate
        found = [(at, k) for c, k in duplicates if (at := _locate(doc, c)) is not None]
        where, key = found[0] if found else ("(top level)", duplicates[0][1])
        raise SceneError(source, f"{where}: duplicate key {key!r}")
    return doc


def scene_from_json_text(
    text: str, source: str = "<json>", base_dir: Path | None = None, name: str = "scene"
) -> Scene:
    """Parse a JSON scene document; ``base_dir`` resolves a relative ``ros_map``."""
    try:
        return _Reader(source, base_dir).scene(_parse(text, source), name)
    except InvalidScene as exc:  # the model's own checks, named after the file
        raise SceneError(source, exc.reason) from None


def load_json_scene(path: str | Path) -> Scene:
    """Read a JSON scene file; the scene name defaults to the file's stem."""
    p = Path(path)
    source = str(path)  # as given, as the other readers name their files
    raw = read_input(p, limit=MAX_BYTES, what="scene file", source=source)
    if not raw.strip():
        raise SceneError(source, "file is empty")
    try:
        text = raw.decode("utf-8-sig")  # a leading byte-order mark is tolerated
    except UnicodeDecodeError:
        raise SceneError(source, "not UTF-8 text (binary file?)") from None
    return scene_from_json_text(text, source, p.parent, p.stem)


def scene_to_json(scene: Scene) -> dict[str, Any]:
    """The canonical JSON document of a scene (inline maps as ``rows``)."""
    grid: Mapping[str, Any]
    if scene.map.ros_map is not None:
        grid = {"ros_map": scene.map.ros_map}
    else:
        grid = {"rows": scene.map.rows()}
    objects = []
    for o in scene.objects:
        entry: dict[str, Any] = {
            "id": o.id,
            "type": o.type,
            "cells": [list(c) for c in o.cells],
            "affordances": dict(o.affordances),
        }
        if o.probabilities:
            entry["probabilities"] = dict(o.probabilities)
        objects.append(entry)
    return {
        "format": FORMAT,
        "name": scene.name,
        "timestep": scene.timestep,
        "map": dict(grid),
        "robot": {"cell": list(scene.robot.cell), "heading": scene.robot.heading.value},
        "task": {
            "start": list(scene.task.start),
            "goal": list(scene.task.goal),
            "goal_label": scene.task.goal_label,
        },
        "objects": objects,
    }


def dumps(scene: Scene) -> str:
    """The canonical JSON text: indented by two spaces, with each ``[x, y]`` cell on one line."""
    return _encode(scene_to_json(scene), 0) + "\n"


def _encode(value: Any, depth: int) -> str:
    """``json.dumps(indent=2)`` except that a list of integers stays on one line.

    Done structurally rather than by rewriting the text, so strings that merely look like
    ``[1,2]`` (an object id, say) are never touched.
    """
    inner, outer = "  " * (depth + 1), "  " * depth
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [
            f"{inner}{json.dumps(k, ensure_ascii=False)}: {_encode(v, depth + 1)}"
            for k, v in value.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + outer + "}"
    if isinstance(value, list):
        if not value:
            return "[]"
        if all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            return "[" + ", ".join(str(v) for v in value) + "]"
        return "[\n" + ",\n".join(inner + _encode(v, depth + 1) for v in value) + "\n" + outer + "]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)
