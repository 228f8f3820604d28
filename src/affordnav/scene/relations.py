"""Robot-centred qualitative relations ρ_t(x, q_t): direction and distance (near/far).

Direction is taken in the robot's frame from the robot cell to the object's *nearest* cell:
with ``f`` the component along the heading and ``l`` the component to the robot's left,
the object is ``front`` if ``f >= |l|`` and ``f > 0``, ``behind`` if ``-f >= |l|`` and
``f < 0``, otherwise ``left`` or ``right`` by the sign of ``l``. An object on the robot's own
cell counts as ``front``. Distance is Euclidean in cells between cell centres; the distance
relation and the phrase of the direction are the TBox's (``SpatialRelations``: ``an:near``
holds up to its ``an:maxDistanceToRobot``, 3 cells in the bundled TBox, ``an:far`` beyond).
When several cells are nearest, the one most ahead (largest ``f``) wins, then the one most to
the left (largest ``l``): the tie-break is robot-centred, so turning the whole scene turns
nothing in the answer, and it does not depend on the order the cells are listed in.
The image convention (y down) makes the robot's left of heading (dx, dy) the vector (dy, -dx).
See docs/relations.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from affordnav.knowledge import vocab
from affordnav.knowledge.model import SpatialRelations, local_name
from affordnav.scene.model import Cell, Robot, Scene, SceneObject

#: the four quarter planes around the heading this engine tells apart, named as their
#: an:DirectionRelation individuals (the TBox gives each its phrase)
DIRECTIONS = tuple(local_name(str(d)) for d in vocab.DIRECTIONS)


@dataclass(frozen=True)
class Relation:
    """Where an object is relative to the robot: direction, near/far and the distance in cells."""

    direction: str
    distance: str
    distance_cells: float
    #: the direction said from the robot's point of view (the TBox's an:phrase of it),
    #: e.g. ``in front of me``
    phrase: str


def direction_of(cells: tuple[Cell, ...], robot: Robot) -> tuple[str, float]:
    """The direction of the nearest of ``cells`` from ``robot`` and its distance in cells."""
    rx, ry = robot.cell
    hx, hy = robot.heading.vector
    # exact integer keys: squared distance (nearest first), then most ahead, then most left
    best: tuple[int, int, int] | None = None
    for x, y in cells:
        dx, dy = x - rx, y - ry
        forward = dx * hx + dy * hy
        leftward = dx * hy - dy * hx
        key = (dx * dx + dy * dy, -forward, -leftward)
        if best is None or key < best:
            best = key
    if best is None:
        raise ValueError("an object must cover a cell")
    squared, forward, leftward = best[0], -best[1], -best[2]
    if forward == 0 and leftward == 0:
        direction = "front"
    elif forward > 0 and forward >= abs(leftward):
        direction = "front"
    elif forward < 0 and -forward >= abs(leftward):
        direction = "behind"
    else:
        direction = "left" if leftward > 0 else "right"
    return direction, math.sqrt(squared)


def relation_terms(obj: SceneObject, robot: Robot, relations: SpatialRelations
                   ) -> tuple[str, str, float]:
    """The direction, the distance relation and the distance in cells of ``obj`` from
    ``robot``: what the ABox states (no :class:`Relation` built, for the writers that state it
    for every object at every robot move)."""
    try:
        direction, dist = direction_of(obj.cells, robot)
    except ValueError:
        raise ValueError(f"object {obj.id!r} covers no cell") from None
    return direction, relations.distance_of(dist), dist


def relation_of(obj: SceneObject, robot: Robot, relations: SpatialRelations) -> Relation:
    """ρ_t(x, q_t) of ``obj`` from ``robot``, named and said as ``relations`` (the TBox's)."""
    direction, distance, dist = relation_terms(obj, robot, relations)
    return Relation(direction, distance, dist, relations.phrases[direction])


def relation_in(scene: Scene, object_id: str, relations: SpatialRelations) -> Relation:
    """ρ_t(x, q_t) of the scene's object ``object_id`` relative to the robot's current pose."""
    return relation_of(scene.object(object_id), scene.robot, relations)
