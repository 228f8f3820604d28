"""The baseline of a counterfactual evaluation: the original map's two distance fields.

Every fast method answers "what would the route cost if these cells were cheaper?" from
``d_s`` (cost from the start to each cell) and ``d_g`` (cost from each cell to the goal,
the cell's own cost not included) of the *original* map. A :class:`Baseline` is planned
once per cost map (:meth:`Baseline.plan`: one engine call for both fields) and then serves
every stage of an explanation: the baseline cost C0 and route (:meth:`route`, read off
``d_s``), every hypothetical change (``counterfactual.evaluate_on``) and the factors' routes
(``counterfactual.route_after``), without another graph or another full search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from affordnav.planning.engine import Engine, default
from affordnav.planning.grid import (
    FloatArray,
    GridGraph,
    PathResult,
    Step,
    as_cost_array,
    check_cell,
    steps,
)
from affordnav.scene.model import Cell


@dataclass(frozen=True, eq=False)
class Baseline:
    """Original costs and distance fields as flat arrays (index ``y * width + x``)."""

    grid: FloatArray
    """The validated, read-only cost map ``[y, x]``."""
    connectivity: int
    start: int
    goal: int
    d_s: FloatArray
    d_g: FloatArray
    engine: Engine

    @classmethod
    def plan(
        cls,
        costs: ArrayLike,
        start: Cell,
        goal: Cell,
        connectivity: int = 4,
        engine: Engine | None = None,
    ) -> Baseline:
        """Validate the cost map and compute both fields (the only full searches needed)."""
        steps(connectivity)
        grid = as_cost_array(costs)
        (sx, sy), (gx, gy) = check_cell(start, grid.shape), check_cell(goal, grid.shape)
        width = int(grid.shape[1])
        engine = engine or default()
        s, g = sy * width + sx, gy * width + gx
        d_s, d_g = engine.fields(grid.ravel(), width, s, g, connectivity)
        return cls(grid, connectivity, s, g, d_s, d_g, engine)

    def from_start(self, start: Cell) -> Baseline:
        """This baseline for the same map and goal with the robot at ``start``: the field to
        the goal is kept, only the one from the start is searched again (a robot that moved
        on an unchanged map)."""
        x, y = check_cell(start, self.grid.shape)
        s = y * self.width + x
        if s == self.start:
            return self
        d_s = self.engine.distances(self.costs, self.width, s, self.connectivity)
        return Baseline(self.grid, self.connectivity, s, self.goal, d_s, self.d_g, self.engine)

    def serves(self, costs: ArrayLike, goal: Cell, connectivity: int) -> bool:
        """Whether this baseline's map, goal and connectivity are those given."""
        return (connectivity == self.connectivity and self.cell(self.goal) == tuple(goal)
                and np.array_equal(np.asarray(costs), self.grid))

    @property
    def costs(self) -> FloatArray:
        """The cost map, flat."""
        return self.grid.ravel()

    @property
    def height(self) -> int:
        return int(self.grid.shape[0])

    @property
    def width(self) -> int:
        return int(self.grid.shape[1])

    @property
    def steps(self) -> tuple[Step, ...]:
        return steps(self.connectivity)

    @property
    def c0(self) -> float:
        """The baseline route cost C0 (``inf`` if there is no route)."""
        return float(self.d_s[self.goal])

    def cell(self, index: int) -> Cell:
        y, x = divmod(int(index), self.width)
        return (x, y)

    def route(self) -> PathResult:
        """The baseline route, read off ``d_s`` (no new search)."""
        if math.isinf(self.c0):
            return PathResult(math.inf, ())
        cells = self.engine.walk(
            self.d_s, self.costs, self.width, self.start, self.goal, self.connectivity, False
        )
        if cells is None:  # labels absorbed a weight: plan it the slow, sure way
            return GridGraph(self.grid, self.connectivity, self.engine).shortest_path(
                self.cell(self.start), self.cell(self.goal)
            )
        return PathResult(self.c0, tuple(cells))

    @cached_property
    def passable(self) -> np.ndarray:
        return np.isfinite(self.costs)

    @cached_property
    def min_cost(self) -> float:
        """The cheapest finite cost on the map (``inf`` if every cell is impassable)."""
        return float(self.costs.min())  # every finite cost is > 0, so min = cheapest finite
