"""ROS map_server maps (YAML + PGM) read into a GridMap, and JSON scenes that reference them."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from affordnav.errors import SceneError
from affordnav.scene import ros_map
from affordnav.scene.json_io import dumps, load_json_scene, scene_from_json_text
from affordnav.scene.model import GridMap
from affordnav.scene.ros_map import MAX_CELLS, load_ros_map, read_pgm

DATA = Path(__file__).parent / "data"


def p5(pixels: list[list[int]], maxval: int = 255, comment: bool = False) -> bytes:
    h, w = len(pixels), len(pixels[0])
    note = "# made by a test\n" if comment else ""
    head = f"P5\n{note}{w} {h}\n{maxval}\n".encode()
    return head + bytes(v for row in pixels for v in row)


def p2(pixels: list[list[int]], maxval: int = 255) -> bytes:
    h, w = len(pixels), len(pixels[0])
    body = "\n".join(" ".join(str(v) for v in row) for row in pixels)
    return f"P2\n# plain\n{w} {h}\n# another comment\n{maxval}\n{body}\n".encode()


def write_map(tmp: Path, image: bytes | None, yaml_text: str | None = None,
              name: str = "map") -> Path:
    if image is not None:
        (tmp / f"{name}.pgm").write_bytes(image)
    if yaml_text is None:
        yaml_text = (f"image: {name}.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    y = tmp / f"{name}.yaml"
    y.write_text(yaml_text, encoding="utf-8")
    return y


def yaml_with(**fields: object) -> str:
    base: dict[str, object] = {"image": "map.pgm", "resolution": 0.05,
                               "origin": "[0.0, 0.0, 0.0]", "negate": 0,
                               "occupied_thresh": 0.65, "free_thresh": 0.196}
    base.update(fields)
    return "".join(f"{k}: {v}\n" for k, v in base.items() if v is not None)


def one_line(exc: pytest.ExceptionInfo[SceneError]) -> str:
    message = str(exc.value)
    assert "\n" not in message, message
    return message


PIXELS = [[0, 0, 0, 0], [0, 254, 205, 0], [0, 254, 254, 0]]
EXPECTED = ["####", "#.##", "#..#"]  # 205 is unknown (between the thresholds): a wall


# -- reading ---------------------------------------------------------------------------
def test_fixture_map() -> None:
    g = load_ros_map(DATA / "ros" / "map.yaml")
    # 205 is occupancy 50/255 = 0.196078... > free_thresh 0.196: unknown, so a wall
    assert g.rows() == ["######", "#....#", "#.#.##", "######"]
    assert g.ros_map == str(DATA / "ros" / "map.yaml")
    assert load_ros_map(DATA / "ros" / "map.yaml", as_written="m.yaml").ros_map == "m.yaml"


@pytest.mark.parametrize("encode", [p5, p2, lambda px: p5(px, comment=True)],
                         ids=["P5", "P2", "P5-comment"])
def test_p5_and_p2_read_alike(tmp_path: Path, encode) -> None:
    g = load_ros_map(write_map(tmp_path, encode(PIXELS)))
    assert g.rows() == EXPECTED
    assert g.walls.shape == (3, 4)  # [y, x]: image row 0 is map row 0 (the top)


def test_header_comments_anywhere_between_tokens(tmp_path: Path) -> None:
    img = b"P5 # magic\n#c1\n# c2\r\n4\t# width\n3 #h\n255\n" + bytes(
        v for row in PIXELS for v in row)
    assert load_ros_map(write_map(tmp_path, img)).rows() == EXPECTED


@pytest.mark.parametrize(
    ("pixel", "free", "occupied", "wall"),
    [
        (205, 0.196, 0.65, True),  # 0.19608 ≥ free: unknown → wall
        (205, 0.25, 0.65, False),  # < free: free
        (204, 0.2, 0.65, True),  # 51/255 = 0.2 exactly = free_thresh: unknown → wall
        (205, 0.2, 0.65, False),
        (102, 0.2, 0.6, True),  # 153/255 = 0.6 exactly = occupied_thresh: unknown → wall
        (101, 0.2, 0.6, True),  # > occupied: occupied
        (0, 0.0, 1.0, True),  # occupancy 1.0 is not > 1.0 but is unknown → wall
        (255, 0.0, 1.0, True),  # 0.0 ≥ free_thresh 0.0: unknown → wall
        (255, 0.01, 1.0, False),
        (254, 0.25, 0.65, False),
    ],
)
def test_trinary_thresholds(tmp_path: Path, pixel: int, free: float, occupied: float,
                            wall: bool) -> None:
    y = write_map(tmp_path, p5([[pixel]]), yaml_with(free_thresh=free, occupied_thresh=occupied))
    assert load_ros_map(y).is_wall((0, 0)) is wall


def test_threshold_defaults(tmp_path: Path) -> None:
    # without thresholds: occupied 0.65, free 0.25 (Nav2's map_saver defaults)
    y = write_map(tmp_path, p5([[0, 191, 192, 254]]),
                  yaml_with(occupied_thresh=None, free_thresh=None, negate=None))
    # 191 → 64/255 = 0.251 (unknown), 192 → 63/255 = 0.247 (free)
    assert load_ros_map(y).rows() == ["##.."]


def test_negate_swaps_black_and_white(tmp_path: Path) -> None:
    y = write_map(tmp_path, p5([[0, 254, 205, 40]]), yaml_with(negate=1))
    # occupancy = p / 255: 0 free, 254 wall, 205 = 0.80 wall, 40 = 0.157 free
    assert load_ros_map(y).rows() == [".##."]
    y = write_map(tmp_path, p5([[0, 254, 205, 40]]), yaml_with(negate="true"))
    assert load_ros_map(y).rows() == [".##."]  # YAML true


def test_scale_mode_reads_like_trinary(tmp_path: Path) -> None:
    y = write_map(tmp_path, p5(PIXELS), yaml_with(mode="scale"))
    assert load_ros_map(y).rows() == EXPECTED


def test_maxval_below_255_is_scaled(tmp_path: Path) -> None:
    # maxval 15: 15 is white (free), 0 black (wall), 12 → 3/15 = 0.2 < 0.25 free, 11 unknown
    y = write_map(tmp_path, p2([[15, 0, 12, 11]], maxval=15), yaml_with(free_thresh=0.25))
    assert load_ros_map(y).rows() == [".#.#"]
    y = write_map(tmp_path, p5([[1, 0]], maxval=1), yaml_with())
    assert load_ros_map(y).rows() == [".#"]


def test_image_path_relative_to_yaml_and_absolute(tmp_path: Path) -> None:
    (tmp_path / "img").mkdir()
    (tmp_path / "img" / "floor.pgm").write_bytes(p5(PIXELS))
    y = write_map(tmp_path, None, yaml_with(image="img/floor.pgm"))
    assert load_ros_map(y).rows() == EXPECTED
    y = write_map(tmp_path, None, yaml_with(image=str(tmp_path / "img" / "floor.pgm")))
    assert load_ros_map(y).rows() == EXPECTED


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.data())
def test_any_grid_survives_p5_and_p2(w: int, h: int, data: st.DataObject) -> None:
    import tempfile

    walls = np.array(data.draw(st.lists(st.booleans(), min_size=w * h, max_size=w * h)),
                     dtype=bool).reshape(h, w)
    pixels = np.where(walls, 0, 254).tolist()
    with tempfile.TemporaryDirectory() as tmp:
        for encode in (p5, p2):
            got = load_ros_map(write_map(Path(tmp), encode(pixels)))
            assert got == GridMap(walls, ros_map=got.ros_map)


# -- errors ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("yaml_text", "fragment"),
    [
        ("resolution: 0.05\norigin: [0, 0, 0]\n", "no 'image' key"),
        ("- image: map.pgm\n", "no 'image' key"),
        ("", "no 'image' key"),
        ("image: [map.pgm\n", "cannot read ROS map YAML"),
        (yaml_with(image='""'), "'image' must be a file name"),
        (yaml_with(image=3), "'image' must be a file name"),
        (yaml_with(mode="raw"), "mode 'raw' is not supported"),
        (yaml_with(mode="fancy"), "mode 'fancy' is not supported"),
        (yaml_with(occupied_thresh="high"), "occupied_thresh must be a number in [0, 1]"),
        (yaml_with(occupied_thresh=1.5), "occupied_thresh must be a number in [0, 1]"),
        (yaml_with(free_thresh=".nan"), "free_thresh must be a number in [0, 1]"),
        (yaml_with(free_thresh=-0.1), "free_thresh must be a number in [0, 1]"),
        (yaml_with(free_thresh="abc"), "free_thresh must be a number"),
        (yaml_with(free_thresh="true"), "free_thresh must be a number"),
        (yaml_with(free_thresh=0.7), "free_thresh 0.7 exceeds occupied_thresh 0.65"),
        (yaml_with(negate=2), "negate must be 0 or 1"),
        (yaml_with(negate="maybe"), "negate must be 0 or 1"),
        (yaml_with(negate=0.5), "negate must be 0 or 1"),
    ],
)
def test_bad_yaml(tmp_path: Path, yaml_text: str, fragment: str) -> None:
    y = write_map(tmp_path, p5(PIXELS), yaml_text)
    with pytest.raises(SceneError) as exc:
        load_ros_map(y)
    message = one_line(exc)
    assert message.startswith(f"{y}: ") and fragment in message, message


def test_missing_and_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="ROS map YAML not found"):
        load_ros_map(tmp_path / "nope.yaml")
    with pytest.raises(SceneError, match="is a directory, not a ROS map YAML"):
        load_ros_map(tmp_path)  # a directory
    (tmp_path / "bin.yaml").write_bytes(b"image: \xff\xfe\n")
    with pytest.raises(SceneError, match="not UTF-8 text"):
        load_ros_map(tmp_path / "bin.yaml")
    y = write_map(tmp_path, None)  # the YAML names map.pgm, which does not exist
    with pytest.raises(SceneError) as exc:
        load_ros_map(y)
    assert one_line(exc) == f"{tmp_path / 'map.pgm'}: PGM image of the ROS map not found"


@pytest.mark.parametrize(
    ("image", "fragment"),
    [
        (b"", "expected P5 or P2"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "expected P5 or P2"),
        (b"P6\n4 3\n255\n" + bytes(36), "expected P5 or P2"),
        (b"P5x 4 3 255\n" + bytes(12), "expected P5 or P2"),
        (b"P5\n4 3\n", "truncated header"),
        (b"P5\n4 3\n255", "truncated"),
        (b"P5\n# only a comment", "truncated header"),
        (b"P5\n4 three\n255\n" + bytes(12), "bad header numbers"),
        (b"P5\n4 -3\n255\n" + bytes(12), "bad header numbers"),
        (b"P5\n4 " + b"9" * 40 + b"\n255\n", "bad header numbers"),
        (b"P5\n0 3\n255\n", "empty size 0x3"),
        (b"P5\n4 3\n65535\n" + bytes(24), "only 8-bit"),
        (b"P5\n4 3\n0\n" + bytes(12), "only 8-bit"),
        (b"P5\n4 3\n255\n" + bytes(11), "truncated (expected 4x3 pixels)"),
        (b"P2\n4 3\n255\n" + b"0 " * 11, "truncated (expected 4x3 pixels)"),
        (b"P2\n4 3\n255\n" + b"0 " * 13, "truncated (expected 4x3 pixels)"),
        (b"P2\n2 1\n255\n0 x\n", "non-numeric pixel"),
        (b"P2\n2 1\n255\n0 -5\n", "non-numeric pixel"),
        (b"P2\n2 1\n255\n0 256\n", "above its maxval 255"),
        (b"P5\n2 1\n15\n\x00\x10", "above its maxval 15"),
        (b"P5\n3000 3000\n255\n", f"exceeds the limit of {MAX_CELLS} cells"),
    ],
)
def test_bad_pgm(tmp_path: Path, image: bytes, fragment: str) -> None:
    y = write_map(tmp_path, image)
    with pytest.raises(SceneError) as exc:
        load_ros_map(y)
    message = one_line(exc)
    assert message.startswith(f"{tmp_path / 'map.pgm'}: "), message
    assert fragment in message, message


def test_pgm_file_size_limit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "big.pgm").write_bytes(p2([[255] * 100] * 10))
    assert read_pgm(tmp_path / "big.pgm").shape == (10, 100)
    monkeypatch.setattr(ros_map, "MAX_PGM_BYTES", 500)
    with pytest.raises(SceneError, match="exceeds the limit of 500 bytes"):
        read_pgm(tmp_path / "big.pgm")


def test_read_pgm_values() -> None:
    values = read_pgm(DATA / "ros" / "map.pgm")
    assert values.shape == (4, 6) and values[2, 4] == 205 and values[1, 1] == 254


# -- JSON scenes on a ROS map ---------------------------------------------------------------
def test_json_scene_resolves_ros_map_against_its_own_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # not the scene's directory
    s = load_json_scene(DATA / "json" / "ros_scene.json")
    assert s.map.ros_map == "../ros/map.yaml"  # kept as written
    assert s.map.walls.tolist() == load_ros_map(DATA / "ros" / "map.yaml").walls.tolist()
    assert s.object("door_1").cells == ((2, 1),)
    text = dumps(s)
    assert json.loads(text)["map"] == {"ros_map": "../ros/map.yaml"}
    again = scene_from_json_text(text, base_dir=DATA / "json")
    assert again == s and dumps(again) == text
    t = load_json_scene(Path(os.path.relpath(DATA / "ros" / "scene.json")))
    assert t.map.ros_map == "map.yaml" and t.map.rows()[2] == "#.#.##"


def test_json_scene_with_missing_ros_map(tmp_path: Path) -> None:
    doc = json.loads((DATA / "ros" / "scene.json").read_text())
    doc["map"] = {"ros_map": "maps/gone.yaml"}
    (tmp_path / "s.json").write_text(json.dumps(doc))
    with pytest.raises(SceneError) as exc:
        load_json_scene(tmp_path / "s.json")
    assert one_line(exc) == (
        f"{tmp_path / 's.json'}: map.ros_map: {tmp_path / 'maps' / 'gone.yaml'}: ROS map YAML "
        "not found")


def test_json_scene_with_bad_pgm_and_out_of_map_cell(tmp_path: Path) -> None:
    write_map(tmp_path, b"P5\n4 3\n255\n" + bytes(5))
    doc = json.loads((DATA / "ros" / "scene.json").read_text())
    (tmp_path / "s.json").write_text(json.dumps(doc))
    with pytest.raises(SceneError) as exc:
        load_json_scene(tmp_path / "s.json")
    assert one_line(exc).startswith(f"{tmp_path / 's.json'}: map.ros_map: ")
    assert "truncated" in str(exc.value)
    write_map(tmp_path, p5(PIXELS))  # 4x3: the door at [3, 1] is inside; the goal [3, 2] too
    doc["robot"]["cell"] = [4, 1]
    (tmp_path / "s.json").write_text(json.dumps(doc))
    with pytest.raises(SceneError) as exc:
        load_json_scene(tmp_path / "s.json")
    assert one_line(exc) == f"{tmp_path / 's.json'}: robot.cell: cell [4, 1] is outside the 4x3 map"


def test_write_ros_map_round_trip(tmp_path: Path) -> None:
    from affordnav.scene.ros_map import write_ros_map

    g = GridMap.from_rows(["#####", "#..##", "#...#"])
    write_ros_map(g, tmp_path / "out.yaml")
    assert (tmp_path / "out.pgm").exists()
    back = load_ros_map(tmp_path / "out.yaml")
    assert back == GridMap(g.walls, ros_map=str(tmp_path / "out.yaml"))


def _raster_outcome(read, raster: bytes) -> tuple[str, object]:
    try:
        return "values", read(raster, 255, "map.pgm").tolist()
    except SceneError as exc:
        return "error", str(exc)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=40) | st.lists(
    st.sampled_from([b"0", b"7", b"25", b"255", b"0255", b"1000", b"00001", b"12345", b" ",
                     b"\n", b"\t", b"\x0b", b"\x0c", b"\r", b"#", b"a", b"-", b"."]),
    max_size=20).map(b"".join))
def test_plain_raster_whole_array_reading_equals_token_by_token(raster: bytes) -> None:
    # the vectorized P2 body reading gives the same pixels, or the same first error
    assert _raster_outcome(ros_map._plain_raster, raster) == _raster_outcome(
        ros_map._plain_raster_tokens, raster)
