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

Every replan is a plain Dijkstra from the start that stops at the goal (or when the start's
component is exhausted: a pair that does not connect start and goal costs ∞ after searching
that component only). The maps of one environment are rebuilt together, as rows of one array
(:meth:`World.costs_many`), and searched in one call of the planning engine
(``planning.grid.route_costs``), so the oracle costs about one small search per map.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from affordnav.bench.paper import BenchEnv, free_map, free_set
from affordnav.bench.profiles import BenchProfile
from affordnav.planning.grid import route_costs

Key = tuple[str, str]
Pair = frozenset[Key]
REL_TOL = 1e-9


class World:
    """The world of one environment: its free cells once, its cost maps under any changes."""

    def __init__(self, env: BenchEnv, profile: BenchProfile) -> None:
        self.env = env
        self.profile = profile
        size = env.size
        empty, self.free = free_map(env, profile.free_cost)  # the walls and the floor
        self._empty = empty.ravel()
        free_cells = free_set(env)
        #: per object, its (type, states) and the flat indices of its cells that are free
        self._objects = [
            (o.object_id, o.type_name, o.states,
             [y * size + x for x, y in o.footprint if (x, y) in free_cells])
            for o in env.objects
        ]
        self._bench_objects = env.objects
        self._index = {oid: i for i, (oid, *_rest) in enumerate(self._objects)}
        self._cost_now = [profile.cost_of(o) for o in env.objects]
        covered: dict[int, list[int]] = {}
        for i, (_oid, _t, _st, cells) in enumerate(self._objects):
            for cell in cells:
                covered.setdefault(cell, []).append(i)
        single = [(cell, own[0]) for cell, own in covered.items() if len(own) == 1]
        self._single_owner = (np.array([c for c, _o in single], dtype=np.intp),
                              np.array([o for _c, o in single], dtype=np.intp))
        self._shared = [(cell, own) for cell, own in covered.items() if len(own) > 1]
        (sx, sy), (gx, gy) = env.start, env.goal
        self._ends = [sy * size + sx, gy * size + gx]

    def _cost_with(self, i: int, done: set[str]) -> float:
        """Object ``i``'s cost with the affordances ``done`` fulfilled (the cost rule)."""
        return self.profile.cost_fulfilled(self._bench_objects[i], frozenset(done))

    def costs_many(self, fulfilled: Sequence[Iterable[Key]]) -> npt.NDArray[np.float64]:
        """One cost map per set of fulfilled affordances, rebuilt from the objects: row ``i``
        is the flat map (``y * size + x``) of the world with ``fulfilled[i]`` made true.

        Every object's cost in every map comes from the profile's cost rule on the object's
        (changed) states; a cell covered by several objects costs the most expensive of them;
        start and goal cost the free-cell cost.
        """
        per_object = np.empty((len(fulfilled), len(self._objects)))
        per_object[:] = self._cost_now
        for row, keys in enumerate(fulfilled):
            done: dict[int, set[str]] = {}
            for oid, aff in keys:
                done.setdefault(self._index[oid], set()).add(aff)
            for i, affs in done.items():
                per_object[row, i] = self._cost_with(i, affs)
        return self._maps(per_object)

    def single_maps(self, keys: Sequence[Key]) -> npt.NDArray[np.float64]:
        """``costs_many([(), (k₀,), (k₁,), …])``, built column-wise."""
        owner, alone = self._alone(keys)
        per_object = np.tile(self._cost_now, (1 + len(keys), 1))
        per_object[np.arange(1, 1 + len(keys)), owner] = alone
        return self._maps(per_object)

    def pair_maps(self, keys: Sequence[Key]) -> tuple[npt.NDArray[np.float64],
                                                       list[tuple[Key, Key]]]:
        """``costs_many`` of every pair of distinct keys (``itertools.combinations`` order),
        built column-wise, and the pairs."""
        owner, alone = self._alone(keys)
        combos = list(itertools.combinations(keys, 2))
        first, second = np.triu_indices(len(keys), 1)
        per_object = np.tile(self._cost_now, (len(combos), 1))
        rows = np.arange(len(combos))
        per_object[rows, owner[first]] = alone[first]
        per_object[rows, owner[second]] = alone[second]
        for r in np.flatnonzero(owner[first] == owner[second]):  # both on one object
            (oid, a), (_same, b) = combos[r]
            i = self._index[oid]
            per_object[r, i] = self._cost_with(i, {a, b})
        return self._maps(per_object), combos

    def _alone(self, keys: Sequence[Key]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]:
        """Per key: the index of its object, and the object's cost with only it fulfilled."""
        index = self._index
        owner = [index[oid] for oid, _a in keys]
        return (np.array(owner, dtype=np.intp),
                np.array([self._cost_with(i, {a}) for i, (_o, a) in zip(owner, keys,
                                                                       strict=True)]))

    def _maps(self, per_object: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Flat maps, one row per row of object costs (see ``costs_many``)."""
        maps = np.repeat(self._empty[None, :], len(per_object), axis=0)
        cells, owners = self._single_owner
        if cells.size:
            maps[:, cells] = per_object[:, owners]
        for cell, covering in self._shared:
            maps[:, cell] = per_object[:, covering].max(axis=1)
        maps[:, self._ends] = self.profile.free_cost
        return maps

    def costs(self, fulfilled: Iterable[Key] = ()) -> npt.NDArray[np.float64]:
        """The cost map ``[y, x]`` with the affordances ``fulfilled`` made true."""
        size = self.env.size
        return self.costs_many([tuple(fulfilled)])[0].reshape(size, size)

    def routes(self, fulfilled: Sequence[Iterable[Key]]) -> list[float]:
        """C with each set in ``fulfilled`` applied: a fresh Dijkstra on each rebuilt map,
        all in one call of the planning engine."""
        if not fulfilled:
            return []
        return _route_costs([(self, self.costs_many(fulfilled))])[0]

    def route(self, fulfilled: Iterable[Key] = ()) -> float:
        """C with ``fulfilled`` applied: a fresh Dijkstra on the rebuilt map."""
        return self.routes([tuple(fulfilled)])[0]


def world_costs(
    env: BenchEnv, profile: BenchProfile, fulfilled: Iterable[Key] = ()
) -> npt.NDArray[np.float64]:
    """The cost map of the world with the affordances ``fulfilled`` made true, from scratch."""
    return World(env, profile).costs(fulfilled)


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
    #: every pair replanned (where ``needs_pair``) and its route cost, in the same order
    pair_table: tuple[tuple[tuple[Key, Key], ...], tuple[float, ...]] = field(
        default=((), ()), compare=False, repr=False)

    @cached_property
    def pair_costs(self) -> Mapping[Pair, float]:
        """The route cost of every pair replanned (where ``needs_pair``)."""
        return {frozenset(c): v for c, v in zip(*self.pair_table, strict=True)}

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.base_cost)

    @property
    def needs_pair(self) -> bool:
        """No route, and no single change gives one."""
        return not self.feasible and math.isinf(self.best_single_cost)

    def positive(self) -> int:
        """How many single changes have U > 0 (restore a route or shorten it)."""
        return self._positive

    @cached_property
    def _positive(self) -> int:
        return sum(improves(c, self.base_cost) for c in self.single_costs.values())

    def cost_of(self, key: Key) -> float:
        """Route cost after ``key`` alone (C0 for a change the world does not admit)."""
        return self.single_costs.get(key, self.base_cost)


def oracle(env: BenchEnv, profile: BenchProfile, *, pairs: bool = True) -> OracleTruth:
    """Replan once per single change, and per pair where no single change restores."""
    return oracle_many((env,), profile, pairs=pairs)[0]


def _route_costs(jobs: Sequence[tuple[World, npt.NDArray[np.float64]]]) -> list[list[float]]:
    """Per (world, flat maps): each map's route cost, every map searched in one engine call."""
    problems = []
    for world, maps in jobs:
        env, size = world.env, world.env.size
        problems += [(m, env.start, env.goal) for m in maps.reshape(len(maps), size, size)]
    costs = route_costs(problems) if problems else []
    out, at = [], 0
    for _world, maps in jobs:
        out.append([float(c) for c in costs[at:at + len(maps)]])
        at += len(maps)
    return out


def oracle_many(envs: Sequence[BenchEnv], profile: BenchProfile, *, pairs: bool = True
                ) -> list[OracleTruth]:
    """:func:`oracle` for many environments: the single changes of all of them replanned in
    one engine call, then the pairs of those that need them in one more."""
    worlds = [World(env, profile) for env in envs]
    keys = [[(o.object_id, a) for o in env.objects for a in profile.candidates_of(o)]
            for env in envs]
    singles = _route_costs([(w, w.single_maps(ks)) for w, ks in zip(worlds, keys,
                                                                     strict=True)])
    needs = [pairs and math.isinf(c[0]) and not any(map(math.isfinite, c[1:]))
             for c in singles]
    pair_jobs = [(w, *w.pair_maps(ks)) for w, ks, need in zip(worlds, keys, needs, strict=True)
                 if need]
    pair_maps = iter(_route_costs([(w, maps) for w, maps, _c in pair_jobs]))
    combos = iter([c for _w, _m, c in pair_jobs])
    out = []
    for ks, (base, *costs), need in zip(keys, singles, needs, strict=True):
        single = dict(zip(ks, costs, strict=True))
        best = _best(single)
        gt = _ties(single, best) if improves(best, base) else set()
        cs: list[tuple[Key, Key]] = next(combos) if need else []
        values: list[float] = next(pair_maps) if need else []
        best_pair = min((v for v in values if math.isfinite(v)), default=math.inf)
        bound = best_pair + REL_TOL * max(1.0, abs(best_pair))
        pair_gt = frozenset(frozenset(c) for c, v in zip(cs, values, strict=True)
                            if v <= bound) if math.isfinite(best_pair) else frozenset()
        out.append(OracleTruth(
            base_cost=float(base),
            single_costs=single,
            singles=frozenset(gt),
            best_single_cost=float(best),
            pairs=pair_gt,
            best_pair_cost=float(best_pair),
            pairs_checked=len(cs),
            replans=1 + len(ks) + len(cs),
            pair_table=(tuple(cs), tuple(values)),
        ))
    return out


def pair_cost(env: BenchEnv, profile: BenchProfile, keys: Iterable[Key],
              truth: OracleTruth | None = None) -> float:
    """Route cost with every change in ``keys`` applied together (a fresh replan, or the
    replan ``truth`` already made of this pair)."""
    chosen = tuple(keys)
    if truth is not None:
        hit = truth.pair_costs.get(frozenset(chosen)) if len(set(chosen)) == 2 else None
        if hit is not None:
            return hit
    return World(env, profile).route(chosen)
