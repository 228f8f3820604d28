"""The scene model: immutability, the change methods, equality and hashing."""

from __future__ import annotations

import copy
import dataclasses
import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from affordnav.errors import InvalidScene
from affordnav.knowledge.base import bundled
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.relations import relation_in


def door(oid: str = "door_1", cells=((2, 1),), open_: bool = False) -> SceneObject:
    return SceneObject(oid, "door", cells, {"openable": open_})


def make_scene() -> Scene:
    grid = GridMap.from_rows(["#####", "#...#", "#...#", "#####"])
    return Scene(
        grid,
        Robot((1, 1), Heading.EAST),
        Task((1, 1), (3, 2), "bookshelf"),
        (door(), SceneObject("chair_1", "chair", [(2, 2)], {"movable": True}, {"movable": 0.8})),
        timestep=4,
        name="lab",
    )


# -- Heading ----------------------------------------------------------------------------
def test_heading_vectors_follow_image_convention() -> None:
    assert Heading.NORTH.vector == (0, -1)  # up = smaller row
    assert Heading.SOUTH.vector == (0, 1)
    assert Heading.EAST.vector == (1, 0)
    assert Heading.WEST.vector == (-1, 0)
    assert Heading("west") is Heading.WEST


# -- GridMap ----------------------------------------------------------------------------
def test_grid_from_rows_indexes_y_then_x() -> None:
    g = GridMap.from_rows(["#..", "..."])
    assert (g.width, g.height) == (3, 2)
    assert g.walls.shape == (2, 3)
    assert g.is_wall((0, 0)) and not g.is_wall((1, 0)) and not g.is_wall((0, 1))
    assert g.rows() == ["#..", "..."]
    assert g.wall_cells() == [(0, 0)]


def test_grid_walls_are_read_only_and_copied() -> None:
    source = np.zeros((2, 3), dtype=bool)
    g = GridMap(source)
    source[0, 0] = True  # the caller's array is not shared
    assert not g.is_wall((0, 0))
    with pytest.raises(ValueError):
        g.walls[0, 0] = True
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.walls = source  # type: ignore[misc]


def test_grid_rejects_bad_input() -> None:
    with pytest.raises(ValueError):
        GridMap(np.zeros(3, dtype=bool))
    with pytest.raises(ValueError):
        GridMap.from_rows([])
    with pytest.raises(ValueError):
        GridMap.from_rows(["..", "..."])
    with pytest.raises(ValueError, match="'x'"):
        GridMap.from_rows([".x"])


@pytest.mark.parametrize("cell", [(-1, 0), (0, -1), (3, 0), (0, 2)])
def test_grid_refuses_cells_outside(cell: tuple[int, int]) -> None:
    # negative numpy indices would otherwise wrap round to the far side of the map
    with pytest.raises(ValueError, match="outside"):
        GridMap.from_wall_cells(3, 2, [cell])
    with pytest.raises(IndexError):
        GridMap.empty(3, 2).is_wall(cell)
    assert not GridMap.empty(3, 2).contains(cell)


def test_grid_equality_and_hash() -> None:
    a = GridMap.from_rows(["#.", ".."])
    b = GridMap.from_wall_cells(2, 2, [(0, 0)])
    assert a == b and hash(a) == hash(b)
    assert a != GridMap.from_rows([".#", ".."])
    assert a != GridMap.from_rows(["#.", "..", ".."])  # other shape
    assert a != GridMap(a.walls, ros_map="map.yaml")
    assert GridMap.empty(2, 3) != GridMap.empty(3, 2)  # same bytes, other shape
    assert len({a, b, GridMap(a.walls, ros_map="m.yaml")}) == 2
    assert a.__eq__("#.") is NotImplemented


@given(st.lists(st.lists(st.booleans(), min_size=1, max_size=6), min_size=1, max_size=6))
def test_grid_rows_round_trip(bits: list[list[bool]]) -> None:
    width = len(bits[0])
    arr = np.array([(row * width)[:width] for row in bits], dtype=bool)
    g = GridMap(arr)
    again = GridMap.from_rows(g.rows())
    assert again == g and hash(again) == hash(g)
    assert GridMap.from_wall_cells(g.width, g.height, g.wall_cells()) == g


# -- SceneObject ------------------------------------------------------------------------
def test_object_is_frozen_and_mappings_read_only() -> None:
    o = door()
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.id = "x"  # type: ignore[misc]
    for mutate in (
        lambda: o.affordances.__setitem__("openable", True),
        lambda: o.affordances.update(openable=True),
        lambda: o.affordances.pop("openable"),
        lambda: o.affordances.clear(),
        lambda: o.affordances.setdefault("x", True),
        lambda: o.affordances.popitem(),
        lambda: o.affordances.__delitem__("openable"),
        lambda: o.probabilities.__setitem__("openable", 0.5),
    ):
        with pytest.raises(TypeError):
            mutate()
    d = o.affordances
    with pytest.raises(TypeError):
        d |= {"x": True}  # type: ignore[misc]
    assert dict(o.affordances) == {"openable": False}


def test_object_copies_the_callers_mapping() -> None:
    states = {"openable": False}
    o = SceneObject("d", "door", [(0, 0)], states)
    states["openable"] = True
    assert o.affordances["openable"] is False


def test_object_normalises_numpy_values() -> None:
    o = SceneObject("d", "door", [(np.int64(2), np.int32(3))], {"openable": np.bool_(True)},
                    {"openable": np.float32(0.5)})
    assert o.cells == ((2, 3),) and all(type(v) is int for v in o.cells[0])
    assert o.affordances["openable"] is True
    assert type(o.probabilities["openable"]) is float


@pytest.mark.parametrize(
    "kwargs",
    [
        {"cells": ()},
        {"cells": [(1.5, 0)]},
        {"affordances": {"openable": "false"}},
        {"affordances": {"openable": 2}},
        {"probabilities": {"openable": 1.5}},
        {"probabilities": {"openable": float("nan")}},
        {"probabilities": {"movable": 0.5}},  # not an affordance of the object
    ],
)
def test_object_rejects_invalid(kwargs: dict) -> None:
    args = {"id": "d", "type": "door", "cells": [(0, 0)], "affordances": {"openable": False}}
    args.update(kwargs)
    with pytest.raises(ValueError):
        SceneObject(**args)


def test_object_with_state_and_unfulfilled() -> None:
    o = SceneObject("c", "cabinet", [(0, 0)], {"movable": False, "openable": False})
    p = o.with_state("openable", True)
    assert o.affordances["openable"] is False  # the original is untouched
    assert p.affordances == {"movable": False, "openable": True}
    assert p.unfulfilled() == ["movable"]
    assert o.unfulfilled() == ["movable", "openable"]
    with pytest.raises(KeyError):
        o.with_state("pushable", True)


@pytest.mark.parametrize("state", ["false", "yes", "", None, 2, 0.5])
def test_with_state_refuses_a_state_that_is_no_boolean(state: object) -> None:
    """As the constructor does: ``with_state(..., "false")`` opened the door (bool("false"))."""
    with pytest.raises(InvalidScene, match="must be a boolean"):
        door().with_state("openable", state)  # type: ignore[arg-type]
    with pytest.raises(InvalidScene, match="must be a boolean"):
        make_scene().with_state("door_1", "openable", state)  # type: ignore[arg-type]
    assert door().with_state("openable", np.bool_(True)).affordances["openable"] is True


def test_object_equality_and_hash() -> None:
    assert door() == door() and hash(door()) == hash(door())
    assert door() != door(open_=True)
    assert door() != door(cells=((2, 2),))
    assert door().with_state("openable", True) == door(open_=True)


# -- Robot / Task -----------------------------------------------------------------------
def test_robot_and_task_normalise() -> None:
    r = Robot([np.int64(1), 2], "north")  # type: ignore[arg-type]
    assert r == Robot((1, 2), Heading.NORTH) and type(r.cell[0]) is int
    assert Task([0, 0], [np.int64(3), 1]) == Task((0, 0), (3, 1))  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        Robot((0, 0), "up")  # type: ignore[arg-type]


# -- Scene ------------------------------------------------------------------------------
def test_scene_lookup() -> None:
    s = make_scene()
    assert s.object("door_1").type == "door"
    with pytest.raises(KeyError, match="nope"):
        s.object("nope")


def test_scene_rejects_duplicate_ids() -> None:
    with pytest.raises(ValueError, match="door_1"):
        dataclasses.replace(make_scene(), objects=(door(), door(cells=((3, 1),))))
    with pytest.raises(ValueError, match="door_1"):
        make_scene().with_object(door(cells=((3, 1),)))


def test_scene_changes_return_new_scenes() -> None:
    s = make_scene()
    before = copy.deepcopy(s)

    t = s.with_state("door_1", "openable", True)
    assert t.object("door_1").affordances["openable"] is True
    assert [o.id for o in t.objects] == ["door_1", "chair_1"]  # order kept

    m = s.move_object("chair_1", [(3, 1), (3, 2)])
    assert m.object("chair_1").cells == ((3, 1), (3, 2))
    assert m.object("chair_1").probabilities == {"movable": 0.8}

    w = s.with_object(door("door_2", ((3, 2),)))
    assert [o.id for o in w.objects] == ["door_1", "chair_1", "door_2"]
    assert w.without_object("door_2") == s
    assert s.without_object("door_1").objects == (s.object("chair_1"),)
    with pytest.raises(KeyError):
        s.without_object("door_9")
    with pytest.raises(KeyError):
        s.replace_object(door("door_9"))

    r = s.with_robot((2, 1))
    assert r.robot == Robot((2, 1), Heading.EAST)  # heading kept
    assert s.with_robot((2, 1), Heading.WEST).robot.heading is Heading.WEST

    n = s.step()
    assert n.timestep == 5 and dataclasses.replace(n, timestep=4) == s
    n2 = s.step(robot=Robot((3, 1), Heading.SOUTH))
    assert n2.timestep == 5 and n2.robot.cell == (3, 1)
    with pytest.raises(TypeError):
        s.step(timestep=9)

    assert s == before  # nothing above touched the original


def test_scene_is_frozen_hashable_and_equal_by_value() -> None:
    s = make_scene()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.timestep = 1  # type: ignore[misc]
    assert isinstance(s.objects, tuple)
    assert s == make_scene() and hash(s) == hash(make_scene())
    assert s != s.step()
    assert s != s.with_state("door_1", "openable", True)
    assert len({s, make_scene(), s.step()}) == 2


def test_scene_pickles_and_deep_copies() -> None:
    s = make_scene()
    for clone in (pickle.loads(pickle.dumps(s)), copy.deepcopy(s), copy.copy(s)):
        assert clone == s and hash(clone) == hash(s)
        with pytest.raises(TypeError):
            clone.objects[0].affordances["openable"] = True  # type: ignore[index]
        assert not clone.map.walls.flags.writeable


def test_scene_relation_uses_robot_pose() -> None:
    s = make_scene()
    relations = bundled().vocabulary.relations
    rel = relation_in(s, "door_1", relations)
    assert (rel.direction, rel.distance, rel.distance_cells) == ("front", "near", 1.0)
    closer = dataclasses.replace(relations, distances=(("near", 0.5), ("far", math.inf)))
    assert relation_in(s, "door_1", closer).distance == "far"


@pytest.mark.parametrize(("make", "message"), [
    (lambda: Task((1, 1), "x"), "a cell is a pair (x, y) of integers, got 'x'"),
    (lambda: Robot((1, 1, 1)), "a cell is a pair (x, y) of integers, got (1, 1, 1)"),
    (lambda: Robot(None), "a cell is a pair (x, y) of integers, got None"),  # type: ignore[arg-type]
    (lambda: Robot((1, "a")), "a cell coordinate must be an integer, got 'a'"),
    (lambda: Robot(("1", 2)), "a cell coordinate must be an integer, got '1'"),
    (lambda: Robot((True, 2)), "a cell coordinate must be an integer, got True"),
    (lambda: Robot((1, 1), "up"),  # type: ignore[arg-type]
     "a heading must be north, east, south or west, got 'up'"),
    (lambda: make_scene().with_robot(Robot((1, 1))),  # type: ignore[arg-type]
     "a cell is a pair (x, y) of integers, got Robot(cell=(1, 1), heading=<Heading.EAST: "
     "'east'>)"),
    (lambda: dataclasses.replace(make_scene(), robot=(1, 1)),
     "scene.robot must be a Robot, got (1, 1) (tuple)"),
    (lambda: dataclasses.replace(make_scene(), map=["#.#"]),
     "scene.map must be a GridMap (GridMap.from_rows builds one), got ['#.#'] (list)"),
    (lambda: dataclasses.replace(make_scene(), task=None),
     "scene.task must be a Task, got None (NoneType)"),
    (lambda: dataclasses.replace(make_scene(), objects=("door_1",)),
     "scene.objects[0] must be a SceneObject, got 'door_1' (str)"),
], ids=lambda x: None)
def test_content_the_model_cannot_hold_is_one_invalid_scene_line(make: object,
                                                                  message: str) -> None:
    """Before: ValueError 'not enough values to unpack', TypeError 'cannot unpack
    non-iterable', AttributeError later on, or (for '1' and True) a coordinate taken."""
    with pytest.raises(InvalidScene) as caught:
        make()  # type: ignore[operator]
    assert caught.value.reason == message


@pytest.mark.parametrize(("make", "message"), [
    (lambda: GridMap(np.zeros((2, 2)), base_costs=np.ones((3, 3))),
     "base costs of shape (3, 3) for a map of (2, 2)"),
    (lambda: GridMap(np.zeros((2, 2)), base_costs=np.full((2, 2), np.nan)),
     "base costs must be finite and >= 1"),
    (lambda: GridMap.empty(-1, 2), "a map width must be an integer >= 0, got -1"),
    (lambda: GridMap.empty(3, "2"), "a map height must be an integer >= 0, got '2'"),
    (lambda: GridMap.from_wall_cells(2.5, 2, []), "a map width must be an integer >= 0, got 2.5"),
], ids=lambda x: None)
def test_a_map_the_model_cannot_hold_is_one_invalid_scene_line(make: object,
                                                               message: str) -> None:
    """Before: bare ValueErrors (base costs), numpy's 'negative dimensions are not allowed'
    and a TypeError ('str' object cannot be interpreted as an integer)."""
    with pytest.raises(InvalidScene) as caught:
        make()  # type: ignore[operator]
    assert caught.value.reason == message


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"id": 1}, "an object id must be a string, got 1"),
    ({"type": None}, "an object type must be a string, got None"),
    ({"affordances": ["openable"]},
     "d: affordances must map affordance names to values, got ['openable']"),
    ({"probabilities": {"openable": "x"}}, "d: P(openable) must lie in [0, 1], got 'x'"),
    ({"probabilities": {"openable": True}}, "d: P(openable) must lie in [0, 1], got True"),
], ids=lambda x: None)
def test_an_object_the_model_cannot_hold_is_one_invalid_scene_line(kwargs: dict,
                                                                   message: str) -> None:
    """Before: an int id was taken and failed in the ABox writer (TypeError 'expected string
    or bytes-like object'); a list of affordances and a string probability raised bare
    ValueErrors of dict() and float()."""
    args = {"id": "d", "type": "door", "cells": [(0, 0)], "affordances": {"openable": False}}
    args.update(kwargs)
    with pytest.raises(InvalidScene) as caught:
        SceneObject(**args)
    assert caught.value.reason == message
