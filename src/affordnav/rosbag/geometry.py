"""From ROS metres and quaternions to affordnav cells and headings.

A ``nav_msgs/OccupancyGrid`` places cell ``(i, j)`` (column ``i``, row ``j`` counted from the
grid's origin) at ``origin + R(θ) · ((i, j) + ½) · resolution`` in the map frame, where
``origin`` is ``info.origin`` (position and yaw θ). affordnav counts rows from the top, so the
grid's row ``j`` is affordnav's ``y = height − 1 − j``. The rules, documented in docs/rosbag.md:

- **a point** lies in the cell that contains it: ``floor`` of its grid coordinates, half-open
  (a point on the line between two cells belongs to the one of larger column / row);
- **a heading** is the nearest of east (+x of the grid), north, west and south; a yaw exactly
  between two goes to the counter-clockwise one;
- **a footprint polygon** covers the cells whose centres lie inside it (even–odd rule, with the
  half-open crossing test, so two polygons that share an edge never share a cell); a polygon
  that contains no cell centre (smaller than a cell, or a point or a segment) covers the cells
  its vertices lie in;
- **an origin rotated about z** is handled (points are rotated into the grid); an origin tilted
  out of the floor plane is refused.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from affordnav.scene.model import Cell, Heading

#: a footprint with more vertices than this is refused (perception outlines have tens)
MAX_VERTICES = 10_000
#: how far from the floor plane a quaternion may tilt (|x|, |y| of the unit quaternion)
MAX_TILT = 1e-6

_HEADINGS = (Heading.EAST, Heading.NORTH, Heading.WEST, Heading.SOUTH)


class GeometryError(ValueError):
    """A pose, footprint or map geometry that cannot be turned into cells (one line)."""


@dataclass(frozen=True)
class Quaternion:
    x: float
    y: float
    z: float
    w: float

    def normalised(self) -> Quaternion:
        n = math.sqrt(self.x**2 + self.y**2 + self.z**2 + self.w**2)
        if not math.isfinite(n) or n < 1e-9:
            raise GeometryError(f"quaternion {self.as_tuple()} is not a rotation")
        return Quaternion(self.x / n, self.y / n, self.z / n, self.w / n)

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.x, self.y, self.z, self.w)

    def yaw(self) -> float:
        """The rotation about z (radians, counter-clockwise from +x)."""
        q = self.normalised()
        return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y**2 + q.z**2))

    def is_planar(self) -> bool:
        """Whether this is a rotation about z alone (within :data:`MAX_TILT`)."""
        q = self.normalised()
        return abs(q.x) <= MAX_TILT and abs(q.y) <= MAX_TILT

    def __mul__(self, o: Quaternion) -> Quaternion:
        return Quaternion(
            self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
            self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
        )

    def rotate(self, v: tuple[float, float, float]) -> tuple[float, float, float]:
        q = self.normalised()
        p = q * Quaternion(v[0], v[1], v[2], 0.0) * Quaternion(-q.x, -q.y, -q.z, q.w)
        return (p.x, p.y, p.z)


@dataclass(frozen=True)
class Transform:
    """A rigid transform: ``p ↦ rotation · p + translation`` (a TF ``parent → child``)."""

    translation: tuple[float, float, float]
    rotation: Quaternion

    def compose(self, inner: Transform) -> Transform:
        """``self ∘ inner``: first ``inner`` (child in parent), then ``self``."""
        tx, ty, tz = self.rotation.rotate(inner.translation)
        x, y, z = self.translation
        return Transform((x + tx, y + ty, z + tz), (self.rotation * inner.rotation).normalised())


@dataclass(frozen=True)
class MapFrame:
    """Where a grid lies in its frame: size in cells, resolution in metres, origin pose."""

    frame_id: str
    width: int
    height: int
    resolution: float
    origin_x: float
    origin_y: float
    origin_yaw: float = 0.0

    @classmethod
    def of(cls, frame_id: str, width: int, height: int, resolution: float,
           position: tuple[float, float], orientation: Quaternion) -> MapFrame:
        """The frame of an OccupancyGrid's ``info``; a GeometryError if it cannot be used."""
        if not (math.isfinite(resolution) and resolution > 0):
            raise GeometryError(f"map resolution {resolution!r} is not a positive number")
        if width <= 0 or height <= 0:
            raise GeometryError(f"map size {width}x{height} is empty")
        if not all(math.isfinite(v) for v in position):
            raise GeometryError(f"map origin {position} is not finite")
        if not orientation.is_planar():
            raise GeometryError(
                f"map origin orientation {orientation.as_tuple()} tilts out of the floor plane"
            )
        return cls(frame_id, width, height, float(resolution), float(position[0]),
                   float(position[1]), orientation.yaw())

    # -- points ---------------------------------------------------------------------------
    def to_grid(self, x: float, y: float) -> tuple[float, float]:
        """Grid coordinates in cells (y up, from the origin) of a point in the map frame."""
        dx, dy = x - self.origin_x, y - self.origin_y
        c, s = math.cos(self.origin_yaw), math.sin(self.origin_yaw)
        return ((c * dx + s * dy) / self.resolution, (-s * dx + c * dy) / self.resolution)

    def cell_of(self, x: float, y: float) -> Cell:
        """The affordnav cell holding the point; a GeometryError when it is off the map."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise GeometryError(f"point ({x!r}, {y!r}) is not finite")
        gx, gy = self.to_grid(x, y)
        # grid coordinates that overflow to ±inf (a point ~1e308 m from the origin, or a
        # resolution of 1e-40 m) lie as far outside the map as any: not a floor() of infinity
        if not (0 <= gx < self.width and 0 <= gy < self.height):
            raise GeometryError(self._outside(x, y))
        return (math.floor(gx), self.height - 1 - math.floor(gy))

    def _outside(self, x: float, y: float) -> str:
        return (f"({x:g}, {y:g}) m lies outside the map "
                f"({self.width}x{self.height} cells of {self.resolution:g} m)")

    def heading_of(self, yaw: float) -> Heading:
        """The nearest of the four headings to ``yaw`` (radians in the map frame)."""
        quarter = (yaw - self.origin_yaw) / (math.pi / 2)
        return _HEADINGS[math.floor(quarter + 0.5) % 4]

    # -- polygons -------------------------------------------------------------------------
    def footprint_cells(self, points: Sequence[tuple[float, float]],
                        max_cells: int | None = None) -> tuple[Cell, ...]:
        """The affordnav cells a footprint polygon covers (rules in the module docstring).

        A GeometryError when the polygon is empty, too large, not finite or leaves the map,
        or (``max_cells``) covers more cells than that, found before they are all listed.
        Cells come in row-major order from the top-left.
        """
        if not points:
            raise GeometryError("footprint has no vertices")
        if len(points) > MAX_VERTICES:
            raise GeometryError(f"footprint has {len(points)} vertices (limit {MAX_VERTICES})")
        if not all(math.isfinite(float(v)) for p in points for v in p):
            raise GeometryError("footprint has a vertex that is not finite")
        pts = np.array([self.to_grid(float(x), float(y)) for x, y in points], dtype=np.float64)
        gx, gy = pts[:, 0], pts[:, 1]
        # closed bounds: a vertex on the map's outer edge is inside (no cell centre beyond it);
        # a finite vertex whose grid coordinates overflow to ±inf is outside, not "not finite"
        inside = (gx >= 0) & (gy >= 0) & (gx <= self.width) & (gy <= self.height)
        if not inside.all():
            bad = points[int(np.argmin(inside))]
            raise GeometryError(f"footprint vertex {self._outside(bad[0], bad[1])}")
        cells = _scanline(gx, gy, self.width, self.height, max_cells)
        if not cells:
            cells = sorted({(min(math.floor(i), self.width - 1), min(math.floor(j),
                            self.height - 1)) for i, j in pts}, key=lambda c: (-c[1], c[0]))
        return tuple((i, self.height - 1 - j) for i, j in cells)

    def cells_inside(self, points: Sequence[tuple[float, float]]) -> tuple[Cell, ...]:
        """The cells whose centres lie inside the polygon (even–odd, half-open), clipped to
        the map; no checks and no fallback (:meth:`footprint_cells` adds both)."""
        pts = np.array([self.to_grid(float(x), float(y)) for x, y in points], dtype=np.float64)
        if pts.size == 0:
            return ()
        cells = _scanline(pts[:, 0], pts[:, 1], self.width, self.height)
        return tuple((i, self.height - 1 - j) for i, j in cells)


def _scanline(gx: np.ndarray, gy: np.ndarray, width: int, height: int,
              max_cells: int | None = None) -> list[tuple[int, int]]:
    """Grid cells ``(i, j)`` whose centres lie inside the polygon (even–odd, half-open).

    Row by row from the top: the crossings of the row's centre line with the edges, sorted,
    bound the runs ``[c_2k, c_2k+1)`` of inside centres. Time O(rows × edges + cells); the
    rows go in blocks of about a million (row, edge) pairs, so memory stays O(edges + cells)
    (a 10 000-vertex outline over 2000 rows took 680 MB at once). More than ``max_cells``
    cells is a GeometryError as soon as a row passes it.
    """
    if gx.size < 3:
        return []
    j0 = max(0, math.ceil(float(gy.min()) - 0.5))
    j1 = min(height - 1, math.floor(float(gy.max()) - 0.5))
    if j1 < j0:
        return []
    # each edge from its lower to its upper end, so an edge two polygons share gives both the
    # same crossings to the last bit
    xa, ya, xb, yb = gx, gy, np.roll(gx, -1), np.roll(gy, -1)
    up = ya <= yb
    x1, y1 = np.where(up, xa, xb), np.where(up, ya, yb)
    x2, y2 = np.where(up, xb, xa), np.where(up, yb, ya)
    block = max(1, 1_000_000 // gx.size)
    out: list[tuple[int, int]] = []
    for top in range(j1, j0 - 1, -block):  # top row first
        cy = np.arange(top, max(j0, top - block + 1) - 1, -1, dtype=np.float64)[:, None] + 0.5
        crosses = (y1[None, :] > cy) != (y2[None, :] > cy)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # where an edge crosses the line, t lies in [0, 1]; elsewhere xc is not used
            t = (cy - y1[None, :]) / (y2 - y1)[None, :]
            xc = x1[None, :] + t * (x2 - x1)[None, :]
        for r in range(cy.shape[0]):
            row = np.sort(xc[r][crosses[r]])
            j = top - r
            for a, b in zip(row[0::2], row[1::2], strict=True):
                lo = max(0, math.ceil(float(a) - 0.5))
                hi = min(width, math.ceil(float(b) - 0.5))
                out.extend((i, j) for i in range(lo, hi))
            if max_cells is not None and len(out) > max_cells:
                raise GeometryError(f"footprint covers more than {max_cells} cells")
    return out


def occupancy_walls(values: np.ndarray, width: int, height: int, lethal: int) -> np.ndarray:
    """Walls ``[y, x]`` (affordnav rows, top first) of OccupancyGrid ``data``: cells of value
    ≥ ``lethal`` and unknown cells (−1). A GeometryError for values outside −1…100."""
    grid = _grid(values, width, height)
    return np.flipud((grid >= lethal) | (grid == -1))


def occupancy_base_costs(values: np.ndarray, width: int, height: int, lethal: int,
                         scale: float) -> np.ndarray:
    """Base costs ``[y, x]``: ``1 + scale · v / 100`` for a passable cell of value ``v`` (0 →
    1, the free-cell cost), 1 on walls (they are walls whatever their base cost)."""
    grid = _grid(values, width, height).astype(np.float64)
    passable = (grid >= 0) & (grid < lethal)
    return np.flipud(np.where(passable, 1.0 + scale * grid / 100.0, 1.0))


def _grid(values: np.ndarray, width: int, height: int) -> np.ndarray:
    if values.size != width * height:
        raise GeometryError(f"map data holds {values.size} cells, info says {width}x{height}")
    grid = values.astype(np.int16).reshape(height, width)
    if grid.size and (grid.min() < -1 or grid.max() > 100):
        bad = int(grid[(grid < -1) | (grid > 100)][0])
        raise GeometryError(f"map cell value {bad} is outside -1 (unknown) … 100")
    return grid


__all__ = [
    "MAX_VERTICES",
    "GeometryError",
    "MapFrame",
    "Quaternion",
    "Transform",
    "occupancy_base_costs",
    "occupancy_walls",
]
