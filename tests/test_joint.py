"""Joint explanations: the layered search against exhaustive replanning, and hand-made scenes."""

from __future__ import annotations

import itertools
import math
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.errors import ArgumentError, UnknownName
from affordnav.explanation.explainer import scene_cost_map
from affordnav.explanation.joint import (
    apply_members,
    build_problem,
    explain_joint,
    explain_joint_from,
    mention_order,
)
from affordnav.explanation.result import Status
from affordnav.knowledge.base import bundled
from affordnav.planning.grid import shortest_path
from affordnav.planning.joint import (
    Intervention,
    JointObject,
    JointProblem,
    JointResult,
    Objective,
    _Evaluated,
    exhaustive,
    layered,
    select,
    solve,
)
from affordnav.reasoning.candidates import CandidatePair
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

INF = math.inf
F = frozenset

# -- engine-level random problems ------------------------------------------------------------

# (affordances, cost of each fulfilled subset): hard, soft (door, person), a cabinet cleared
# by either affordance, a cabinet cleared only by both, and an obstacle no change can touch
KINDS: list[tuple[tuple[str, ...], Callable[[frozenset[str]], float]]] = [
    (("movable",), lambda s: 1.0 if s else INF),
    (("movable",), lambda s: 2.0 if s else INF),
    (("openable",), lambda s: 1.0 if s else 5.0),
    (("can_step_aside",), lambda s: 1.0 if s else 8.0),
    (("movable", "openable"), lambda s: 1.0 if s else INF),
    (("movable", "openable"), lambda s: 1.0 if len(s) == 2 else INF),
    ((), lambda s: INF),
    ((), lambda s: 3.0),
]


@st.composite
def problems(draw: st.DrawFn, max_side: int = 7, max_objects: int = 6) -> tuple[JointProblem, int]:
    w = draw(st.integers(2, max_side))
    h = draw(st.integers(1, max_side))
    cells = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    walls = draw(st.sets(cells, max_size=w * h // 4))
    free = sorted(set(itertools.product(range(w), range(h))) - walls)
    objects: list[JointObject] = []
    interventions: list[Intervention] = []
    for n in range(draw(st.integers(0, max_objects))):
        if not free:
            break
        affs, rule = KINDS[draw(st.integers(0, len(KINDS) - 1))]
        fp = draw(st.lists(st.sampled_from(free), min_size=1, max_size=4, unique=True))
        admissible = tuple(a for a in affs if draw(st.integers(0, 5)) > 0)
        table = {
            F(sub): rule(F(sub))
            for r in range(len(admissible) + 1)
            for sub in itertools.combinations(admissible, r)
        }
        oid = f"obj_{n}"
        objects.append(JointObject(oid, tuple(fp), table))
        for a in admissible:
            effort = draw(st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0]))
            interventions.append(Intervention(oid, a, effort))
    costs = np.ones((h, w))
    for x, y in walls:
        costs[y, x] = INF
    for obj in objects:
        for x, y in obj.cells:
            costs[y, x] = max(o.current for o in objects if (x, y) in o.cells)
    start, goal = draw(cells), draw(cells)
    conn = draw(st.sampled_from([4, 8]))
    k = draw(st.integers(1, 3))
    return JointProblem(costs, start, goal, objects, interventions, conn), k


def names(result: JointResult) -> list[tuple[str, str]]:
    return [(m.object_id, m.affordance) for m in result.members]


def check_problem(problem: JointProblem, k: int) -> None:
    fast, ref = layered(problem, k), exhaustive(problem, k)
    assert names(fast) == names(ref)
    assert fast.objective is ref.objective
    assert fast.cost == ref.cost  # both replan the same set
    assert math.isclose(fast.effort, ref.effort)
    replanned = shortest_path(
        problem.costs_under(fast.members), problem.start, problem.goal, problem.connectivity
    ).cost
    assert fast.cost == replanned
    if fast.objective is Objective.RESTORE:
        assert fast.found == math.isfinite(fast.cost)
    else:
        assert fast.cost <= fast.baseline_cost
        assert fast.found == (fast.cost < fast.baseline_cost)
    assert len(fast.members) <= k


@settings(max_examples=800, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_layered_equals_exhaustive(case: tuple[JointProblem, int]) -> None:
    check_problem(*case)


@pytest.mark.slow
@settings(max_examples=8000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_side=10, max_objects=9))
def test_layered_equals_exhaustive_large_budget(case: tuple[JointProblem, int]) -> None:
    check_problem(*case)


# -- scene-level random scenes: the problem against costs.py itself ------------------------------

VOCAB = bundled().vocabulary
TYPES = ["chair", "cart", "cabinet", "door", "person"]


@st.composite
def scenes(draw: st.DrawFn, max_side: int = 6) -> tuple[Scene, int, str, int]:
    w = draw(st.integers(2, max_side))
    h = draw(st.integers(1, max_side))
    cells = st.tuples(st.integers(0, w - 1), st.integers(0, h - 1))
    walls = draw(st.sets(cells, max_size=w * h // 4))
    objects = []
    for n in range(draw(st.integers(0, 5))):
        kind = draw(st.sampled_from(TYPES))
        fp = draw(st.lists(cells, min_size=1, max_size=3, unique=True))  # walls included
        states = {a: draw(st.booleans()) for a in VOCAB.types[kind].affordances}
        objects.append(SceneObject(f"{kind}_{n}", kind, tuple(fp), states))
    scene = Scene(
        map=GridMap.from_wall_cells(w, h, walls),
        robot=Robot(draw(cells), draw(st.sampled_from(list(Heading)))),
        task=Task(start=(0, 0), goal=draw(cells), goal_label="bookshelf"),
        objects=tuple(objects),
    )
    return (
        scene,
        draw(st.integers(1, 3)),
        draw(st.sampled_from(sorted(VOCAB.profiles))),
        draw(st.sampled_from([4, 8])),
    )


def unfulfilled(scene: Scene) -> list[CandidatePair]:
    """What the SPARQL enumeration admits: every unfulfilled affordance the type admits."""
    from rdflib import URIRef

    return [
        CandidatePair(o.id, a, URIRef(f"urn:{o.id}"), URIRef(f"urn:{o.id}:{a}"))
        for o in scene.objects
        for a in sorted(o.unfulfilled())
    ]


def brute_from_scene(
    scene: Scene, pairs: list[CandidatePair], k: int, profile: str, conn: int
) -> list[tuple[float, int, float, tuple[Any, ...], list[Any]]]:
    """Every subset replanned on the rules' cost map of the scene with those affordances
    fulfilled."""
    prof = VOCAB.profiles[profile]
    start, goal = scene.robot.cell, scene.task.goal
    out = []
    for r in range(1, k + 1):
        for combo in itertools.combinations(pairs, r):
            changed = apply_members(scene, combo)  # type: ignore[arg-type]
            c = shortest_path(scene_cost_map(changed, prof).costs, start, goal, conn).cost
            effort = sum(VOCAB.effort(scene.object(p.object_id).type, p.affordance) for p in combo)
            out.append((c, r, effort, combo, [(p.object_id, p.affordance) for p in combo]))
    return out


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_scene_problem_matches_cost_map(case: tuple[Scene, int, str, int]) -> None:
    scene, k, profile, conn = case
    prof = VOCAB.profiles[profile]
    pairs = unfulfilled(scene)
    problem = build_problem(scene, pairs, prof, bundled(), conn)
    # the problem's cost map for every subset is costs.py's map of the changed scene
    for r in range(0, min(k, len(pairs)) + 1):
        for combo in itertools.combinations(problem.interventions, r):
            expected = scene_cost_map(apply_members(scene, combo), prof).costs
            np.testing.assert_array_equal(problem.costs_under(combo), expected)
    result = explain_joint_from(scene, pairs, prof, bundled(), max_changes=k,
                                connectivity=conn)
    ref = exhaustive(problem, k)
    # the same set, listed in the order the sentence names it (nearest first)
    assert sorted((m.object_id, m.affordance) for m in result.members) == sorted(names(ref))
    assert result.members == mention_order(result.members)
    assert result.method == "layered"
    evaluated = brute_from_scene(scene, pairs, k, profile, conn)
    if math.isinf(result.baseline_cost):
        feasible = [e for e in evaluated if math.isfinite(e[0])]
        if feasible:
            size = min(e[1] for e in feasible)
            assert len(result.members) == size
            assert math.isclose(result.resulting_cost, min(e[0] for e in feasible if e[1] == size))
            assert result.status is Status.BLOCKED_EXPLAINED and result.restores_feasibility
        else:
            assert result.members == () and result.status is Status.BLOCKED_UNEXPLAINED
    else:
        best = min([e[0] for e in evaluated], default=result.baseline_cost)
        assert math.isclose(result.resulting_cost, min(best, result.baseline_cost))


# -- hand-made scenes --------------------------------------------------------------------------

CORRIDOR = ["#########", "#.......#", "#########"]


def corridor(*objects: SceneObject) -> Scene:
    return Scene(
        map=GridMap.from_rows(CORRIDOR),
        robot=Robot((1, 1), Heading.EAST),
        task=Task(start=(1, 1), goal=(7, 1), goal_label="bookshelf"),
        objects=objects,
        name="corridor",
    )


def run(scene: Scene, k: int = 3, profile: str = "affordnav", method: Any = "auto") -> Any:
    return explain_joint_from(
        scene, unfulfilled(scene), VOCAB.profiles[profile], bundled(), max_changes=k,
        method=method,
    )


def chair(n: int, x: int) -> SceneObject:
    return SceneObject(f"chair_{n}", "chair", ((x, 1),), {"movable": False})


def test_two_chairs_in_one_corridor_need_both() -> None:
    scene = corridor(chair(1, 3), chair(2, 5))
    for method in ("layered", "exhaustive"):
        e = run(scene, method=method)
        assert [m.object_id for m in e.members] == ["chair_1", "chair_2"]
        assert e.status is Status.BLOCKED_EXPLAINED and e.restores_feasibility
        assert e.resulting_cost == 6.0 and e.total_effort == 6.0
        assert e.resulting_path[0] == (1, 1) and e.resulting_path[-1] == (7, 1)
        assert e.sentence == (
            "Please move the first chair and the second chair in front of me so I can "
            "continue to the bookshelf."
        )


def test_chair_and_cart_sentence_names_both() -> None:
    cart = SceneObject("cart_1", "cart", ((5, 1),), {"movable": False})
    e = run(corridor(chair(1, 3), cart))
    assert e.sentence == (
        "Please move the chair and the cart in front of me so I can continue to the bookshelf."
    )


def test_two_chairs_need_both_so_one_change_is_not_enough() -> None:
    e = run(corridor(chair(1, 3), chair(2, 5)), k=1)
    assert e.members == () and e.status is Status.BLOCKED_UNEXPLAINED
    assert e.sentence == "No change I know of would let me reach the bookshelf."
    assert math.isinf(e.resulting_cost) and e.resulting_path == ()


def test_a_single_change_suffices() -> None:
    door = SceneObject("door_1", "door", ((5, 1),), {"openable": False})
    e = run(corridor(chair(1, 3), door))
    assert [(m.object_id, m.affordance) for m in e.members] == [("chair_1", "movable")]
    assert e.resulting_cost == 10.0  # the closed door stays: a set of one is the smallest


def test_nothing_suffices_is_honest() -> None:
    # the cart is already moved (no candidate) and the wall at (5, 1) stays
    wall = SceneObject("cart_1", "cart", ((6, 1),), {"movable": True})
    rows = ["#########", "#....#..#", "#########"]
    scene = Scene(
        GridMap.from_rows(rows),
        Robot((1, 1)),
        Task((1, 1), (7, 1), "bookshelf"),
        (chair(1, 3), wall),
    )
    e = run(scene)
    assert e.members == () and e.status is Status.BLOCKED_UNEXPLAINED
    assert e.sentence == "No set of up to 3 changes I know of would let me reach the bookshelf."


def test_cabinet_needs_both_affordances_under_the_paper_profile() -> None:
    cab = SceneObject("cabinet_1", "cabinet", ((4, 1),), {"movable": False, "openable": False})
    paper = run(corridor(cab), profile="paper")
    assert [m.affordance for m in paper.members] == ["movable", "openable"]
    assert paper.sentence == (
        "Please move and open the cabinet in front of me so I can continue to the bookshelf."
    )
    mine = run(corridor(cab), profile="affordnav")
    assert [m.affordance for m in mine.members] == ["openable"]  # effort 2 beats move's 3


def test_overlapping_hard_objects_must_both_change() -> None:
    cart = SceneObject("cart_1", "cart", ((4, 1),), {"movable": False})
    e = run(corridor(chair(1, 4), cart))
    assert [m.object_id for m in e.members] == ["cart_1", "chair_1"]


def test_improving_variant_takes_the_best_cost_by_fewest_changes() -> None:
    rows = ["#########", "#.......#", "#.#####.#", "#.......#", "#########"]
    door = SceneObject("door_1", "door", ((3, 1),), {"openable": False})
    person = SceneObject("person_1", "person", ((5, 1),), {"can_step_aside": False})
    scene = Scene(
        GridMap.from_rows(rows), Robot((1, 1)), Task((1, 1), (7, 1), "bookshelf"), (door, person)
    )
    e = run(scene)
    assert e.baseline_cost == 10.0  # round the loop: 4 + 2 + 4
    assert [m.object_id for m in e.members] == ["door_1", "person_1"]
    assert e.resulting_cost == 6.0 and e.status is Status.ROUTE_IMPROVABLE
    assert e.sentence == (
        "Please open the door in front of me, and could the person in front of me please "
        "step aside, so my route to the bookshelf is 4 steps shorter?"
    )
    single = run(scene, k=1)
    assert single.members == () and single.status is Status.ROUTE_CLEAR


def test_non_monotone_tables_fall_back_to_exhaustive() -> None:
    costs = np.array([[1.0, 2.0, 1.0]])
    odd = JointObject(
        "odd", ((1, 0),), {F(): 2.0, F({"a"}): 1.0, F({"b"}): 1.0, F({"a", "b"}): 5.0}
    )
    ivs = [Intervention("odd", "a", 1.0), Intervention("odd", "b", 1.0)]
    p = JointProblem(costs, (0, 0), (2, 0), [odd], ivs)
    assert not p.monotone
    assert solve(p).method == "exhaustive"
    with pytest.raises(ValueError, match="monotone"):
        layered(p)


def test_inconsistent_base_costs_are_refused() -> None:
    obj = JointObject("c", ((0, 0),), {F(): INF, F({"movable"}): 1.0})
    with pytest.raises(ValueError, match="occupants"):
        JointProblem(np.ones((1, 2)), (0, 0), (1, 0), [obj], [])


@pytest.mark.parametrize("reasoner", ["native"])
def test_explain_joint_runs_the_sparql_pipeline(reasoner: Any) -> None:
    cart = SceneObject("cart_1", "cart", ((5, 1),), {"movable": False})
    e = explain_joint(corridor(chair(1, 3), cart), reasoner=reasoner)
    assert sorted(e.candidates) == [("cart_1", "movable"), ("chair_1", "movable")]
    assert [m.object_id for m in e.members] == ["chair_1", "cart_1"]  # as the sentence says
    assert e.sentence.startswith("Please move the chair and the cart in front of me")


def grid_problem(rows: list[str], objects: dict[str, str], k: int = 1) -> JointProblem:
    """A problem from rows: ``#`` wall, ``.`` free, a digit that cost, a letter an object's cell.

    ``objects`` maps a letter to an object id; each object is hard (inf) and cleared (1) by
    ``movable`` at effort 1. ``S`` and ``G`` are the start and the goal (free cells).
    """
    costs = np.ones((len(rows), len(rows[0])))
    cells: dict[str, list[tuple[int, int]]] = {}
    start = goal = (0, 0)
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            if ch == "#":
                costs[y, x] = INF
            elif ch.isdigit():
                costs[y, x] = float(ch)
            elif ch in objects:
                costs[y, x] = INF
                cells.setdefault(ch, []).append((x, y))
            elif ch == "S":
                start = (x, y)
            elif ch == "G":
                goal = (x, y)
    objs = [
        JointObject(objects[ch], tuple(cs), {F(): INF, F({"movable"}): 1.0})
        for ch, cs in cells.items()
    ]
    ivs = [Intervention(o.id, "movable", 1.0) for o in objs]
    return JointProblem(costs, start, goal, objs, ivs)


def test_a_shortcut_through_a_spent_object_is_kept() -> None:
    # chair A (two cells, one a shortcut near the start) and cart B each restore the route:
    # {A} costs 13 via the shortcut, {B} costs 15; the cell after the shortcut is also
    # reachable without any change, more dearly, round the detour, which must not hide it
    rows = [
        "SA.153AG",
        ".#.####.",
        ".#.B....",
        ".#.#####",
        "...#####",
    ]
    p = grid_problem(rows, {"A": "chair_1", "B": "cart_1"})
    for solver in (layered, exhaustive):
        r = solver(p, 1)
        assert names(r) == [("chair_1", "movable")] and r.cost == 13.0


@pytest.mark.parametrize("first", ["chair_2", "chair_10"])
def test_ties_go_to_the_natural_order(first: str) -> None:
    # two equal corridors, one chair each: the tie goes to chair_2 whichever is met first
    other = "chair_10" if first == "chair_2" else "chair_2"
    rows = ["S.A..", ".###.", ".B..G"]
    p = grid_problem(rows, {"A": first, "B": other})
    for solver in (layered, exhaustive):
        assert names(solver(p, 1)) == [("chair_2", "movable")]


TWO = {F(): INF, F({"movable"}): 1.0, F({"openable"}): 1.0, F({"movable", "openable"}): 1.0}


def test_tie_between_affordances_of_one_object_goes_to_the_natural_order() -> None:
    # the slow property test's falsifying example: the only route, (0,0) (1,0) (1,1) (1,2)
    # (0,2), needs one change to obj_5 (on (1,0) and the goal) and one to obj_0 (the goal);
    # all efforts are 0, so the four sets tie and {obj_0/movable, obj_5/movable} is first in
    # natural order. The search spent obj_5 (index 8) before obj_0 (index 0), and a frozenset
    # {8, 0} iterates as 8, 0: comparing unsorted member tuples chose obj_5/openable.
    one = {F(): INF, F({"movable"}): 1.0}
    objs = [
        JointObject("obj_0", ((0, 2),), TWO),
        JointObject("obj_1", ((0, 1),), TWO),
        JointObject("obj_2", ((0, 1),), one),
        JointObject("obj_3", ((0, 1),), one),
        JointObject("obj_4", ((0, 1),), TWO),
        JointObject("obj_5", ((0, 1), (0, 2), (1, 0)), TWO),
        JointObject("obj_6", ((0, 1),), {F(): INF}),
        JointObject("obj_7", ((0, 1),), {F(): INF}),
    ]
    ivs = [Intervention(o.id, a, 0.0) for o in objs for a in sorted(o.affordances)]
    p = JointProblem([[INF, INF], [INF, 1.0], [INF, 1.0]], (0, 0), (0, 2), objs, ivs)
    for solver in (layered, exhaustive):
        r = solver(p, 2)
        assert names(r) == [("obj_0", "movable"), ("obj_5", "movable")], solver
        assert r.cost == 4.0


def test_select_depends_on_the_set_not_on_member_order() -> None:
    a, b = Intervention("obj_0", "openable", 0.0), Intervention("obj_5", "movable", 0.0)
    c = Intervention("obj_0", "movable", 0.0)
    sets = [_Evaluated((b, c), 4.0, 0.0), _Evaluated((a, b), 4.0, 0.0)]
    for objective in Objective:
        for items in (sets, sets[::-1]):
            chosen = select(items, objective)
            assert chosen is not None and set(chosen.members) == {b, c}


@pytest.mark.parametrize("order", [("chair_2", "chair_02"), ("chair_02", "chair_2")])
def test_ids_with_equal_natural_keys_tie_by_the_raw_id(order: tuple[str, str]) -> None:
    # "chair_2" and "chair_02" have the same natural key; the raw id decides ("0" < "2"),
    # whichever object is listed (and met) first
    rows = ["S.A..", ".###.", ".B..G"]
    p = grid_problem(rows, {"A": order[0], "B": order[1]})
    for solver in (layered, exhaustive):
        assert names(solver(p, 1)) == [("chair_02", "movable")]


def test_worked_example_is_what_its_script_builds(
    tmp_path: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    """The files, and what the script prints: docs/joint.md §5 shows it (it once listed the
    members in another order than the script prints them). ``build_joint.py [OUT_DIR]`` makes
    OUT_DIR (it was a traceback: 'directory ... does not exist')."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    here = root / "examples" / "joint"
    spec = importlib.util.spec_from_file_location("build_joint", here / "build_joint.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / "new" / "folder"
    module.main(out)
    doc = (root / "docs" / "joint.md").read_text(encoding="utf-8")
    shown = doc.split("python3 examples/joint/build_joint.py", 1)[1].split("```\n", 2)[1]
    assert capsys.readouterr().out == shown
    for name in ("scene.json", "scene.owl"):
        assert (out / name).read_bytes() == (here / name).read_bytes(), name
    e = explain_joint(here / "scene.owl")
    assert e.sentence == (
        "Please move the chair and the cart in front of me so I can continue to the bookshelf."
    )
    assert [m.object_id for m in e.members] == ["chair_1", "cart_1"] and e.resulting_cost == 10.0


def chairs_in_a_row(n: int) -> Scene:
    """A corridor blocked by ``n`` chairs: only all of them moved give the route back."""
    width = n + 6
    return Scene(
        map=GridMap.from_rows(["#" * width, "#" + "." * (width - 2) + "#", "#" * width]),
        robot=Robot((1, 1), Heading.EAST),
        task=Task(start=(1, 1), goal=(width - 2, 1), goal_label="bookshelf"),
        objects=tuple(chair(i, 2 + i) for i in range(n)),
        name="chairs",
    )


def test_an_exhaustive_search_too_large_names_the_api_parameters() -> None:
    """Through the Python API the refusal names ``max_changes`` and ``method``, not the
    command line's ``--max-changes``/``--method`` (which the CLI still names: test_joint_io)."""
    with pytest.raises(ArgumentError) as caught:
        explain_joint(chairs_in_a_row(24), max_changes=1000, method="exhaustive",
                      validate=False)
    assert str(caught.value) == (
        "max_changes: the exhaustive search would replan more than 100000 sets: after 55454 "
        "smaller ones, the 24 changes give 134596 sets of 6; lower max_changes or use "
        "method='layered'")
    assert caught.value.exit_code == 2 and isinstance(caught.value, ValueError)
    assert pickle.loads(pickle.dumps(caught.value)).args == caught.value.args


def test_candidates_of_objects_not_in_the_scene_are_one_unknown_name_line() -> None:
    """A KeyError before, printed with quotes round the message and a list's brackets."""
    from rdflib import URIRef

    scene = corridor(chair(1, 3))
    with pytest.raises(UnknownName) as caught:
        pair = CandidatePair("chair_9", "movable", URIRef("urn:chair_9"), URIRef("urn:chair_9:m"))
        explain_joint_from(scene, [pair], VOCAB.profiles[
            "affordnav"], bundled())
    assert str(caught.value) == "pairs: candidates name objects not in scene 'corridor': chair_9"
