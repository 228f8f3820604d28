"""The ontology pipeline (every environment through ``explain``) agrees with the fast path.

The fast path costs environments from the compiled knowledge base's tabulated rule
conclusions, the ontology pipeline builds each one's ABox, validates it with SHACL, runs the
rules and the SPARQL queries on it: they must give the same files. All 1000 seeds of the
paper's main, clutter and noise experiments (paper profile, SHACL on, about a minute on two
cores); with the oracle's outcomes and joint explanations too on 100 seeds per experiment for
the paper profile and 40 for the affordnav profile: the same C0, candidate set, hypothetical
costs, utilities, ranking, sentences, roles. Also: the Dask executor against a LocalCluster
on loopback.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import pytest

from affordnav.bench import outputs
from affordnav.bench.experiments import BenchResults, run_seed
from affordnav.bench.methods import reason
from affordnav.bench.paper import corrupt, make_environment
from affordnav.bench.pipeline import env_to_scene, explain_env, reason_ontology
from affordnav.bench.profiles import AFFORDNAV, PAPER
from affordnav.bench.runner import run
from affordnav.bench.varied import make_varied
from affordnav.cli import bench as bench_cli

SEEDS = {"paper": range(100), "affordnav": range(40)}


def _same(ontology: BenchResults, fast: BenchResults) -> None:
    assert ontology.pipeline == "ontology" and fast.pipeline == "fast"
    assert dataclasses.replace(ontology, pipeline="fast") == fast
    files_o = outputs.render_files(ontology)
    files_f = outputs.render_files(fast)
    files_o.pop("summary.json", None), files_f.pop("summary.json", None)  # names the pipeline
    assert files_o == files_f


#: the 1000 paper seeds in parts, so that the test workers share them (every seed's result
#: depends on that seed alone, so equal parts mean equal wholes)
PARTS = 8


@pytest.mark.parametrize("part", range(PARTS))
def test_every_paper_seed_of_main_clutter_and_noise_matches_the_fast_path(part: int) -> None:
    size = 1000 // PARTS
    seeds = range(part * size, (part + 1) * size)
    exps = ("main", "clutter", "noise")
    fast = run(seeds, exps, "paper", jobs=1)
    onto = run(seeds, exps, "paper", jobs=1, pipeline="ontology", shacl=True)
    assert len(onto.cases) == size and sorted(onto.noise) == [0.0, 0.1, 0.2, 0.3]
    assert [c.seed for c in onto.cases] == list(seeds)
    _same(onto, fast)


@pytest.mark.parametrize("profile", ["paper", "affordnav"])
def test_main_with_shacl_matches_the_fast_path(profile: str) -> None:
    seeds = SEEDS[profile]
    fast = run(seeds, ("main",), profile, jobs=2, oracle=True)
    onto = run(seeds, ("main",), profile, jobs=2, pipeline="ontology", shacl=True, oracle=True)
    assert len(onto.cases) == len(seeds) and len(onto.main_oracle) == 2 * len(seeds)
    _same(onto, fast)
    # the comparison has teeth: restorable, improvable and clear environments all occur
    kinds = {(math.isinf(c.base_cost), c.num_positive_candidates > 0) for c in onto.cases}
    assert {(True, True), (False, True), (False, False)} <= kinds


@pytest.mark.parametrize("profile", ["paper", "affordnav"])
def test_clutter_and_noise_match_the_fast_path(profile: str) -> None:
    exps = ("clutter", "noise")
    seeds = SEEDS[profile]
    fast = run(seeds, exps, profile, jobs=2, oracle=True)
    onto = run(seeds, exps, profile, jobs=2, pipeline="ontology", shacl=True, oracle=True)
    assert sorted(onto.clutter) == [0.0, 2.0, 4.0, 6.0, 8.0]
    assert all(len(v) == 2 * len(seeds) for v in onto.noise.values())
    _same(onto, fast)
    if profile == "paper":  # pairs are needed (cabinets must be moved and opened)
        assert any(o.joint_hit for outs in onto.clutter_oracle.values() for o in outs)


def test_varied_maps_match_the_fast_path() -> None:
    for seed in range(5):
        for profile in ("paper", "affordnav"):
            fast = run_seed(seed, ("varied",), profile, max_size=40)
            onto = run_seed(seed, ("varied",), profile, pipeline="ontology", shacl=True,
                            max_size=40)
            assert onto == fast


def test_a_corrupted_scene_with_a_half_known_cabinet_passes_shacl() -> None:
    def half_cabinets(seed: int) -> list[str]:
        noisy = corrupt(make_environment(seed, PAPER), 1.0)
        return [o.object_id for o in noisy.objects
                if o.type_name == "cabinet" and len(o.affordances) == 1]

    seed = next(s for s in range(100) if half_cabinets(s))
    noisy = corrupt(make_environment(seed, PAPER), 1.0)
    e = explain_env(noisy, PAPER, validate=True)  # raises ValidationFailed if SHACL rejects
    assert "validation" in e.timings
    assert reason_ontology(noisy, PAPER) == reason(noisy, PAPER)


def test_the_scene_uses_the_tbox_names_and_profiles() -> None:
    env = make_environment(3, PAPER)
    scene = env_to_scene(env, PAPER)
    people = [o for o in scene.objects if o.type == "person"]
    assert people and all(set(o.affordances) == {"can_step_aside"} for o in people)
    assert scene.robot.cell == env.start and scene.task.goal == env.goal
    assert int((~scene.map.walls).sum()) == 42
    assert explain_env(env, PAPER, validate=False).profile == "paper"
    assert explain_env(make_environment(3, AFFORDNAV), AFFORDNAV,
                       validate=False).profile == "affordnav"
    # the bench maps the person's affordance back to the reference's name
    r = reason_ontology(env, PAPER, validate=False)
    assert {c.affordance for c in r.ranked if c.type_name == "person"} <= {"movable"}


def test_multi_cell_objects_reach_the_scene() -> None:
    env = next(e for e in (make_varied(s, AFFORDNAV, 60) for s in range(50))
               if any(len(o.footprint) > 1 for o in e.objects))
    scene = env_to_scene(env, AFFORDNAV)
    wide = {o.object_id: o.footprint for o in env.objects if len(o.footprint) > 1}
    assert {o.id: o.cells for o in scene.objects if o.id in wide} == wide


def test_dask_executor_matches_the_local_runner(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    from affordnav.bench.dask_runner import run_dask

    seeds = range(0, 24)
    exps = ("main", "noise", "varied")
    local = run(seeds, exps, "affordnav", jobs=1, oracle=True, max_size=40)
    # two workers in this process, talking TCP over loopback (no process start-up cost)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        with distributed.Client(cluster) as client:
            remote = run_dask(seeds, exps, "affordnav", address=client, oracle=True,
                              max_size=40)
        # the CLI connects by address
        parser = argparse.ArgumentParser()
        bench_cli.register(parser.add_subparsers())
        outs = {}
        for name, extra in (("local", ["--jobs", "1"]),
                            ("dask", ["--dask", cluster.scheduler_address])):
            outs[name] = tmp_path / name
            args = parser.parse_args(["bench", "--experiment", "main", "--seeds", "6",
                                      "--no-plots", "--out", str(outs[name]), *extra])
            assert args.func(args) == 0
    assert remote == local
    assert outputs.render_files(remote) == outputs.render_files(local)
    files = sorted(p.name for p in outs["local"].iterdir())
    assert files == sorted(p.name for p in outs["dask"].iterdir())
    assert all((outs["local"] / f).read_bytes() == (outs["dask"] / f).read_bytes()
               for f in files)
