"""The reference counterfactual evaluator: apply each change to a copy and replan."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from affordnav.planning.change import Change, footprints
from affordnav.planning.engine import Engine
from affordnav.planning.grid import FloatArray, GridGraph, as_cost_array, check_cell
from affordnav.scene.model import Cell


def evaluate_brute(
    costs: ArrayLike,
    start: Cell,
    goal: Cell,
    changes: Sequence[Change],
    connectivity: int = 4,
    engine: Engine | None = None,
) -> FloatArray:
    """Route cost with each change applied, by searching each changed map afresh (in
    ``engine``, default :func:`affordnav.planning.engine.default`; the search stops at the goal)."""
    base = as_cost_array(costs)
    start, goal = check_cell(start, base.shape), check_cell(goal, base.shape)
    footprints(changes, base)  # the same validation as the fast method
    out = np.empty(len(changes))
    for k, change in enumerate(changes):
        out[k] = GridGraph(change.apply(base), connectivity, engine).cost(start, goal)
    return out
