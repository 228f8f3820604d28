"""The paper's procedural world: a two-corridor library, shortcut blockers and distractors.

This reproduces the reference generator draw for draw, so that seed ``s`` gives the same
objects in the same cells as in the published results. Two details matter for that:

- the free cells are the Python set ``set(direct) | set(detour)`` of *(row, col)* tuples,
  built in exactly that way; the order in which this set iterates decides which cells
  ``random.sample`` returns. We build it on (row, col) and only then convert each cell to
  affordnav's ``(x, y) = (col, row)``, keeping the order.
- every random call happens in the reference's order (see ``make_environment``).

Cells in this module's results are ``(x, y)``; cost arrays are ``[y, x]``.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from operator import attrgetter
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from affordnav.bench.frozen_init import fast_init
from affordnav.bench.profiles import BenchProfile

Cell = tuple[int, int]
#: (type, states) → its pattern number (``BenchObject.pattern``)
_PATTERNS: dict[tuple[str, tuple[tuple[str, int], ...]], int] = {}

SIZE = 15
UNRESOLVED_PROBABILITY = 0.35
CLUTTER_SEED_OFFSET = 50000
CLUTTER_SEED_STRIDE = 17
NOISE_SEED_OFFSET = 10000


@fast_init
@dataclass(frozen=True)
class BenchObject:
    """One object: its cell, its affordances in order and their states (0 unmet, 1 met)."""

    object_id: str
    type_name: str
    cell: Cell
    affordances: tuple[str, ...]
    states: Mapping[str, int] = field(hash=False)
    role: str  # "shortcut" or "distractor" (varied maps: "blocker", "door", "distractor")
    #: every cell the object covers when it covers more than ``cell`` (varied maps)
    cells: tuple[Cell, ...] = ()
    #: a number per (type, states in order): what the rules' conclusions about the object
    #: depend on (equal objects, equal patterns; interned once per process, not an input)
    pattern: int = field(init=False, compare=False, repr=False, hash=False)

    @property
    def footprint(self) -> tuple[Cell, ...]:
        """All cells the object covers (``cell`` first)."""
        return self.cells or (self.cell,)

    def __post_init__(self) -> None:
        key = (self.type_name, tuple(self.states.items()))
        self.__dict__["pattern"] = _PATTERNS.setdefault(key, len(_PATTERNS))  # frozen

    def unresolved(self) -> tuple[str, ...]:
        """Affordances whose state is 0, in the object's order."""
        return tuple(a for a in self.affordances if self.states[a] == 0)


@fast_init
@dataclass(frozen=True)
class BenchEnv:
    """One generated environment; ``free_cells`` keeps the reference's set iteration order.

    Maps are ``size × size``; cells not in ``free_cells`` are walls.
    """

    seed: int
    size: int
    start: Cell
    goal: Cell
    direct: tuple[Cell, ...]
    free_cells: tuple[Cell, ...]
    objects: tuple[BenchObject, ...]


def _rc_to_xy(cell: tuple[int, int]) -> Cell:
    row, col = cell
    return (col, row)


def corridors(size: int = SIZE) -> tuple[list[Cell], list[Cell], list[Cell]]:
    """Direct corridor, detour corridor and free cells, as (x, y), in the reference's orders."""
    return tuple(list(part) for part in _corridors(size))  # type: ignore[return-value]


@lru_cache(maxsize=8)
def _corridors(size: int) -> tuple[tuple[Cell, ...], tuple[Cell, ...], tuple[Cell, ...]]:
    """``corridors`` once per size (every environment of a size shares these tuples)."""
    mid = size // 2
    direct_rc = [(mid, c) for c in range(size)]
    detour_rc: list[tuple[int, int]] = []
    detour_rc.extend((r, 0) for r in range(mid, -1, -1))
    detour_rc.extend((0, c) for c in range(1, size))
    detour_rc.extend((r, size - 1) for r in range(1, mid + 1))
    free_rc = set(direct_rc) | set(detour_rc)  # this exact construction fixes the order
    return (
        tuple(_rc_to_xy(c) for c in direct_rc),
        tuple(_rc_to_xy(c) for c in detour_rc),
        tuple(_rc_to_xy(c) for c in free_rc),
    )


def _draw_object(
    rnd: random.Random,
    profile: BenchProfile,
    index: int,
    cell: Cell,
    role: str,
) -> BenchObject:
    """A type, then (distractors only) one ``random()`` per affordance in order."""
    types, type_affordances = profile.draw_tables
    type_name = rnd.choice(types)
    affordances = type_affordances[type_name]
    if role == "shortcut":
        values = (0,) * len(affordances)
    else:
        values = tuple([0 if rnd.random() < UNRESOLVED_PROBABILITY else 1 for _ in affordances])
    states, pattern = _shared_states(type_name, affordances, values)
    return _new_object(_object_id(index), type_name, cell, affordances, states, role, pattern)


#: (type, affordances, states) → the one read-only states mapping and its pattern number
_STATES: dict[tuple[str, tuple[str, ...], tuple[int, ...]], tuple[Mapping[str, int], int]] = {}
_IDS: list[str] = []
#: pattern → the unmet affordances of an object with it (``BenchObject.unresolved``)
_UNMET: dict[int, tuple[str, ...]] = {}


def _shared_states(type_name: str, affordances: tuple[str, ...], values: tuple[int, ...]
                   ) -> tuple[Mapping[str, int], int]:
    """One read-only states mapping per (type, affordances, states), shared by every object
    so drawn, and the pattern number ``BenchObject.__post_init__`` would give it."""
    key = (type_name, affordances, values)
    hit = _STATES.get(key)
    if hit is None:
        states = MappingProxyType(dict(zip(affordances, values, strict=True)))
        pattern = _PATTERNS.setdefault((type_name, tuple(states.items())), len(_PATTERNS))
        hit = _STATES[key] = (states, pattern)
    return hit


def _object_id(index: int) -> str:
    """``f"o{index}"``, made once per index."""
    while len(_IDS) <= index:
        _IDS.append(f"o{len(_IDS)}")
    return _IDS[index]


_object_new = object.__new__


def _new_object(object_id: str, type_name: str, cell: Cell, affordances: tuple[str, ...],
                states: Mapping[str, int], role: str, pattern: int) -> BenchObject:
    """``BenchObject(object_id, type_name, cell, affordances, states, role)`` of a one-cell
    object whose pattern is known: the same instance dictionary, in the same order, without
    the ``__init__`` and ``__post_init__`` calls (≈ 28 000 objects per paper run)."""
    obj: BenchObject = _object_new(BenchObject)
    obj.__dict__.update({"object_id": object_id, "type_name": type_name, "cell": cell,
                         "affordances": affordances, "states": states, "role": role,
                         "cells": (), "pattern": pattern})
    return obj


def make_environment(seed: int, profile: BenchProfile, size: int = SIZE) -> BenchEnv:
    """The base environment of ``seed``: 2–4 shortcut blockers, then 3–6 distractors."""
    rnd = random.Random(seed)
    direct, _detour, free = _corridors(size)
    start, goal = direct[0], direct[-1]
    shortcut_cells = rnd.sample(direct[2:-2], rnd.randint(2, 4))
    objects = [
        _draw_object(rnd, profile, i, cell, "shortcut") for i, cell in enumerate(shortcut_cells)
    ]
    occupied = {start, goal, *shortcut_cells}
    pool = [c for c in free if c not in occupied]
    for cell in rnd.sample(pool, rnd.randint(3, 6)):
        objects.append(_draw_object(rnd, profile, len(objects), cell, "distractor"))
    return BenchEnv(seed, size, start, goal, direct, free, tuple(objects))


def add_clutter(env: BenchEnv, extra: int, profile: BenchProfile,
                pool: Sequence[Cell] | None = None) -> BenchEnv:
    """``extra`` more distractors on unoccupied free cells; draws from Random(50000+s+17·extra).

    ``pool`` is :func:`clutter_pool` of ``env`` if already known (every level shares it)."""
    rnd = random.Random(CLUTTER_SEED_OFFSET + env.seed + CLUTTER_SEED_STRIDE * extra)
    if pool is None:
        pool = clutter_pool(env)
    objects = list(env.objects)
    for cell in rnd.sample(pool, min(extra, len(pool))):
        objects.append(_draw_object(rnd, profile, len(objects), cell, "distractor"))
    return BenchEnv(env.seed, env.size, env.start, env.goal, env.direct, env.free_cells,
                    tuple(objects))


def clutter_pool(env: BenchEnv) -> list[Cell]:
    """The free cells no object, start or goal occupies, in ``free_cells`` order (what
    :func:`add_clutter` samples from)."""
    occupied = {env.start, env.goal, *(o.cell for o in env.objects)}
    return [c for c in env.free_cells if c not in occupied]


def corrupt(env: BenchEnv, miss_rate: float) -> BenchEnv:
    """The incomplete ontology: each *unmet* affordance is dropped with probability ``miss_rate``.

    Draws from ``Random(10000 + s)``; a ``random()`` is drawn only for state-0 affordances. An
    object left with no affordance keeps ``choice`` of its original ones. As in the reference,
    a dropped affordance takes its state with it, so the cost rule sees fewer states: a cabinet
    that was moved but not opened loses "openable" and becomes passable. Where nothing is
    dropped the result is ``env`` itself.
    """
    rnd = random.Random(NOISE_SEED_OFFSET + env.seed)
    draw = rnd.random
    objects = []
    for obj in env.objects:
        unmet = _UNMET.get(obj.pattern)
        if unmet is None:
            unmet = _UNMET[obj.pattern] = obj.unresolved()
        # one random() per unmet affordance, in the object's order
        dropped = [a for a in unmet if draw() < miss_rate] if unmet else None
        if not dropped:  # nothing dropped: the object as it is
            objects.append(obj)
            continue
        kept = [a for a in obj.affordances if a not in dropped]
        if not kept:
            kept = [rnd.choice(obj.affordances)]
            if len(kept) == len(obj.affordances):  # its one affordance, kept after all
                objects.append(obj)
                continue
        affordances = tuple(kept)
        states, pattern = _shared_states(obj.type_name, affordances,
                                         tuple([obj.states[a] for a in kept]))
        objects.append(_new_object(obj.object_id, obj.type_name, obj.cell, affordances, states,
                                   obj.role, pattern) if not obj.cells
                       else replace(obj, affordances=affordances, states=states))
    if all(o is c for o, c in zip(objects, env.objects, strict=True)):
        return env  # nothing dropped: the clean environment itself (its results are known)
    return BenchEnv(env.seed, env.size, env.start, env.goal, env.direct, env.free_cells,
                    tuple(objects))


def cost_array(env: BenchEnv, profile: BenchProfile) -> npt.NDArray[np.float64]:
    """The cost map ``[y, x]``: free cells at the TBox's free-cell cost, object cells by what
    the rules conclude for the object (``profile.object_cost``), walls ∞.

    Start and goal are forced to the free-cell cost, as the reference forces them to 1. A cell
    covered by several objects costs the most expensive of them (as in
    ``affordnav.reasoning.costs``); walls stay walls.
    """
    free_cost = profile.free_cost
    base, _free = free_map(env, free_cost)
    size = env.size
    objects = env.objects
    free = free_set(env)
    cells = list(map(_CELL, objects))
    if one_free_cell_each(objects, cells, free):  # the paper's objects
        costs = base.copy()
        flat = costs.ravel()
        cost_of = profile.cost_of
        for (x, y), obj in zip(cells, objects, strict=True):  # item by item: faster than
            flat[y * size + x] = cost_of(obj)                  # fancy indexing on a dozen
        (sx, sy), (gx, gy) = env.start, env.goal
        flat[sy * size + sx] = flat[gy * size + gx] = free_cost
        return costs
    worst: dict[Cell, float] = {}
    for obj in env.objects:
        c = profile.cost_of(obj)
        for cell in obj.cells or (obj.cell,):
            if cell in free:
                worst[cell] = max(worst[cell], c) if cell in worst else c
    worst[env.start] = worst[env.goal] = free_cost
    costs = base.copy()
    costs.ravel()[[y * size + x for x, y in worst]] = list(worst.values())
    return costs


_CELL = attrgetter("cell")
_CELLS = attrgetter("cells")


def one_free_cell_each(objects: Sequence[BenchObject], cells: Sequence[Cell],
                       free: frozenset[Cell]) -> bool:
    """Whether every object covers one cell (``cells``, the objects' cells in order), free
    and no other object's."""
    return (not any(map(_CELLS, objects)) and free.issuperset(cells)
            and len(set(cells)) == len(cells))


def free_set(env: BenchEnv) -> frozenset[Cell]:
    """The free cells of ``env`` as a set (shared like :func:`free_map`)."""
    key = id(env.free_cells)
    hit = _FREE_SETS.get(key)
    if hit is None or hit[0] is not env.free_cells:
        if len(_FREE_SETS) > 64:
            _FREE_SETS.clear()
        hit = _FREE_SETS[key] = (env.free_cells, frozenset(env.free_cells))
    return hit[1]


_FREE_SETS: dict[int, tuple[tuple[Cell, ...], frozenset[Cell]]] = {}


_FREE_MAPS: dict[tuple[int, int, float], tuple[tuple[Cell, ...], npt.NDArray[np.float64],
                                               npt.NDArray[np.bool_]]] = {}


def free_map(
    env: BenchEnv, free_cost: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """The map without objects (free cells at ``free_cost``, walls ∞) and the free mask, both
    read-only and shared by every environment with the same free-cell tuple (the paper's
    environments share one; clutter and noise copies share their base's)."""
    key = (env.size, id(env.free_cells), free_cost)
    hit = _FREE_MAPS.get(key)
    if hit is None or hit[0] is not env.free_cells:
        costs = np.full((env.size, env.size), math.inf)
        free = np.zeros((env.size, env.size), dtype=bool)
        for x, y in env.free_cells:
            costs[y, x] = free_cost
            free[y, x] = True
        costs.flags.writeable = False
        free.flags.writeable = False
        if len(_FREE_MAPS) > 64:  # varied maps: each has its own free cells
            _FREE_MAPS.clear()
        hit = _FREE_MAPS[key] = (env.free_cells, costs, free)
    return hit[1], hit[2]
