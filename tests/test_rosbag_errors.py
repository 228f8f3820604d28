"""Bad bags: one line on stderr, exit 2, nothing written (docs/rosbag.md, "When a bag is bad")."""

from __future__ import annotations

import math
import shutil
import sqlite3
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml

from affordnav.cli import main
from affordnav.rosbag.topics import Topics
from affordnav.rosbag.writer import BagWriter, ObjectRecord

RES = 0.5
ROWS = ["##########", "#........#", "#........#", "#........#", "##########"]
H, W = len(ROWS), len(ROWS[0])


def centre(x: int, y: int) -> tuple[float, float]:
    return ((x + 0.5) * RES, (H - 1 - y + 0.5) * RES)


def square(x: int, y: int) -> list[tuple[float, float]]:
    cx, cy = centre(x, y)
    d = 0.3 * RES
    return [(cx - d, cy - d), (cx + d, cy - d), (cx + d, cy + d), (cx - d, cy + d)]


DOOR = ObjectRecord("door_1", "door", square(5, 2), {"openable": False})


def grid_values() -> np.ndarray:
    return np.flipud(np.array([[100 if c == "#" else 0 for c in r] for r in ROWS])).astype(
        np.int8).ravel()


def bag(path: Path, storage: str = "sqlite3", *, skip: tuple[str, ...] = (),
        tweak: Callable[[BagWriter], None] | None = None, pose: tuple[float, float] | None = None,
        goal: tuple[float, float] | None = None, objects: list[ObjectRecord] | None = None,
        frames: dict[str, str] | None = None, origin_yaw: float = 0.0,
        tilt: bool = False) -> Path:
    frames = frames or {}
    with BagWriter(path, storage) as w:  # type: ignore[arg-type]
        if "map" not in skip:
            if tilt:
                t = w.store.types
                info = t["nav_msgs/msg/MapMetaData"](
                    map_load_time=w._header(0, "map").stamp, resolution=RES, width=W, height=H,
                    origin=t["geometry_msgs/msg/Pose"](
                        position=t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
                        orientation=t["geometry_msgs/msg/Quaternion"](
                            x=math.sin(0.2), y=0.0, z=0.0, w=math.cos(0.2))))
                msg = t["nav_msgs/msg/OccupancyGrid"](header=w._header(0, "map"), info=info,
                                                      data=grid_values())
                w.write("/map", "nav_msgs/msg/OccupancyGrid", 0, msg)
            else:
                w.map(0, grid_values(), W, H, RES, origin_yaw=origin_yaw)
        if "goal" not in skip:
            w.goal(10, *(goal or centre(8, 2)), frame=frames.get("goal", "map"))
        if "pose" not in skip:
            w.pose(20, *(pose or centre(1, 2)), 0.0, frame=frames.get("pose", "map"))
        if "objects" not in skip:
            w.objects(30, objects if objects is not None else [DOOR],
                      frame=frames.get("objects", "map"))
        if tweak:
            tweak(w)
    return path


def run(capsys: pytest.CaptureFixture[str], tmp_path: Path, bag_path: Path, *extra: str
        ) -> tuple[int, str]:
    out = tmp_path / "out"
    code = main(["explain", "--rosbag", str(bag_path), "-o", str(out), *extra])
    err = capsys.readouterr().err
    assert not out.exists(), "nothing may be left behind"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")], "no temp dirs"
    return code, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_good_bag_passes(tmp_path: Path, capsys: pytest.CaptureFixture[str], storage: str):
    b = bag(tmp_path / "good", storage)
    assert main(["explain", "--rosbag", str(b), "-o", str(tmp_path / "o")]) == 0
    assert "1 timesteps" in capsys.readouterr().out


@pytest.mark.parametrize("missing,topic", [("objects", "/semantic_objects"),
                                           ("pose", "/amcl_pose"), ("map", "/map"),
                                           ("goal", "/goal_pose")])
def test_a_missing_topic_lists_the_topics_the_bag_has(tmp_path, capsys, missing, topic):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", skip=(missing,)))
    line = one_line(err)
    assert code == 2
    assert f"no topic {topic!r}" in line and "the bag has:" in line
    present = [t for t in ("/map", "/goal_pose", "/amcl_pose", "/semantic_objects") if t != topic]
    for t in present:
        assert t in line


def test_topic_names_from_yaml_and_options(tmp_path, capsys):
    b = bag(tmp_path / "b")
    cfg = tmp_path / "topics.yaml"
    cfg.write_text("objects: /perception/objects\n")
    code, err = run(capsys, tmp_path, b, "--topics", str(cfg))
    assert code == 2 and "no topic '/perception/objects'" in one_line(err)
    code, err = run(capsys, tmp_path, b, "--topics", str(cfg), "--objects-topic",
                    "/semantic_objects", "-o", str(tmp_path / "fine"))
    # -o given twice: the last wins, so this run writes to tmp_path/fine
    assert code == 0 and (tmp_path / "fine" / "timeline.json").is_file()


def test_a_topic_of_the_wrong_type(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        t = w.store.types
        w.write("/semantic_objects_str", "std_msgs/msg/String", 40, t["std_msgs/msg/String"](
            data="door"))

    b = bag(tmp_path / "b", tweak=tweak)
    code, err = run(capsys, tmp_path, b, "--objects-topic", "/semantic_objects_str")
    assert code == 2
    assert ("topic '/semantic_objects_str' has type std_msgs/msg/String (expected "
            "affordnav_msgs/msg/SemanticObjectArray)") in one_line(err)


def test_an_unknown_message_type(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        conn = w._writer.add_connection("/things", "my_msgs/msg/Thing",
                                        msgdef="string name\n", rihs01="RIHS01_" + "0" * 64)
        w._writer.write(conn, 40, b"\x00\x01\x00\x00\x01\x00\x00\x00\x00")

    b = bag(tmp_path / "b", "mcap", tweak=tweak)
    code, err = run(capsys, tmp_path, b, "--objects-topic", "/things")
    assert code == 2
    assert "has type my_msgs/msg/Thing, a type affordnav does not know" in one_line(err)


def test_affordnav_msgs_recorded_with_another_definition(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        conn = w._writer.add_connection(
            "/other_objects", "affordnav_msgs/msg/SemanticObjectArray",
            msgdef="std_msgs/Header header\nstring[] names\n", rihs01="RIHS01_" + "1" * 64)
        w._writer.write(conn, 40, b"\x00\x01\x00\x00" + b"\x00" * 16)

    # the only connection of the type (rosbags keeps one definition per type)
    b = bag(tmp_path / "b", "mcap", tweak=tweak, skip=("objects",))
    code, err = run(capsys, tmp_path, b, "--objects-topic", "/other_objects")
    assert code == 2 and "was recorded with another definition" in one_line(err)


def test_a_different_type_hash_with_the_same_definition_is_read(tmp_path, capsys):
    """A recorder that hashes differently but embeds the same .msg definitions."""
    def tweak(w: BagWriter) -> None:
        msgdef, _ = w.store.generate_msgdef("affordnav_msgs/msg/SemanticObjectArray",
                                            ros_version=2)
        conn = w._writer.add_connection(
            "/objects_hashed", "affordnav_msgs/msg/SemanticObjectArray", msgdef=msgdef,
            rihs01="RIHS01_" + "2" * 64)
        t = w.store.types
        msg = t["affordnav_msgs/msg/SemanticObjectArray"](header=w._header(40, "map"),
                                                          objects=[])
        w._writer.write(conn, 40, w.store.serialize_cdr(
            msg, "affordnav_msgs/msg/SemanticObjectArray"))

    b = bag(tmp_path / "b", "mcap", tweak=tweak, skip=("objects",))
    assert main(["explain", "--rosbag", str(b), "-o", str(tmp_path / "o"),
                 "--objects-topic", "/objects_hashed"]) == 0
    assert "1 timesteps" in capsys.readouterr().out


@pytest.mark.parametrize("role,topic", [("pose", "/amcl_pose"), ("goal", "/goal_pose"),
                                        ("objects", "/semantic_objects")])
def test_a_frame_other_than_the_maps(tmp_path, capsys, role, topic):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", frames={role: "odom"}))
    assert code == 2
    line = one_line(err)
    assert f"{topic} at " in line and "frame 'odom' is not the map's frame 'map'" in line


@pytest.mark.parametrize("kwargs,what", [
    ({"pose": (-1.0, 1.0)}, "robot pose (-1, 1) m lies outside the map"),
    ({"pose": (W * RES, 1.0)}, "robot pose (5, 1) m lies outside the map"),
    ({"goal": (1.0, 99.0)}, "goal (1, 99) m lies outside the map"),
    ({"objects": [ObjectRecord("door_1", "door", [(4.0, 1.0), (6.0, 1.0), (6.0, 2.0)],
                               {"openable": False})]},
     "object 'door_1': footprint vertex (6, 1) m lies outside the map"),
])
def test_a_pose_or_object_outside_the_map(tmp_path, capsys, kwargs, what):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", **kwargs))
    assert code == 2 and what in one_line(err)


def test_a_tilted_map_origin_is_refused_a_rotated_one_is_read(tmp_path, capsys):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", tilt=True))
    assert code == 2 and "tilts out of the floor plane" in one_line(err)
    # rotated about z: read (positions are rotated into the grid); here the pose lands off it
    code, err = run(capsys, tmp_path, bag(tmp_path / "c", origin_yaw=math.pi / 2))
    assert code == 2 and "lies outside the map" in one_line(err)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_truncated_bag(tmp_path, capsys, storage):
    b = bag(tmp_path / "b", storage)
    (data,) = [p for p in b.iterdir() if p.suffix in (".db3", ".mcap")]
    blob = data.read_bytes()
    data.write_bytes(blob[: len(blob) // 2])
    code, err = run(capsys, tmp_path, b)
    assert code == 2 and "cannot read the bag" in one_line(err)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_corrupt_storage_file(tmp_path, capsys, storage):
    b = bag(tmp_path / "b", storage)
    (data,) = [p for p in b.iterdir() if p.suffix in (".db3", ".mcap")]
    blob = bytearray(data.read_bytes())
    for i in range(64, len(blob), 7):
        blob[i] ^= 0x5A
    data.write_bytes(bytes(blob))
    code, err = run(capsys, tmp_path, b)
    assert code == 2 and "cannot" in one_line(err)


def test_a_message_that_does_not_decode(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        w.write_raw("/semantic_objects", "affordnav_msgs/msg/SemanticObjectArray", 50,
                    b"\x00\x01\x00\x00" + b"\xff" * 40)

    code, err = run(capsys, tmp_path, bag(tmp_path / "b", tweak=tweak))
    line = one_line(err)
    assert code == 2
    assert "/semantic_objects at " in line and "cannot decode" in line


def test_an_object_type_the_tbox_does_not_know(tmp_path, capsys):
    objs = [ObjectRecord("sofa_1", "sofa", square(5, 2), {"movable": False})]
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", objects=objs))
    line = one_line(err)
    assert code == 2
    assert "object 'sofa_1' has type 'sofa', which the TBox does not know (known: " in line
    assert "door" in line


def test_an_affordance_the_type_does_not_admit(tmp_path, capsys):
    objs = [ObjectRecord("door_1", "door", square(5, 2), {"movable": False})]
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", objects=objs))
    assert code == 2 and "has affordance 'movable'; the TBox admits openable" in one_line(err)


@pytest.mark.parametrize(("oid", "reason"), [
    ("", "objects[0]: an object id must not be empty"),
    ("door\x01", "'door\\x01' holds the character U+0001, which XML cannot carry"),
])
def test_an_object_no_scene_may_hold_names_the_bag_and_the_time(tmp_path, capsys, oid, reason):
    """An empty id or one XML cannot carry was refused by the ABox builder in a line naming
    the scene ('b: objects[0]: …'), not the bag, with no time."""
    path = bag(tmp_path / "b", objects=[ObjectRecord(oid, "door", square(5, 2),
                                                     {"openable": False})])
    code, err = run(capsys, tmp_path, path)
    assert code == 2 and one_line(err) == f"affordnav: {path}: at 0.000 s (t=0): {reason}"


def test_two_objects_with_one_id(tmp_path, capsys):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", objects=[DOOR, DOOR]))
    assert code == 2 and "two objects share the id 'door_1'" in one_line(err)


def test_a_timestep_that_violates_the_shapes_names_the_bag_the_time_and_the_timestep(
        tmp_path, capsys):
    """A goal that moves onto a wall mid-run fails SHACL (exit 1), in a line that says which
    bag, when and which timestep (it said ``b: task <…/t000#task> …``: the scene's name, no
    time, and the first timestep's individual)."""
    def tweak(w: BagWriter) -> None:
        w.goal(2_000_000_000, *centre(9, 2))  # (9, 2) is the east wall
        w.objects(2_500_000_000, [DOOR])

    path = bag(tmp_path / "b", tweak=tweak)
    code, err = run(capsys, tmp_path, path)
    assert code == 1
    assert one_line(err) == (
        f"affordnav: {path}: at 2.500 s (t=1): task <https://w3id.org/affordnav/scene/b/t001"
        "#task> leads to an:goalCell (9, 2), which is a wall")


def test_storage_files_out_of_time_order_are_refused(tmp_path, capsys):
    """rosbags reads a bag's storage files one after another: a metadata.yaml that lists a later
    file first replayed the run backwards (t=0 at 1 s, t=1 at 0 s: the timeline ended with the
    door closed, which it was at the start), with exit 0. Now one line, exit 2."""
    opened = ObjectRecord("door_1", "door", square(5, 2), {"openable": True})
    bag(tmp_path / "late", objects=[opened])  # times 0 … 30 ns
    with BagWriter(tmp_path / "early", "sqlite3") as w:  # the same topics, earlier
        w.map(0, grid_values(), W, H, RES)
        w.goal(0, *centre(8, 2))
        w.pose(0, *centre(1, 2), 0.0)
        w.objects(0, [DOOR])
    joined = tmp_path / "joined"
    joined.mkdir()
    meta = {}
    for part, shift in (("late", 1_000_000_000), ("early", 0)):
        db = joined / f"{part}.db3"
        shutil.copy(tmp_path / part / f"{part}.db3", db)
        with sqlite3.connect(db) as con:  # the late file's messages 1 s later
            con.execute("UPDATE messages SET timestamp = timestamp + ?", (shift,))
        info = yaml.safe_load((tmp_path / part / "metadata.yaml").read_text())[
            "rosbag2_bagfile_information"]
        if not meta:
            meta = info
            meta["starting_time"]["nanoseconds_since_epoch"] = 0
        else:
            meta["files"] += info["files"]
            meta["relative_file_paths"] += info["relative_file_paths"]
            meta["message_count"] += info["message_count"]
    (joined / "metadata.yaml").write_text(yaml.safe_dump(
        {"rosbag2_bagfile_information": meta}))
    code, err = run(capsys, tmp_path, joined)
    assert code == 2 and one_line(err) == (
        f"affordnav: {joined}: /map at 0.000 s: comes after a message at 1.000 s; the bag's "
        "storage files overlap in time or metadata.yaml lists them out of order")


def test_footprints_that_cover_more_cells_than_a_scene_may_hold_are_refused_early(
        tmp_path, capsys):
    """Thirty 4-vertex outlines over a 2000 x 2000 costmap (a 2 KB message) took 23 GB and
    minutes: every footprint was rasterised into its 4 000 000 cells before the scene's size
    was checked. A footprint stops at the statement limit of a scene, and so do the
    footprints of one snapshot together."""
    big = [ObjectRecord(f"chair_{k}", "chair", [(0.0, 0.0), (99.9, 0.0), (99.9, 99.9),
                                                 (0.0, 99.9)], {"movable": False})
           for k in range(30)]
    path = tmp_path / "b"
    with BagWriter(path, "sqlite3") as w:
        w.map(0, np.zeros(2000 * 2000, dtype=np.int8), 2000, 2000, 0.05)
        w.goal(10, 50.0, 50.0)
        w.pose(20, 1.0, 1.0, 0.0)
        w.objects(30, big)
    code, err = run(capsys, tmp_path, path)
    assert code == 2 and one_line(err) == (
        f"affordnav: {path}: /semantic_objects at 0.000 s: object 'chair_0': footprint covers "
        "more than 750000 cells")


def test_footprints_of_one_snapshot_share_the_limit(tmp_path, capsys, monkeypatch):
    import affordnav.rosbag.scenes as scenes

    monkeypatch.setattr(scenes, "MAX_STATEMENTS", 20)  # the 8 x 3 free cells of ROWS: 24
    row = [ObjectRecord(f"chair_{k}", "chair", [(0.5 + 0.5 * k, 0.5), (1.0 + 0.5 * k, 0.5),
                                                (1.0 + 0.5 * k, 2.0), (0.5 + 0.5 * k, 2.0)],
                        {"movable": False}) for k in range(8)]  # 3 cells each
    code, err = run(capsys, tmp_path, bag(tmp_path / "b", objects=row))
    assert code == 2 and one_line(err) == (
        f"affordnav: {tmp_path / 'b'}: /semantic_objects at 0.000 s: the footprints cover more "
        "than 20 cells together (up to object 'chair_6'), more than a scene's ABox may hold "
        "statements")
    fine = bag(tmp_path / "c", objects=row[:6])  # 18 cells
    assert main(["explain", "--rosbag", str(fine), "-o", str(tmp_path / "fine")]) == 0


def test_a_bag_without_a_single_complete_moment(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        pass

    # the objects come before the goal and the pose, and never again
    path = tmp_path / "b"
    with BagWriter(path, "sqlite3") as w:
        w.map(0, grid_values(), W, H, RES)
        w.objects(5, [DOOR])
        w.goal(10, *centre(8, 2))
        w.pose(20, *centre(1, 2), 0.0)
    code, err = run(capsys, tmp_path, path)
    # (it said "no transform from 'map' to 'base_link' in /amcl_pose": no TF is read here)
    assert code == 2 and one_line(err) == (
        f"affordnav: {path}: no timestep to explain: no message on /semantic_objects at or "
        "after 0.000 s, when the map, pose, goal and objects had all arrived")


@pytest.mark.parametrize("every", ["1", "1e300"])
def test_every_longer_than_the_bag_says_why_there_is_no_timestep(tmp_path, capsys, every):
    """The one moment of ``--every`` (the bag's start) comes before the objects arrived:
    ``--every 1e300`` was an OverflowError (exit 70), ``--every 1`` blamed a missing TF."""
    path = bag(tmp_path / "b")
    code, err = run(capsys, tmp_path, path, "--every", every)
    assert code == 2 and one_line(err) == (
        f"affordnav: {path}: no timestep to explain: one every {float(every):g} s from the "
        "bag's start gives none at or after 0.000 s, when the map, pose, goal and objects had "
        "all arrived")


def test_a_tf_chain_that_never_reaches_the_base_frame(tmp_path, capsys):
    with BagWriter(tmp_path / "b", "sqlite3") as w:
        w.map(0, grid_values(), W, H, RES)
        w.goal(10, *centre(8, 2))
        w.tf(20, [("map", "odom", 0.0, 0.0, 0.0)])  # odom -> base_link never comes
        w.objects(30, [DOOR])
    code, err = run(capsys, tmp_path, tmp_path / "b", "--pose-topic", "/tf")
    assert code == 2 and one_line(err) == (
        f"affordnav: {tmp_path / 'b'}: no timestep to explain: no transform from 'map' to "
        "'base_link' in /tf")


@pytest.mark.parametrize("make,what", [
    (lambda p: p, "bag not found"),
    (lambda p: (p.mkdir(), p)[1], "not a rosbag2 directory (no metadata.yaml)"),
    (lambda p: (p.with_suffix(".txt").write_text("x"), p.with_suffix(".txt"))[1],
     "not a rosbag2 bag"),
    (lambda p: (p.with_suffix(".mcap").write_bytes(b"not an mcap"), p.with_suffix(".mcap"))[1],
     "cannot read the bag"),
])
def test_not_a_bag(tmp_path, capsys, make, what):
    code, err = run(capsys, tmp_path, make(tmp_path / "nothing"))
    assert code == 2 and what in one_line(err)


@pytest.mark.parametrize("text,reason", [
    # rosbags quoted PyYAML's multi-line message: "cannot read the bag: Could not load YAML
    # from …/metadata.yaml: while parsing a flow sequence\n  in \"<unicode string>\", …"
    ("rosbag2_bagfile_information: [1, 2\n",
     "not valid YAML here (line 2, column 1: expected ',' or ']', but got '<stream end>')"),
    ("rosbag2_bagfile_information:\n  version: 5\n   bad: indent\n",
     "not valid YAML here (line 3, column 7: mapping values are not allowed here)"),
    ("a: &x [1]\nb: *x\n",
     "not valid YAML here (line 2, column 4: uses the alias *x; aliases are not allowed here)"),
    ("just a string\n",
     "not rosbag2 metadata (no rosbag2_bagfile_information mapping at the top level)"),
])
def test_a_bad_metadata_yaml(tmp_path, capsys, text, reason):
    b = bag(tmp_path / "b")
    (b / "metadata.yaml").write_text(text)
    code, err = run(capsys, tmp_path, b)
    assert code == 2
    assert one_line(err) == f"affordnav: {b / 'metadata.yaml'}: {reason}"
    assert "\\n" not in err


def test_metadata_yaml_that_is_not_utf8(tmp_path, capsys):
    b = bag(tmp_path / "b")
    (b / "metadata.yaml").write_bytes(b"\xff\xfe\x00garbage")
    code, err = run(capsys, tmp_path, b)
    assert code == 2 and one_line(err).startswith(f"affordnav: {b / 'metadata.yaml'}: not UTF-8")


@pytest.mark.parametrize("text,what", [
    ("a: &x /m\nmap: *x\n", "anchors and aliases"),
    ("map: [[[[[/m]]]]]\n", "nested deeper"),
    ("maps: /m\n", "unknown key 'maps'"),
    ("map: [/m\n", "not YAML at line"),
])
def test_a_bad_topics_file(tmp_path, capsys, text, what):
    cfg = tmp_path / "t.yaml"
    cfg.write_text(text)
    code, err = run(capsys, tmp_path, bag(tmp_path / "b"), "--topics", str(cfg))
    assert code == 2 and what in one_line(err)


def test_an_output_directory_that_is_not_ours_is_refused(tmp_path, capsys):
    b = bag(tmp_path / "b")
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    code = main(["explain", "--rosbag", str(b), "-o", str(out)])
    assert code == 3
    assert "was not written by affordnav" in one_line(capsys.readouterr().err)
    assert sorted(p.name for p in out.iterdir()) == ["thesis.tex"]


def test_the_bag_itself_is_never_the_output(tmp_path, capsys):
    b = bag(tmp_path / "b")
    before = sorted(p.name for p in b.iterdir())
    code = main(["explain", "--rosbag", str(b), "-o", str(b)])
    assert code == 3
    assert sorted(p.name for p in b.iterdir()) == before


@pytest.mark.parametrize("args,what", [
    (["--every", "0"], "--every: must be a positive number"),
    (["--lethal", "0"], "--lethal: must lie in 1"),
    (["--costmap-scale", "2"], "--costmap-scale: needs --costmap-costs"),
    # 1e308 was a two-line RuntimeWarning and 'scene: base costs must be finite', 1e300 a
    # scale whose route sums could overflow to 'no route'
    (["--costmap-costs", "--costmap-scale", "1e308"],
     "--costmap-scale: must be a finite number in 0 … 1e+06"),
    (["--costmap-costs", "--costmap-scale", "-1"],
     "--costmap-scale: must be a finite number in 0 … 1e+06"),
    (["--costmap-costs", "--format", "owl"], "no form for base cell costs"),
    (["--joint"], "cannot be combined with --uncertain or --joint"),
])
def test_usage_errors(tmp_path, capsys, args, what):
    code, err = run(capsys, tmp_path, bag(tmp_path / "b"), *args)
    assert code == 2 and what in one_line(err)


@pytest.mark.parametrize("option", [
    ["--topics", "topics.yaml"], ["--map-topic", "/costmap"], ["--pose-topic", "/tf"],
    ["--goal-topic", "/goal"], ["--objects-topic", "/objects"], ["--base-frame", "base"],
    ["--goal-label", "desk"], ["--every", "2"], ["--lethal", "50"], ["--costmap-costs"],
    ["--costmap-scale", "2"]])
def test_a_recorded_runs_option_without_rosbag_is_a_usage_error(capsys, option):
    """``explain SCENE --every 2`` (or ``--topics``, ``--costmap-costs``, …) explained the
    scene with exit 0 and the option ignored; like ``--max-changes`` without ``--joint`` it is
    one line and exit 2."""
    root = Path(__file__).resolve().parent.parent / "examples"
    for where in ([str(root / "library" / "scene_t000.owl")], ["--series", str(root / "series")]):
        assert main(["explain", *where, *option]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and captured.err == (
            f"affordnav: {option[0]}: applies to a recorded run only; add --rosbag BAG\n")


def test_the_bag_is_not_modified(tmp_path, capsys):
    b = bag(tmp_path / "b", "mcap")
    copy = tmp_path / "copy"
    shutil.copytree(b, copy)
    assert main(["explain", "--rosbag", str(b), "-o", str(tmp_path / "o")]) == 0
    for f in copy.iterdir():
        assert (b / f.name).read_bytes() == f.read_bytes()


def test_topics_defaults_are_nav2s():
    t = Topics()
    assert (t.map, t.pose, t.goal, t.base_frame) == ("/map", "/amcl_pose", "/goal_pose",
                                                     "base_link")


def test_every_with_too_many_timesteps_is_refused_before_reading(tmp_path, capsys):
    def tweak(w: BagWriter) -> None:
        w.objects(10 * 1_000_000_000, [DOOR])

    code, err = run(capsys, tmp_path, bag(tmp_path / "b", tweak=tweak), "--every", "1e-5")
    assert code == 2
    assert "--every 1e-05 s gives 1000001 timesteps over 10.0 s of bag (limit 600000)" in (
        one_line(err))


def test_every_past_a_duration_metadata_understates_is_refused_not_run(tmp_path, capsys):
    """The --every bound trusted metadata.yaml's duration: a bag whose messages go on long
    after it (11 days here, the metadata saying 40 ns) ran 1e9 ticks of 1 µs, a hang. The
    messages themselves bound the ticks now."""
    path = bag(tmp_path / "b", tweak=lambda w: w.objects(10**15, [DOOR]))
    meta = yaml.safe_load((path / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    info["duration"]["nanoseconds"] = info["files"][0]["duration"]["nanoseconds"] = 40
    (path / "metadata.yaml").write_text(yaml.safe_dump(meta))
    code, err = run(capsys, tmp_path, path, "--every", "0.000001")
    assert code == 2 and one_line(err) == (
        f"affordnav: {path}: --every 1e-06 s gives 1000000000001 timesteps over 1000000.0 s "
        "of bag (limit 600000)")


def test_every_with_too_many_timesteps_names_the_read_option_through_the_api(tmp_path):
    """explain_rosbag(bag, ReadOptions(every=1e-5)) said '--every 1e-05 s gives ...', an option
    the caller never used; the command line still says so (the test above)."""
    import pickle

    from affordnav.explanation.timeline import explain_rosbag
    from affordnav.rosbag.scenes import ReadOptions, TooManyTicks

    def tweak(w: BagWriter) -> None:
        w.objects(10 * 1_000_000_000, [DOOR])

    path = bag(tmp_path / "b", tweak=tweak)
    with pytest.raises(TooManyTicks) as caught:
        explain_rosbag(path, ReadOptions(every=1e-5))
    assert caught.value.reason == ("ReadOptions.every = 1e-05 s gives 1000001 timesteps over "
                                   "10.0 s of bag (limit 600000)")
    assert str(pickle.loads(pickle.dumps(caught.value))) == str(caught.value)


def test_a_failure_while_writing_leaves_the_previous_outputs_as_they_were(tmp_path):
    from affordnav.outputs.timeline import MARKER, write_directory

    out = tmp_path / "out"
    write_directory(out, {"timeline.json": b"old"})

    def boom() -> bytes:
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError):
        write_directory(out, {"timeline.json": b"new", "scenes/t000001.explained.owl": boom})
    assert (out / "timeline.json").read_bytes() == b"old" and (out / MARKER).is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    write_directory(out, {"timeline.csv": b"newer"})
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "timeline.csv"]
