"""What a planning engine answers, and the shapes of what it takes and gives.

Two engines implement :class:`Engine`: the compiled C kernel (``engine.CEngine``) and the
pure-Python/scipy fallback (``pyengine.PyEngine``); ``engine.default()`` picks one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
ChangeSpec = tuple[Sequence[tuple[int, int]], Sequence[float]]
"""A change as the engines take it: ``(cells, new_costs)``, cells as ``(x, y)`` tuples."""

Problem = tuple[FloatArray, tuple[int, int], tuple[int, int], Sequence[ChangeSpec]]
"""One map of ``evaluate_many``: 2-D float64 costs, start and goal ``(x, y)``, changes."""
Many = list[tuple[float, tuple[float, ...]]]
"""``evaluate_many``'s result: per problem, C0 and each change's cost."""

Route = list[tuple[int, int]]
"""A route as the engines give it: ``(x, y)`` cells, start first."""


class Engine(Protocol):
    """What the planner needs from an engine (both implementations below)."""

    name: str

    def distances(
        self, costs: FloatArray, width: int, source: int, connectivity: int,
        reverse: bool = False, target: int = -1,
    ) -> FloatArray: ...

    def fields(
        self, costs: FloatArray, width: int, start: int, goal: int, connectivity: int
    ) -> tuple[FloatArray, FloatArray]: ...

    def walk(
        self, dist: FloatArray, costs: FloatArray, width: int, source: int, end: int,
        connectivity: int, reverse: bool,
    ) -> Route | None: ...

    def search(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        connectivity: int, min_cost: float, changes: Sequence[ChangeSpec], best: float,
    ) -> tuple[FloatArray, str]: ...

    def search_path(
        self, costs: FloatArray, d_s: FloatArray, d_g: FloatArray, width: int, start: int,
        goal: int, connectivity: int, min_cost: float, change: ChangeSpec, best: float,
    ) -> tuple[float, Route | None]: ...

    def evaluate_many(self, problems: Sequence[Problem], connectivity: int) -> Many: ...

    def route_costs(
        self, problems: Sequence[tuple[FloatArray, tuple[int, int], tuple[int, int]]],
        connectivity: int,
    ) -> list[float]: ...

    def replan_many(self, problems: Sequence[Problem], connectivity: int) -> Many: ...
