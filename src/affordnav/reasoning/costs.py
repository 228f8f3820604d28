"""The cost map M(O_t): what entering each cell costs, induced from the scene and the TBox.

Free cells cost the profile's ``an:freeCellCost``, walls cannot be entered (``inf``), and every
cell an object covers costs what the profile's cost rule for the object's type gives for a
passable or a blocked object. Whether an object is passable is not decided here: the caller
passes each object's cost, read off the rules' conclusions for the scene
(``reasoning/passability.py``), and a hypothetical change is costed from what the rules
conclude for the changed object (``reasoning/semantics.py``). Where objects overlap, a cell
costs the most expensive of them: a cell is only as passable as its worst occupant.

A map may carry per-cell base costs (``GridMap.base_costs``, e.g. a Nav2 costmap's inflation),
in units of the free-cell cost: then a free cell costs its base cost × ``an:freeCellCost``, and
an occupied cell the higher of that and its occupants' costs, so clearing an object never makes
its cells cheaper than the map says they are (:func:`free_costs`, :func:`occupied_cell_cost`;
docs/cost-semantics.md, "Base costs").
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np

from affordnav.knowledge.model import CostProfile
from affordnav.reasoning.semantics import ObjectSemantics
from affordnav.scene.model import Cell, GridMap, Scene, SceneObject


@dataclass(frozen=True, eq=False)
class CostMap:
    """The cost array ``costs[y, x]`` and, per object id, its current cell cost."""

    costs: np.ndarray
    object_costs: Mapping[str, float]

    def cell_cost(self, cell: Cell) -> float:
        x, y = cell
        return float(self.costs[y, x])


def object_costs(
    scene: Scene, profile: CostProfile, passable: Collection[str]
) -> dict[str, float]:
    """Each object's cell cost under ``profile``, given the ids of the passable objects."""
    return {o.id: profile.cell_cost(o.type, o.id in passable) for o in scene.objects}


def free_costs(grid: GridMap, profile: CostProfile) -> np.ndarray:
    """What entering each cell costs with no object on it (a new array; walls not set):
    the profile's free-cell cost, times the map's base cost where it has them."""
    if grid.base_costs is None:
        return np.full((grid.height, grid.width), profile.free_cell_cost, dtype=np.float64)
    return grid.base_costs * profile.free_cell_cost


def occupied_cell_cost(floor: float, occupant_costs: float) -> float:
    """A cell with objects on a map with base costs: its occupants' (highest) cost, or the
    cell's own cost (``floor``, from :func:`free_costs`) if that is higher."""
    return max(floor, occupant_costs)


def cost_map(scene: Scene, profile: CostProfile, costs_by_object: Mapping[str, float]) -> CostMap:
    """M(O_t) under ``profile`` with each object's cell cost as given."""
    free = free_costs(scene.map, profile)
    based = scene.map.base_costs is not None
    costs = free.copy()
    occupied = np.zeros(costs.shape, dtype=bool)
    for obj in scene.objects:
        c = costs_by_object[obj.id]
        for x, y in obj.cells:
            if occupied[y, x]:
                costs[y, x] = max(costs[y, x], c)
            else:
                costs[y, x] = occupied_cell_cost(free[y, x], c) if based else c
            occupied[y, x] = True
    costs[scene.map.walls] = math.inf
    return CostMap(costs, dict(costs_by_object))


def semantic_cost_map(scene: Scene, profile: CostProfile, semantics: ObjectSemantics) -> CostMap:
    """M(O_t) with each object costed by the tabulated rule conclusions for its pattern
    (equal to the rules run on the scene's ABox, as a test checks)."""
    return cost_map(scene, profile, {
        o.id: semantics.cell_cost(profile, o.type, o.affordances) for o in scene.objects
    })


def changed_cost(
    semantics: ObjectSemantics, profile: CostProfile, obj: SceneObject, affordance: str
) -> float:
    """The cell cost of ``obj`` after h(x, a): ``affordance`` fulfilled, as the rules say."""
    states = dict(obj.affordances)
    states[affordance] = True
    return semantics.cell_cost(profile, obj.type, states)


def cells_after_change(
    scene: Scene, profile: CostProfile, base: CostMap, object_id: str, affordance: str,
    semantics: ObjectSemantics,
) -> tuple[tuple[Cell, ...], tuple[float, ...]]:
    """The footprint of h(x, a) and the new cost of each of its cells.

    A cell shared with other objects keeps the highest of their costs; walls stay walls.
    Cells whose cost does not change are left out.
    """
    objects, _ = _occupancy(scene)
    highest = _highest_occupants(scene, base)
    obj = objects[object_id]
    new = changed_cost(semantics, profile, obj, affordance)
    base_costs = scene.map.base_costs
    cells: list[Cell] = []
    values: list[float] = []
    for cell in obj.cells:
        x, y = cell
        if scene.map.walls[y, x]:
            continue
        top_id, top, second = highest[cell]
        other = second if top_id == object_id else top  # the dearest *other* occupant
        value = new if other is None else max(new, other)
        if base_costs is not None:
            value = occupied_cell_cost(float(base_costs[y, x]) * profile.free_cell_cost, value)
        if value != base.costs[y, x]:
            cells.append(cell)
            values.append(value)
    return tuple(cells), tuple(values)


_last_highest: tuple[Scene, CostMap, dict[Cell, tuple[str, float, float | None]]] | None = None


def _highest_occupants(
    scene: Scene, base: CostMap
) -> dict[Cell, tuple[str, float, float | None]]:
    """Per occupied cell: the dearest occupant's id and cost, and the second-highest cost.

    The cost a cell keeps when one occupant's changes is that of the dearest *other*
    occupant: the top one's, or the second's for the top object itself. Kept for the
    (scene, cost map) last asked about, so a change costs O(its cells) even when thousands
    of objects share a cell (a scan of the occupants per change made that quadratic).
    """
    global _last_highest
    hit = _last_highest
    if hit is not None and hit[0] is scene and hit[1] is base:
        return hit[2]
    highest: dict[Cell, tuple[str, float, float | None]] = {}
    for o in scene.objects:
        cost = base.object_costs[o.id]
        for cell in dict.fromkeys(o.cells):
            entry = highest.get(cell)
            if entry is None:
                highest[cell] = (o.id, cost, None)
                continue
            top_id, top, second = entry
            if cost > top:
                highest[cell] = (o.id, cost, top)
            elif second is None or cost > second:
                highest[cell] = (top_id, top, cost)
    _last_highest = (scene, base, highest)
    return highest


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
