"""The JSON interchange format affordnav-scene/1 (docs/json-format.md)."""

from __future__ import annotations

import contextlib
import copy
import json
import re
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.errors import SceneError
from affordnav.scene import json_io
from affordnav.scene.json_io import (
    FORMAT,
    dumps,
    load_json_scene,
    scene_from_json_text,
    scene_to_json,
)
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

DATA = Path(__file__).parent / "data" / "json"
DOCS = Path(__file__).parent.parent / "docs" / "json-format.md"

BASE: dict[str, Any] = {
    "format": "affordnav-scene/1",
    "timestep": 0,
    "map": {"width": 5, "height": 4, "walls": [[0, 0], [4, 3]]},
    "robot": {"cell": [1, 1], "heading": "east"},
    "task": {"start": [1, 1], "goal": [3, 2], "goal_label": "bookshelf"},
    "objects": [
        {
            "id": "door_3",
            "type": "door",
            "cells": [[2, 1]],
            "affordances": {"openable": False},
            "probabilities": {"openable": 0.3},
        }
    ],
}

class _Delete:
    """The marker "remove this key" (a stable repr: test ids must not hold an address)."""

    def __repr__(self) -> str:
        return "DELETE"


DELETE = _Delete()


def changed(path: tuple, value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(BASE)
    target = doc
    for key in path[:-1]:
        target = target[key]
    if value is DELETE:
        del target[path[-1]]
    elif isinstance(target, list) and path[-1] == len(target):
        target.append(value)
    else:
        target[path[-1]] = value
    return doc


def load_text(tmp_path: Path, text: str | bytes, name: str = "scene.json") -> Scene:
    """Read ``text`` as the file ``name`` of ``tmp_path``, named as a user in that folder
    would name it (messages name the file as it was given)."""
    p = tmp_path / name
    if isinstance(text, str):
        p.write_text(text, encoding="utf-8")
    else:
        p.write_bytes(text)
    with contextlib.chdir(tmp_path):
        return load_json_scene(name)


def assert_error(exc: pytest.ExceptionInfo[SceneError], where: str, fragment: str,
                 source: str = "scene.json") -> None:
    message = str(exc.value)
    assert "\n" not in message and "\r" not in message, message
    assert message.startswith(f"{source}: {where}: "), message
    assert fragment in message, message
    assert exc.value.source == source


# -- reading ---------------------------------------------------------------------------
def test_base_document_reads() -> None:
    s = scene_from_json_text(json.dumps(BASE), name="fallback")
    assert s.name == "fallback" and s.timestep == 0
    assert s.map == GridMap.from_wall_cells(5, 4, [(0, 0), (4, 3)])
    assert s.robot == Robot((1, 1), Heading.EAST)
    assert s.task == Task((1, 1), (3, 2), "bookshelf")
    (door,) = s.objects
    assert door == SceneObject("door_3", "door", ((2, 1),), {"openable": False},
                               {"openable": 0.3})


def test_defaults() -> None:
    doc = {"format": FORMAT, "map": {"width": 2, "height": 1},
           "robot": {"cell": [0, 0]}, "task": {"start": [0, 0], "goal": [1, 0]},
           "objects": []}
    s = scene_from_json_text(json.dumps(doc))
    assert (s.timestep, s.name, s.robot.heading, s.task.goal_label) == (
        0, "scene", Heading.EAST, "goal")
    assert s.map == GridMap.empty(2, 1) and s.objects == ()


def test_example_file_and_its_canonical_text() -> None:
    s = load_json_scene(DATA / "library.json")
    assert s.name == "library" and s.timestep == 3
    assert s.map.rows()[1] == "#..#..#"  # x column, y row from the top
    assert s.map.is_wall((3, 1)) and not s.map.is_wall((1, 3))
    assert s.object("cabinet_1").cells == ((4, 1), (5, 1))
    canonical = (DATA / "library.canonical.json").read_text(encoding="utf-8")
    assert dumps(s) == canonical
    again = load_json_scene(DATA / "library.canonical.json")
    assert again == s and dumps(again) == canonical  # a fixed point


def test_docs_example_is_a_valid_scene() -> None:
    text = DOCS.read_text(encoding="utf-8")
    blocks = re.findall(r"```json\n(.*?)```", text, flags=re.S)
    assert blocks, "docs/json-format.md has no ```json example"
    scenes = [scene_from_json_text(b) for b in blocks if '"format"' in b]
    assert scenes
    # the complete example is the library scene, in canonical form
    assert dumps(load_json_scene(DATA / "library.json")) in [b for b in blocks]


def test_rows_form_with_matching_size() -> None:
    doc = changed(("map",), {"rows": [".....", ".#...", ".....", "....."], "width": 5,
                             "height": 4})
    assert scene_from_json_text(json.dumps(doc)).map.wall_cells() == [(1, 1)]


def test_byte_order_mark_is_tolerated(tmp_path: Path) -> None:
    s = load_text(tmp_path, b"\xef\xbb\xbf" + json.dumps(BASE).encode())
    assert s.object("door_3").type == "door"


def test_non_ascii_text_round_trips(tmp_path: Path) -> None:
    doc = changed(("objects", 0, "id"), "tür_3 [1,2]")
    s = load_text(tmp_path, json.dumps(doc, ensure_ascii=False))
    assert s.objects[0].id == "tür_3 [1,2]"
    assert scene_from_json_text(dumps(s)) == s
    assert "tür_3 [1,2]" in dumps(s)  # written as UTF-8 text, not escaped or rewritten


def test_ids_that_look_like_cells_are_not_rewritten() -> None:
    for oid in ("[1,2]", "[ 1 , 2 ]", "[\n1,\n2\n]"):
        s = scene_from_json_text(json.dumps(changed(("objects", 0, "id"), oid)))
        assert scene_from_json_text(dumps(s)).objects[0].id == oid


def test_name_from_file_stem(tmp_path: Path) -> None:
    assert load_text(tmp_path, json.dumps(BASE), "corridor_7.json").name == "corridor_7"
    doc = dict(BASE, name="given")
    assert load_text(tmp_path, json.dumps(doc), "other.json").name == "given"


# -- error cases ----------------------------------------------------------------------
STRUCTURE_ERRORS = [
    # (path, value, location, fragment)
    (("format",), "affordnav-scene/2", "format", "expected 'affordnav-scene/1'"),
    (("format",), 1, "format", "got 1"),
    (("format",), DELETE, "(top level)", "missing key 'format'"),
    (("map",), DELETE, "(top level)", "missing key 'map'"),
    (("robot",), DELETE, "(top level)", "missing key 'robot'"),
    (("task",), DELETE, "(top level)", "missing key 'task'"),
    (("objects",), DELETE, "(top level)", "missing key 'objects'"),
    (("extra",), 1, "(top level)", "unknown key 'extra'"),
    (("timestep",), "0", "timestep", "expected an integer"),
    (("timestep",), -1, "timestep", "at least 0"),
    (("timestep",), 1.0, "timestep", "expected an integer"),
    (("timestep",), True, "timestep", "expected an integer, got a boolean"),
    (("name",), "", "name", "non-empty string"),
    (("name",), 7, "name", "non-empty string"),
    (("map",), [], "map", "expected an object"),
    (("map", "width"), DELETE, "map", "missing key 'width'"),
    (("map", "width"), "5", "map.width", "expected an integer"),
    (("map", "width"), 0, "map.width", "at least 1"),
    (("map", "height"), 2.5, "map.height", "expected an integer"),
    (("map", "walls"), {}, "map.walls", "expected a list"),
    (("map", "walls"), [[5, 0]], "map.walls[0]", "outside the map"),
    (("map", "walls"), [[0, -1]], "map.walls[0][1]", "at least 0"),
    (("map", "colour"), "red", "map", "unknown key 'colour'"),
    (("map",), {"width": 5000, "height": 5000}, "map", "exceeds the limit"),
    (("map",), {"rows": []}, "map.rows", "non-empty list"),
    (("map",), {"rows": "..."}, "map.rows", "non-empty list"),
    (("map",), {"rows": ["...", ".."]}, "map.rows[1]", "same length"),
    (("map",), {"rows": ["...", 3]}, "map.rows[1]", "non-empty string"),
    (("map",), {"rows": ["..x"]}, "map.rows[0]", "'x'"),
    (("map",), {"rows": ["..."], "width": 4}, "map.width", "rows give 3"),
    (("map",), {"rows": ["...", "..."], "height": 3}, "map.height", "rows give 2"),
    (("map",), {"rows": ["..."], "walls": []}, "map", "unknown key 'walls'"),
    (("map",), {"ros_map": "m.yaml", "rows": ["."]}, "map", "unknown key 'rows'"),
    (("map",), {"ros_map": 3}, "map.ros_map", "non-empty string"),
    (("robot",), [1, 1], "robot", "expected an object"),
    (("robot", "cell"), DELETE, "robot", "missing key 'cell'"),
    (("robot", "speed"), 1, "robot", "unknown key 'speed'"),
    (("robot", "heading"), "up", "robot.heading", "north, east, south, west"),
    (("robot", "heading"), ["east"], "robot.heading", "north, east, south, west"),
    (("robot", "cell"), "1,1", "robot.cell", "expected a cell [x, y]"),
    (("robot", "cell"), [1], "robot.cell", "expected a cell [x, y]"),
    (("robot", "cell"), [1, 1, 0], "robot.cell", "expected a cell [x, y]"),
    (("robot", "cell"), {"x": 1, "y": 1}, "robot.cell", "expected a cell [x, y]"),
    (("robot", "cell"), [1.0, 1], "robot.cell[0]", "expected an integer, got a number 1.0"),
    (("robot", "cell"), [1, 1.5], "robot.cell[1]", "expected an integer"),
    (("robot", "cell"), [-1, 1], "robot.cell[0]", "at least 0"),
    (("robot", "cell"), [True, 1], "robot.cell[0]", "got a boolean"),
    (("robot", "cell"), [None, 1], "robot.cell[0]", "got null"),
    (("robot", "cell"), [5, 1], "robot.cell", "outside the 5x4 map"),
    (("task", "goal"), [1, 4], "task.goal", "outside the 5x4 map"),
    (("task", "start"), DELETE, "task", "missing key 'start'"),
    (("task", "via"), [1, 1], "task", "unknown key 'via'"),
    (("task", "goal_label"), "", "task.goal_label", "non-empty string"),
    (("objects",), {}, "objects", "expected a list"),
    (("objects", 0), "door_3", "objects[0]", "expected an object"),
    (("objects", 0, "id"), DELETE, "objects[0]", "missing key 'id'"),
    (("objects", 0, "affordances"), DELETE, "objects[0]", "missing key 'affordances'"),
    (("objects", 0, "colour"), "red", "objects[0]", "unknown key 'colour'"),
    (("objects", 0, "id"), "", "objects[0].id", "non-empty string, got an empty string"),
    (("objects", 0, "id"), 3, "objects[0].id", "non-empty string, got an integer"),
    (("objects", 0, "type"), None, "objects[0].type", "non-empty string"),
    (("objects", 0, "cells"), [], "objects[0].cells", "non-empty list"),
    (("objects", 0, "cells"), [2, 1], "objects[0].cells[0]", "expected a cell"),
    (("objects", 0, "cells"), [[2, 1], [2, 1]], "objects[0].cells", "lists a cell twice"),
    (("objects", 0, "cells"), [[2, 1], [9, 9]], "objects[0].cells[1]", "outside"),
    (("objects", 0, "cells"), [[2, 1], [2, 1.0]], "objects[0].cells[1][1]", "integer"),
    (("objects", 0, "affordances"), {}, "objects[0].affordances", "non-empty object"),
    (("objects", 0, "affordances"), [], "objects[0].affordances", "non-empty object"),
    (("objects", 0, "affordances", "openable"), "false",
     "objects[0].affordances.openable", "expected true or false"),
    (("objects", 0, "affordances", "openable"), 0,
     "objects[0].affordances.openable", "expected true or false, got 0"),
    (("objects", 0, "affordances"), {"": True}, 'objects[0].affordances[""]',
     "affordance name"),
    (("objects", 0, "affordances"), {"a\nb": 1}, 'objects[0].affordances["a\\nb"]',
     "true or false"),
    (("objects", 0, "probabilities"), [], "objects[0].probabilities", "expected an object"),
    (("objects", 0, "probabilities", "openable"), 1.5,
     "objects[0].probabilities.openable", "in [0, 1], got 1.5"),
    (("objects", 0, "probabilities", "openable"), -0.1,
     "objects[0].probabilities.openable", "in [0, 1]"),
    (("objects", 0, "probabilities", "openable"), "0.3",
     "objects[0].probabilities.openable", "in [0, 1]"),
    (("objects", 0, "probabilities", "openable"), True,
     "objects[0].probabilities.openable", "in [0, 1]"),
    (("objects", 0, "probabilities", "movable"), 0.5,
     "objects[0].probabilities.movable", "names no affordance"),
    (("objects", 1), dict(BASE["objects"][0], cells=[[3, 1]]), "objects[1].id",
     "duplicate object id 'door_3'"),
]


@pytest.mark.parametrize(("path", "value", "where", "fragment"), STRUCTURE_ERRORS,
                         ids=[f"{'.'.join(map(str, c[0]))}={c[1]!r}"[:60]
                              for c in STRUCTURE_ERRORS])
def test_structure_errors(tmp_path: Path, path: tuple, value: Any, where: str,
                          fragment: str) -> None:
    doc = changed(path, value)
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, json.dumps(doc))
    assert_error(exc, where, fragment)


def test_top_level_must_be_an_object(tmp_path: Path) -> None:
    for text in ("[]", "3", '"scene"', "null"):
        with pytest.raises(SceneError) as exc:
            load_text(tmp_path, text)
        assert_error(exc, "(top level)", "expected an object")


def test_boundary_probabilities_and_cells_are_accepted() -> None:
    for p in (0, 1, 0.0, 1.0):
        doc = changed(("objects", 0, "probabilities", "openable"), p)
        assert scene_from_json_text(json.dumps(doc)).objects[0].probabilities["openable"] == p
    doc = changed(("robot", "cell"), [4, 3])  # the far corner is inside
    assert scene_from_json_text(json.dumps(doc)).robot.cell == (4, 3)


BASE_TEXT = json.dumps(BASE)

TEXT_ERRORS = [
    # (old, new, location, fragment): a textual edit of the base document
    ('"openable": 0.3', '"openable": NaN', "objects[0].probabilities.openable",
     "NaN is not a valid JSON number"),
    ('"cell": [1, 1]', '"cell": [Infinity, 1]', "robot.cell[0]", "Infinity"),
    ('"cell": [1, 1]', '"cell": [1, -Infinity]', "robot.cell[1]", "-Infinity"),
    ('"cell": [1, 1]', '"cell": [1e400, 1]', "robot.cell[0]", "got a number inf"),
    ('"cell": [1, 1]', '"cell": [1, 1], "cell": [2, 2]', "robot", "duplicate key 'cell'"),
    ('"timestep": 0', '"timestep": 0, "timestep": 1', "(top level)", "duplicate key"),
    ('"openable": false', '"openable": false, "openable": true',
     "objects[0].affordances", "duplicate key 'openable'"),
    ('"width": 5', '"width": 5, "width": 5', "map", "duplicate key 'width'"),
]


@pytest.mark.parametrize(("old", "new", "where", "fragment"), TEXT_ERRORS)
def test_text_errors(tmp_path: Path, old: str, new: str, where: str, fragment: str) -> None:
    assert old in BASE_TEXT
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, BASE_TEXT.replace(old, new, 1))
    assert_error(exc, where, fragment)


def test_duplicate_inside_a_dropped_duplicate(tmp_path: Path) -> None:
    text = BASE_TEXT.replace('"robot": {', '"robot": {"x": 1, "x": 2}, "robot": {', 1)
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, text)
    assert_error(exc, "(top level)", "duplicate key 'robot'")


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        (b"", "file is empty"),
        (b"  \n\t ", "file is empty"),
        (bytes(range(256)) * 4, "not UTF-8"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not UTF-8"),
        ('{"format": "affordnav-scene/1", "name": "caf\u00e9"}'.encode("latin-1"), "not UTF-8"),
        (b"\x00\x01\x02 hello", "not valid JSON (line 1, column 1"),
        (b'{"format": "affordnav-scene/1",\n "map": }', "not valid JSON (line 2"),
        (b'{"format": "affordnav-scene/1"', "not valid JSON"),
        (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
        (b'{"a": ' * 100_000 + b"1" + b"}" * 100_000, "nested too deeply"),
        (b'{"timestep": ' + b"9" * 5000 + b"}", "not valid JSON"),
    ],
    ids=["empty", "blank", "binary", "png", "latin-1", "control", "syntax", "truncated",
         "deep-list", "deep-object", "huge-int"],
)
def test_unreadable_content(tmp_path: Path, content: bytes, fragment: str) -> None:
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, content)
    message = str(exc.value)
    assert "\n" not in message and message.startswith("scene.json: "), message
    assert fragment in message, message


def test_surrogate_escape_is_not_text(tmp_path: Path) -> None:
    text = BASE_TEXT.replace('"door_3"', '"door_\\ud800"')
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, text)
    assert_error(exc, "objects[0].id", "surrogate")


def test_directory_missing_and_oversize_files(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "dir.json").mkdir()
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SceneError, match=r"^dir\.json: is a directory"):
        load_json_scene("dir.json")
    with pytest.raises(SceneError, match=r"^missing\.json: no such file$"):
        load_json_scene("missing.json")
    monkeypatch.setattr(json_io, "MAX_BYTES", 100)
    with pytest.raises(SceneError, match=r"^scene\.json: file of \d+ bytes exceeds the limit"):
        load_text(tmp_path, BASE_TEXT)


def test_messages_name_the_file_as_given(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Two files of one name in two folders: each message says which (they named the base
    name only, so ``validate a/x.json b/x.json`` could not tell them apart)."""
    for folder, text in (("a", BASE_TEXT.replace('"timestep": 0', '"timestep": NaN')),
                         ("b", "[")):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "x.json").write_text(text, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    for folder in ("a", "b"):
        with pytest.raises(SceneError) as exc:
            load_json_scene(f"{folder}/x.json")
        assert str(exc.value).startswith(f"{folder}/x.json: "), str(exc.value)
        assert exc.value.source == f"{folder}/x.json"
    with pytest.raises(SceneError, match=f"^{re.escape(str(tmp_path))}/a/x.json: "):
        load_json_scene(tmp_path / "a" / "x.json")


def test_oversize_rows_map(tmp_path: Path) -> None:
    rows = ["." * 2000] * 2001  # 4 002 000 cells > MAX_CELLS
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, json.dumps(changed(("map",), {"rows": rows})))
    assert_error(exc, "map", "exceeds the limit of 4000000 cells")


def test_error_messages_stay_short(tmp_path: Path) -> None:
    big = [[[[[[1]]]]]] * 1000
    with pytest.raises(SceneError) as exc:
        load_text(tmp_path, json.dumps(changed(("robot", "cell"), big)))
    assert len(str(exc.value)) < 200


# -- writing and round trips -------------------------------------------------------------
def test_writer_output_shape() -> None:
    s = load_json_scene(DATA / "library.json")
    doc = scene_to_json(s)
    assert list(doc) == ["format", "name", "timestep", "map", "robot", "task", "objects"]
    assert doc["map"] == {"rows": s.map.rows()}
    assert "probabilities" not in doc["objects"][1]  # omitted when empty
    assert json.loads(dumps(s)) == doc
    assert dumps(s).endswith("}\n") and "\t" not in dumps(s)


def test_writer_keeps_ros_map_reference() -> None:
    s = Scene(GridMap(GridMap.empty(3, 3).walls, ros_map="maps/floor.yaml"), Robot((0, 0)),
              Task((0, 0), (2, 2)))
    assert scene_to_json(s)["map"] == {"ros_map": "maps/floor.yaml"}


def test_writer_output_is_plain_json_for_numpy_inputs() -> None:
    import numpy as np

    s = Scene(GridMap.empty(3, 3), Robot((np.int64(1), np.int64(1))),
              Task((np.int32(0), 0), (2, np.int64(2))),
              (SceneObject("d", "door", [(np.int64(2), 1)], {"openable": np.bool_(False)}),))
    assert scene_from_json_text(dumps(s)) == s


names = st.text(min_size=1, max_size=8)


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    width, height = draw(st.integers(1, 7)), draw(st.integers(1, 7))
    walls = draw(st.lists(st.booleans(), min_size=width * height, max_size=width * height))
    grid = GridMap.from_wall_cells(
        width, height, [(i % width, i // width) for i, w in enumerate(walls) if w])
    cell = st.tuples(st.integers(0, width - 1), st.integers(0, height - 1))
    ids = draw(st.lists(names, max_size=4, unique=True))
    objects = []
    for oid in ids:
        states = draw(st.dictionaries(names, st.booleans(), min_size=1, max_size=3))
        probs = draw(st.dictionaries(st.sampled_from(sorted(states)),
                                     st.floats(0, 1, allow_subnormal=True), max_size=3))
        cells = draw(st.lists(cell, min_size=1, max_size=4, unique=True))
        objects.append(SceneObject(oid, draw(names), cells, states, probs))
    return Scene(grid, Robot(draw(cell), draw(st.sampled_from(list(Heading)))),
                 Task(draw(cell), draw(cell), draw(names)), tuple(objects),
                 draw(st.integers(0, 10**6)), draw(names))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_round_trip_and_fixed_point(scene: Scene) -> None:
    text = dumps(scene)
    again = scene_from_json_text(text)
    assert again == scene
    assert dumps(again) == text
    assert json.loads(text) == scene_to_json(scene)


@settings(max_examples=25, deadline=None)
@given(scenes())
def test_round_trip_through_a_file(tmp_path_factory: pytest.TempPathFactory,
                                   scene: Scene) -> None:
    p = tmp_path_factory.mktemp("rt") / "scene.json"
    p.write_text(dumps(scene), encoding="utf-8")
    assert load_json_scene(p) == scene
