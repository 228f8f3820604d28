"""Invariants of the explainer on random scenes (hypothesis), through explain's public stages.

- fulfilling an affordance never raises a path cost (every candidate's hypothetical cost, and
  the baseline of the scene with the change made, are at most the baseline);
- utilities are ≥ 0 and follow the paper's definition;
- the ranking is a total, deterministic order: shuffled candidates rank the same;
- the same scene as ``.owl`` and as ``.json`` gives the same explanation;
- explaining never modifies the input file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.cli import main
from affordnav.cli.formats import to_json
from affordnav.explanation import ranking
from affordnav.explanation.explainer import (
    assemble,
    evaluate_candidates,
    explain,
    reason,
    resolve_profile,
)
from affordnav.knowledge.base import bundled
from affordnav.scene.json_io import dumps
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import save_scene

VOCAB = bundled().vocabulary
TYPES = sorted(VOCAB.types)
PROFILES = sorted(VOCAB.profiles)
FAST = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=12, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    """A small random scene: walls, a robot and a goal on free cells, objects on free cells."""
    width = draw(st.integers(3, 9))
    height = draw(st.integers(3, 7))
    cells = [(x, y) for y in range(height) for x in range(width)]
    walls = draw(st.sets(st.sampled_from(cells), max_size=len(cells) // 3))
    free = [c for c in cells if c not in walls]
    if len(free) < 2:
        free = cells[:2]
        walls -= set(free)
    robot = draw(st.sampled_from(free))
    goal = draw(st.sampled_from(free))
    spots = [c for c in free if c not in (robot, goal)]
    count = draw(st.integers(0, min(6, len(spots))))
    placed = draw(st.permutations(spots))[:count] if spots else []
    objects = []
    for i, cell in enumerate(placed):
        kind = draw(st.sampled_from(TYPES))
        states = {a: draw(st.booleans()) for a in VOCAB.types[kind].affordances}
        cells_of = [cell]
        neighbour = (cell[0] + 1, cell[1])
        if neighbour in spots and neighbour not in placed and draw(st.booleans()):
            cells_of.append(neighbour)  # a two-cell object
        objects.append(SceneObject(f"{kind}_{i + 1}", kind, tuple(cells_of), states))
    return Scene(
        map=GridMap.from_wall_cells(width, height, walls),
        robot=Robot(robot, draw(st.sampled_from(list(Heading)))),
        task=Task(robot, goal, "bookshelf"),
        objects=tuple(objects),
        name="random",
    )


def _evaluate(scene: Scene, profile: str, connectivity: int):  # type: ignore[no-untyped-def]
    reasoned = reason(scene, resolve_profile(profile), validate=False)
    return reasoned, evaluate_candidates(
        scene, reasoned.pairs, resolve_profile(profile), passable=reasoned.passable,
        connectivity=connectivity,
    )


@FAST
@given(scenes(), st.sampled_from(PROFILES), st.sampled_from([4, 8]))
def test_fulfilling_an_affordance_never_raises_a_cost(
    scene: Scene, profile: str, connectivity: int
) -> None:
    _, evaluated = _evaluate(scene, profile, connectivity)
    c0 = evaluated.baseline.cost
    for cand in evaluated.candidates:
        assert cand.hypothetical_cost <= c0 + 1e-9
        # made for real, the change gives a baseline no higher either, and equal to the
        # counterfactual evaluator's answer
        changed = scene.with_state(cand.object_id, cand.affordance, True)
        _, after = _evaluate(changed, profile, connectivity)
        assert after.baseline.cost <= c0 + 1e-9
        assert math.isclose(after.baseline.cost, cand.hypothetical_cost, rel_tol=1e-9) or (
            math.isinf(after.baseline.cost) and math.isinf(cand.hypothetical_cost)
        )


@FAST
@given(scenes(), st.sampled_from(PROFILES), st.floats(1.0, 1e6))
def test_utilities_are_non_negative(scene: Scene, profile: str, lam: float) -> None:
    reasoned = reason(scene, resolve_profile(profile), validate=False)
    evaluated = evaluate_candidates(scene, reasoned.pairs, resolve_profile(profile),
                                    passable=reasoned.passable, lam=lam)
    c0 = evaluated.baseline.cost
    for cand in evaluated.candidates:
        assert cand.utility >= 0.0
        if math.isinf(c0):
            assert cand.utility == (0.0 if math.isinf(cand.hypothetical_cost) else lam)
        else:
            assert cand.utility == max(0.0, c0 - cand.hypothetical_cost)


@FAST
@given(scenes(), st.sampled_from(PROFILES), st.randoms(use_true_random=False))
def test_ranking_is_total_and_deterministic(
    scene: Scene, profile: str, rng: random.Random
) -> None:
    _, evaluated = _evaluate(scene, profile, 4)
    ranked = ranking.rank(evaluated.candidates)
    keys = [ranking.ranking_key(c) for c in ranked]
    assert len(set(keys)) == len(keys), "two candidates tie on the whole ranking key"
    shuffled = list(evaluated.candidates)
    rng.shuffle(shuffled)
    assert ranking.rank(shuffled) == ranked
    prof = resolve_profile(profile)
    a = assemble(scene, evaluated, prof, top_k=3)
    b = assemble(scene, dataclasses.replace(evaluated, candidates=tuple(shuffled)), prof, top_k=3)
    assert a.factors == b.factors and a.sentence == b.sentence


def test_ranking_is_total_for_ids_with_leading_zeros() -> None:
    from affordnav.explanation.result import Candidate
    from affordnav.scene.relations import relation_of

    robot = Robot((0, 0))
    cands = [
        Candidate(object_id=i, object_type="chair", affordance="movable",
                  relation=relation_of(SceneObject(i, "chair", ((1, 0),), {"movable": False}),
                                       robot, bundled().vocabulary.relations),
                  baseline_cost=math.inf, hypothetical_cost=3.0, utility=1000.0, effort=1.0)
        for i in ("chair_2", "chair_02")
    ]
    assert ranking.rank(cands) == ranking.rank(cands[::-1])


def _explanation_json(path: Path) -> dict[str, object]:
    result = explain(path, top_k=3, validate=False)
    doc = to_json(result, "scene")
    doc.pop("scene")
    return doc


@SLOW
@given(scenes())
def test_owl_and_json_give_the_same_explanation(tmp_path_factory: pytest.TempPathFactory,
                                                scene: Scene) -> None:
    d = tmp_path_factory.mktemp("same")
    owl, js = d / "scene.owl", d / "scene.json"
    save_scene(scene, owl)
    js.write_text(dumps(scene), encoding="utf-8")
    assert _explanation_json(owl) == _explanation_json(js)


@SLOW
@given(scenes(), st.sampled_from(["text", "json", "owl"]), st.sampled_from(["owl", "json"]))
def test_explaining_never_modifies_the_input(
    tmp_path_factory: pytest.TempPathFactory, scene: Scene, fmt: str, suffix: str
) -> None:
    d = tmp_path_factory.mktemp("keep")
    path = d / f"scene.{suffix}"
    if suffix == "owl":
        save_scene(scene, path)
    else:
        path.write_text(dumps(scene), encoding="utf-8")
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    mtime = path.stat().st_mtime_ns
    listing = {p.name for p in d.iterdir()}  # the scene (and the catalog save_scene wrote)
    explain(path, validate=False)
    args = ["explain", str(path), "--format", fmt]
    if fmt == "owl":
        args += ["-o", str(d / "out.owl")]
    assert main(args) in (0, 1)  # 1: a random scene may violate a shape (e.g. a wall start)
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before
    assert path.stat().st_mtime_ns == mtime
    # nothing but the output and the catalog-v001.xml every written .owl gets beside it
    assert {p.name for p in d.iterdir()} in (
        listing, listing | {"out.owl"}, listing | {"out.owl", "catalog-v001.xml"}
    )
