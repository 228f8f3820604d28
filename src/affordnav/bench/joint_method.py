"""The method's joint explanation of an environment: the preferred set of at most two changes.

Used only where no single change restores a route (judged by the oracle). The problem is the
one ``affordnav.planning.joint`` defines (docs/joint.md): the method's own cost map
(``paper.cost_array``) and, per object, the cost the rules conclude for every subset of its
admissible interventions fulfilled (``BenchProfile.object_cost``). The objective is
``planning.joint``'s with k = 2 — C0 = ∞: the fewest changes giving a route, then the lowest
cost, the lowest total effort, the first set in natural order; C0 < ∞: the lowest cost, then
the fewest changes, effort, order — with its tie tolerance (``close_or_below``).

:func:`joint_proposals` solves it exhaustively for many environments at once: every set of
one or two interventions becomes one change of the counterfactual evaluator, and all sets of
all environments are costed in one ``evaluate_many`` call of the planning engine (on these
maps a layered search in Python costs more than the whole batch). :func:`solved_proposal`
asks ``planning.joint.solve`` instead; the two agree (tests/test_bench_affordnav.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from affordnav.bench.frozen_init import fast_init
from affordnav.bench.methods import planning_engine
from affordnav.bench.pairs import own_or_both
from affordnav.bench.paper import BenchEnv, BenchObject, Cell, cost_array
from affordnav.bench.profiles import BenchProfile
from affordnav.bench.records import Reasoning
from affordnav.planning.joint import (
    Intervention,
    JointObject,
    JointProblem,
    beats,
    close_or_below,
    set_key,
    solve,
)

Key = tuple[str, str]
MAX_CHANGES = 2
_NONE: frozenset[str] = frozenset()


@fast_init
@dataclass(frozen=True)
class _Costed:
    members: tuple[Intervention, ...]
    cost: float
    effort: float


def _tables(env: BenchEnv, profile: BenchProfile
            ) -> list[tuple[BenchObject, tuple[str, ...], Mapping[frozenset[str], float]]]:
    """Per object: its admissible interventions and its cell cost for each subset fulfilled."""
    subset_costs = profile.subset_costs
    return [(obj, *subset_costs(obj)) for obj in env.objects]


def joint_problem(env: BenchEnv, profile: BenchProfile) -> JointProblem:
    """The environment as a ``planning.joint`` problem."""
    objects: list[JointObject] = []
    interventions: list[Intervention] = []
    for obj, affs, table in _tables(env, profile):
        objects.append(JointObject(obj.object_id, obj.footprint, table))
        interventions += [
            Intervention(obj.object_id, a, profile.effort(obj.type_name, a)) for a in affs
        ]
    return JointProblem(cost_array(env, profile), env.start, env.goal, objects, interventions)


def solved_proposal(env: BenchEnv, profile: BenchProfile) -> tuple[Key, ...]:
    """The preferred set as ``planning.joint.solve`` finds it (``()`` if none helps)."""
    result = solve(joint_problem(env, profile), max_changes=MAX_CHANGES)
    return tuple((m.object_id, m.affordance) for m in result.members)


def joint_proposal(env: BenchEnv, profile: BenchProfile) -> tuple[Key, ...]:
    """The method's preferred set of at most two changes (``()`` if none helps)."""
    return joint_proposals((env,), profile)[0]


Spec = tuple[tuple[Cell, ...], tuple[float, ...]]
Chosen = tuple[tuple[int, Intervention], ...]
"""A set of interventions, each with the index of its object."""


_INTERVENTIONS: dict[tuple[str, str, float], Intervention] = {}


def _intervention(object_id: str, affordance: str, effort: float) -> Intervention:
    """``Intervention(object_id, affordance, effort)``, one shared instance per value (an
    immutable value: the clutter levels and noisy copies of a seed repeat the same ones)."""
    key = (object_id, affordance, effort)
    hit = _INTERVENTIONS.get(key)
    if hit is None:
        if len(_INTERVENTIONS) > 4096:  # varied maps: many ids
            _INTERVENTIONS.clear()
        hit = _INTERVENTIONS[key] = Intervention(object_id, affordance, effort)
    return hit


class _Sets:
    """An environment's interventions, and the cost-map change of any set of them."""

    def __init__(self, env: BenchEnv, profile: BenchProfile) -> None:
        self.tables = _tables(env, profile)
        interventions_of = profile.interventions_of
        self.singles = [(i, _intervention(obj.object_id, a, effort))
                        for i, obj in enumerate(env.objects)
                        for a, _cost, effort in interventions_of(obj)]
        cells = {obj.cell for obj in env.objects}
        #: every object one cell of its own: a change is its objects' cells and new costs
        self.simple = len(cells) == len(env.objects) and all(
            not obj.cells for obj in env.objects)
        self._owners: dict[Cell, list[int]] | None = None

    @property
    def owners(self) -> dict[Cell, list[int]]:
        """Per cell, the objects covering it (made on first use)."""
        if self._owners is None:
            self._owners = {}
            for i, (obj, _affs, _table) in enumerate(self.tables):
                for cell in obj.footprint:
                    self._owners.setdefault(cell, []).append(i)
        return self._owners

    @property
    def noop(self) -> list[bool]:
        """Per single intervention: does it leave the cost map as it is?"""
        if self.simple:
            tables = self.tables
            return [tables[i][2][frozenset((m.affordance,))] == tables[i][2][_NONE]
                    for i, m in self.singles]
        return [self._noop((s,)) for s in self.singles]

    @property
    def opens(self) -> list[bool]:
        """Per single intervention: does it make an impassable cell passable?"""
        if self.simple:
            tables = self.tables
            return [math.isfinite(tables[i][2][frozenset((m.affordance,))])
                    and math.isinf(tables[i][2][_NONE]) for i, m in self.singles]
        return [self._opens((s,)) for s in self.singles]

    def _opens(self, chosen: Chosen) -> bool:
        cells, new = self.change(chosen)
        tables, owners = self.tables, self.owners
        return any(
            math.isfinite(v) and math.isinf(max(tables[j][2][_NONE] for j in owners[c]))
            for c, v in zip(cells, new, strict=True))

    def _noop(self, chosen: Chosen) -> bool:
        cells, new = self.change(chosen)
        tables, owners = self.tables, self.owners
        return all(
            v == max(tables[j][2][_NONE] for j in owners[c])
            for c, v in zip(cells, new, strict=True))

    def pairs(self, no_route: bool = False) -> list[Chosen]:
        """The pairs worth costing: a change that leaves the map as it is, joined to one on
        another object, gives that one's map — its cost and fewer changes (so ``planning.joint``
        never prefers the pair). With ``no_route`` (no route, and no single change gives one),
        a pair on two objects gives a route only if both changes make a cell passable."""
        skip = self.noop if not no_route else [not o for o in self.opens]
        singles = self.singles
        kept = [x for x, s in enumerate(skip) if not s]
        # an object's interventions are consecutive in ``singles``
        return [(singles[x], singles[y])
                for x, y in own_or_both([i for i, _s in singles], kept)]

    def pair_changes(self, pairs: Sequence[tuple[tuple[int, Intervention], ...]]
                     ) -> list[Spec]:
        """``change`` of each pair of interventions."""
        if not self.simple:
            return [self.change(c) for c in pairs]
        tables = self.tables
        out: list[Spec] = []
        for (i, a), (j, b) in pairs:
            if i == j:
                out.append(((tables[i][0].cell,),
                            (tables[i][2][frozenset((a.affordance, b.affordance))],)))
            else:
                out.append(((tables[i][0].cell, tables[j][0].cell),
                            (tables[i][2][frozenset((a.affordance,))],
                             tables[j][2][frozenset((b.affordance,))])))
        return out

    def change(self, chosen: Sequence[tuple[int, Intervention]]) -> Spec:
        done: dict[int, set[str]] = {}
        for i, m in chosen:
            done.setdefault(i, set()).add(m.affordance)
        tables = self.tables
        if self.simple:
            return (tuple(tables[i][0].cell for i in done),
                    tuple(tables[i][2][frozenset(affs)] for i, affs in done.items()))
        cells = tuple(dict.fromkeys(c for i in done for c in tables[i][0].footprint))
        return cells, tuple(
            max(tables[j][2][frozenset(done.get(j, ()))] for j in self.owners[c]) for c in cells)


def _least(items: list[_Costed], key: str) -> list[_Costed]:
    best = min(getattr(e, key) for e in items)
    return [e for e in items if close_or_below(getattr(e, key), best)]


def _select(costed: list[_Costed], c0: float) -> tuple[Intervention, ...]:
    """``planning.joint``'s choice among the sets that beat C0 (exhaustive, k = 2)."""
    found = [e for e in costed if beats(e.cost, c0)]
    if not found:
        return ()
    if math.isinf(c0):  # restore: the fewest changes first
        size = min(len(e.members) for e in found)
        items = _least([e for e in found if len(e.members) == size], "cost")
    else:
        items = _least(found, "cost")
        size = min(len(e.members) for e in items)
        items = [e for e in items if len(e.members) == size]
    items = _least(items, "effort")
    best = min(items, key=lambda e: set_key(e.members))
    return tuple(sorted(best.members, key=lambda m: m.order_key))


def joint_proposals(envs: Sequence[BenchEnv], profile: BenchProfile,
                    reasonings: Sequence[Reasoning] | None = None,
                    cost_maps: Sequence[npt.NDArray[np.float64]] | None = None,
                    ) -> list[tuple[Key, ...]]:
    """The method's preferred set for each environment; the sets to cost of every
    environment go to one call of the planning engine.

    With ``reasonings`` (the method's :func:`~affordnav.bench.methods.reason` of each
    environment), C0 and the single changes' costs are taken from them, and pairs are costed
    only where they can be preferred (no single change restores a route, or C0 is finite).
    ``cost_maps`` are the environments' ``cost_array`` maps, if already built.
    """
    maps = cost_maps if cost_maps is not None else [cost_array(e, profile) for e in envs]
    sets = [_Sets(env, profile) for env in envs]
    todo: list[list[Chosen]] = []
    known: list[tuple[float, list[Chosen], list[float]] | None] = []
    for k, env_sets in enumerate(sets):
        if reasonings is None:
            known.append(None)
            singles: list[Chosen] = [(s,) for s in env_sets.singles]
            todo.append(singles + env_sets.pairs())  # singles first
            continue
        r = reasonings[k]
        by_key = r.by_key()
        single_costs = [by_key[(m.object_id, m.affordance)].hypothetical_cost
                        for _i, m in env_sets.singles]
        stuck = math.isinf(r.base_cost)
        restored = stuck and any(map(math.isfinite, single_costs))
        known.append((r.base_cost, [(s,) for s in env_sets.singles], single_costs))
        todo.append([] if restored else env_sets.pairs(no_route=stuck))
    planned = planning_engine().evaluate_many(
        [(costs, env.start, env.goal,
          [s.change(c) for c in chosen if len(c) == 1]
          + s.pair_changes([c for c in chosen if len(c) == 2]))
         for env, costs, s, chosen in zip(envs, maps, sets, todo, strict=True)], 4)
    out: list[tuple[Key, ...]] = []
    for given, chosen, (c0, costs) in zip(known, todo, planned, strict=True):
        every, every_cost = list(chosen), list(costs)
        if given is not None:
            c0, singles, single_costs = given
            every, every_cost = singles + every, single_costs + every_cost
        costed = [_Costed(tuple(m for _i, m in ms), float(c),
                          math.fsum(m.effort for _i, m in ms))
                  for ms, c in zip(every, every_cost, strict=True) if beats(float(c), c0)]
        best = _select(costed, float(c0))
        out.append(tuple((m.object_id, m.affordance) for m in best))
    return out
