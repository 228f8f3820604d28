"""The cost map M(O_t): what entering each cell costs, induced from the scene and the TBox.

Free cells cost 1, walls are impassable (``inf``), and every cell an object covers costs what
the active cost profile (TBox data, see docs/cost-semantics.md) gives for that object's type
and affordance states. Where objects overlap, a cell costs the most expensive of them: a cell
is only as passable as its worst occupant.

A map may carry per-cell base costs (``GridMap.base_costs``, e.g. a Nav2 costmap's inflation):
then a free cell costs its base cost instead of 1, and an occupied cell the higher of its base
cost and its occupants' costs, so clearing an object never makes its cells cheaper than the
map says they are (:func:`free_costs`; docs/cost-semantics.md, "Base costs").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from affordnav.knowledge.tbox import CostProfile
from affordnav.scene.model import Cell, GridMap, Scene, SceneObject

FREE_CELL_COST = 1.0


@dataclass(frozen=True, eq=False)
class CostMap:
    """The cost array ``costs[y, x]`` and, per object id, its cells and current cost."""

    costs: np.ndarray
    object_costs: Mapping[str, float]

    def cell_cost(self, cell: Cell) -> float:
        x, y = cell
        return float(self.costs[y, x])


def object_cost(profile: CostProfile, obj: SceneObject, states: Mapping[str, bool]) -> float:
    return float(profile.object_cost(obj.type, states))


def free_costs(grid: GridMap) -> np.ndarray:
    """What entering each cell costs with no object on it (a new array; walls not set).

    The free-cell cost everywhere, or the map's base costs (in units of it) where it has them.
    """
    if grid.base_costs is None:
        return np.full((grid.height, grid.width), FREE_CELL_COST, dtype=np.float64)
    return grid.base_costs * FREE_CELL_COST


def occupied_cell_cost(floor: float, occupant_costs: float) -> float:
    """An occupied cell's cost: its occupants' (highest) cost, or its base cost if higher."""
    return max(floor, occupant_costs)


def cost_map(scene: Scene, profile: CostProfile) -> CostMap:
    """M(O_t) under ``profile``."""
    free = free_costs(scene.map)
    based = scene.map.base_costs is not None
    costs = free.copy()
    occupied = np.zeros(costs.shape, dtype=bool)
    per_object: dict[str, float] = {}
    for obj in scene.objects:
        c = object_cost(profile, obj, obj.affordances)
        per_object[obj.id] = c
        for x, y in obj.cells:
            if occupied[y, x]:
                costs[y, x] = max(costs[y, x], c)
            else:
                costs[y, x] = occupied_cell_cost(free[y, x], c) if based else c
            occupied[y, x] = True
    costs[scene.map.walls] = math.inf
    return CostMap(costs, per_object)


def cells_after_change(
    scene: Scene, profile: CostProfile, base: CostMap, object_id: str, affordance: str
) -> tuple[tuple[Cell, ...], tuple[float, ...]]:
    """The footprint of h(x, a) and the new cost of each of its cells.

    A cell shared with other objects keeps the highest of their costs; walls stay walls.
    Cells whose cost does not change are left out.
    """
    objects, occupants = _occupancy(scene)
    obj = objects[object_id]
    states = dict(obj.affordances)
    states[affordance] = True
    new = object_cost(profile, obj, states)
    others: dict[Cell, float] = {}
    for cell in obj.cells:
        for other_id in occupants[cell]:
            if other_id != object_id:
                cost = base.object_costs[other_id]
                others[cell] = max(others[cell], cost) if cell in others else cost
    base_costs = scene.map.base_costs
    cells: list[Cell] = []
    values: list[float] = []
    for cell in obj.cells:
        x, y = cell
        if scene.map.walls[y, x]:
            continue
        value = max(new, others[cell]) if cell in others else new
        if base_costs is not None:
            value = occupied_cell_cost(float(base_costs[y, x]) * FREE_CELL_COST, value)
        if value != base.costs[y, x]:
            cells.append(cell)
            values.append(value)
    return tuple(cells), tuple(values)


_last_occupancy: tuple[Scene, dict[str, SceneObject], dict[Cell, list[str]]] | None = None


def _occupancy(scene: Scene) -> tuple[dict[str, SceneObject], dict[Cell, list[str]]]:
    """Objects by id and the ids covering each cell, for the scene last asked about.

    Every candidate of a timestep asks about the same scene, so one entry suffices; without
    it each change would scan all objects (quadratic at 10 000 objects).
    """
    global _last_occupancy
    hit = _last_occupancy
    if hit is not None and hit[0] is scene:
        return hit[1], hit[2]
    objects = {o.id: o for o in scene.objects}
    occupants: dict[Cell, list[str]] = {}
    for o in scene.objects:
        for cell in o.cells:
            occupants.setdefault(cell, []).append(o.id)
    _last_occupancy = (scene, objects, occupants)
    return objects, occupants
