"""The benchmark's shortcuts against the plain computations they replace.

Each fast path of the paper benchmark (objects made without ``__init__``, the noisy copies
drawn over each pattern's unmet affordances, one clutter pool per seed, the oracle's simple
worlds searched as cell changes, the joint method's and the oracle's pair filters, the
semantic-only sort) is compared here with the straightforward version, on generated
environments of many seeds (hypothesis picks them).
"""

from __future__ import annotations

import itertools
import random
from dataclasses import replace
from types import MappingProxyType

from hypothesis import given, settings
from hypothesis import strategies as st

from affordnav.bench import oracle as oracle_mod
from affordnav.bench.experiments import CLUTTER_LEVELS, MISS_RATES, noise_envs
from affordnav.bench.joint_method import _Sets
from affordnav.bench.methods import line_distance, semantic_only
from affordnav.bench.paper import (
    NOISE_SEED_OFFSET,
    BenchEnv,
    BenchObject,
    add_clutter,
    clutter_pool,
    corrupt,
    make_environment,
)
from affordnav.bench.profiles import AFFORDNAV, PAPER
from affordnav.bench.varied import make_varied

seeds = st.integers(min_value=0, max_value=100_000)


def _plain_corrupt(env: BenchEnv, miss_rate: float) -> BenchEnv:
    """``corrupt`` as first written: every object rebuilt through ``dataclasses.replace``."""
    rnd = random.Random(NOISE_SEED_OFFSET + env.seed)
    objects = []
    for obj in env.objects:
        kept = [a for a in obj.affordances
                if not (obj.states[a] == 0 and rnd.random() < miss_rate)]
        if not kept and obj.affordances:
            kept = [rnd.choice(obj.affordances)]
        if len(kept) == len(obj.affordances):
            objects.append(obj)
            continue
        states = MappingProxyType({a: obj.states[a] for a in kept})
        objects.append(replace(obj, affordances=tuple(kept), states=states))
    return BenchEnv(env.seed, env.size, env.start, env.goal, env.direct, env.free_cells,
                    tuple(objects))


def _same_object(fast: BenchObject, plain: BenchObject) -> None:
    assert fast == plain
    assert fast.pattern == plain.pattern
    assert list(fast.__dict__) == list(plain.__dict__)
    assert {k: v for k, v in fast.__dict__.items() if k != "states"} == {
        k: v for k, v in plain.__dict__.items() if k != "states"}
    assert dict(fast.states) == dict(plain.states)


@settings(max_examples=60, deadline=None)
@given(seeds)
def test_drawn_objects_equal_objects_made_by_init(seed: int) -> None:
    base = make_environment(seed, PAPER)
    for env in (base, *(add_clutter(base, k, PAPER) for k in CLUTTER_LEVELS[1:])):
        for obj in env.objects:
            plain = BenchObject(obj.object_id, obj.type_name, obj.cell, obj.affordances,
                                dict(obj.states), obj.role)
            _same_object(obj, plain)


@settings(max_examples=60, deadline=None)
@given(seeds, st.sampled_from(MISS_RATES[1:]) | st.floats(0.0, 1.0))
def test_corrupt_equals_the_plain_corruption(seed: int, rate: float) -> None:
    clean = make_environment(seed, PAPER)
    fast, plain = corrupt(clean, rate), _plain_corrupt(clean, rate)
    assert fast == plain
    for f, p, c in zip(fast.objects, plain.objects, clean.objects, strict=True):
        _same_object(f, p)
        assert (f is c) == (p is c)  # an object nothing was dropped from is kept as it is
    # nothing dropped: the clean environment itself (so that it is reasoned about once)
    assert (fast is clean) == (plain == clean)


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_noise_copies_are_shared_exactly_where_equal(seed: int) -> None:
    clean = make_environment(seed, PAPER)
    envs = noise_envs(clean)
    plain = [_plain_corrupt(clean, r) if r else clean for r in MISS_RATES]
    assert envs == plain
    for a, b in itertools.pairwise(range(len(envs))):
        assert (envs[a] is envs[b]) == (plain[a] == plain[b])


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_clutter_with_a_shared_pool_equals_clutter_alone(seed: int) -> None:
    base = make_environment(seed, PAPER)
    pool = clutter_pool(base)
    for extra in CLUTTER_LEVELS:
        assert add_clutter(base, extra, PAPER, pool) == add_clutter(base, extra, PAPER)


def _row_truth(env: BenchEnv, profile: object) -> oracle_mod.OracleTruth:
    """The oracle with every world searched as rebuilt rows (``World.simple`` off)."""
    original = oracle_mod.World.__init__

    def rows_only(self: oracle_mod.World, *args: object) -> None:
        original(self, *args)  # type: ignore[arg-type]
        self.simple = False

    oracle_mod.World.__init__ = rows_only  # type: ignore[method-assign]
    try:
        return oracle_mod.oracle(env, profile)  # type: ignore[arg-type]
    finally:
        oracle_mod.World.__init__ = original  # type: ignore[method-assign]


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_oracle_simple_worlds_equal_rebuilt_rows(seed: int) -> None:
    """The cell-change searches of simple worlds give the verdicts of searching every map
    rebuilt from the objects (pairs included)."""
    base = make_environment(seed, PAPER)
    for env in (base, *(add_clutter(base, k, PAPER) for k in CLUTTER_LEVELS[1:])):
        assert oracle_mod.World(env, PAPER).simple
        fast, rows = oracle_mod.oracle(env, PAPER), _row_truth(env, PAPER)
        # the same verdict; the cell-change pairs search the world's own map once more
        assert replace(fast, replans=rows.replans) == rows
        assert fast.replans - rows.replans == (1 if fast.needs_pair else 0)
        assert fast.pair_table == rows.pair_table
        assert fast.positive_count == rows.positive_count == sum(
            oracle_mod.improves(c, fast.base_cost) for c in fast.single_costs.values())


def _plain_pairs(sets: _Sets, no_route: bool) -> list[object]:
    skip = sets.noop if not no_route else [not o for o in sets.opens]
    singles = sets.singles
    return [(singles[x], singles[y]) for x, y in itertools.combinations(range(len(singles)), 2)
            if singles[x][0] == singles[y][0] or not (skip[x] or skip[y])]


@settings(max_examples=40, deadline=None)
@given(seeds, st.booleans())
def test_joint_pairs_equal_the_filtered_combinations(seed: int, no_route: bool) -> None:
    base = make_environment(seed, PAPER)
    envs = [base, *(add_clutter(base, k, PAPER) for k in CLUTTER_LEVELS[1:]),
            make_varied(seed, AFFORDNAV, 40)]
    for env in envs:
        profile = AFFORDNAV if env.size != base.size else PAPER
        sets = _Sets(env, profile)
        assert sets.pairs(no_route) == _plain_pairs(sets, no_route)


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_semantic_only_equals_the_plain_sort(seed: int) -> None:
    base = make_environment(seed, PAPER)
    for env, profile in ((base, PAPER), (add_clutter(base, 8, PAPER), PAPER),
                         (make_varied(seed, AFFORDNAV, 40), AFFORDNAV)):
        sy, level = env.start[1], env.start[1] == env.goal[1]
        scored = [
            (-(float(abs(o.cell[1] - sy)) if level and not o.cells
               else min(line_distance(env, c) for c in o.footprint)), o.object_id, affs[0])
            for o in env.objects for affs in [profile.candidates_of(o)] if affs]
        scored.sort(key=lambda t: (-t[0], profile.id_key(t[1])))
        assert semantic_only(env, profile) == [(oid, a) for _, oid, a in scored[:2]]


@given(st.lists(st.integers(0, 4), max_size=12).map(sorted), st.data())
@settings(max_examples=200, deadline=None)
def test_own_or_both_is_the_filtered_combinations(owners: list[int], data: st.DataObject) -> None:
    from affordnav.bench.pairs import own_or_both

    chosen = data.draw(st.sets(st.integers(0, max(0, len(owners) - 1))).map(
        lambda s: {x for x in s if x < len(owners)}))
    expected = [(x, y) for x, y in itertools.combinations(range(len(owners)), 2)
                if owners[x] == owners[y] or (x in chosen and y in chosen)]
    assert own_or_both(owners, chosen) == expected
