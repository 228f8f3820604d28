"""Metres to cells: points, headings and footprint polygons (rules in rosbag/geometry.py)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from affordnav.rosbag.geometry import GeometryError, MapFrame, Quaternion, Transform
from affordnav.scene.model import Heading

finite = st.floats(-50, 50, allow_nan=False)
yaws = st.floats(-math.pi, math.pi, allow_nan=False)
resolutions = st.sampled_from([0.025, 0.05, 0.1, 0.25, 0.5, 1.0])


def frame(width=20, height=10, res=0.5, ox=0.0, oy=0.0, yaw=0.0) -> MapFrame:
    return MapFrame("map", width, height, res, ox, oy, yaw)


def world(f: MapFrame, gx: float, gy: float) -> tuple[float, float]:
    """Map-frame metres of grid coordinates (cells, y up)."""
    c, s = math.cos(f.origin_yaw), math.sin(f.origin_yaw)
    x, y = gx * f.resolution, gy * f.resolution
    return (f.origin_x + c * x - s * y, f.origin_y + s * x + c * y)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), resolutions, finite, finite, yaws, st.data())
def test_a_cell_centre_maps_back_to_its_cell(w, h, res, ox, oy, yaw, data):
    f = frame(w, h, res, ox, oy, yaw)
    i, j = data.draw(st.integers(0, w - 1)), data.draw(st.integers(0, h - 1))
    x, y = world(f, i + 0.5, j + 0.5)
    assert f.cell_of(x, y) == (i, h - 1 - j)


@settings(max_examples=200, deadline=None)
@given(yaws, st.integers(0, 3), st.floats(-0.7, 0.7))
def test_the_nearest_heading(origin_yaw, k, noise):
    f = frame(yaw=origin_yaw)
    expected = [Heading.EAST, Heading.NORTH, Heading.WEST, Heading.SOUTH][k]
    assert f.heading_of(origin_yaw + k * math.pi / 2 + noise) is expected


def test_a_tie_between_headings_goes_counter_clockwise():
    assert frame().heading_of(math.pi / 4) is Heading.NORTH
    assert frame().heading_of(-math.pi / 4) is Heading.EAST


def test_points_on_cell_borders_belong_to_the_larger_cell_and_the_map_is_half_open():
    f = frame(4, 2, 1.0)
    assert f.cell_of(1.0, 0.0) == (1, 1)  # grid row 0 is affordnav's bottom row
    assert f.cell_of(0.0, 1.0) == (0, 0)
    with pytest.raises(GeometryError, match="outside the map"):
        f.cell_of(4.0, 0.5)
    with pytest.raises(GeometryError, match="outside the map"):
        f.cell_of(-1e-9, 0.5)


def cells_of_grid_rect(f: MapFrame, i0, j0, i1, j1):
    return {(i, f.height - 1 - j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)}


@settings(max_examples=150, deadline=None)
@given(resolutions, finite, finite, yaws, st.integers(0, 15), st.integers(0, 7),
       st.integers(0, 4), st.integers(0, 2), st.floats(0.05, 0.45))
def test_a_rectangle_covers_exactly_its_cells(res, ox, oy, yaw, i0, j0, di, dj, shrink):
    f = frame(20, 10, res, ox, oy, yaw)
    i1, j1 = min(i0 + di, 19), min(j0 + dj, 9)
    corners = [(i0 + shrink, j0 + shrink), (i1 + 1 - shrink, j0 + shrink),
               (i1 + 1 - shrink, j1 + 1 - shrink), (i0 + shrink, j1 + 1 - shrink)]
    poly = [world(f, a, b) for a, b in corners]
    assert set(f.footprint_cells(poly)) == cells_of_grid_rect(f, i0, j0, i1, j1)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 20), st.floats(0, 10)), min_size=4, max_size=4))
def test_two_polygons_sharing_an_edge_share_no_cell_and_cover_their_union(pts):
    """A quadrilateral split along its diagonal p0–p2: the halves partition its cells."""
    f = frame(20, 10, 1.0)
    p0, p1, p2, p3 = pts
    a = set(f.cells_inside([p0, p1, p2]))
    b = set(f.cells_inside([p0, p2, p3]))
    whole = set(f.cells_inside([p0, p1, p2, p3]))
    if _simple_convex(pts):
        assert not (a & b)
        assert a | b == whole


def _simple_convex(pts) -> bool:
    signs = set()
    for k in range(4):
        (x1, y1), (x2, y2), (x3, y3) = pts[k], pts[(k + 1) % 4], pts[(k + 2) % 4]
        cross = (x2 - x1) * (y3 - y2) - (y2 - y1) * (x3 - x2)
        if abs(cross) < 1e-9:
            return False
        signs.add(cross > 0)
    return len(signs) == 1


def test_a_polygon_smaller_than_a_cell_covers_the_cell_it_lies_in():
    f = frame(10, 10, 1.0)
    assert f.footprint_cells([(3.2, 4.2), (3.4, 4.2), (3.3, 4.4)]) == ((3, 5),)
    assert f.footprint_cells([(2.5, 2.5)]) == ((2, 7),)  # a point
    assert f.footprint_cells([(2.2, 2.5), (4.7, 2.5)]) == ((2, 7), (4, 7))  # a segment


def test_footprints_off_the_map_empty_or_not_finite_are_refused():
    f = frame(10, 10, 1.0)
    with pytest.raises(GeometryError, match="outside the map"):
        f.footprint_cells([(9.0, 9.0), (10.5, 9.0), (10.0, 9.5)])
    with pytest.raises(GeometryError, match="no vertices"):
        f.footprint_cells([])
    with pytest.raises(GeometryError, match="not finite"):
        f.footprint_cells([(1.0, 1.0), (math.nan, 2.0), (2.0, 2.0)])
    # a vertex on the map's outer edge is inside
    assert f.footprint_cells([(9.2, 9.2), (10.0, 9.2), (10.0, 10.0), (9.2, 10.0)]) == ((9, 0),)


any_finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(any_finite, any_finite, any_finite, any_finite,
       st.floats(1e-45, 1e6, allow_nan=False), yaws)
def test_any_finite_point_is_a_cell_or_outside_the_map(x, y, ox, oy, res, yaw):
    # a point ~1e308 m from the origin, or a tiny resolution, overflows the grid coordinates
    # to ±inf: that point lies outside the map (it was an OverflowError from floor(), exit 70)
    f = frame(10, 5, res, ox, oy, yaw)
    try:
        i, j = f.cell_of(x, y)
    except GeometryError as exc:
        assert "outside the map" in str(exc)
    else:
        assert 0 <= i < 10 and 0 <= j < 5
    try:
        cells = f.footprint_cells([(x, y), (x + 1.0, y), (x, y + 1.0)])
    except GeometryError as exc:
        assert "outside the map" in str(exc)
    else:
        assert all(0 <= i < 10 and 0 <= j < 5 for i, j in cells)


def test_a_point_whose_grid_coordinates_overflow_lies_outside_the_map():
    f = frame(10, 5, 0.5, -1.7e308, 0.0)
    with pytest.raises(GeometryError, match=r"\(1\.7e\+308, 1\) m lies outside the map"):
        f.cell_of(1.7e308, 1.0)
    with pytest.raises(GeometryError, match=r"footprint vertex \(1\.7e\+308, 1\) m lies "
                                            r"outside the map"):
        f.footprint_cells([(1.7e308, 1.0), (1.7e308, 2.0), (1.6e308, 1.0)])


def test_a_tilted_origin_is_refused_and_quaternions_give_yaw():
    q = Quaternion(0.0, 0.0, math.sin(0.3), math.cos(0.3))
    assert q.yaw() == pytest.approx(0.6)
    assert Quaternion(0.0, 0.0, 0.0, 2.0).yaw() == 0.0  # normalised
    with pytest.raises(GeometryError, match="not a rotation"):
        Quaternion(0.0, 0.0, 0.0, 0.0).yaw()
    with pytest.raises(GeometryError, match="tilts out of the floor plane"):
        MapFrame.of("map", 4, 4, 1.0, (0.0, 0.0), Quaternion(math.sin(0.1), 0, 0, math.cos(0.1)))


@settings(max_examples=100, deadline=None)
@given(finite, finite, yaws, finite, finite, yaws)
def test_tf_composition_is_the_composed_planar_pose(x1, y1, a1, x2, y2, a2):
    def tf(x, y, a):
        return Transform((x, y, 0.0), Quaternion(0.0, 0.0, math.sin(a / 2), math.cos(a / 2)))

    out = tf(x1, y1, a1).compose(tf(x2, y2, a2))
    ex = x1 + math.cos(a1) * x2 - math.sin(a1) * y2
    ey = y1 + math.sin(a1) * x2 + math.cos(a1) * y2
    assert out.translation[0] == pytest.approx(ex, abs=1e-9)
    assert out.translation[1] == pytest.approx(ey, abs=1e-9)
    d = (out.rotation.yaw() - (a1 + a2) + math.pi) % (2 * math.pi) - math.pi
    assert abs(d) < 1e-9
