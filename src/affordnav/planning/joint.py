"""Minimal joint intervention sets: the fewest changes that give the robot a (better) route.

A :class:`JointProblem` is a base cost map, a start and a goal, the *objects* whose cells may
change, and the admissible interventions h(x, a) on them. An object's cells all cost what its
cost table gives for the set of its affordances that are fulfilled; a cell shared by several
objects costs the most expensive of them (as in ``affordnav.reasoning.costs``). Tables are per
object, not per intervention, because neither combination nor overlap is a per-intervention effect:
a cabinet that must be moved *and* opened, or two hard objects on one cell, change nothing
one at a time.

Objectives (bound ``k`` on the set size), ties in cost and effort compared with
:func:`close_or_below`:

- C0 = ∞ (*restore*): the smallest set with a finite route cost; then the lowest cost, the
  lowest total effort, and the first in natural order of (object id, affordance).
- C0 < ∞ (*improve*): the lowest cost reachable with at most ``k`` changes, if it beats C0;
  then the smallest set reaching it, the lowest effort, natural order.

Two exact solvers: :func:`exhaustive` replans every subset; :func:`layered` is one best-first
search over (cell, spent interventions). :func:`solve` uses the layered search whenever its
proof applies (monotone cost tables, see docs/joint.md) and falls back to exhaustive otherwise.
"""

from __future__ import annotations

import enum
import heapq
import itertools
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from affordnav import arguments
from affordnav.errors import ArgumentError
from affordnav.planning.grid import FloatArray, GridGraph, as_cost_array, check_cell, steps
from affordnav.scene.ids import natural_key
from affordnav.scene.model import Cell

DEFAULT_MAX_CHANGES = 3
#: sets the exhaustive reference may replan (as ``--samples`` bounds the worlds evaluated):
#: each is one route search, and ``sum C(n, i)`` for i <= k grows as n^k (24 changes and
#: ``--max-changes 1000`` meant 2^24 replans, still running after 120 s)
MAX_EXHAUSTIVE_SETS = 100_000
REL_TOL = 1e-9
"""Costs (and efforts) this close count as equal: sums of √2 steps differ in the last bits."""

Method = Literal["auto", "layered", "exhaustive"]
METHODS: tuple[Method, ...] = ("auto", "layered", "exhaustive")


def close_or_below(value: float, best: float) -> bool:
    """Whether ``value`` ties with or beats ``best`` within :data:`REL_TOL`."""
    if math.isinf(best):
        return True
    return value <= best + REL_TOL * max(1.0, abs(best))


def beats(value: float, reference: float) -> bool:
    """Whether ``value`` is lower than ``reference`` by more than the tie tolerance."""
    if math.isinf(value):
        return False
    if math.isinf(reference):
        return True
    return value < reference - REL_TOL * max(1.0, abs(reference))


@dataclass(frozen=True)
class JointObject:
    """An object's cells and its cell cost for every subset of its candidate affordances.

    ``costs[frozenset()]`` is the object's current cost; ``affordances`` are the affordances
    that interventions may fulfil (the union of the table's keys).
    """

    id: str
    cells: tuple[Cell, ...]
    costs: Mapping[frozenset[str], float]

    @property
    def affordances(self) -> frozenset[str]:
        return frozenset().union(*self.costs)

    @property
    def current(self) -> float:
        return self.costs[frozenset()]

    def monotone(self) -> bool:
        """Whether fulfilling more affordances never raises the cost; the layered proof needs it."""
        return all(
            self.costs[big] <= self.costs[small]
            for small in self.costs
            for big in self.costs
            if small < big
        )


@dataclass(frozen=True)
class Intervention:
    """One hypothetical change h(x, a) and what it costs the helper to make."""

    object_id: str
    affordance: str
    effort: float

    @property
    def order_key(self) -> tuple[object, ...]:
        """Natural order of (object id, affordance); the raw id breaks ``a_2``/``a_02`` ties."""
        return (natural_key(self.object_id), self.object_id, self.affordance)


class Objective(enum.Enum):
    RESTORE = "restore"
    """No route now: fewest changes to get one."""
    IMPROVE = "improve"
    """A route now: the cheapest route within ``k`` changes, by the fewest changes."""


@dataclass(frozen=True)
class JointResult:
    """The chosen set (``()`` if no set of at most ``k`` changes helps) and its effect."""

    objective: Objective
    members: tuple[Intervention, ...]
    baseline_cost: float
    cost: float
    """The route cost with ``members`` applied (the baseline when there are none)."""
    effort: float
    max_changes: int
    method: Literal["layered", "exhaustive"]
    work: int = field(default=0, compare=False)
    """Replans (exhaustive) or search states expanded (layered): a size, not a time."""

    @property
    def found(self) -> bool:
        return bool(self.members)

    @property
    def restores_feasibility(self) -> bool:
        return math.isinf(self.baseline_cost) and not math.isinf(self.cost)


class JointProblem:
    """A cost map, a route to plan and the interventions that may change it (validated)."""

    def __init__(
        self,
        costs: ArrayLike,
        start: Cell,
        goal: Cell,
        objects: Sequence[JointObject],
        interventions: Sequence[Intervention],
        connectivity: int = 4,
    ) -> None:
        steps(connectivity)
        self.costs = as_cost_array(costs)
        shape = self.costs.shape
        self.start = check_cell(start, shape)
        self.goal = check_cell(goal, shape)
        self.connectivity = connectivity
        self.objects = tuple(objects)
        self.by_id = {o.id: o for o in self.objects}
        if len(self.by_id) != len(self.objects):
            raise ValueError("two joint objects share an id")
        self.interventions = tuple(sorted(interventions, key=lambda i: i.order_key))
        keys = [(i.object_id, i.affordance) for i in self.interventions]
        if len(set(keys)) != len(keys):
            raise ValueError("an intervention is listed twice")
        self.occupants: dict[Cell, list[str]] = {}
        for obj in self.objects:
            self._check_object(obj)
            for cell in obj.cells:
                self.occupants.setdefault(check_cell(cell, shape), []).append(obj.id)
        for cell, ids in self.occupants.items():
            x, y = cell
            if max(self.by_id[i].current for i in ids) != self.costs[y, x]:
                raise ValueError(f"cell {cell} does not cost what its occupants {ids} cost now")
        for i in self.interventions:
            owner = self.by_id.get(i.object_id)
            if owner is None or i.affordance not in owner.affordances:
                raise ValueError(f"no cost table entry for {i.affordance!r} of {i.object_id!r}")
            if not (math.isfinite(i.effort) and i.effort >= 0):
                raise ValueError(f"effort of {i.object_id}/{i.affordance} must be finite and >= 0")

    @staticmethod
    def _check_object(obj: JointObject) -> None:
        if len(set(obj.cells)) != len(obj.cells):
            raise ValueError(f"object {obj.id!r} lists a cell twice")
        affs = sorted(obj.affordances)
        for r in range(len(affs) + 1):
            for subset in itertools.combinations(affs, r):
                cost = obj.costs.get(frozenset(subset))
                if cost is None:
                    raise ValueError(f"object {obj.id!r} has no cost for {sorted(subset)}")
                if math.isnan(cost) or cost <= 0:
                    raise ValueError(f"object {obj.id!r}: costs must be > 0 (inf = impassable)")

    @property
    def monotone(self) -> bool:
        """Whether every cost table is non-increasing as affordances get fulfilled."""
        return all(o.monotone() for o in self.objects)

    def costs_under(self, chosen: Iterable[Intervention]) -> FloatArray:
        """The cost map with the interventions ``chosen`` made."""
        fulfilled: dict[str, set[str]] = {}
        for i in chosen:
            fulfilled.setdefault(i.object_id, set()).add(i.affordance)
        out = np.array(self.costs, copy=True)
        touched = {c for oid in fulfilled for c in self.by_id[oid].cells}
        for x, y in touched:
            out[y, x] = max(
                self.by_id[oid].costs[frozenset(fulfilled.get(oid, ()))]
                for oid in self.occupants[(x, y)]
            )
        return out

    def baseline(self) -> float:
        return GridGraph(self.costs, self.connectivity).cost(self.start, self.goal)


# -- choosing among evaluated sets -----------------------------------------------------------


@dataclass(frozen=True)
class _Evaluated:
    members: tuple[Intervention, ...]
    cost: float
    effort: float


def _least(items: list[_Evaluated], key: str) -> list[_Evaluated]:
    best = min(getattr(e, key) for e in items)
    return [e for e in items if close_or_below(getattr(e, key), best)]


def set_key(members: Iterable[Intervention]) -> tuple[tuple[object, ...], ...]:
    """The natural-order key of a *set*: its members' order keys, sorted.

    Sorted here, not by the caller, so the key depends on the set alone and never on the
    order its members were collected in (a frozenset iterates in hash order).
    """
    return tuple(sorted(m.order_key for m in members))


def select(evaluated: Iterable[_Evaluated], objective: Objective) -> _Evaluated | None:
    """The preferred set under ``objective`` (both solvers choose with this one function).

    The choice depends only on each item's set of members, cost and effort, not on the order
    of ``evaluated`` or of the members within an item.
    """
    items = list(evaluated)
    if not items:
        return None
    if objective is Objective.RESTORE:
        size = min(len(e.members) for e in items)
        items = _least([e for e in items if len(e.members) == size], "cost")
    else:
        items = _least(items, "cost")
        size = min(len(e.members) for e in items)
        items = [e for e in items if len(e.members) == size]
    items = _least(items, "effort")
    return min(items, key=lambda e: set_key(e.members))


def _result(
    problem: JointProblem, c0: float, k: int, best: _Evaluated | None, method: str, work: int
) -> JointResult:
    objective = Objective.RESTORE if math.isinf(c0) else Objective.IMPROVE
    if best is None:
        return JointResult(objective, (), c0, c0, 0.0, k, method, work)  # type: ignore[arg-type]
    members = tuple(sorted(best.members, key=lambda m: m.order_key))
    # the reported cost is a replan, so both solvers report the same number for the same set
    cost = GridGraph(problem.costs_under(members), problem.connectivity).cost(
        problem.start, problem.goal
    )
    effort = math.fsum(m.effort for m in members)
    return JointResult(objective, members, c0, cost, effort, k, method, work)  # type: ignore[arg-type]


def _check_k(max_changes: int) -> int:
    return arguments.integer("max_changes", max_changes, 1)


# -- exhaustive reference ----------------------------------------------------------------------


def exhaustive(problem: JointProblem, max_changes: int = DEFAULT_MAX_CHANGES) -> JointResult:
    """Replan every subset of at most ``max_changes`` interventions (the reference).

    Under *restore*, sizes are tried in increasing order and larger sizes are skipped once a
    size restores a route: no larger set can be preferred.
    """
    k = _check_k(max_changes)
    c0 = problem.baseline()
    restore = math.isinf(c0)
    found: list[_Evaluated] = []
    work = 0
    n = len(problem.interventions)
    for size in range(1, min(k, n) + 1):
        if work + math.comb(n, size) > MAX_EXHAUSTIVE_SETS:
            raise TooManySets(work, n, size, problem.monotone)
        for combo in itertools.combinations(problem.interventions, size):
            evaluated = _replanned(problem, combo)
            work += 1
            if beats(evaluated.cost, c0):
                found.append(evaluated)
        if restore and found:
            break
    objective = Objective.RESTORE if restore else Objective.IMPROVE
    return _result(problem, c0, k, select(found, objective), "exhaustive", work)


def _count(n: int) -> str:
    text = str(n)
    return text if len(text) <= 24 else f"a number of {len(text)} digits"


class TooManySets(ArgumentError):
    """The exhaustive search would replan more than :data:`MAX_EXHAUSTIVE_SETS` sets: after
    ``done`` smaller ones, the ``changes`` interventions give too many sets of ``size``.

    The message names the API's parameters (``max_changes``, ``method='layered'``, the latter
    only where the layered search is exact); the command line words the same refusal with its
    options through :meth:`reason_naming`.
    """

    def __init__(self, done: int, changes: int, size: int, monotone: bool) -> None:
        self.done, self.changes, self.size, self.monotone = done, changes, size, monotone
        super().__init__("max_changes", self.reason_naming("max_changes", "method='layered'"))

    def reason_naming(self, budget: str, layered: str) -> str:
        """The reason, with ``budget`` naming the bound on the set and ``layered`` the way to
        choose the layered search."""
        sets = _count(math.comb(self.changes, self.size))
        return (f"the exhaustive search would replan more than {MAX_EXHAUSTIVE_SETS} sets: "
                f"after {self.done} smaller ones, the {self.changes} changes give {sets} sets "
                f"of {self.size}; lower {budget}" + (f" or use {layered}" if self.monotone else ""))

    def __reduce__(self) -> tuple[type[TooManySets], tuple[int, int, int, bool]]:  # type: ignore[override]
        return (type(self), (self.done, self.changes, self.size, self.monotone))


# -- layered best-first search ---------------------------------------------------------------


def _subsets(items: Sequence[int], room: int) -> Iterator[tuple[int, ...]]:
    for r in range(min(room, len(items)) + 1):
        yield from itertools.combinations(items, r)


class _Layered:
    """Best-first search over states (cell, spent interventions); see docs/joint.md."""

    def __init__(self, problem: JointProblem, k: int, c0: float) -> None:
        self.p = problem
        self.k = k
        self.c0 = c0
        self.restore = math.isinf(c0)
        h, w = problem.costs.shape
        self.w = w
        self.h = h
        self.base: list[float] = problem.costs.ravel().tolist()
        ivs = problem.interventions
        by_obj: dict[str, list[int]] = {}
        for n, iv in enumerate(ivs):
            obj = problem.by_id[iv.object_id]
            # a set of fewest changes only spends on objects that are impassable now: a change
            # to a passable object never decides whether a route exists (docs/joint.md, Lemma 1)
            if self.restore and math.isfinite(obj.current):
                continue
            by_obj.setdefault(iv.object_id, []).append(n)
        self.eligible = tuple(n for ns in by_obj.values() for n in ns)
        self.effort = [iv.effort for iv in ivs]
        self.aff = [iv.affordance for iv in ivs]
        # per covered cell: its occupants as (member indices, table keyed by member indices)
        self.occ: dict[int, list[tuple[frozenset[int], dict[frozenset[int], float]]]] = {}
        self.members_at: dict[int, tuple[int, ...]] = {}
        tables: dict[str, tuple[frozenset[int], dict[frozenset[int], float]]] = {}
        for obj in problem.objects:
            mine = by_obj.get(obj.id, [])
            table = {
                frozenset(sub): obj.costs[frozenset(self.aff[n] for n in sub)]
                for sub in _subsets(mine, len(mine))
            }
            tables[obj.id] = (frozenset(mine), table)
        for cell, ids in problem.occupants.items():
            v = cell[1] * w + cell[0]
            self.occ[v] = [tables[i] for i in ids]
            self.members_at[v] = tuple(sorted({n for i in ids for n in by_obj.get(i, [])}))
        optimistic = problem.costs_under(ivs[n] for n in self.eligible)
        to_goal = GridGraph(optimistic, problem.connectivity).distances_to(problem.goal)
        self.h_goal: list[float] = to_goal.ravel().tolist()
        self.moves = [(s.dx, s.dy, s.factor) for s in steps(problem.connectivity)]

    def cost(self, v: int, spent: frozenset[int]) -> float:
        occ = self.occ.get(v)
        if occ is None:
            return self.base[v]
        return max(table[spent & mine] for mine, table in occ)

    def key(self, size: int, cost: float, effort: float, v: int) -> tuple[float, ...]:
        f = cost + self.h_goal[v]
        return (size, f, effort) if self.restore else (f, size, effort)

    def run(self) -> tuple[list[_Evaluated], int]:
        p, w = self.p, self.w
        start = p.start[1] * w + p.start[0]
        goal = p.goal[1] * w + p.goal[0]
        settled: dict[int, list[tuple[frozenset[int], float]]] = {}
        empty: frozenset[int] = frozenset()
        heap: list[tuple[tuple[float, ...], int, int, frozenset[int], float, float]] = []
        counter = itertools.count()
        if math.isfinite(self.h_goal[start]):
            heap.append((self.key(0, 0.0, 0.0, start), next(counter), start, empty, 0.0, 0.0))
        goals: list[_Evaluated] = []
        bound: tuple[float, ...] | None = None
        work = 0
        while heap:
            key, _, v, spent, cost, effort = heapq.heappop(heap)
            if bound is not None and not self._within(key, bound):
                break
            labels = settled.setdefault(v, [])
            if any(c <= cost and s <= spent for s, c in labels):
                continue
            labels.append((spent, cost))
            work += 1
            if v == goal:
                if self.restore or beats(cost, self.c0):
                    if bound is None:
                        bound = key
                    members = tuple(p.interventions[n] for n in sorted(spent))
                    goals.append(_Evaluated(members, cost, effort))
                continue
            self._expand(v, spent, cost, effort, heap, counter)
        return goals, work

    def _within(self, key: tuple[float, ...], bound: tuple[float, ...]) -> bool:
        """Whether a popped key may still tie with the first goal reached (same size first)."""
        if self.restore:
            return key[0] == bound[0] and close_or_below(key[1], bound[1])
        return close_or_below(key[0], bound[0])

    def _expand(
        self,
        v: int,
        spent: frozenset[int],
        cost: float,
        effort: float,
        heap: list[tuple[tuple[float, ...], int, int, frozenset[int], float, float]],
        counter: Iterator[int],
    ) -> None:
        w, h = self.w, self.h
        y, x = divmod(v, w)
        room = self.k - len(spent)
        for dx, dy, factor in self.moves:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < w and 0 <= ny < h):
                continue
            u = ny * w + nx
            if math.isinf(self.h_goal[u]):
                continue
            corners = [ny * w + x, y * w + nx] if dx and dy else []
            blocked = [c for c in corners if math.isinf(self.cost(c, spent))]
            if any(c not in self.occ for c in blocked):
                continue  # a wall or fixed obstacle at the corner: no spend can open it
            # spend on what is entered, and on a corner only when it would block the step
            free: set[int] = set(self.members_at.get(u, ()))
            for c in blocked:
                free.update(self.members_at.get(c, ()))
            free.difference_update(spent)
            for extra in _subsets(sorted(free), room):
                now = spent.union(extra) if extra else spent
                step = self.cost(u, now)
                if math.isinf(step) or any(math.isinf(self.cost(c, now)) for c in blocked):
                    continue
                new_cost = cost + step * factor
                if not self.restore and not beats(new_cost + self.h_goal[u], self.c0):
                    continue  # no route through here can beat the baseline
                new_effort = effort + math.fsum(self.effort[n] for n in extra)
                heapq.heappush(
                    heap,
                    (
                        self.key(len(now), new_cost, new_effort, u),
                        next(counter),
                        u,
                        now,
                        new_cost,
                        new_effort,
                    ),
                )


def layered(problem: JointProblem, max_changes: int = DEFAULT_MAX_CHANGES) -> JointResult:
    """One best-first search over (cell, spent interventions): exact for monotone cost tables.

    Raises ``ValueError`` if some table is not monotone (use :func:`solve` to fall back).
    """
    k = _check_k(max_changes)
    if not problem.monotone:
        raise ValueError("the layered search needs monotone cost tables; use exhaustive()")
    c0 = problem.baseline()
    goals, work = _Layered(problem, k, c0).run()
    if len(goals) > 1:
        # choose among tied sets on the numbers the reference computes: a replanned cost and
        # a fsum of efforts, not the search's path sums (they may differ in the last bits)
        goals = [_replanned(problem, g.members) for g in goals]
    objective = Objective.RESTORE if math.isinf(c0) else Objective.IMPROVE
    return _result(problem, c0, k, select(goals, objective), "layered", work)


def _replanned(problem: JointProblem, members: tuple[Intervention, ...]) -> _Evaluated:
    """The set with its replanned route cost and its ``fsum`` effort (the reference's numbers)."""
    graph = GridGraph(problem.costs_under(members), problem.connectivity)
    cost = graph.cost(problem.start, problem.goal)
    return _Evaluated(members, cost, math.fsum(m.effort for m in members))


def solve(
    problem: JointProblem, max_changes: int = DEFAULT_MAX_CHANGES, method: Method = "auto"
) -> JointResult:
    """The preferred set; ``auto`` takes the layered search whenever its proof applies."""
    arguments.choice("method", method, METHODS)
    if method == "exhaustive" or (method == "auto" and not problem.monotone):
        return exhaustive(problem, max_changes)
    return layered(problem, max_changes)


__all__ = [
    "DEFAULT_MAX_CHANGES",
    "Intervention",
    "JointObject",
    "JointProblem",
    "JointResult",
    "Method",
    "Objective",
    "exhaustive",
    "layered",
    "select",
    "set_key",
    "solve",
]
