"""Robot-centred direction (front/behind/left/right) and near/far, as in docs/relations.md."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from affordnav.knowledge.base import bundled
from affordnav.knowledge.model import SpatialRelations
from affordnav.scene.model import Heading, Robot, SceneObject
from affordnav.scene.relations import DIRECTIONS, Relation, relation_of

R = (10, 10)  # the robot's cell in every test
TBOX = bundled().vocabulary.relations


def within(radius: float) -> SpatialRelations:
    """The TBox's relations with an:near up to ``radius`` cells."""
    return SpatialRelations(TBOX.phrases, (("near", radius), ("far", math.inf)))


def rel(heading: Heading, *offsets: tuple[int, int], relations: SpatialRelations = TBOX
        ) -> Relation:
    cells = [(R[0] + dx, R[1] + dy) for dx, dy in offsets]
    return relation_of(SceneObject("o", "chair", cells, {"movable": False}), Robot(R, heading),
                       relations)


# World offsets (x right, y DOWN) of an object two cells away in each robot direction,
# written out by hand rather than derived from the heading vector.
TABLE = {
    Heading.NORTH: {"front": (0, -2), "behind": (0, 2), "left": (-2, 0), "right": (2, 0)},
    Heading.EAST: {"front": (2, 0), "behind": (-2, 0), "left": (0, -2), "right": (0, 2)},
    Heading.SOUTH: {"front": (0, 2), "behind": (0, -2), "left": (2, 0), "right": (-2, 0)},
    Heading.WEST: {"front": (-2, 0), "behind": (2, 0), "left": (0, 2), "right": (0, -2)},
}


@pytest.mark.parametrize("heading", list(Heading))
@pytest.mark.parametrize("direction", DIRECTIONS)
def test_every_heading_and_direction(heading: Heading, direction: str) -> None:
    r = rel(heading, TABLE[heading][direction])
    assert r.direction == direction
    assert (r.distance, r.distance_cells) == ("near", 2.0)


def test_phrases() -> None:
    assert rel(Heading.EAST, (1, 0)).phrase == "in front of me"
    assert rel(Heading.EAST, (-1, 0)).phrase == "behind me"
    assert rel(Heading.EAST, (0, -1)).phrase == "on my left"
    assert rel(Heading.EAST, (0, 1)).phrase == "on my right"


@pytest.mark.parametrize(
    ("offset", "direction"),
    [
        ((2, -2), "front"),  # exact diagonals go to front / behind
        ((2, 2), "front"),
        ((-2, -2), "behind"),
        ((-2, 2), "behind"),
        ((2, -3), "left"),  # just past the diagonal
        ((2, 3), "right"),
        ((-2, -3), "left"),
        ((-2, 3), "right"),
        ((0, -5), "left"),  # beside the robot, even when far
    ],
)
def test_sector_boundaries_facing_east(offset: tuple[int, int], direction: str) -> None:
    assert rel(Heading.EAST, offset).direction == direction


@pytest.mark.parametrize(
    ("offset", "distance"),
    [((3, 0), "near"), ((0, -3), "near"), ((2, 2), "near"), ((3, 1), "far"), ((4, 0), "far"),
     ((-2, -2), "near"), ((2, 3), "far")],
)
def test_near_far_boundary(offset: tuple[int, int], distance: str) -> None:
    r = rel(Heading.NORTH, offset)
    assert r.distance == distance
    assert r.distance_cells == pytest.approx(math.hypot(*offset))


def test_the_tboxs_near_radius_is_three_and_any_bands_work() -> None:
    assert TBOX.distances == (("near", 3.0), ("far", math.inf))  # an:maxDistanceToRobot
    assert rel(Heading.NORTH, (0, -4), relations=within(4)).distance == "near"
    assert rel(Heading.NORTH, (0, -1), relations=within(0.5)).distance == "far"
    assert rel(Heading.NORTH, (0, 0), relations=within(0)).distance == "near"
    bands = SpatialRelations(TBOX.phrases, (("near", 1.0), ("medium", 5.0), ("far", math.inf)))
    assert [rel(Heading.NORTH, (0, -d), relations=bands).distance for d in (1, 2, 5, 6)] == [
        "near", "medium", "medium", "far"]


def test_robot_own_cell_is_front_and_near() -> None:
    for heading in Heading:
        r = rel(heading, (0, 0))
        assert (r.direction, r.distance, r.distance_cells) == ("front", "near", 0.0)
        # an object covering the robot's cell and more is still measured from that cell
        assert rel(heading, (0, 0), (0, 5), (5, 0)).direction == "front"


def test_multi_cell_object_measured_from_nearest_cell() -> None:
    # a long object ahead whose nearest cell is on the robot's left
    r = rel(Heading.NORTH, (-1, 0), (-1, -1), (-1, -2), (-1, -3), (-1, -4))
    assert (r.direction, r.distance, r.distance_cells) == ("left", "near", 1.0)
    # far away except one cell behind
    r = rel(Heading.NORTH, (0, -8), (1, -8), (0, 3))
    assert (r.direction, r.distance, r.distance_cells) == ("behind", "near", 3.0)
    # all cells beyond the radius: far, at the nearest distance
    r = rel(Heading.EAST, (5, 0), (6, 0), (4, 2))
    assert (r.direction, r.distance) == ("front", "far")
    assert r.distance_cells == math.sqrt(20)


@pytest.mark.parametrize("heading", list(Heading))
def test_ties_prefer_ahead_then_left(heading: Heading) -> None:
    t = TABLE[heading]
    half = {d: (dx // 2, dy // 2) for d, (dx, dy) in t.items()}  # one cell away
    # equidistant cells in every pair of directions: front > left > right > behind
    assert rel(heading, half["left"], half["right"]).direction == "left"
    assert rel(heading, half["right"], half["left"]).direction == "left"
    assert rel(heading, half["right"], half["front"]).direction == "front"
    assert rel(heading, half["behind"], half["left"]).direction == "left"
    assert rel(heading, half["behind"], half["right"]).direction == "right"
    assert rel(heading, half["behind"], half["front"]).direction == "front"
    r = rel(heading, *half.values())
    assert (r.direction, r.distance_cells) == ("front", 1.0)


def test_equal_distances_are_compared_exactly() -> None:
    # 1² + 7² = 5² + 5² = 50: both nearest; the most-ahead one decides
    assert rel(Heading.EAST, (1, -7), (5, 5)).direction == "front"  # (5, 5) on the diagonal
    assert rel(Heading.SOUTH, (1, -7), (5, 5)).direction == "front"  # (5, 5) again
    assert rel(Heading.NORTH, (1, -7), (5, 5)).direction == "front"  # (1, -7)
    assert rel(Heading.WEST, (1, -7), (5, 5)).direction == "right"  # (1, -7): f=-1, l=-7
    assert rel(Heading.WEST, (5, 5), (1, -7)).distance_cells == math.sqrt(50)


def test_object_without_cells_is_refused() -> None:
    with pytest.raises(ValueError):
        SceneObject("o", "chair", [], {"movable": False})


# -- properties -------------------------------------------------------------------------
offsets = st.lists(
    st.tuples(st.integers(-8, 8), st.integers(-8, 8)), min_size=1, max_size=6, unique=True
)
_TURN = {Heading.NORTH: Heading.EAST, Heading.EAST: Heading.SOUTH,
         Heading.SOUTH: Heading.WEST, Heading.WEST: Heading.NORTH}


@given(offsets, st.sampled_from(list(Heading)))
def test_turning_the_whole_scene_changes_nothing(cells: list, heading: Heading) -> None:
    # a quarter turn clockwise on screen (y down): (x, y) -> (-y, x), north -> east
    turned = [(-dy, dx) for dx, dy in cells]
    assert rel(_TURN[heading], *turned) == rel(heading, *cells)


@given(offsets, st.sampled_from(list(Heading)), st.randoms(use_true_random=False))
def test_cell_order_does_not_matter(cells: list, heading: Heading, rnd) -> None:
    shuffled = list(cells)
    rnd.shuffle(shuffled)
    assert rel(heading, *shuffled) == rel(heading, *cells)


@given(offsets, st.sampled_from(list(Heading)), st.floats(0, 12))
def test_distance_is_the_nearest_cell(cells: list, heading: Heading, radius: float) -> None:
    r = rel(heading, *cells, relations=within(radius))
    nearest = min(math.hypot(dx, dy) for dx, dy in cells)
    assert r.distance_cells == pytest.approx(nearest)
    assert r.distance == ("near" if nearest <= radius + 1e-9 else "far")
    assert r.direction in DIRECTIONS


@given(st.tuples(st.integers(-8, 8), st.integers(-8, 8)), st.sampled_from(list(Heading)))
def test_single_cell_direction_by_angle(offset: tuple[int, int], heading: Heading) -> None:
    dx, dy = offset
    if offset == (0, 0):
        return
    hx, hy = heading.vector
    # the angle from the heading, counter-clockwise as the robot sees it (y is down)
    angle = math.degrees(math.atan2(hy * dx - hx * dy, hx * dx + hy * dy))
    expected = ("front" if -45 <= angle <= 45 else "behind" if abs(angle) >= 135
                else "left" if angle > 0 else "right")
    assert rel(heading, offset).direction == expected


@pytest.mark.parametrize(
    ("heading", "expected"),
    [
        (Heading.NORTH, {"C": ("front", 2.0), "K": ("left", 3.0),
                         "D": ("behind", math.sqrt(2)), "B": ("left", 1.0)}),
        (Heading.EAST, {"C": ("left", 2.0), "K": ("behind", 3.0),
                        "D": ("front", math.sqrt(2)), "B": ("front", 1.0)}),
    ],
)
def test_worked_example_of_the_docs(heading: Heading, expected: dict) -> None:
    # docs/relations.md: the robot at (3, 2)
    cells = {"C": [(3, 0)], "K": [(0, 2), (0, 3)], "D": [(4, 3)], "B": [(2, 2), (4, 2)]}
    for name, (direction, d) in expected.items():
        r = relation_of(SceneObject(name, "chair", cells[name], {"movable": False}),
                        Robot((3, 2), heading), TBOX)
        assert (r.direction, r.distance, r.distance_cells) == (direction, "near", d), name
