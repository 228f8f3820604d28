"""Robot-centred qualitative relations ρ_t(x, q_t): direction and near/far.

Direction is taken in the robot's frame from the robot cell to the object's *nearest* cell:
with ``f`` the component along the heading and ``l`` the component to the robot's left,
the object is ``front`` if ``f >= |l|`` and ``f > 0``, ``behind`` if ``-f >= |l|`` and
``f < 0``, otherwise ``left`` or ``right`` by the sign of ``l``. An object on the robot's own
cell counts as ``front``. Distance is Euclidean in cells between cell centres; an object is
``near`` when its nearest cell lies within ``NEAR_RADIUS`` cells (default 3), else ``far``.
When several cells are nearest, the one most ahead (largest ``f``) wins, then the one most to
the left (largest ``l``): the tie-break is robot-centred, so turning the whole scene turns
nothing in the answer, and it does not depend on the order the cells are listed in.
The image convention (y down) makes the robot's left of heading (dx, dy) the vector (dy, -dx).
See docs/relations.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from affordnav.scene.model import Robot, Scene, SceneObject

NEAR_RADIUS = 3.0
DIRECTIONS = ("front", "behind", "left", "right")
DISTANCES = ("near", "far")

_PHRASES = {
    "front": "in front of me",
    "behind": "behind me",
    "left": "on my left",
    "right": "on my right",
}


@dataclass(frozen=True)
class Relation:
    """Where an object is relative to the robot: direction, near/far and the distance in cells."""

    direction: str
    distance: str
    distance_cells: float

    @property
    def phrase(self) -> str:
        """The direction said from the robot's point of view, e.g. ``in front of me``."""
        return _PHRASES[self.direction]


def relation_of(obj: SceneObject, robot: Robot, near_radius: float = NEAR_RADIUS) -> Relation:
    rx, ry = robot.cell
    hx, hy = robot.heading.vector
    # exact integer keys: squared distance (nearest first), then most ahead, then most left
    best: tuple[int, int, int] | None = None
    for x, y in obj.cells:
        dx, dy = x - rx, y - ry
        forward = dx * hx + dy * hy
        leftward = dx * hy - dy * hx
        key = (dx * dx + dy * dy, -forward, -leftward)
        if best is None or key < best:
            best = key
    if best is None:
        raise ValueError(f"object {obj.id!r} covers no cell")
    squared, forward, leftward = best[0], -best[1], -best[2]
    dist = math.sqrt(squared)
    if forward == 0 and leftward == 0:
        direction = "front"
    elif forward > 0 and forward >= abs(leftward):
        direction = "front"
    elif forward < 0 and -forward >= abs(leftward):
        direction = "behind"
    else:
        direction = "left" if leftward > 0 else "right"
    return Relation(direction, "near" if dist <= near_radius else "far", dist)


def relation_in(scene: Scene, object_id: str, near_radius: float | None = None) -> Relation:
    """ρ_t(x, q_t) of the scene's object ``object_id`` relative to the robot's current pose."""
    return relation_of(
        scene.object(object_id), scene.robot, NEAR_RADIUS if near_radius is None else near_radius
    )
