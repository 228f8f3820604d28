"""The stream explainer: every update equals explaining the same scene from scratch."""

from __future__ import annotations

import importlib.util
import json
import random
import shutil
from dataclasses import replace
from pathlib import Path
from types import ModuleType

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rdflib import Graph

from affordnav.cli import main
from affordnav.errors import AffordnavError, ArgumentError, InvalidScene, ValidationFailed
from affordnav.explanation.explainer import explain, reason, resolve_profile
from affordnav.explanation.stream import (
    Explainer,
    MoveObject,
    MoveRobot,
    PutObject,
    RemoveObject,
    SetState,
    SetTask,
    apply_changes,
    describe,
    diff,
    explain_series,
)
from affordnav.knowledge.base import bundled
from affordnav.knowledge.base import load as load_kb
from affordnav.reasoning.rules import infer
from affordnav.scene.io import save
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import scene_to_graph
from affordnav.validation import load
from kb_edits import edited_shapes

ROOT = Path(__file__).resolve().parents[1]
SERIES = ROOT / "examples" / "series"


def _module(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SCENES: list[Scene] = _module(SERIES / "build_series.py").timesteps()


def _pairs(ps: object) -> list[tuple[str, str]]:
    return [(p.object_id, p.affordance) for p in ps]  # type: ignore[attr-defined]


def _check_equal(ex: Explainer, scene: Scene, validate: bool = False, **options: int) -> None:
    """The explainer's state is exactly what a from-scratch run builds for ``scene``."""
    assert ex.scene == scene
    assert ex.explanation == explain(scene, validate=validate, **options)
    assert set(ex.abox()) == set(scene_to_graph(scene))
    reasoned = reason(scene, resolve_profile(options.get("profile")), validate=False)
    assert set(ex.inferred()) == set(reasoned.inferred)
    assert _pairs(ex.pairs) == _pairs(reasoned.pairs)


def test_series_example_has_at_least_ten_steps_and_starts_with_the_library() -> None:
    assert len(SCENES) >= 10
    library = _module(ROOT / "examples" / "library" / "build_library.py").timesteps()
    assert SCENES[: len(library)] == library
    assert [s.timestep for s in SCENES] == list(range(len(SCENES)))


def test_series_files_are_what_the_script_builds() -> None:
    for scene in SCENES:
        path = SERIES / f"scene_t{scene.timestep:03d}.owl"
        assert load.load(path) == scene


def test_replay_equals_from_scratch_at_every_step() -> None:
    ex = Explainer(SCENES[0])  # validates: first from scratch, then changed individuals
    assert ex.local_rules
    _check_equal(ex, SCENES[0], validate=True)
    for scene in SCENES[1:]:
        ex.update(scene)
        _check_equal(ex, scene, validate=True)
    assert ex.rebuilds == 0


def test_replay_by_change_objects_equals_from_scratch() -> None:
    ex = Explainer(SCENES[0], validate=False)
    for before, after in zip(SCENES, SCENES[1:], strict=False):
        delta = diff(before, after)
        assert delta is not None
        assert replace(apply_changes(before, delta), timestep=after.timestep) == after
        ex.update(delta)
        _check_equal(ex, after)


def _random_scene(rng: random.Random) -> Scene:
    size = 14
    walls = {(x, y) for x in range(size) for y in range(size)
             if x in (0, size - 1) or y in (0, size - 1) or (y == 7 and x % 5 != 2)}
    free = [(x, y) for x in range(size) for y in range(size) if (x, y) not in walls]
    v = bundled().vocabulary
    objects = []
    for i, cell in enumerate(rng.sample(free[2:-2], 10)):
        t = rng.choice(sorted(v.types))
        extra = [c for c in free if abs(c[0] - cell[0]) + abs(c[1] - cell[1]) == 1][:1]
        cells = (cell, *extra) if rng.random() < 0.3 else (cell,)
        objects.append(SceneObject(f"{t}_{i}", t, cells,
                                   {a: rng.random() < 0.4 for a in v.types[t].affordances}))
    return Scene(GridMap.from_wall_cells(size, size, walls), Robot(free[0], Heading.EAST),
                 Task(free[0], free[-1], "bookshelf"), tuple(objects), 0, "random")


def _random_change(rng: random.Random, scene: Scene, free: list[tuple[int, int]],
                   serial: int) -> list:  # type: ignore[type-arg]
    v = bundled().vocabulary
    kind = rng.choice(["robot", "state", "move", "add", "remove", "state", "task"])
    objs = list(scene.objects)
    if kind == "task":  # a new errand, sometimes from where the robot stands
        start = scene.robot.cell if rng.random() < 0.5 else rng.choice(free)
        task = SetTask(Task(start, rng.choice(free), rng.choice(["bookshelf", "desk", ""])))
        return [task, MoveRobot(rng.choice(free))] if rng.random() < 0.3 else [task]
    if kind == "robot" or not objs:
        return [MoveRobot(rng.choice(free), rng.choice(list(Heading)))]
    obj = rng.choice(objs)
    if kind == "state":
        a = rng.choice(sorted(obj.affordances))
        flip: list = [SetState(obj.id, a, not obj.affordances[a])]  # type: ignore[type-arg]
        return flip + [MoveRobot(rng.choice(free))] if rng.random() < 0.3 else flip
    if kind == "move":
        return [MoveObject(obj.id, (rng.choice(free),))]
    if kind == "remove":
        return [RemoveObject(obj.id)]
    t = rng.choice(sorted(v.types))
    new = SceneObject(f"{t}_new{serial}", t, (rng.choice(free),),
                      {a: False for a in v.types[t].affordances})
    return [PutObject(new), MoveRobot(rng.choice(free))] if rng.random() < 0.3 else [PutObject(new)]


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("connectivity", [4, 8])
def test_random_changes_equal_from_scratch(seed: int, connectivity: int) -> None:
    rng = random.Random(seed)
    scene = _random_scene(rng)
    free = [(x, y) for x in range(14) for y in range(14) if not scene.map.walls[y, x]]
    ex = Explainer(scene, validate=False, connectivity=connectivity)
    for step in range(25):
        ex.update(_random_change(rng, ex.scene, free, step))
        assert ex.explanation == explain(ex.scene, validate=False, connectivity=connectivity)
        assert set(ex.abox()) == set(scene_to_graph(ex.scene))
        # the rules' conclusions, patched per changed object, are those of a full run
        assert set(ex.inferred()) == set(infer(scene_to_graph(ex.scene)))
    _check_equal(ex, ex.scene, connectivity=connectivity)


def _hostile_step(rng: random.Random, scene: Scene, free: list[tuple[int, int]]) -> Scene:
    """The next scene of a perception that disagrees with itself: an id reused with another
    type, probabilities that come and go, a robot that only turns, several objects moved at
    once (onto each other, onto walls), a goal or robot on a wall or off the map, a wall
    that appears or goes, a scene that changes its name."""
    v = bundled().vocabulary
    objects = list(scene.objects)
    kind = rng.choice(["retype", "probability", "turn", "several", "goal", "robot", "wall",
                       "rename", "drop"])
    def cell(off_map: bool = True) -> tuple[int, int]:  # a free cell, else a wall or off it
        bad = [(0, 0), (3, 7), (13, 9)] + ([(20, 3), (-1, 2)] if off_map else [])
        return rng.choice(free) if rng.random() < 0.6 else rng.choice(bad)

    if kind == "retype" and objects:
        k = rng.randrange(len(objects))
        t = rng.choice(sorted(v.types))
        objects[k] = SceneObject(objects[k].id, t, objects[k].cells,
                                 {a: rng.random() < 0.5 for a in v.types[t].affordances})
    elif kind == "probability" and objects:
        k = rng.randrange(len(objects))
        o = objects[k]
        p = {a: rng.choice([0.0, 0.3, 1.0]) for a in o.affordances if rng.random() < 0.7}
        objects[k] = SceneObject(o.id, o.type, o.cells, o.affordances, p)
    elif kind == "turn":
        scene = replace(scene, robot=Robot(scene.robot.cell, rng.choice(list(Heading))))
    elif kind == "several" and objects:
        for k in rng.sample(range(len(objects)), min(3, len(objects))):
            o = objects[k]
            objects[k] = SceneObject(o.id, o.type, tuple({cell(False), cell(False)}),
                                     {a: rng.random() < 0.5 for a in o.affordances})
    elif kind == "goal":
        scene = replace(scene, task=Task(scene.task.start, cell(),
                                         rng.choice(["bookshelf", "door", ""])))
    elif kind == "robot":
        scene = replace(scene, robot=Robot(cell(), scene.robot.heading))
    elif kind == "wall":
        walls = scene.map.walls.copy()
        x, y = rng.choice(free)
        walls[y, x] = not walls[y, x]
        scene = replace(scene, map=GridMap(walls))
    elif kind == "rename":
        scene = replace(scene, name=rng.choice(["random", "random_b"]))
    elif objects:
        objects.pop(rng.randrange(len(objects)))
    return replace(scene, objects=tuple(objects), timestep=scene.timestep + 1)


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 2**32), st.sampled_from([4, 8]))
def test_hostile_sequences_equal_from_scratch_refusals_included(seed: int,
                                                                connectivity: int) -> None:
    """Every update of a sequence whose timesteps disagree equals ``explain()`` of the same
    scene: the explanation and the ABox, or the same refusal (type and every line) with the
    explainer left at the last good timestep."""
    rng = random.Random(seed)
    scene = _random_scene(rng)
    free = [(x, y) for x in range(14) for y in range(14) if not scene.map.walls[y, x]]
    ex = Explainer(scene, connectivity=connectivity)
    for _ in range(12):
        new = _hostile_step(rng, ex.scene, free)
        try:
            want = explain(new, connectivity=connectivity)
        except AffordnavError as scratch:
            before = ex.scene
            with pytest.raises(type(scratch)) as streamed:
                ex.update(new)
            assert str(streamed.value) == str(scratch)
            assert ex.scene == before
            continue
        assert ex.update(new) == want
        assert set(ex.abox()) == set(scene_to_graph(new))


@pytest.mark.parametrize("seed", [4, 5])
def test_focused_validation_of_the_bundled_shapes_is_a_full_one(seed: int) -> None:
    """The bundled shapes say ``ans:validatedPerObject true``, so an update validates the
    changed objects alone: on random changes that land on walls, outside the map and on other
    objects' cells, it refuses exactly the updates a from-scratch validation refuses."""
    rng = random.Random(seed)
    scene = _random_scene(rng)
    anywhere = [(x, y) for x in range(-2, 17) for y in range(-2, 17)]
    ex = Explainer(scene)
    refused = 0
    for step in range(30):
        changes = _random_change(rng, ex.scene, anywhere, step)
        try:
            after = apply_changes(ex.scene, changes)
        except ValueError:
            continue  # the scene model refuses it before any validation
        after = replace(after, timestep=ex.scene.timestep + 1)  # as update numbers it
        try:
            explain(after)
        except ValidationFailed as scratch:
            refused += 1
            before = ex.scene
            with pytest.raises(ValidationFailed) as streamed:
                ex.update(changes)
            assert ex.scene == before
            # the same lines, naming the individuals of this timestep (…/t<NNN>#chair_3), not
            # of the first one the explainer keeps internally
            assert sorted(streamed.value.messages) == sorted(scratch.messages)
        else:
            ex.update(changes)
    assert refused >= 3


def test_options_are_kept_across_updates() -> None:
    ex = Explainer(SCENES[0], validate=False, ranking="effort", beta=2.0, top_k=3,
                   profile="paper")
    for scene in SCENES[1:6]:
        result = ex.update(scene)
        assert result == explain(scene, validate=False, ranking="effort", beta=2.0, top_k=3,
                                 profile="paper")


def test_invalid_change_is_refused_and_the_explainer_stays_put() -> None:
    ex = Explainer(SCENES[0])
    outside = SceneObject("chair_9", "chair", ((40, 40),), {"movable": False})
    with pytest.raises(ValidationFailed, match="chair_9"):
        ex.update([PutObject(outside)])
    assert ex.scene == SCENES[0]
    assert ex.update(SCENES[1]) == explain(SCENES[1])


def test_an_update_the_planner_refuses_leaves_the_explainer_at_the_last_good_timestep(
) -> None:
    """With ``validate=False`` a robot off the map reaches the planner, which refuses it; the
    explainer was left half patched: ``scene`` the refused one at t=1, ``explanation`` t=0's.
    The same for a scene with another map (a rebuild), whose refusal also counted as one."""
    first = SCENES[0]
    ex = Explainer(first, validate=False)
    off = replace(SCENES[1], robot=Robot((50, 1), Heading.EAST))
    with pytest.raises(ValueError, match="outside"):
        explain(off, validate=False)
    with pytest.raises(ValueError, match="outside"):
        ex.update(off)
    assert ex.scene == first and ex.explanation == explain(first, validate=False)
    walls = first.map.walls.copy()
    walls[1, 6] = True
    with pytest.raises(ValueError, match="outside"):
        ex.update(replace(off, map=GridMap(walls)))
    assert ex.scene == first and ex.rebuilds == 0
    _check_equal(ex, first)
    assert ex.update(SCENES[1]) == explain(SCENES[1], validate=False)


def test_a_state_that_is_no_boolean_is_refused_and_the_explainer_stays_put() -> None:
    """``SetState(..., "false")`` opened the cabinet (``bool("false")``) and explained that."""
    ex = Explainer(SCENES[0])
    with pytest.raises(InvalidScene, match="must be a boolean"):
        ex.update([SetState("cabinet_1", "openable", "false")])  # type: ignore[arg-type]
    assert ex.scene == SCENES[0] and ex.explanation == explain(SCENES[0])


@pytest.mark.parametrize("lam", [float("nan"), float("inf"), 0.0, -5.0])
def test_the_explainer_refuses_a_lambda_as_explain_does(lam: float) -> None:
    """Unchecked, Λ = NaN (or ≤ 0) made every restoring change worthless: 'No single change
    I know of would let me reach the bookshelf.' for the library at t0."""
    with pytest.raises(ValueError, match=r"^lam: must be a finite number in \(0, inf\)"):
        explain(SCENES[0], lam=lam)
    with pytest.raises(ValueError, match=r"^lam: must be a finite number in \(0, inf\)"):
        Explainer(SCENES[0], lam=lam)


@pytest.mark.parametrize(("timestep", "message"), [
    (-1, "timestep: must be at least 0, got -1"),
    ("3", "timestep: expected an integer, got '3' (str)"),
    (2.0, "timestep: expected an integer, got 2.0"),
])
def test_an_update_refuses_a_timestep_no_scene_file_can_hold(timestep: object,
                                                             message: str) -> None:
    """update(..., timestep=-1) or '3' was taken: the explainer then held a timestep that
    explain() refuses (SHACL: a non-negative xsd:integer) and that a saved .json cannot be
    read back with ('timestep: expected an integer, got a string "3"')."""
    ex = Explainer(SCENES[0])
    with pytest.raises(ArgumentError) as caught:
        ex.update([], timestep=timestep)  # type: ignore[arg-type]
    assert str(caught.value) == message and ex.scene == SCENES[0]


def test_a_shape_on_the_relations_is_checked_when_the_robot_moves(tmp_path: Path) -> None:
    """A robot move changes every object's relations; with a shape that reads them (here,
    added only to a copy of the shapes file) every object is validated again, as a
    from-scratch explain validates it."""
    kb = load_kb(None, edited_shapes(tmp_path, """
        ans:NearbyShape a sh:PropertyShape ;
            sh:targetClass an:SemanticObject ;
            sh:path an:distanceToRobot ;
            sh:maxInclusive 8.0 ;
            sh:message "is farther than 8 cells from the robot" ;
            sh:severity sh:Violation .
    """))
    first = SCENES[0]
    ex = Explainer(first, kb=kb)
    free = [(x, y) for y in range(first.map.height) for x in range(first.map.width)
            if not first.map.walls[y, x]]
    far = next(c for c in free
               if any((c[0] - o.cells[0][0]) ** 2 + (c[1] - o.cells[0][1]) ** 2 > 64
                      for o in first.objects))
    moved = replace(apply_changes(first, [MoveRobot(far)]), timestep=1)
    with pytest.raises(ValidationFailed, match="farther than 8 cells"):
        explain(moved, kb=kb)
    with pytest.raises(ValidationFailed, match="farther than 8 cells"):
        ex.update([MoveRobot(far)])
    assert ex.scene == first
    near = SCENES[1]
    assert ex.update(near) == explain(near, kb=kb)


JOINING_SHAPE = """
    ans:OneObjectPerCellShape a sh:NodeShape ;
        sh:targetClass an:SemanticObject ;
        sh:sparql [ a sh:SPARQLConstraint ;
            sh:message "shares a cell with {?other}" ;
            sh:prefixes <https://w3id.org/affordnav/shapes> ;
            sh:select \"\"\"
                SELECT $this ?other WHERE {
                    ?scene an:hasObject $this , ?other .
                    $this an:occupiesCell ?cell . ?other an:occupiesCell ?cell .
                    FILTER ($this != ?other)
                }\"\"\" ] .
"""


def test_the_cli_series_checks_a_shape_joining_two_objects_in_full(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``explain --series`` validates each file whole, as ``explain FILE`` does: a shape of
    the user's own that joins two objects (one cell each) catches the step that puts an
    object onto another's cell, which a focused validation of the moved object alone could
    not see (docs/stream.md)."""
    shapes = edited_shapes(tmp_path / "shapes", JOINING_SHAPE)
    first = SCENES[0]
    a, b = first.objects[0], first.objects[1]
    onto = replace(apply_changes(first, [MoveObject(a.id, b.cells)]), timestep=1)
    folder = tmp_path / "run"
    folder.mkdir()
    save(first, folder / "scene_t000.json")
    save(onto, folder / "scene_t001.json")
    assert main(["--shapes", str(shapes), "explain", str(folder / "scene_t001.json")]) == 1
    alone = capsys.readouterr().err
    assert "shares a cell with" in alone
    assert main(["--shapes", str(shapes), "explain", "--series", str(folder)]) == 1
    assert capsys.readouterr().err == alone.replace(  # the series names a step by its file
        str(folder / "scene_t001.json"), "scene_t001.json")
    assert main(["explain", "--series", str(folder)]) == 0  # the bundled shapes allow it



def test_an_update_checks_a_shape_joining_two_objects_in_full(tmp_path: Path) -> None:
    """A shape of the user's own that does not say ``ans:validatedPerObject true`` may join
    objects, so every update validates the whole scene: the change that puts an object onto
    another's cell fails as a from-scratch explain fails (a focused validation of the moved
    object alone passed it). The bundled shapes all say it, so their updates stay focused."""
    kb = load_kb(None, edited_shapes(tmp_path, JOINING_SHAPE))
    first = SCENES[0]
    a, b = first.objects[0], first.objects[1]
    ex = Explainer(first, kb=kb)
    with pytest.raises(ValidationFailed, match="shares a cell with") as scratch:
        explain(replace(apply_changes(first, [MoveObject(a.id, b.cells)]), timestep=1), kb=kb)
    with pytest.raises(ValidationFailed, match="shares a cell with") as streamed:
        ex.update([MoveObject(a.id, b.cells)])
    assert sorted(streamed.value.messages) == sorted(scratch.value.messages)  # t001's names
    assert ex.scene == first  # left at the last good timestep
    assert ex.update(SCENES[1]) == explain(SCENES[1], kb=kb)
    from affordnav.validation.shacl import bundled_program, program_of

    assert bundled_program().per_object and not program_of(kb).per_object
    Explainer(first).update([MoveObject(a.id, b.cells)])  # the bundled shapes allow it


def test_a_new_task_is_patched_not_rebuilt() -> None:
    scene = _random_scene(random.Random(7))
    free = [(x, y) for x in range(14) for y in range(14) if not scene.map.walls[y, x]]
    ex = Explainer(scene)  # validated, so the new task's cells are checked too
    for goal in free[-10:-60:-9]:
        new = replace(ex.scene, task=Task(ex.scene.robot.cell, goal, "bookshelf")).step()
        assert diff(ex.scene, new) == [SetTask(new.task)]
        assert ex.update(new) == explain(new)
        assert set(ex.abox()) == set(scene_to_graph(new))
    assert ex.rebuilds == 0
    wall = next((x, y) for y in range(14) for x in range(14) if scene.map.walls[y, x])
    with pytest.raises(ValidationFailed, match="wall"):
        ex.update([SetTask(Task(ex.scene.robot.cell, wall, "bookshelf"))])


def test_map_change_rebuilds() -> None:
    ex = Explainer(SCENES[0], validate=False)
    rows = SCENES[0].map.rows()
    rows[4] = "#.....##....#"[: len(rows[4])]
    other = SCENES[1].step(map=GridMap.from_rows(rows))
    assert diff(SCENES[1], other) is None
    assert ex.update(other) == explain(other, validate=False)
    assert ex.rebuilds == 1


def test_each_timestep_saves_as_its_own_abox(tmp_path: Path) -> None:
    ex = Explainer(SCENES[0], validate=False)
    for scene in SCENES[1:8]:
        ex.update(scene)
    path = ex.save(tmp_path / "scene_t007.owl")
    assert load.load(path) == SCENES[7]
    assert set(Graph().parse(path, format="xml")) == set(scene_to_graph(SCENES[7]))


def test_series_reports_what_changed_and_why() -> None:
    steps = list(explain_series(SCENES, validate=False))
    assert [s.timestep for s in steps] == list(range(len(SCENES)))
    by_t = {s.timestep: s for s in steps}
    assert by_t[1].events == ("I moved to (2, 3)",) and not by_t[1].changed
    assert "the cabinet was opened" in by_t[2].events and by_t[2].changed
    assert by_t[4].report.endswith("My route to the bookshelf is clear.")
    assert "the person stepped aside" in by_t[4].events
    assert "the cabinet is closed again" in by_t[6].events
    assert by_t[6].explanation.sentence.startswith("Please open the cabinet")
    assert "the person is gone" in by_t[5].events
    assert not any(s.rebuilt for s in steps[1:])


def test_a_series_step_explained_afresh_says_what_made_it_so() -> None:
    """A step whose scene has another name is explained from scratch; its report said "the map
    changed" when the map was the same."""
    first = SCENES[0]
    renamed = replace(first, name="library_b", timestep=1)
    walls = first.map.walls.copy()
    walls[1, 6] = True
    rebuilt = replace(renamed, map=GridMap(walls), timestep=2)
    steps = list(explain_series([first, renamed, rebuilt], validate=False))
    assert [s.rebuilt for s in steps] == [True, True, True]
    assert steps[1].events == ("the scene is now 'library_b'",)
    assert steps[2].events == ("the map changed",)
    both = replace(first, map=GridMap(walls), timestep=3)  # back to 'library', new map
    assert list(explain_series([first, renamed, both], validate=False))[2].events == (
        "the map changed", "the scene is now 'library'")


def test_an_id_that_comes_back_with_another_type_is_said_so() -> None:
    """Perception reused ``chair_1`` for a person: the report said "the person changed", of a
    person nobody had seen before."""
    first = SCENES[0]
    chair = first.object("chair_1")
    person = SceneObject("chair_1", "person", chair.cells, {"can_step_aside": False})
    second = replace(first.replace_object(person), timestep=1)
    steps = list(explain_series([first, second], validate=False))
    assert steps[1].events == ("the chair is now a person",)
    door = SceneObject("chair_1", "door", chair.cells, {"openable": True})
    assert describe(PutObject(door), second, second.replace_object(door)) == (
        "the person is now a door")
    moved = SceneObject("chair_1", "person", ((2, 3),), {"can_step_aside": False},
                        {"can_step_aside": 0.4})  # same type, other probabilities
    assert describe(PutObject(moved), second, second.replace_object(moved)) == (
        "the person changed")


def test_a_robot_that_only_turns_says_so() -> None:
    """It said "I moved to (1, 3), facing west" of a robot that had not left its cell."""
    first = SCENES[0]
    turned = replace(first, robot=Robot(first.robot.cell, Heading.WEST), timestep=1)
    steps = list(explain_series([first, turned], validate=False))
    assert steps[1].events == ("I turned to face west",)
    assert describe(MoveRobot((2, 3), Heading.WEST), first, first) == (
        "I moved to (2, 3), facing west")


@pytest.mark.parametrize(("extra", "line"), [
    (["--uncertain"], "affordnav: --series: cannot be combined with --uncertain"),
    (["--reasoner", "pellet"], "affordnav: --reasoner: --series explains with the native rules "
                               "only"),
])
def test_cli_series_refuses_what_it_would_ignore(capsys: pytest.CaptureFixture[str],
                                                 extra: list[str], line: str) -> None:
    """``--series --uncertain`` ranked by plain utility and ``--series --reasoner pellet`` ran
    the native rules, both with exit 0, as if asked for nothing (``--rosbag`` refuses both)."""
    assert main(["explain", "--series", str(SERIES), *extra]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.strip() == line


def test_cli_series_refuses_a_file_whose_timestep_is_not_its_names(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """``scene_t001.owl`` holding timestep 5 was explained second and reported as t=5,
    before ``scene_t002.owl``'s t=2."""
    for source in [*(SERIES / f"scene_t00{t}.owl" for t in range(3)), SERIES / "catalog-v001.xml"]:
        shutil.copy(source, tmp_path / source.name)
    second = tmp_path / "scene_t001.owl"
    save(replace(load.load(second), timestep=5), second)
    assert main(["explain", "--series", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip() == (f"affordnav: {second}: holds timestep 5, but its name says 1; "
                                    "a series file is named after its timestep")


def test_cli_series(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["explain", "--series", str(SERIES)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2].startswith("* t=2: the cabinet was opened.")
    assert len([line for line in out if "t=" in line]) == len(SCENES)
    target = tmp_path / "series.json"
    assert main(["explain", "--series", str(SERIES), "--format", "json", "-o", str(target)]) == 0
    data = json.loads(target.read_text())
    assert [d["timestep"] for d in data] == list(range(len(SCENES)))
    assert data[2]["changed"] is True and data[1]["changed"] is False
    assert main(["explain"]) == 2
    assert main(["explain", "--series", str(tmp_path)]) == 2
