"""``affordnav.bench`` reproduces the paper's published results seed for seed, column for column.

The reference files live in ``tests/data/paper-results`` (see PROVENANCE.md there). One
full run (1000 seeds, all three experiments, fast counterfactual evaluator, all cores) is
shared by the comparisons below.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from affordnav.bench import outputs
from affordnav.bench.experiments import BenchResults, run_seed
from affordnav.bench.methods import reason, semantic_only
from affordnav.bench.paper import (
    BenchEnv,
    BenchObject,
    corridors,
    corrupt,
    cost_array,
    make_environment,
)
from affordnav.bench.profiles import PAPER, paper_relation
from affordnav.bench.records import Candidate
from affordnav.bench.runner import run
from affordnav.cli import bench as bench_cli
from affordnav.errors import OutputError
from affordnav.planning.grid import shortest_path

REF = Path(__file__).parent / "data" / "paper-results"
REFERENCE_CSVS = (
    "benchmark_cases.csv",
    "method_comparison.csv",
    "distractor_robustness_results.csv",
    "distractor_robustness_summary.csv",
    "ontology_noise_results.csv",
    "ontology_noise_summary.csv",
)
#: the columns that identify a row (the rest are compared value by value)
ROW_KEYS = {
    "benchmark_cases.csv": ("seed",),
    "method_comparison.csv": ("seed", "method"),
    "distractor_robustness_results.csv": ("extra_distractors", "seed", "method"),
    "distractor_robustness_summary.csv": ("extra_distractors", "method"),
    "ontology_noise_results.csv": ("seed", "miss_rate"),
    "ontology_noise_summary.csv": ("miss_rate",),
}


@pytest.fixture(scope="module")
def full_run() -> BenchResults:
    return run(range(1000), ("main", "clutter", "noise"), "paper")


@pytest.fixture(scope="module")
def files(full_run: BenchResults) -> dict[str, str]:
    return outputs.render_files(full_run)


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


@pytest.mark.parametrize("name", REFERENCE_CSVS)
def test_every_row_and_column_matches_the_reference(name: str, files: dict[str, str]) -> None:
    ref_text = (REF / name).read_text(encoding="utf-8")
    ref, ours = _rows(ref_text), _rows(files[name])
    keys = ROW_KEYS[name]
    assert list(ours[0]) == list(ref[0]), "columns differ"
    ref_by = {tuple(r[k] for k in keys): r for r in ref}
    our_by = {tuple(r[k] for k in keys): r for r in ours}
    assert sorted(our_by) == sorted(ref_by), "different (seed, level, method) rows"
    bad = {
        (key, col): (ref_by[key][col], our_by[key][col])
        for key in ref_by
        for col in ref[0]
        if ref_by[key][col] != our_by[key][col]
    }
    assert not bad, f"{len(bad)} cells differ, e.g. {list(bad.items())[:5]}"
    # and the file as a whole, row order and number formatting included
    assert files[name] == ref_text


def test_summary_json_reference_keys_are_exact(files: dict[str, str]) -> None:
    ref = json.loads((REF / "summary.json").read_text(encoding="utf-8"))
    ours = json.loads(files["summary.json"])
    assert list(ours)[: len(ref)] == list(ref)
    assert {k: ours[k] for k in ref} == ref


def test_summary_json_carries_our_metrics(files: dict[str, str], full_run: BenchResults) -> None:
    ours = json.loads(files["summary.json"])
    infeasible = [c for c in full_run.cases if c.base_feasible == 0]
    assert ours["num_infeasible_envs"] == len(infeasible) == 548
    # the ontology-guided top factor restores a route exactly where some candidate has U = Λ
    restorable = sum(c.top_delta == PAPER.lam for c in infeasible)
    assert ours["ontology_feasibility_recovery_top1"] == pytest.approx(restorable / 548)
    assert sum(ours["positive_candidates_histogram"].values()) == 1000
    assert ours["baseline_feasibility_recovery_top2"] >= ours["baseline_feasibility_recovery_top1"]


def test_results_do_not_depend_on_jobs() -> None:
    seeds = range(40, 52)
    one = run(seeds, ("main", "clutter", "noise"), "paper", jobs=1)
    two = run(seeds, ("main", "clutter", "noise"), "paper", jobs=2)
    assert one == two
    assert outputs.render_files(one) == outputs.render_files(two)


def test_fast_and_brute_counterfactuals_agree() -> None:
    for seed in range(0, 300, 7):
        assert run_seed(seed, ("main", "clutter", "noise"), "paper", "fast") == run_seed(
            seed, ("main", "clutter", "noise"), "paper", "brute"
        )


def test_corridor_geometry_and_coordinates() -> None:
    direct, detour, free = corridors()
    assert direct[0] == (0, 7) and direct[-1] == (14, 7)  # (x, y) = (col, row)
    assert len(free) == len(set(free)) == 42
    assert detour[:2] == [(0, 7), (0, 6)] and detour[8] == (1, 0) and detour[-1] == (14, 7)
    env = BenchEnv(0, 15, direct[0], direct[-1], tuple(direct), tuple(free), ())
    costs = cost_array(env, PAPER)
    assert shortest_path(costs, env.start, env.goal).cost == 14.0
    costs[7, 3] = math.inf  # block the direct corridor: only the detour remains
    assert shortest_path(costs, env.start, env.goal).cost == 28.0


def test_generated_objects_follow_the_reference_rules() -> None:
    for seed in range(200):
        env = make_environment(seed, PAPER)
        shortcut = [o for o in env.objects if o.role == "shortcut"]
        distractors = [o for o in env.objects if o.role == "distractor"]
        assert 2 <= len(shortcut) <= 4 and 3 <= len(distractors) <= 6
        assert all(o.cell[1] == 7 and 2 <= o.cell[0] <= 12 for o in shortcut)
        assert all(set(o.states.values()) == {0} for o in shortcut)
        cells = [o.cell for o in env.objects]
        assert len(set(cells)) == len(cells) and env.start not in cells and env.goal not in cells
        assert [o.object_id for o in env.objects] == [f"o{i}" for i in range(len(cells))]


def test_seed_one_is_the_published_example() -> None:
    env = make_environment(1, PAPER)
    r = reason(env, PAPER)
    assert math.isinf(r.base_cost)
    assert [(c.type_name, c.relation, c.affordance) for c in r.top()] == [
        ("chair", "right", "movable")
    ]


def _cand(oid: str, u: float) -> Candidate:
    return Candidate(oid, "chair", (0, 0), "movable", "distractor", "back", 1.0, u)


def test_paper_ranking_compares_ids_as_strings() -> None:
    ranked = sorted([_cand("o2", 5.0), _cand("o10", 5.0), _cand("o3", 7.0)],
                    key=PAPER.ranking_key)
    assert [c.object_id for c in ranked] == ["o3", "o10", "o2"]


def test_baseline_ties_break_on_string_ids() -> None:
    direct, _detour, free = corridors()
    objs = tuple(
        BenchObject(oid, "chair", cell, ("movable",), {"movable": 0}, "distractor")
        for oid, cell in (("o2", (4, 7)), ("o10", (9, 7)), ("o1", (0, 3)))
    )
    env = BenchEnv(0, 15, direct[0], direct[-1], tuple(direct), tuple(free), objs)
    assert semantic_only(env, PAPER) == [("o10", "movable"), ("o2", "movable")]


def test_reference_directions() -> None:
    robot = (0, 7)
    assert paper_relation(robot, (5, 7)) == "right"
    assert paper_relation(robot, (3, 0)) == "back"  # up the map, |d_row| >= |d_col|
    assert paper_relation(robot, (12, 0)) == "right"


def test_dropped_state_vanishes_and_a_half_done_cabinet_becomes_passable() -> None:
    direct, _detour, free = corridors()
    cabinet = BenchObject("o0", "cabinet", (5, 7), ("movable", "openable"),
                          {"movable": 1, "openable": 0}, "shortcut")
    env = BenchEnv(3, 15, direct[0], direct[-1], tuple(direct), tuple(free), (cabinet,))
    assert math.isinf(cost_array(env, PAPER)[7, 5])
    dropped = corrupt(env, miss_rate=1.0)
    (obj,) = dropped.objects
    assert obj.affordances == ("movable",) and dict(obj.states) == {"movable": 1}
    assert cost_array(dropped, PAPER)[7, 5] == 1.0
    assert corrupt(env, miss_rate=0.0) == env


def test_cli_writes_reference_named_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    parser = argparse.ArgumentParser()
    bench_cli.register(parser.add_subparsers())
    out = tmp_path / "deep" / "out"
    args = parser.parse_args(["bench", "--experiment", "all", "--out", str(out), "--seeds", "12",
                              "--jobs", "1"])
    assert args.func(args) == 0
    names = {p.name for p in out.iterdir()}
    assert set(REFERENCE_CSVS) | {"summary.json", "precision_recall_barplot.png",
                                  "distractor_robustness.png", "ontology_noise_robustness.png",
                                  "feasibility_recovery.png", "metrics_summary.csv"} <= names
    assert not [n for n in names if n.endswith(".tmp")]
    cases = _rows((out / "benchmark_cases.csv").read_text())
    ref = _rows((REF / "benchmark_cases.csv").read_text())[:12]
    assert cases == ref
    assert (out / "precision_recall_barplot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "ontology_guided" in capsys.readouterr().out


def test_cli_refuses_an_out_that_is_a_file(tmp_path: Path) -> None:
    parser = argparse.ArgumentParser()
    bench_cli.register(parser.add_subparsers())
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    args = parser.parse_args(["bench", "--out", str(target), "--seeds", "2"])
    with pytest.raises(OutputError):
        args.func(args)
    assert target.read_text() == "keep me"


def test_cost_array_is_indexed_y_x() -> None:
    env = make_environment(4, PAPER)
    costs = cost_array(env, PAPER)
    for obj in env.objects:
        x, y = obj.cell
        assert costs[y, x] == PAPER.object_cost(obj.type_name, obj.states)
    assert np.isinf(costs[8:, :]).all()  # nothing below the direct corridor's row
