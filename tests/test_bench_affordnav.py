"""The affordnav profile, the independent oracle, the varied maps and their outputs."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pytest

from affordnav.bench import oracle as oracle_mod
from affordnav.bench.experiments import run_seed
from affordnav.bench.joint_method import joint_proposal
from affordnav.bench.methods import ground_truth, reason, semantic_only
from affordnav.bench.metrics import oracle_outcome, summarize_oracle
from affordnav.bench.oracle import oracle
from affordnav.bench.paper import BenchEnv, BenchObject, corridors, make_environment
from affordnav.bench.profiles import AFFORDNAV, PAPER, PROFILES, VARIANTS
from affordnav.bench.records import Candidate
from affordnav.bench.runner import run
from affordnav.bench.varied import MAX_SIZE, MIN_SIZE, make_varied
from affordnav.cli import bench as bench_cli
from affordnav.errors import UsageError
from affordnav.knowledge.base import bundled
from affordnav.planning.grid import shortest_path
from affordnav.reasoning.semantics import object_semantics
from kb_edits import edited_kb


def _env(*objects: BenchObject, seed: int = 0) -> BenchEnv:
    direct, _detour, free = corridors()
    return BenchEnv(seed, 15, direct[0], direct[-1], tuple(direct), tuple(free), objects)


def _obj(oid: str, type_name: str, cell: tuple[int, int], role: str = "shortcut",
         **states: int) -> BenchObject:
    return BenchObject(oid, type_name, cell, tuple(states), MappingProxyType(states), role)


# -- the affordnav profile -----------------------------------------------------------------


def test_affordnav_costs_come_from_the_tbox(tmp_path: Path) -> None:
    kb = bundled()
    semantics = object_semantics(kb)
    tbox = kb.profile("affordnav")
    for type_name, affs in AFFORDNAV.type_affordances.items():
        for bits in range(2 ** len(affs)):
            states = {a: (bits >> i) & 1 for i, a in enumerate(affs)}
            expected = semantics.cell_cost(tbox, type_name, {a: bool(v) for a, v in states.items()})
            assert AFFORDNAV.object_cost(type_name, states) == expected
    # the cabinet is cleared by either affordance, unlike the paper's rule
    assert AFFORDNAV.object_cost("cabinet", {"movable": 1, "openable": 0}) == 1.0
    assert PAPER.object_cost("cabinet", {"movable": 1, "openable": 0}) == math.inf
    # edit the TBox: the profile follows (no constant in the bench)
    edited = edited_kb(tmp_path, [(
        '<appliesToType rdf:resource="&an;Person"/>\n'
        '        <blockedCost rdf:datatype="&xsd;double">8.0</blockedCost>',
        '<appliesToType rdf:resource="&an;Person"/>\n'
        '        <blockedCost rdf:datatype="&xsd;double">3.5</blockedCost>',
    )])
    assert AFFORDNAV.bind(edited).object_cost("person", {"can_step_aside": 0}) == 3.5
    assert AFFORDNAV.object_cost("person", {"can_step_aside": 0}) == 8.0


def test_person_can_step_aside_and_the_draws_stay_the_paper_s() -> None:
    assert AFFORDNAV.type_affordances["person"] == ("can_step_aside",)
    assert AFFORDNAV.effort("person", "can_step_aside") == bundled().vocabulary.effort(
        "person", "can_step_aside")
    for seed in range(50):
        a, p = make_environment(seed, AFFORDNAV), make_environment(seed, PAPER)
        assert [(o.object_id, o.type_name, o.cell, o.role) for o in a.objects] == [
            (o.object_id, o.type_name, o.cell, o.role) for o in p.objects]
        assert [tuple(o.states.values()) for o in a.objects] == [
            tuple(o.states.values()) for o in p.objects]


def _cand(oid: str, u: float, cost: float, effort: float, aff: str = "movable") -> Candidate:
    return Candidate(oid, "chair", (0, 0), aff, "distractor", "front", cost, u, effort)


def test_affordnav_ranking_natural_ids_then_cost_then_effort() -> None:
    cands = [_cand("o10", 1000.0, 20.0, 3.0), _cand("o2", 1000.0, 20.0, 3.0),
             _cand("o3", 1000.0, 18.0, 5.0), _cand("o4", 1000.0, 20.0, 1.0),
             _cand("o1", 7.0, 1.0, 1.0)]
    assert [c.object_id for c in sorted(cands, key=AFFORDNAV.ranking_key)] == [
        "o3", "o4", "o2", "o10", "o1"]
    assert [c.object_id for c in sorted(cands, key=PAPER.ranking_key)] == [
        "o10", "o2", "o3", "o4", "o1"]


def test_baseline_ids_in_natural_order() -> None:
    objs = (_obj("o2", "chair", (4, 7), movable=0), _obj("o10", "chair", (9, 7), movable=0),
            _obj("o1", "chair", (0, 3), "distractor", movable=0))
    assert semantic_only(_env(*objs), AFFORDNAV) == [("o2", "movable"), ("o10", "movable")]
    assert semantic_only(_env(*objs), PAPER) == [("o10", "movable"), ("o2", "movable")]


def test_distractor_on_the_direct_corridor_counts_by_what_it_does() -> None:
    objs = (_obj("o0", "door", (4, 7), openable=0),
            _obj("o1", "chair", (9, 7), "distractor", movable=0))
    env = _env(*objs)
    # the chair blocks the corridor; moving it lets the robot pass the door (cost 5)
    assert ("o1", "movable") in ground_truth(reason(env, AFFORDNAV))
    assert ("o1", "movable") not in ground_truth(reason(env, PAPER))
    assert ("o1", "movable") in oracle(env, PAPER).singles  # the oracle ignores roles


def test_the_variants_fix_one_quirk_each() -> None:
    names = {v.name for v in VARIANTS}
    assert names == {"paper+natural_ids", "paper+step_aside", "paper+cost_ties",
                     "paper+corridor_blockers", "paper+any_clearing"}
    for v in VARIANTS:
        assert PROFILES[v.name] is v
        for seed in range(20):  # every variant reasons on every type (the person included)
            env = make_environment(seed, v)
            assert env.objects[0].cell == make_environment(seed, PAPER).objects[0].cell
            assert reason(env, v).base_cost == oracle(env, v).base_cost


# -- the oracle ----------------------------------------------------------------------------


def test_oracle_needs_a_pair_for_a_cabinet_under_the_paper_rule() -> None:
    env = _env(_obj("o0", "cabinet", (5, 7), movable=0, openable=0),
               _obj("o1", "cabinet", (0, 3), "distractor", movable=0, openable=0))  # detour
    t = oracle(env, PAPER)
    assert math.isinf(t.base_cost) and t.needs_pair
    assert t.pairs == {frozenset({("o0", "movable"), ("o0", "openable")})}
    assert t.best_pair_cost == 14.0 and t.singles == frozenset()
    # the method's joint explanation finds that pair; under affordnav one change suffices
    assert set(joint_proposal(env, PAPER) or ()) == {("o0", "movable"), ("o0", "openable")}
    a = oracle(env, AFFORDNAV)
    assert not a.needs_pair and a.singles == {("o0", "movable"), ("o0", "openable")}


def test_oracle_ground_truth_is_the_best_single_change() -> None:
    # door on the direct corridor (C0 = 14 + 4 = 18 through it), person on the detour
    env = _env(_obj("o0", "door", (4, 7), openable=0),
               _obj("o1", "person", (0, 2), "distractor", movable=0))
    t = oracle(env, PAPER)
    assert t.base_cost == 18.0
    assert t.single_costs == {("o0", "openable"): 14.0, ("o1", "movable"): 18.0}
    assert t.singles == {("o0", "openable")} and t.positive() == 1
    # a feasible env where nothing helps has an empty GT
    clear = _env(_obj("o1", "person", (0, 2), "distractor", movable=0))
    assert oracle(clear, PAPER).singles == frozenset()


def test_oracle_agrees_with_the_method_s_evaluator_but_not_by_construction() -> None:
    for seed in range(150):
        for profile in (PAPER, AFFORDNAV):
            for env in (make_environment(seed, profile), make_varied(seed, profile, 40)):
                r, t = reason(env, profile), oracle(env, profile)
                assert r.base_cost == t.base_cost
                assert {c.key: c.hypothetical_cost for c in r.ranked} == dict(t.single_costs)


def test_oracle_outcome_scores_predictions_and_pairs() -> None:
    env = _env(_obj("o0", "cabinet", (5, 7), movable=0, openable=0),
               _obj("o1", "cabinet", (0, 3), "distractor", movable=0, openable=0))
    t = oracle(env, PAPER)
    pair = (("o0", "openable"), ("o0", "movable"))
    hit = oracle_outcome(0, "m", [], t, 1000.0, pair, 14.0)
    miss = oracle_outcome(0, "m", [("o1", "movable")], t, 1000.0, (("o1", "movable"),
                                                                    ("o0", "movable")), math.inf)
    detour = oracle_outcome(0, "m", [], t, 1000.0, (("o1", "movable"), ("o1", "openable")),
                            28.0)
    assert detour.joint_hit is False and detour.joint_restores is True
    assert hit.joint_hit and hit.joint_restores and hit.precision is None
    assert miss.joint_hit is False and miss.joint_restores is False
    assert miss.restores_top1 is False and miss.top_utility == 0.0
    s = summarize_oracle("m", [hit, miss, detour])
    assert s.num_pair_restorable == 3 and s.joint_hit_rate == pytest.approx(1 / 3)
    assert s.joint_restore_rate == pytest.approx(2 / 3)
    feasible = _env(_obj("o0", "door", (4, 7), openable=0))
    good = oracle_outcome(0, "m", [("o0", "openable")], oracle(feasible, PAPER), 1000.0)
    assert (good.precision, good.recall, good.top1_optimal, good.top_utility) == (
        1.0, 1.0, True, 4.0)


def test_oracle_replans_from_scratch_without_the_method(monkeypatch: pytest.MonkeyPatch) -> None:
    import affordnav.bench.methods as methods

    def refuse(*a: object, **k: object) -> None:
        raise AssertionError("the oracle used the method")

    import affordnav.planning.counterfactual as counterfactual

    for name in ("interventions", "intervention_specs", "reason", "reason_many",
                 "cost_array", "planning_engine"):
        monkeypatch.setattr(methods, name, refuse)
    for name in ("evaluate", "evaluate_many", "evaluate_on"):  # the method's evaluator
        monkeypatch.setattr(counterfactual, name, refuse)
    maps: list[int] = []
    real = oracle_mod._engine()

    class Counting:
        """The engine, counting every map it searches."""

        def route_costs(self, problems: list[Any], conn: int) -> object:
            maps.append(len(problems))
            return real.route_costs(problems, conn)

        def replan_many(self, problems: list[Any], conn: int) -> object:
            maps.append(sum(1 + len(p[3]) for p in problems))
            return real.replan_many(problems, conn)

    monkeypatch.setattr(oracle_mod, "_engine", Counting)
    seed = next(s for s in range(100) if oracle(make_environment(s, PAPER), PAPER).pairs)
    maps.clear()
    t = oracle(make_environment(seed, PAPER), PAPER)
    assert sum(maps) == t.replans  # every map searched is counted
    n = len(t.single_costs)
    # the world's own map, each single change, each pair (the world's map once more before
    # the pairs where they are replanned as changes of it)
    assert t.pairs_checked == n * (n - 1) // 2 and t.replans <= 2 + n + t.pairs_checked
    # a map is searched once: changes that leave their object as it is share a map
    # every replan is a plain search on a map rebuilt from the world's objects
    keys = list(t.single_costs)
    world = oracle_mod.World(make_environment(seed, PAPER), PAPER)
    for k in keys:
        assert t.single_costs[k] == shortest_path(world.costs((k,)), world.env.start,
                                                  world.env.goal).cost
    for pair, cost in t.pair_costs.items():
        assert cost == shortest_path(world.costs(pair), world.env.start, world.env.goal).cost


def test_oracle_world_maps_are_rebuilt_from_the_objects() -> None:
    """``World.costs`` equals the map built cell by cell from the objects' changed states."""
    for seed in range(40):
        for env in (make_environment(seed, PAPER), make_varied(seed, AFFORDNAV, 40)):
            profile = PAPER if env.size == 15 else AFFORDNAV
            world = oracle_mod.World(env, profile)
            keys = [(o.object_id, a) for o in env.objects
                    for a in profile.candidates(o.type_name, o.states)]
            for chosen in [(), *((k,) for k in keys[:4]), tuple(keys[:2]), tuple(keys[-2:])]:
                worst: dict[tuple[int, int], float] = {}
                for obj in env.objects:
                    mine = {a for oid, a in chosen if oid == obj.object_id}
                    c = profile.object_cost(obj.type_name, {a: 1 if a in mine else v
                                                            for a, v in obj.states.items()})
                    for cell in obj.footprint:
                        worst[cell] = max(worst.get(cell, c), c)
                expected = np.where(world.free, profile.free_cost, math.inf)
                for (x, y), c in worst.items():
                    if world.free[y, x]:
                        expected[y, x] = c
                for x, y in (env.start, env.goal):
                    expected[y, x] = profile.free_cost
                assert np.array_equal(world.costs(chosen), expected)


def _random_envs(count: int) -> list[tuple[BenchEnv, object]]:
    """Paper, clutter, noise and varied environments of both profiles."""
    from affordnav.bench.paper import add_clutter, corrupt

    out: list[tuple[BenchEnv, object]] = []
    for seed in range(count):
        for profile in (PAPER, AFFORDNAV):
            base = make_environment(seed, profile)
            out += [(base, profile), (add_clutter(base, 2 + seed % 7, profile), profile),
                    (corrupt(base, 0.1 * (1 + seed % 3)), profile)]
            if seed % 4 == 0:
                out.append((make_varied(seed, profile, 48), profile))
    return out


def test_batched_reasoning_equals_one_environment_at_a_time() -> None:
    from affordnav.bench.methods import reason_many

    envs = _random_envs(30)
    for profile in (PAPER, AFFORDNAV):
        mine = [e for e, p in envs if p is profile]
        batched = reason_many(mine, profile)
        assert batched == [reason(e, profile) for e in mine]
        assert batched == [reason(e, profile, "brute") for e in mine]


def test_oracle_in_batches_equals_one_environment_at_a_time() -> None:
    envs = _random_envs(25)
    for profile in (PAPER, AFFORDNAV):
        mine = [e for e, p in envs if p is profile]
        batched = oracle_mod.oracle_many(mine, profile)
        for env, truth in zip(mine, batched, strict=True):
            one = oracle(env, profile)
            assert truth == one and truth.pair_costs == one.pair_costs


def test_batched_joint_proposals_equal_planning_joint_solve() -> None:
    from affordnav.bench.joint_method import joint_proposals, solved_proposal

    envs = _random_envs(40)
    for profile in (PAPER, AFFORDNAV):
        mine = [e for e, p in envs if p is profile]
        expected = [solved_proposal(e, profile) for e in mine]
        assert joint_proposals(mine, profile) == expected
        assert joint_proposals(mine, profile, [reason(e, profile) for e in mine]) == expected
        assert any(len(j) == 2 for j in expected) and any(len(j) == 1 for j in expected)


def test_clutter_and_noise_level_zero_are_the_base_environment() -> None:
    from affordnav.bench.paper import add_clutter, corrupt

    for seed in range(50):
        base = make_environment(seed, PAPER)
        assert add_clutter(base, 0, PAPER) == base
        assert corrupt(base, 0.0) == base


# -- varied maps ---------------------------------------------------------------------------


def test_varied_maps_are_deterministic_and_well_formed() -> None:
    sizes, wide, doors = set(), 0, 0
    for seed in range(60):
        env = make_varied(seed, AFFORDNAV)
        assert env == make_varied(seed, AFFORDNAV)
        assert MIN_SIZE <= env.size <= MAX_SIZE
        free = set(env.free_cells)
        cells = [c for o in env.objects for c in o.footprint]
        assert len(cells) == len(set(cells)) and set(cells) <= free
        assert env.start in free and env.goal in free
        assert env.start not in cells and env.goal not in cells
        assert all(0 < x < env.size - 1 and 0 < y < env.size - 1 for x, y in free)
        sizes.add(env.size)
        wide += sum(len(o.footprint) > 1 for o in env.objects)
        doors += sum(o.role == "door" for o in env.objects)
    assert max(sizes) > 150 and min(sizes) < 60 and wide > 20 and doors > 20


def test_varied_results_do_not_depend_on_jobs() -> None:
    one = run(range(12), ("varied",), "affordnav", jobs=1, max_size=60)
    two = run(range(12), ("varied",), "affordnav", jobs=2, max_size=60)
    assert one == two and len(one.varied_cases) == 12
    cats = {c.category for c in run(range(40), ("varied",), "paper", jobs=2,
                                     max_size=40).varied_cases}
    assert {"feasible", "single_restores", "pair_restores"} <= cats


def test_main_affordnav_seed_result_is_consistent() -> None:
    r = run_seed(1, ("main",), "affordnav", use_oracle=True)
    assert r.case is not None and r.main_oracle is not None
    onto = next(o for o in r.main_oracle if o.method == "ontology_guided")
    assert onto.top1_optimal in (True, None)
    assert r.case.example_explanation.startswith(("Please", "Could"))


# -- CLI and files -------------------------------------------------------------------------


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_cli_affordnav_profile_writes_oracle_and_varied_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    parser = argparse.ArgumentParser()
    bench_cli.register(parser.add_subparsers())
    out = tmp_path / "out"
    args = parser.parse_args(["bench", "--experiment", "all", "--profile", "affordnav",
                              "--out", str(out), "--seeds", "8", "--jobs", "2",
                              "--max-size", "40"])
    assert args.func(args) == 0
    names = {p.name for p in out.iterdir()}
    assert {"oracle_outcomes.csv", "oracle_summary.csv", "varied_cases.csv", "oracle_main.png",
            "oracle_varied.png", "joint_explanations.png", "varied_by_size.png",
            "summary.json"} <= names
    summary = json.loads((out / "summary.json").read_text())
    assert summary["profile"] == "affordnav" and summary["varied"]["num_envs"] == 8
    rows = _rows((out / "oracle_summary.csv").read_text())
    assert {r["experiment"] for r in rows} == {"main", "clutter", "noise", "varied"}
    assert "against the independent oracle" in capsys.readouterr().out


def test_cli_refuses_a_bad_max_size(tmp_path: Path) -> None:
    parser = argparse.ArgumentParser()
    bench_cli.register(parser.add_subparsers())
    args = parser.parse_args(["bench", "--out", str(tmp_path), "--max-size", "500"])
    with pytest.raises(UsageError, match=r"^--max-size: must lie in \d+\.\.\d+, got 500$"):
        args.func(args)
