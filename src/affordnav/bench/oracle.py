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
(:meth:`World.costs_many`), and searched in one ``route_costs`` call of the planning engine,
so the oracle costs about one small search per map.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from affordnav.bench.frozen_init import fast_init
from affordnav.bench.pairs import own_or_both
from affordnav.bench.paper import BenchEnv, free_map, free_set
from affordnav.bench.profiles import BenchProfile
from affordnav.planning.engine import Engine
from affordnav.planning.engine import default as default_engine

Key = tuple[str, str]
Pair = frozenset[Key]
Spec = tuple[tuple[tuple[int, int], ...], tuple[float, ...]]
"""A change of a map as the planning engine takes it: (cells ``(x, y)``, new costs)."""
REL_TOL = 1e-9
_NONE: frozenset[str] = frozenset()
_NO_KEYS: frozenset[Key] = frozenset()


class World:
    """The world of one environment: its free cells once, its cost maps under any changes."""

    def __init__(self, env: BenchEnv, profile: BenchProfile) -> None:
        self.env = env
        self.profile = profile
        size = env.size
        empty, self.free = free_map(env, profile.free_cost)  # the walls and the floor
        self._empty = empty.ravel()
        objects = env.objects
        self._bench_objects = objects
        #: per object, its cost as it is (what the profile's rules conclude; never the
        #: method's fields)
        cost_of = profile.cost_of
        self._now = [cost_of(o) for o in objects]
        (sx, sy), (gx, gy) = env.start, env.goal
        free_cost = profile.free_cost
        ends = (sy * size + sx, gy * size + gx)
        free_cells = free_set(env)
        if not any(o.cells for o in objects):  # one cell each (the paper's objects)
            cells = [o.cell for o in objects]
            alone = free_cells.issuperset(cells)
        else:  # per object, its free cells
            mine = [[c for c in o.footprint if c in free_cells] for o in objects]
            alone = all(len(m) == 1 for m in mine)
            cells = [m[0] for m in mine] if alone else []
        #: each object one free cell of its own, neither start nor goal: a changed map is the
        #: world's map with the changed objects' cells at their new costs
        self.simple = (alone and len(set(cells)) == len(cells) and env.start not in cells
                       and env.goal not in cells)
        #: per object of a simple world, its one free cell (x, y), and its flat index
        self._cell = cells if self.simple else []
        self._flat = [y * size + x for x, y in cells] if self.simple else []
        #: start and goal cost the free-cell cost (forced only where that changes the map:
        #: on the map without objects a cell costs the free-cell cost iff it is free)
        self._ends = [c for c, cell in zip(ends, (env.start, env.goal), strict=True)
                      if cell not in free_cells]
        self._layout: tuple[npt.NDArray[np.intp], npt.NDArray[np.intp] | None,
                            list[tuple[int, list[int]]], npt.NDArray[np.float64]] | None = None
        if not self.simple:
            self._ends = [c for c in ends if c in self._covered() or self._empty[c] != free_cost]
        #: what simple_singles found: its keys, and per key its object and cost alone
        self._singles: tuple[list[Key], list[int], list[float]] | None = None

    @property
    def _index(self) -> dict[str, int]:
        """Per object id, the object's index (made on first use)."""
        built = self.__dict__.get("_index_built")
        if built is None:
            built = self._index_built = {o.object_id: i
                                         for i, o in enumerate(self._bench_objects)}
        return built

    @property
    def _tables(self) -> list[tuple[tuple[str, ...], Mapping[frozenset[str], float]]]:
        """Per object: its admissible interventions and its cost under each subset of them
        fulfilled (``BenchProfile.subset_costs``; made on first use)."""
        built = self.__dict__.get("_tables_built")
        if built is None:
            subset_costs = self.profile.subset_costs
            built = self._tables_built = [subset_costs(o) for o in self._bench_objects]
        return built

    def _covered(self) -> dict[int, list[int]]:
        """Per free flat cell covered by objects, the indices of the objects covering it."""
        size, free_cells = self.env.size, free_set(self.env)
        covered: dict[int, list[int]] = {}
        for i, o in enumerate(self._bench_objects):
            for x, y in o.footprint:
                if (x, y) in free_cells:
                    covered.setdefault(y * size + x, []).append(i)
        return covered

    def _cells_layout(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp] | None,
                                     list[tuple[int, list[int]]], npt.NDArray[np.float64]]:
        """(cells covered by one object, which (None: object i covers cell i, in order), the
        cells several objects cover with their objects, every object's current cost): what
        the row-wise map builders read (made on first use; a simple world's searches never
        need it)."""
        if self._layout is None:
            covered = self._covered()
            single = [(cell, own[0]) for cell, own in covered.items() if len(own) == 1]
            owners = [o for _c, o in single]
            self._layout = (
                np.array([c for c, _o in single], dtype=np.intp),
                None if owners == list(range(len(self._bench_objects)))
                else np.array(owners, dtype=np.intp),
                [(cell, own) for cell, own in covered.items() if len(own) > 1],
                np.array(self._now, dtype=np.float64),
            )
        return self._layout

    def keys(self) -> list[Key]:
        """Every single change h(x, a) of the world, in object then affordance order."""
        return [(o.object_id, a) for o, (affs, _t) in zip(self._bench_objects, self._tables,
                                                           strict=True) for a in affs]

    def _cost_with(self, i: int, done: set[str]) -> float:
        """Object ``i``'s cost with the affordances ``done`` fulfilled (the cost rule)."""
        table = self._tables[i][1]
        key = frozenset(done)
        hit = table.get(key)
        return hit if hit is not None else self.profile.cost_fulfilled(
            self._bench_objects[i], key)

    def costs_many(self, fulfilled: Sequence[Iterable[Key]]) -> npt.NDArray[np.float64]:
        """One cost map per set of fulfilled affordances, rebuilt from the objects: row ``i``
        is the flat map (``y * size + x``) of the world with ``fulfilled[i]`` made true.

        Every object's cost in every map comes from the profile's cost rule on the object's
        (changed) states; a cell covered by several objects costs the most expensive of them;
        start and goal cost the free-cell cost.
        """
        per_object = self._per_object(len(fulfilled))
        for row, keys in enumerate(fulfilled):
            done: dict[int, set[str]] = {}
            for oid, aff in keys:
                done.setdefault(self._index[oid], set()).add(aff)
            for i, affs in done.items():
                per_object[row, i] = self._cost_with(i, affs)
        return self._maps(per_object)

    def single_maps(self, keys: Sequence[Key]) -> tuple[npt.NDArray[np.float64], list[int]]:
        """The distinct maps among ``costs_many([(), (k₀,), (k₁,), …])``, built column-wise:
        row 0 is the world as it is, then one row per key that changes its object's cost; and
        per key the row of its map (0 where fulfilling it leaves the map as it is)."""
        index, tables, now = self._index, self._tables, self._now
        rows = [0] * len(keys)
        owners: list[int] = []
        costs: list[float] = []
        for k, (oid, a) in enumerate(keys):
            i = index[oid]
            c = tables[i][1][frozenset((a,))]
            if c != now[i]:  # the map changes: a row of its own
                owners.append(i)
                costs.append(c)
                rows[k] = len(owners)
        per_object = self._per_object(1 + len(owners))
        if owners:
            per_object[range(1, 1 + len(owners)), owners] = costs
        return self._maps(per_object), rows

    def pair_maps(self, keys: Sequence[Key], single_rows: Sequence[int], no_route: bool = False
                  ) -> tuple[npt.NDArray[np.float64], list[tuple[Key, Key]], list[int | None]]:
        """The maps of every pair of distinct keys (``itertools.combinations`` order) that
        must be searched, the pairs, and per pair where its map is: ``r ≥ 0`` row r of the
        maps returned here, ``-1 - s`` row s of ``single_maps``'s, ``None`` no route.

        A pair on two objects is the other change's map when one change leaves its object's
        cost as it is. With ``no_route`` (neither the world nor any single change has a
        route), a pair on two objects one of which keeps its passability (its cost stays
        finite, or stays ∞) has the passable cells of the other change's map, so no route
        either: it is not searched.
        """
        owner, alone = self._alone(keys)
        combos = list(itertools.combinations(keys, 2))
        first, second = _pair_indices(len(keys))
        now = self._cells_layout()[3][owner]
        changed = alone != now
        same = owner[first] == owner[second]
        if no_route:
            opens = np.isinf(now) & np.isfinite(alone)  # the change makes its object passable
            own = np.flatnonzero(same | (opens[first] & opens[second]))
            where: list[int | None] = [None] * len(combos)
        else:
            own = np.flatnonzero(same | (changed[first] & changed[second]))
            where = [-1 - (single_rows[a] or single_rows[b])  # a no-op joined to the other
                     for a, b in zip(first.tolist(), second.tolist(), strict=True)]
        per_object = self._per_object(len(own))
        rows = np.arange(len(own))
        f, g = first[own], second[own]
        per_object[rows, owner[f]] = alone[f]
        per_object[rows, owner[g]] = alone[g]
        for r, p in enumerate(own.tolist()):
            where[p] = r
            if same[p]:  # both on one object: its cost with both fulfilled
                (oid, a), (_same, b) = combos[p]
                i = self._index[oid]
                per_object[r, i] = self._cost_with(i, {a, b})
        return self._maps(per_object), combos, where

    def world_map(self) -> npt.NDArray[np.float64]:
        """The cost map ``[y, x]`` of the world as it is (``costs()``), built once; read-only."""
        built = self.__dict__.get("_world_map")
        if built is None:
            size = self.env.size
            if self.simple:  # each object's one cell at its cost, start and goal forced
                flat = self._empty.copy()
                for c, v in zip(self._flat, self._now, strict=True):
                    flat[c] = v
                for c in self._ends:
                    flat[c] = self.profile.free_cost
            else:
                flat = self._maps(self._per_object(1))[0]
            built = self._world_map = flat.reshape(size, size)
            built.flags.writeable = False
        return built

    def single_changes(self, keys: Sequence[Key]) -> tuple[list[Spec], list[int]]:
        """:meth:`single_maps` of a :attr:`simple` world as cell changes of
        :meth:`world_map`: one change per key that changes its object's cost, and per key
        the row of its map (0: the world's own map; ``r``: change ``r - 1``)."""
        index, tables, now, cell = self._index, self._tables, self._now, self._cell
        rows = [0] * len(keys)
        changes: list[Spec] = []
        for k, (oid, a) in enumerate(keys):
            i = index[oid]
            c = tables[i][1][frozenset((a,))]
            if c != now[i]:
                changes.append(((cell[i],), (c,)))
                rows[k] = len(changes)
        return changes, rows

    def simple_singles(self) -> tuple[list[Key], list[Spec], list[int]]:
        """:meth:`keys` and their :meth:`single_changes` of a :attr:`simple` world, in one
        pass over the objects' admissible interventions."""
        keys: list[Key] = []
        changes: list[Spec] = []
        rows: list[int] = []
        owner: list[int] = []
        alone: list[float] = []
        intervention_costs = self.profile.intervention_costs
        for i, (obj, now, cell) in enumerate(zip(self._bench_objects, self._now, self._cell,
                                                 strict=True)):
            oid = obj.object_id
            for a, c in intervention_costs(obj):
                keys.append((oid, a))
                owner.append(i)
                alone.append(c)
                if c != now:
                    changes.append(((cell,), (c,)))
                    rows.append(len(changes))
                else:
                    rows.append(0)
        self._singles = (keys, owner, alone)
        return keys, changes, rows

    def pair_changes(self, keys: Sequence[Key], single_rows: Sequence[int],
                     no_route: bool = False
                     ) -> tuple[list[Spec], list[tuple[Key, Key]], list[int | None]]:
        """:meth:`pair_maps` of a :attr:`simple` world as cell changes of :meth:`world_map`
        (``r ≥ 0``: change ``r`` here; ``-1 - s`` row s of :meth:`single_changes`; ``None``
        no route), by the same rules."""
        now, cell = self._now, self._cell
        known = self._singles
        if known is not None and known[0] is keys:  # simple_singles' keys: owners known
            owner, alone = known[1], known[2]
        else:
            index, tables = self._index, self._tables
            owner, alone = [], []
            for oid, a in keys:
                i = index[oid]
                owner.append(i)
                alone.append(tables[i][1][frozenset((a,))])
        n = len(keys)
        if no_route:  # searched: pairs on one object, and pairs of two changes that open
            opening = [x for x, (i, c) in enumerate(zip(owner, alone, strict=True))
                       if math.isinf(now[i]) and math.isfinite(c)]
            where: list[int | None] = [None] * (n * (n - 1) // 2)
            own = own_or_both(owner, opening)  # the keys of one object are consecutive
        else:  # searched: pairs on one object, and pairs of two changes that change the map
            changed = [c != now[i] for i, c in zip(owner, alone, strict=True)]
            where = [-1 - (single_rows[x] or single_rows[y])
                     for x in range(n) for y in range(x + 1, n)]
            own = [(x, y) for x in range(n) for y in range(x + 1, n)
                   if owner[x] == owner[y] or (changed[x] and changed[y])]
        changes: list[Spec] = []
        for x, y in own:
            i, j = owner[x], owner[y]
            where[x * (2 * n - x - 1) // 2 + y - x - 1] = len(changes)  # combinations order
            if i == j:  # both on one object: its cost with both fulfilled
                changes.append(((cell[i],), (self._cost_with(i, {keys[x][1], keys[y][1]}),)))
            else:
                changes.append(((cell[i], cell[j]), (alone[x], alone[y])))
        return changes, list(itertools.combinations(keys, 2)), where

    def _per_object(self, rows: int) -> npt.NDArray[np.float64]:
        """``rows`` rows of every object's current cost."""
        now = self._cells_layout()[3]
        out = np.empty((rows, len(now)))
        out[:] = now
        return out

    def _alone(self, keys: Sequence[Key]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]:
        """Per key: the index of its object, and the object's cost with only it fulfilled."""
        index, tables = self._index, self._tables
        owner = [index[oid] for oid, _a in keys]
        return (np.array(owner, dtype=np.intp),
                np.array([tables[i][1][frozenset((a,))] for i, (_o, a) in zip(owner, keys,
                                                                              strict=True)]))

    def _maps(self, per_object: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Flat maps, one row per row of object costs (see ``costs_many``)."""
        maps = np.empty((len(per_object), self._empty.size))
        maps[:] = self._empty
        cells, owners, shared, _now = self._cells_layout()
        if cells.size:
            maps[:, cells] = per_object if owners is None else per_object[:, owners]
        for cell, covering in shared:
            maps[:, cell] = per_object[:, covering].max(axis=1)
        if self._ends:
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


_PAIR_INDICES: dict[int, tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]] = {}


def _pair_indices(n: int) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """``np.triu_indices(n, 1)``: the index pairs of ``itertools.combinations(range(n), 2)``."""
    hit = _PAIR_INDICES.get(n)
    if hit is None:
        hit = _PAIR_INDICES[n] = np.triu_indices(n, 1)
    return hit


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


@fast_init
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
    positive_count: int = field(init=False, compare=False, repr=False, default=0)

    @property
    def pair_costs(self) -> Mapping[Pair, float]:
        """The route cost of every pair replanned (where ``needs_pair``)."""
        table = self.__dict__.get("_pair_costs")
        if table is None:
            table = {frozenset(c): v for c, v in zip(*self.pair_table, strict=True)}
            object.__setattr__(self, "_pair_costs", table)
        return table

    def pair_cost_of(self, a: Key, b: Key) -> float | None:
        """The route cost of the pair {a, b} if it was replanned (where ``needs_pair``), else
        None: :attr:`pair_costs` without building it (the pairs are in
        ``itertools.combinations`` order of the single changes)."""
        combos, values = self.pair_table
        order = self.__dict__.get("_order")
        if order is None:
            order = {k: i for i, k in enumerate(self.single_costs)}
            object.__setattr__(self, "_order", order)
        i, j = order.get(a), order.get(b)
        if i is None or j is None or i == j:
            return None
        if i > j:
            i, j = j, i
        at = i * (2 * len(order) - i - 1) // 2 + j - i - 1
        if at < len(combos) and set(combos[at]) == {a, b}:
            return values[at]
        return self.pair_costs.get(frozenset((a, b)))

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.base_cost)

    @property
    def needs_pair(self) -> bool:
        """No route, and no single change gives one."""
        return not self.feasible and math.isinf(self.best_single_cost)

    def positive(self) -> int:
        """How many single changes have U > 0 (restore a route or shorten it)."""
        return self.positive_count

    def __post_init__(self) -> None:
        base = self.base_cost  # how many single costs ``improves`` C0, in one pass
        costs = self.single_costs.values()
        if math.isinf(base):
            count = sum(1 for c in costs if not math.isinf(c))
        else:
            bound = base - REL_TOL * max(1.0, abs(base))
            count = sum(1 for c in costs if c < bound)
        self.__dict__["positive_count"] = count  # frozen: set once, as __init__ would

    def cost_of(self, key: Key) -> float:
        """Route cost after ``key`` alone (C0 for a change the world does not admit)."""
        return self.single_costs.get(key, self.base_cost)


def oracle(env: BenchEnv, profile: BenchProfile, *, pairs: bool = True) -> OracleTruth:
    """Replan once per single change, and per pair where no single change restores."""
    return oracle_many((env,), profile, pairs=pairs)[0]


_ENGINE: list[Engine] = []


def _engine() -> Engine:
    """The planning engine (``planning.engine.default()``), chosen once per process."""
    if not _ENGINE:
        _ENGINE.append(default_engine())
    return _ENGINE[0]


def _route_costs(jobs: Sequence[tuple[World, npt.NDArray[np.float64]]]) -> list[list[float]]:
    """Per (world, flat maps): each map's route cost, every map searched in one engine call
    (the rows of each world's fresh C-contiguous float64 block, as the engine takes them)."""
    problems: list[tuple[npt.NDArray[np.float64], tuple[int, int], tuple[int, int]]] = []
    for world, maps in jobs:
        env, size = world.env, world.env.size
        start, goal = env.start, env.goal
        problems += [(m, start, goal) for m in maps.reshape(len(maps), size, size)]
    costs = _engine().route_costs(problems, 4) if problems else []
    out, at = [], 0
    for _world, maps in jobs:
        out.append(costs[at:at + len(maps)])
        at += len(maps)
    return out


def _searched_singles(worlds: Sequence[World]
                      ) -> tuple[list[list[Key]], list[tuple[list[float], list[int]]]]:
    """Per world: its keys (:meth:`World.keys`), and the route cost of each distinct map among
    the world's and its single changes' (the world's first) with per key the index of its
    map there. Simple worlds are replanned in one ``replan_many`` call (each change a fresh
    search on the world's map rebuilt with it), the others as rows of rebuilt maps in one
    ``route_costs`` call."""
    keys: list[list[Key]] = [[]] * len(worlds)
    out: list[tuple[list[float], list[int]]] = [([], [])] * len(worlds)
    simple = [k for k, w in enumerate(worlds) if w.simple]
    if simple:
        problems, rows = [], []
        for k in simple:
            w = worlds[k]
            keys[k], changes, r = w.simple_singles()
            problems.append((w.world_map(), w.env.start, w.env.goal, changes))
            rows.append(r)
        for k, (c0, costs), r in zip(simple, _engine().replan_many(problems, 4), rows,
                                     strict=True):
            out[k] = ([c0, *costs], r)
    other = [k for k, w in enumerate(worlds) if not w.simple]
    if other:
        for k in other:
            keys[k] = worlds[k].keys()
        built = [worlds[k].single_maps(keys[k]) for k in other]
        found = _route_costs([(worlds[k], maps) for k, (maps, _r) in zip(other, built,
                                                                         strict=True)])
        for k, (_maps, r), f in zip(other, built, found, strict=True):
            out[k] = (f, r)
    return keys, out


def _searched_pairs(jobs: Sequence[tuple[World, Sequence[Key], Sequence[int]]]
                    ) -> list[tuple[list[tuple[Key, Key]], list[int | None], list[float], int]]:
    """Per (world, keys, single rows) with no route and no single change giving one: every
    pair (``itertools.combinations`` order), where its cost is (``World.pair_maps``), the
    route cost of each pair map searched, and how many searches were made (simple worlds in
    one ``replan_many`` call, which also searches the world's own map again; the others in
    one ``route_costs`` call)."""
    out: list[tuple[list[tuple[Key, Key]], list[int | None], list[float], int]] = (
        [([], [], [], 0)] * len(jobs))
    simple = [k for k, (w, _ks, _r) in enumerate(jobs) if w.simple]
    if simple:
        problems, found = [], []
        for k in simple:
            w, ks, r = jobs[k]
            changes, combos, where = w.pair_changes(ks, r, no_route=True)
            problems.append((w.world_map(), w.env.start, w.env.goal, changes))
            found.append((combos, where))
        for k, (_c0, replanned), (combos, where) in zip(
                simple, _engine().replan_many(problems, 4), found, strict=True):
            out[k] = (combos, where, list(replanned), 1 + len(replanned))
    other = [k for k, (w, _ks, _r) in enumerate(jobs) if not w.simple]
    if other:
        built = [jobs[k][0].pair_maps(jobs[k][1], jobs[k][2], no_route=True) for k in other]
        searched = _route_costs([(jobs[k][0], maps) for k, (maps, _c, _w) in zip(
            other, built, strict=True)])
        for k, (_maps, combos, where), costs in zip(other, built, searched, strict=True):
            out[k] = (combos, where, costs, len(costs))
    return out


def oracle_many(envs: Sequence[BenchEnv], profile: BenchProfile, *, pairs: bool = True
                ) -> list[OracleTruth]:
    """:func:`oracle` for many environments: the single changes of all of them replanned in
    one engine call, then the pairs of those that need them in one more."""
    worlds = [World(env, profile) for env in envs]
    keys, built = _searched_singles(worlds)
    searched = [found for found, _rows in built]
    singles = [[found[0], *(found[r] for r in rows)] for found, rows in built]
    needs = [pairs and math.isinf(c[0]) and not any(map(math.isfinite, c[1:]))
             for c in singles]
    pair_jobs = _searched_pairs([(w, ks, rows) for w, ks, (_f, rows), need
                                 in zip(worlds, keys, built, needs, strict=True) if need])
    pair_searched = iter([searches for _c, _where, _own, searches in pair_jobs])
    pair_values = iter([
        [math.inf if at is None else own[at] if at >= 0 else found[-1 - at] for at in where]
        for (_c, where, own, _n), found in zip(
            pair_jobs, [s for s, need in zip(searched, needs, strict=True) if need],
            strict=True)
    ])
    combos = iter([c for c, _where, _own, _n in pair_jobs])
    out = []
    for ks, (base, *costs), need, found in zip(keys, singles, needs, searched, strict=True):
        single = dict(zip(ks, costs, strict=True))
        finite = [c for c in costs if c != math.inf]
        best = min(finite) if finite else math.inf
        gt: frozenset[Key] = _NO_KEYS
        if improves(best, base):  # _ties(single, best), over the list
            tie = best + REL_TOL * max(1.0, abs(best))
            gt = frozenset([k for k, c in zip(ks, costs, strict=True) if c <= tie])
        cs: list[tuple[Key, Key]] = next(combos) if need else []
        values: list[float] = next(pair_values) if need else []
        best_pair = min((v for v in values if math.isfinite(v)), default=math.inf)
        bound = best_pair + REL_TOL * max(1.0, abs(best_pair))
        pair_gt = frozenset(frozenset(c) for c, v in zip(cs, values, strict=True)
                            if v <= bound) if math.isfinite(best_pair) else frozenset()
        out.append(OracleTruth(
            base_cost=float(base),
            single_costs=single,
            singles=gt,
            best_single_cost=float(best),
            pairs=pair_gt,
            best_pair_cost=float(best_pair),
            pairs_checked=len(cs),
            replans=len(found) + (next(pair_searched) if need else 0),
            pair_table=(tuple(cs), tuple(values)),
        ))
    return out


def pair_cost(env: BenchEnv, profile: BenchProfile, keys: Iterable[Key],
              truth: OracleTruth | None = None) -> float:
    """Route cost with every change in ``keys`` applied together (a fresh replan, or the
    replan ``truth`` already made of this pair)."""
    chosen = tuple(keys)
    if truth is not None and len(chosen) == 2:
        hit = truth.pair_cost_of(*chosen)
        if hit is not None:
            return hit
    return World(env, profile).route(chosen)
