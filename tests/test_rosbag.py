"""A recorded run explained step by step equals the same scenes built by hand and explained
from scratch, in both rosbag2 storage formats.

The scenario is written twice: in cells (the ground truth, turned into affordnav-scene/1 JSON
text by hand) and in metres (map origin offset, 0.25 m cells, footprints as polygons) into a
bag with ``rosbags``. A door opens, a person steps aside and walks off, a cart appears, the
robot drives; objects are published at 10 Hz, the pose at 2 Hz.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.explanation.explainer import explain
from affordnav.explanation.result import Status
from affordnav.explanation.timeline import explain_rosbag
from affordnav.rosbag.scenes import ReadOptions, read_scenes
from affordnav.rosbag.topics import Topics
from affordnav.rosbag.writer import BagWriter, ObjectRecord
from affordnav.scene.json_io import scene_from_json_text
from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task

RES = 0.25
ORIGIN = (-1.0, -2.0)
ROWS = [
    "################",
    "#.....###......#",
    "#.....###......#",
    "#..............#",
    "#.....###......#",
    "#.....###......#",
    "################",
]
H, W = len(ROWS), len(ROWS[0])
START, GOAL = (2, 3), (13, 3)
NS = 1_000_000_000


def metres(cell: tuple[int, int]) -> tuple[float, float]:
    """Centre of an affordnav cell in the map frame."""
    x, y = cell
    return (ORIGIN[0] + (x + 0.5) * RES, ORIGIN[1] + (H - 1 - y + 0.5) * RES)


def block(x0: int, y0: int, x1: int, y1: int, shrink: float = 0.2) -> list[tuple[float, float]]:
    """A polygon (metres) covering exactly the cells x0..x1, y0..y1 (inclusive)."""
    left, top = metres((x0, y0))
    right, bottom = metres((x1, y1))
    d = (0.5 - shrink) * RES
    return [(left - d, bottom - d), (right + d, bottom - d), (right + d, top + d),
            (left - d, top + d)]


# the world over time, in cells: (time s, robot cell or None, {id: (type, cells, states)})
DOOR = ("door", [(8, 3)], {"openable": False})
PERSON = ("person", [(6, 3), (7, 3)], {"can_step_aside": False})
EVENTS: list[tuple[float, dict[str, tuple[str, list[tuple[int, int]], dict[str, bool]]]]] = [
    (0.0, {"door_1": DOOR, "person_1": PERSON}),
    (1.0, {"door_1": DOOR, "person_1": ("person", [(6, 3), (7, 3)], {"can_step_aside": True})}),
    (1.5, {"door_1": DOOR, "person_1": ("person", [(9, 1)], {"can_step_aside": True})}),
    (2.0, {"door_1": ("door", [(8, 3)], {"openable": True}),
           "person_1": ("person", [(9, 1)], {"can_step_aside": True})}),
    (2.5, {"door_1": ("door", [(8, 3)], {"openable": True}),
           "cart_7": ("cart", [(9, y) for y in range(1, 6)], {"movable": False})}),
]
POSES = [(0.0, (2, 3), 0.0), (0.5, (3, 3), 0.0), (1.0, (4, 3), 0.1), (2.0, (5, 3), -0.2),
         (2.5, (6, 3), math.pi / 2 - 0.3)]
END = 3.0


def state_at(t: float) -> tuple[tuple[int, int], float, dict[str, tuple]]:
    pose = [p for p in POSES if p[0] <= t][-1]
    objects = [e for e in EVENTS if e[0] <= t][-1][1]
    return pose[1], pose[2], objects


def heading(yaw: float) -> str:
    return ["east", "north", "west", "south"][math.floor(yaw / (math.pi / 2) + 0.5) % 4]


def object_times() -> list[float]:
    return [round(k * 0.1, 3) for k in range(int(END * 10) + 1)]


def write_run(path: Path, storage: str, *, pose_type: str = "pose") -> None:
    topics = Topics(pose="/tf") if pose_type == "tf" else Topics()
    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    with BagWriter(path, storage, topics, pose_type=pose_type) as w:  # type: ignore[arg-type]
        w.map(0, values.astype(np.int8).ravel(), W, H, RES, ORIGIN)
        w.goal(1000, *metres(GOAL))
        pose_times = iter(POSES)
        pending = next(pose_times)
        for t in object_times():
            t_ns = round(t * NS)
            while pending is not None and pending[0] <= t:
                x, y = metres(pending[1])
                # a pose off the cell centre by a little: the cell must not change
                w.pose(t_ns + 2000, x + 0.3 * RES, y - 0.2 * RES, pending[2])
                pending = next(pose_times, None)
            _, _, objects = state_at(t)
            records = [ObjectRecord(i, typ, block(min(c[0] for c in cells),
                                                  min(c[1] for c in cells),
                                                  max(c[0] for c in cells),
                                                  max(c[1] for c in cells)), states)
                       for i, (typ, cells, states) in objects.items()]
            w.objects(t_ns + 5000, records)


def hand_json(name: str, k: int, t: float) -> str:
    """The scene at time ``t`` written by hand in the JSON format (not from the bag)."""
    cell, yaw, objects = state_at(t)
    doc = {
        "format": "affordnav-scene/1", "name": name, "timestep": k,
        "map": {"rows": ROWS},
        "robot": {"cell": list(cell), "heading": heading(yaw)},
        "task": {"start": list(START), "goal": list(GOAL), "goal_label": "goal"},
        "objects": [{"id": i, "type": typ, "cells": [list(c) for c in cells],
                     "affordances": states} for i, (typ, cells, states) in objects.items()],
    }
    return json.dumps(doc)


@pytest.fixture(scope="module", params=["sqlite3", "mcap"])
def run_bag(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp(request.param) / "run"
    write_run(path, request.param)
    return path


def test_every_timestep_equals_the_hand_built_scene_explained_from_scratch(run_bag: Path):
    timeline = explain_rosbag(run_bag)
    times = object_times()
    assert [round(s.seconds, 3) for s in timeline.steps] == times
    assert timeline.skipped == 0
    assert timeline.rebuilds == 1  # one map, one goal: only the first step from scratch
    for k, step in enumerate(timeline.steps):
        expected_scene = scene_from_json_text(hand_json("run", k, times[k]), "hand.json")
        assert step.scene == expected_scene, f"step {k} at {times[k]} s"
        assert step.explanation == explain(expected_scene), f"step {k} at {times[k]} s"


def test_the_story_reads_as_it_happened(run_bag: Path):
    steps = explain_rosbag(run_bag).steps
    by_time = {round(s.seconds, 3): s for s in steps}
    first = by_time[0.0].explanation
    assert first.status is Status.ROUTE_IMPROVABLE
    assert first.factors[0].object_id == "person_1"
    assert by_time[1.0].events == ("I moved to (4, 3)", "the person stepped aside")
    assert by_time[2.0].explanation.status is Status.ROUTE_CLEAR or by_time[2.0].changed
    cart = by_time[2.5]
    assert cart.explanation.status is Status.BLOCKED_EXPLAINED
    assert cart.top_factor_name == "move cart_7"
    assert "a cart appeared" in "; ".join(cart.events)
    assert by_time[2.5].scene.robot.heading.value == "north"
    # republished unchanged snapshots change nothing
    assert not by_time[0.1].changed and by_time[0.1].events == ()


def test_tf_pose_and_storage_formats_agree(tmp_path: Path):
    a, b = tmp_path / "a", tmp_path / "b"
    write_run(a, "mcap", pose_type="tf")
    write_run(b, "sqlite3")
    tf = list(read_scenes(a, ReadOptions(topics=Topics(pose="/tf"))))
    plain = list(read_scenes(b))
    assert [t.scene.robot for t in tf] == [t.scene.robot for t in plain]
    assert [t.scene.objects for t in tf] == [t.scene.objects for t in plain]


def test_every_seconds_samples_the_latest_state(tmp_path: Path):
    path = tmp_path / "run"
    write_run(path, "sqlite3")
    timeline = explain_rosbag(path, ReadOptions(every=0.7))
    # ticks at 0, 0.7, 1.4, 2.1, 2.8 s; the first (0 s) comes before any message arrived
    assert [round(s.seconds, 3) for s in timeline.steps] == [0.7, 1.4, 2.1, 2.8]
    assert timeline.skipped == 1
    for k, step in enumerate(timeline.steps):
        expected = scene_from_json_text(hand_json("run", k, step.seconds), "hand.json")
        assert step.explanation == explain(expected)


def test_a_rotated_map_origin_is_handled(tmp_path: Path):
    """The grid rotated by 90°: a pose given in the map frame lands in the same cell."""
    path = tmp_path / "rot"
    theta = math.pi / 2
    c, s = math.cos(theta), math.sin(theta)
    origin = (5.0, 1.0)

    def world(cell: tuple[int, int]) -> tuple[float, float]:
        gx, gy = (cell[0] + 0.5) * RES, (H - 1 - cell[1] + 0.5) * RES
        return (origin[0] + c * gx - s * gy, origin[1] + s * gx + c * gy)

    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    with BagWriter(path, "mcap") as w:
        w.map(0, values.astype(np.int8).ravel(), W, H, RES, origin, origin_yaw=theta)
        w.goal(10, *world(GOAL))
        w.pose(20, *world(START), theta)  # facing the grid's +x: east
        corners = [(-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (-0.3, 0.3)]
        door = [(world((8, 3))[0] + dx * RES, world((8, 3))[1] + dy * RES) for dx, dy in corners]
        w.objects(30, [ObjectRecord("door_1", "door", door, {"openable": False})])
    (ts,) = list(read_scenes(path))
    assert ts.scene.robot == Robot(START, "east")  # type: ignore[arg-type]
    assert ts.scene.task == Task(START, GOAL, "goal")
    assert ts.scene.objects[0].cells == ((8, 3),)
    assert ts.scene.map == GridMap.from_rows(ROWS)


def test_costmap_costs_become_base_costs_and_utilities_reflect_them(tmp_path: Path):
    path = tmp_path / "cost"
    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    values = values.astype(np.int8)
    inflated = values.copy()
    # inflation of 50 in the row the robot would take through the door
    grid_row = H - 1 - 3
    inflated[grid_row, 9:12] = 50
    with BagWriter(path, "sqlite3") as w:
        w.map(0, inflated.ravel(), W, H, RES, ORIGIN)
        w.goal(10, *metres(GOAL))
        w.pose(20, *metres(START), 0.0)
        w.objects(30, [ObjectRecord("door_1", "door", block(8, 3, 8, 3), {"openable": False})])
    plain = explain_rosbag(path)
    based = explain_rosbag(path, ReadOptions(costmap_costs=True, costmap_scale=4.0))
    base = np.ones((H, W))
    base[3, 9:12] = 1 + 4.0 * 50 / 100
    grid = GridMap(GridMap.from_rows(ROWS).walls, base_costs=base)
    by_hand = Scene(grid, Robot(START), Task(START, GOAL, "goal"),
                    (SceneObject("door_1", "door", ((8, 3),), {"openable": False}),), 0, "cost")
    assert based.steps[0].explanation == explain(by_hand)
    # the route pays for the inflated band (or goes round it): C0 is higher than without
    assert based.steps[0].explanation.baseline_cost > plain.steps[0].explanation.baseline_cost
    path_cells = set(based.steps[0].explanation.baseline_path)
    assert (9, 3) in path_cells  # the only cell behind the door: paid for
    assert path_cells.isdisjoint({(10, 3), (11, 3)})  # elsewhere it keeps its clearance


def test_the_stream_with_base_costs_equals_from_scratch_at_every_timestep(tmp_path: Path):
    """The scenario on an inflated costmap: each update (objects open, move, appear over
    inflated cells) equals explaining its scene from scratch, base costs included."""
    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    values = values.astype(np.int8)
    rng = np.random.default_rng(3)
    free = values == 0
    values[free] = rng.integers(0, 99, size=int(free.sum()))
    inflated = tmp_path / "inflated2"
    with BagWriter(inflated, "sqlite3") as w:
        w.map(0, values.ravel(), W, H, RES, ORIGIN)
        w.goal(1000, *metres(GOAL))
        for t in object_times():
            cell, yaw, objects = state_at(t)
            t_ns = round(t * NS)
            w.pose(t_ns + 2000, *metres(cell), yaw)
            w.objects(t_ns + 5000, [ObjectRecord(i, typ, block(
                min(c[0] for c in cells), min(c[1] for c in cells), max(c[0] for c in cells),
                max(c[1] for c in cells)), states) for i, (typ, cells, states) in objects.items()])
    timeline = explain_rosbag(inflated, ReadOptions(costmap_costs=True))
    assert timeline.rebuilds == 1
    for step in timeline.steps:
        assert step.scene.map.base_costs is not None
        assert step.explanation == explain(step.scene), step.timestep


def test_an_object_the_costmap_marks_lethal_is_the_objects_not_a_wall(tmp_path: Path):
    """A costmap's obstacle layer marks the person; the semantic layer says who it is."""
    path = tmp_path / "lethal"
    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    values = values.astype(np.int8)
    values[H - 1 - 3, 6:8] = 100  # the person, seen by the obstacle layer
    with BagWriter(path, "mcap") as w:
        w.map(0, values.ravel(), W, H, RES, ORIGIN)
        w.goal(10, *metres(GOAL))
        w.pose(20, *metres(START), 0.0)
        w.objects(30, [ObjectRecord("person_1", "person", block(6, 3, 7, 3),
                                    {"can_step_aside": False})])
        w.objects(40, [])  # the person is gone, the costmap still shows the blob
    first, second = list(read_scenes(path))
    assert first.scene.map == GridMap.from_rows(ROWS)
    assert second.scene.map.is_wall((6, 3))  # nobody names it any more: the costmap decides
    e = explain_rosbag(path).steps[0].explanation
    assert e.factors[0].object_id == "person_1"


def test_cli_writes_the_timeline_directory_and_prints_the_changes(run_bag: Path,
                                                                   tmp_path: Path):
    from affordnav.cli import main

    out = tmp_path / "out"
    assert main(["explain", "--rosbag", str(run_bag), "-o", str(out), "--format", "json"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".affordnav-timeline", "explanations.json", "timeline.csv",
                     "timeline.json", "timeline.png"]
    doc = json.loads((out / "timeline.json").read_text())
    assert doc["format"] == "affordnav-timeline/1"
    assert len(doc["steps"]) == len(object_times())
    assert doc["steps"][25]["top_factor"] == "move cart_7"
    csv_lines = (out / "timeline.csv").read_text().splitlines()
    assert csv_lines[0] == "time,timestep,status,baseline_cost,top_factor,sentence,changed"
    assert csv_lines[26].startswith("2.500,25,blocked_explained,inf,move cart_7,")
    explanations = json.loads((out / "explanations.json").read_text())
    assert explanations[0]["factors"][0]["object"] == "person_1"
    assert (out / "timeline.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # a second run replaces the directory it wrote
    assert main(["explain", "--rosbag", str(run_bag), "-o", str(out)]) == 0
    assert (out / "explanations.txt").is_file() and not (out / "explanations.json").exists()


def short_bag(path: Path) -> Path:
    """A door on the way, closed at t0, opened at t1."""
    with BagWriter(path, "mcap") as w:
        values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
        w.map(0, values.astype(np.int8).ravel(), W, H, RES, ORIGIN)
        w.goal(10, *metres(GOAL))
        w.pose(20, *metres(START), 0.0)
        for k, open_ in enumerate([False, True]):
            w.objects(30 + k, [ObjectRecord("door_1", "door", block(8, 3, 8, 3),
                                            {"openable": open_})])
    return path


def test_cli_owl_format_writes_one_explained_abox_per_timestep(tmp_path: Path):
    from affordnav.cli import main
    from affordnav.scene.owl_io import load_scene

    path = short_bag(tmp_path / "short")
    out = tmp_path / "owl"
    assert main(["explain", "--rosbag", str(path), "-o", str(out), "--format", "owl"]) == 0
    files = sorted((out / "scenes").iterdir())
    assert [f.name for f in files] == ["catalog-v001.xml", "t000000.explained.owl",
                                       "t000001.explained.owl"]
    assert load_scene(files[2]).object("door_1").affordances["openable"] is True


def test_cli_follows_the_tbox_option_and_catalogs_the_aboxes_with_it(tmp_path: Path):
    """``--tbox`` reaches the recorded run too: a door called "gate" in the edited TBox is
    a gate in every sentence, and the catalog beside the written ABoxes maps the TBox import
    to that TBox (Protégé opens them offline). Before, the run was explained with the bundled
    TBox whatever --tbox said, and the ABoxes had no catalog."""
    import xml.etree.ElementTree as ET

    from affordnav.cli import main
    from affordnav.knowledge import vocab
    from kb_edits import edited_tbox

    tbox = edited_tbox(tmp_path / "tbox", [('<rdfs:label xml:lang="en">door</rdfs:label>',
                                            '<rdfs:label xml:lang="en">gate</rdfs:label>')])
    path = short_bag(tmp_path / "short")
    for form, name in (("text", "explanations.txt"), ("json", "explanations.json")):
        out = tmp_path / form
        assert main(["--tbox", str(tbox), "explain", "--rosbag", str(path), "-o", str(out),
                     "--format", form]) == 0
        said = (out / name).read_text(encoding="utf-8")
        assert "the gate in front of me" in said and "the door" not in said, said
    out = tmp_path / "owl"
    assert main(["--tbox", str(tbox), "explain", "--rosbag", str(path), "-o", str(out),
                 "--format", "owl"]) == 0
    catalog = ET.parse(out / "scenes" / "catalog-v001.xml").getroot()
    entries = {e.get("name"): e.get("uri") for e in catalog.iter(
        "{urn:oasis:names:tc:entity:xmlns:xml:catalog}uri")}
    assert (out / "scenes" / entries[vocab.ONTOLOGY_IRI]).resolve() == tbox.resolve()


# -- random runs: the invariant behind the fixed scenario ----------------------------------

TYPES = {"door": {"openable"}, "person": {"can_step_aside"}, "chair": {"movable"},
         "cart": {"movable"}, "cabinet": {"movable", "openable"}}


@st.composite
def random_runs(draw):
    w, h = draw(st.integers(5, 12)), draw(st.integers(4, 9))
    walls = {(x, y) for x in range(w) for y in range(h)
             if draw(st.booleans()) and draw(st.integers(0, 5)) == 0}
    free = [(x, y) for x in range(w) for y in range(h) if (x, y) not in walls]
    if len(free) < 3:
        walls, free = set(), [(x, y) for x in range(w) for y in range(h)]
    res = draw(st.sampled_from([0.05, 0.1, 0.5]))
    origin = (draw(st.integers(-20, 20)) * 0.25, draw(st.integers(-20, 20)) * 0.25)
    goal = draw(st.sampled_from(free))
    steps = []
    for _ in range(draw(st.integers(1, 6))):
        robot = draw(st.sampled_from(free))
        yaw = draw(st.floats(-3.1, 3.1))
        objects = {}
        for k in range(draw(st.integers(0, 4))):
            typ = draw(st.sampled_from(sorted(TYPES)))
            x0, y0 = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
            x1, y1 = min(w - 1, x0 + draw(st.integers(0, 2))), min(h - 1, y0 + draw(
                st.integers(0, 1)))
            cells = [(x, y) for y in range(y0, y1 + 1) for x in range(x0, x1 + 1)
                     if (x, y) not in walls and (x, y) != robot]
            if not cells:
                continue
            states = {a: draw(st.booleans()) for a in sorted(TYPES[typ])}
            objects[f"{typ}_{k}"] = (typ, cells, states)
        steps.append((robot, yaw, objects))
    return w, h, sorted(walls), res, origin, goal, steps


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow,
          HealthCheck.function_scoped_fixture])
@given(run=random_runs(), storage=st.sampled_from(["sqlite3", "mcap"]))
def test_random_runs_equal_their_ground_truth_explained_from_scratch(tmp_path_factory, run,
                                                                     storage):
    w, h, walls, res, origin, goal, steps = run
    path = tmp_path_factory.mktemp("random") / "run"
    grid = GridMap.from_wall_cells(w, h, walls)

    def centre(c):
        return (origin[0] + (c[0] + 0.5) * res, origin[1] + (h - 1 - c[1] + 0.5) * res)

    def cell_poly(cells):  # one polygon per object: its cells' bounding box (a rectangle)
        xs, ys = [c[0] for c in cells], [c[1] for c in cells]
        lo, hi = centre((min(xs), max(ys))), centre((max(xs), min(ys)))
        d = 0.3 * res
        return [(lo[0] - d, lo[1] - d), (hi[0] + d, lo[1] - d), (hi[0] + d, hi[1] + d),
                (lo[0] - d, hi[1] + d)]

    with BagWriter(path, storage) as wr:
        values = np.flipud(np.where(grid.walls, 100, 0)).astype(np.int8).ravel()
        wr.map(0, values, w, h, res, origin)
        wr.goal(10, *centre(goal))
        for k, (robot, yaw, objects) in enumerate(steps):
            t = (k + 1) * NS
            wr.pose(t, *centre(robot), yaw)
            wr.objects(t + 10, [ObjectRecord(i, typ, cell_poly(cells), states)
                                for i, (typ, cells, states) in objects.items()])
    timeline = explain_rosbag(path)
    assert len(timeline.steps) == len(steps)
    start = steps[0][0]
    for k, (step, (robot, yaw, objects)) in enumerate(zip(timeline.steps, steps, strict=True)):
        # a bounding box covers the whole rectangle: cells on walls are the object's too
        expected_objects = []
        walls_now = set(walls)
        for i, (typ, cells, states) in objects.items():
            xs, ys = [c[0] for c in cells], [c[1] for c in cells]
            box = tuple((x, y) for y in range(min(ys), max(ys) + 1)
                        for x in range(min(xs), max(xs) + 1))
            walls_now -= set(box)
            expected_objects.append(SceneObject(i, typ, box, states))
        expected = Scene(GridMap.from_wall_cells(w, h, walls_now),
                         Robot(robot, heading(yaw)),  # type: ignore[arg-type]
                         Task(start, goal, "goal"), tuple(expected_objects), k, "run")
        assert step.scene == expected, k
        assert step.explanation == explain(expected, validate=False), k


def test_progress_is_a_line_every_few_seconds_when_not_a_terminal():
    import io

    from affordnav.cli.rosbag import Progress

    out = io.StringIO()
    p = Progress(out, every=0.0)
    p(12.5, 50.0, 125)
    p(25.0, 50.0, 250)
    p(61.0, 50.0, 610)  # messages past the duration metadata.yaml gives: no "122 %"
    p.done()
    assert out.getvalue().splitlines() == [
        "affordnav: 125 timesteps, 12.5 of 50.0 s of the bag (25 %), 0 s elapsed",
        "affordnav: 250 timesteps, 25.0 of 50.0 s of the bag (50 %), 0 s elapsed",
        "affordnav: 610 timesteps, 61.0 s of the bag (its metadata.yaml says 50.0 s), "
        "0 s elapsed",
    ]
    quiet = io.StringIO()
    q = Progress(quiet)  # the default: one line per 5 s
    for k in range(1000):
        q(k / 10, 100.0, k)
    assert quiet.getvalue() == ""


def test_a_new_map_mid_run_rebuilds_and_republishing_it_does_not(tmp_path: Path):
    path = tmp_path / "maps"
    first = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    second = first.copy()
    second[H - 1 - 2, 10] = 100  # a new wall at (10, 2)
    second[H - 1 - 3, 11] = 100  # and one under the person at (11, 3)
    person = ObjectRecord("person_1", "person", block(11, 3, 11, 3), {"can_step_aside": False})
    with BagWriter(path, "mcap") as w:
        w.map(0, first.astype(np.int8).ravel(), W, H, RES, ORIGIN)
        w.goal(10, *metres(GOAL))
        w.pose(20, *metres(START), 0.0)
        w.objects(30, [person])
        w.map(40, second.astype(np.int8).ravel(), W, H, RES, ORIGIN)
        w.objects(50, [person])
        w.map(60, second.astype(np.int8).ravel(), W, H, RES, ORIGIN)  # the same again
        w.objects(70, [person])
        w.objects(80, [])
    timeline = explain_rosbag(path)
    walls = [s.scene.map for s in timeline.steps]
    assert not walls[0].is_wall((10, 2)) and walls[1].is_wall((10, 2))
    assert not walls[1].is_wall((11, 3))  # the person's cell is the person's
    assert walls[3].is_wall((11, 3))  # nobody there: the map's wall
    assert [s.rebuilt for s in timeline.steps] == [True, True, False, True]
    for s in timeline.steps:
        assert s.explanation == explain(s.scene)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_messages_that_share_a_time_count_as_received_at_that_time(tmp_path: Path,
                                                                   storage: str):
    """A timestep uses the latest map, pose, goal and objects received at or before its time
    (docs/rosbag.md), whatever order the bag stores messages of one timestamp in (a recorder
    on simulated time stamps a whole /clock tick alike). The objects stored before the map,
    pose and goal of the same instant were skipped, and a pose stored after the objects of
    its instant was not used by them."""
    values = np.flipud(np.array([[100 if ch == "#" else 0 for ch in r] for r in ROWS]))
    door = ObjectRecord("door_1", "door", block(8, 3, 8, 3), {"openable": False})

    def write(path: Path, objects_first: bool) -> Path:
        with BagWriter(path, storage) as w:  # type: ignore[arg-type]
            for t, cell in ((0, START), (NS, (4, 3))):
                if objects_first:
                    w.objects(t, [door])
                if t == 0:
                    w.map(0, values.astype(np.int8).ravel(), W, H, RES, ORIGIN)
                    w.goal(0, *metres(GOAL))
                w.pose(t, *metres(cell), 0.0)
                if not objects_first:
                    w.objects(t, [door])
        return path

    first = list(read_scenes(write(tmp_path / "first", True), ReadOptions(name="run")))
    last = list(read_scenes(write(tmp_path / "last", False), ReadOptions(name="run")))
    assert [(t.time_ns, t.scene) for t in first] == [(t.time_ns, t.scene) for t in last]
    assert [t.time_ns for t in first] == [0, NS]
    assert [t.scene.robot.cell for t in first] == [START, (4, 3)]


def test_a_timestep_only_update_is_exact_abox_included():
    """What a republished snapshot costs the stream: nothing but the timestep is patched."""
    from dataclasses import replace

    from affordnav.explanation.stream import Explainer
    from affordnav.scene import io
    from affordnav.scene.owl_io import scene_to_graph

    scene = io.read(Path(__file__).resolve().parent.parent / "examples/library/scene_t000.json")
    ex = Explainer(scene)
    for t in (1, 2, 7):
        e = ex.update([], timestep=t)
        now = replace(scene, timestep=t)
        assert e == explain(now)
        assert set(ex.abox()) == set(scene_to_graph(now))
    assert ex.update(replace(scene, timestep=8)) == explain(replace(scene, timestep=8))
