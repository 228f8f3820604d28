"""An exhaustive ground truth that does not use the method: replan the world once per change.

For every intervention h(x, a) (x's unmet affordance a becomes fulfilled) the oracle rebuilds
the whole cost map from the world (walls, free cells, every object's cost under the profile's
cost rule with x's states changed) and plans from scratch with Dijkstra. It never uses the
method's counterfactual evaluator, its change footprints, its utility filter or its ranking.

Ground truth (``docs/benchmark.md``):

- ``singles``: the single changes reaching the best route cost any single change reaches,
  provided that cost beats C0 (finite C* < C0, or C0 = ∞ and C* finite); else empty.
- ``pairs``: only where C0 = ∞ and no single change restores a route: the unordered pairs of
  distinct changes (on one object or two) whose joint application reaches the lowest finite
  cost of any pair; empty if no pair restores a route.

A pair is replanned only if it connects start and goal (a connected-components test on the
rebuilt map, exact for the 4-connected grid); the others cannot restore a route.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from affordnav.bench.paper import BenchEnv
from affordnav.bench.profiles import BenchProfile
from affordnav.planning.grid import shortest_path

Key = tuple[str, str]
Pair = frozenset[Key]
REL_TOL = 1e-9


class World:
    """The world of one environment: its free cells once, its cost map under any changes."""

    def __init__(self, env: BenchEnv, profile: BenchProfile) -> None:
        self.env = env
        self.profile = profile
        self.free = np.zeros((env.size, env.size), dtype=bool)
        for x, y in env.free_cells:
            self.free[y, x] = True

    def costs(self, fulfilled: Iterable[Key] = ()) -> npt.NDArray[np.float64]:
        """The cost map with the affordances ``fulfilled`` made true, rebuilt from the objects."""
        env = self.env
        done: dict[str, set[str]] = {}
        for oid, aff in fulfilled:
            done.setdefault(oid, set()).add(aff)
        free_cost = self.profile.free_cost
        costs = np.where(self.free, free_cost, math.inf)
        worst: dict[tuple[int, int], float] = {}
        for obj in env.objects:
            mine = done.get(obj.object_id, set())
            states = {a: 1 if a in mine else v for a, v in obj.states.items()}
            c = self.profile.object_cost(obj.type_name, states)
            for cell in obj.footprint:
                worst[cell] = max(worst.get(cell, c), c)
        for (x, y), c in worst.items():
            if self.free[y, x]:
                costs[y, x] = c
        for x, y in (env.start, env.goal):
            costs[y, x] = free_cost
        return costs

    def route(self, fulfilled: Iterable[Key] = ()) -> float:
        """C with ``fulfilled`` applied: a fresh Dijkstra on the rebuilt map."""
        return float(shortest_path(self.costs(fulfilled), self.env.start, self.env.goal).cost)


def world_costs(
    env: BenchEnv, profile: BenchProfile, fulfilled: Iterable[Key] = ()
) -> npt.NDArray[np.float64]:
    """The cost map of the world with the affordances ``fulfilled`` made true, from scratch."""
    return World(env, profile).costs(fulfilled)


def _connected(costs: npt.NDArray[np.float64], env: BenchEnv) -> bool:
    labels, _ = ndimage.label(np.isfinite(costs))
    (sx, sy), (gx, gy) = env.start, env.goal
    return bool(labels[sy, sx] == labels[gy, gx])


T = TypeVar("T")


def _best(values: Mapping[T, float]) -> float:
    finite = [v for v in values.values() if math.isfinite(v)]
    return min(finite) if finite else math.inf


def _ties(values: Mapping[T, float], best: float) -> set[T]:
    if math.isinf(best):
        return set()
    return {k for k, v in values.items() if v <= best + REL_TOL * max(1.0, abs(best))}


def improves(cost: float, base: float) -> bool:
    """Whether a route cost is strictly better than C0 (beyond rounding)."""
    if math.isinf(cost):
        return False
    return math.isinf(base) or cost < base - REL_TOL * max(1.0, abs(base))


@dataclass(frozen=True)
class OracleTruth:
    """The oracle's verdict on one environment (see the module docstring)."""

    base_cost: float
    #: route cost after each single change, every h(x, a) of the world
    single_costs: Mapping[Key, float]
    singles: frozenset[Key]
    best_single_cost: float
    #: only where C0 = ∞ and no single change restores (else empty / ∞)
    pairs: frozenset[Pair]
    best_pair_cost: float
    pairs_checked: int
    replans: int

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.base_cost)

    @property
    def needs_pair(self) -> bool:
        """No route, and no single change gives one."""
        return not self.feasible and math.isinf(self.best_single_cost)

    def positive(self) -> int:
        """How many single changes have U > 0 (restore a route or shorten it)."""
        return sum(improves(c, self.base_cost) for c in self.single_costs.values())

    def cost_of(self, key: Key) -> float:
        """Route cost after ``key`` alone (C0 for a change the world does not admit)."""
        return self.single_costs.get(key, self.base_cost)


def oracle(env: BenchEnv, profile: BenchProfile, *, pairs: bool = True) -> OracleTruth:
    """Replan once per single change, and per connecting pair where no single change restores."""
    world = World(env, profile)
    base = world.route()
    keys = [(o.object_id, a) for o in env.objects
            for a in profile.candidates(o.type_name, o.states)]
    single = {k: world.route((k,)) for k in keys}
    best = _best(single)
    gt = _ties(single, best)
    if not improves(best, base):
        gt = set()
    replans = 1 + len(keys)
    pair_gt: frozenset[Pair] = frozenset()
    best_pair, checked = math.inf, 0
    if pairs and math.isinf(base) and math.isinf(best):
        pair_costs: dict[Pair, float] = {}
        for a, b in itertools.combinations(keys, 2):
            costs = world.costs((a, b))
            checked += 1
            if _connected(costs, env):
                pair_costs[frozenset((a, b))] = shortest_path(costs, env.start, env.goal).cost
                replans += 1
        best_pair = _best(pair_costs)
        pair_gt = frozenset(_ties(pair_costs, best_pair))
    return OracleTruth(
        base_cost=float(base),
        single_costs=single,
        singles=frozenset(gt),
        best_single_cost=float(best),
        pairs=pair_gt,
        best_pair_cost=float(best_pair),
        pairs_checked=checked,
        replans=replans,
    )


def pair_cost(env: BenchEnv, profile: BenchProfile, keys: Iterable[Key]) -> float:
    """Route cost with every change in ``keys`` applied together (a fresh replan)."""
    return World(env, profile).route(keys)
