"""The picture: a PNG with the map, paths in their colours, written atomically, deterministic."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from affordnav.errors import OutputError
from affordnav.explanation.result import Explanation, Status
from affordnav.outputs import render
from test_writeback import demo


def _has_colour(img: np.ndarray, colour: str, tol: float = 0.02) -> bool:
    rgb = np.array(to_rgb(colour))
    return bool((np.abs(img[..., :3] - rgb).max(axis=-1) < tol).any())


def _png(tmp_path: Path, exp: Explanation, name: str = "out.png") -> np.ndarray:
    scene, _ = demo()
    out = render.render(scene, exp, tmp_path / name)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return imread(out)


def test_blocked_scene_shows_the_hypothetical_path_and_no_route(tmp_path: Path) -> None:
    _, exp = demo()
    img = _png(tmp_path, exp)
    assert img.shape[0] > 300 and img.shape[1] > 500
    assert _has_colour(img, render.HYPOTHETICAL_COLOUR)
    assert _has_colour(img, "#b00000")  # the "no route" box
    assert not _has_colour(img, render.BASELINE_COLOUR)
    assert _has_colour(img, "gold")  # goal star


def test_route_without_factors_shows_only_the_baseline(tmp_path: Path) -> None:
    _, exp = demo()
    clear = replace(exp, status=Status.ROUTE_CLEAR, factors=(), baseline_cost=9.0,
                    baseline_path=((1, 4), (1, 3), (1, 2), (1, 1)),
                    sentence="My route to the bookshelf is clear.")
    img = _png(tmp_path, clear)
    assert _has_colour(img, render.BASELINE_COLOUR)
    assert not _has_colour(img, render.HYPOTHETICAL_COLOUR)
    assert not _has_colour(img, "#b00000")


def test_deterministic_bytes() -> None:
    scene, exp = demo()
    assert render.render_png(scene, exp) == render.render_png(scene, exp)


def test_type_styles_do_not_depend_on_order() -> None:
    a = render.type_styles({"door", "robot_arm", "ladder"})
    b = render.type_styles({"ladder", "robot_arm", "door"})  # two types the TBox has not
    assert a == b and a["door"] != a["ladder"] != a["robot_arm"]


CHAIR_STYLE = ("<displayColour>#2ca02c</displayColour>\n"
               "        <displayMarker>^</displayMarker>")


def test_each_type_is_drawn_as_the_tbox_says(tmp_path: Path) -> None:
    """A type's colour and marker are TBox data (an:displayColour, an:displayMarker),
    inherited by a subclass that gives none; a type with neither gets a spare one, and the
    legend names each type by its rdfs:label."""
    from kb_edits import edited_kb

    kb = edited_kb(tmp_path, [(CHAIR_STYLE, "<displayColour>#123456</displayColour>\n"
                                            "        <displayMarker>*</displayMarker>")],
                   insert="""
    <owl:Class rdf:about="&an;Stool">
        <rdfs:subClassOf rdf:resource="&an;Chair"/>
        <displayMarker>8</displayMarker>
        <rdfs:label xml:lang="en">bar stool</rdfs:label>
        <skos:definition xml:lang="en">A stool.</skos:definition>
    </owl:Class>""")
    styles = render.type_styles({"chair", "stool", "robot_arm", "door"}, kb)
    assert styles["chair"] == ("#123456", "*")
    assert styles["stool"] == ("#123456", "8")  # its own marker, its superclass's colour
    assert styles["robot_arm"] == render.type_styles({"robot_arm"}, kb)["robot_arm"] not in (
        styles["chair"], styles["door"])
    assert render.type_styles({"chair"})["chair"] == ("#2ca02c", "^")  # the bundled TBox's
    scene, exp = demo()
    first, *rest = scene.objects  # drawn as a stool (figure() draws, it does not validate)
    scene = replace(scene, objects=(replace(first, type="stool"), *rest))
    ax = render.figure(scene, exp, kb).axes[0]
    assert "bar stool" in {t.get_text() for t in ax.get_legend().get_texts()}
    assert "8" in {line.get_marker() for line in ax.lines}


@pytest.mark.parametrize("value,reason", [
    ("<displayColour>green</displayColour>", r'an:displayColour must be a colour written '
                                             r'"#rrggbb", found \'green\''),
    ("<displayColour>#12345g</displayColour>", r"an:displayColour must be"),
    ("<displayMarker>x</displayMarker>", r"an:displayMarker must be one of the markers o v"),
    ("<displayColour>#000000</displayColour>", r"has 2 values of an:displayColour"),
])
def test_a_display_annotation_the_renderer_cannot_draw_is_a_tbox_error(
    tmp_path: Path, value: str, reason: str
) -> None:
    from affordnav.errors import TBoxError
    from kb_edits import edited_kb

    edit = (CHAIR_STYLE, CHAIR_STYLE + "\n        " + value) if "Colour>#000" in value else (
        CHAIR_STYLE, value + "\n        <displayMarker>^</displayMarker>"
        if "Colour" in value else "<displayColour>#2ca02c</displayColour>\n        " + value)
    with pytest.raises(TBoxError, match=r"an:Chair.*" + reason):
        edited_kb(tmp_path, [edit])


def test_unwritable_target(tmp_path: Path) -> None:
    scene, exp = demo()
    with pytest.raises(OutputError):
        render.render(scene, exp, tmp_path / "missing" / "x.png")
    with pytest.raises(OutputError):
        render.render(scene, exp, tmp_path)


def test_every_legend_marker_is_drawn() -> None:
    """The legend's "no route now" cross marks the goal on the map; without it, neither."""
    scene, exp = demo()
    for explanation, blocked in ((exp, True), (replace(
            exp, status=Status.ROUTE_CLEAR, factors=(), baseline_cost=9.0,
            baseline_path=((1, 4), (1, 3), (1, 2), (1, 1))), False)):
        ax = render.figure(scene, explanation).axes[0]
        legend = {t.get_text() for t in ax.get_legend().get_texts()}
        crosses = [tuple(line.get_xydata()[0]) for line in ax.lines if line.get_marker() == "x"]
        assert ("no route now (goal out of reach)" in legend) is blocked
        assert crosses == ([tuple(map(float, scene.task.goal))] if blocked else [])
        drawn = {line.get_marker() for line in ax.lines}
        for handle in ax.get_legend().legend_handles:
            marker = getattr(handle, "get_marker", lambda: "None")()
            assert marker in ("None", "", None) or marker in drawn, marker


def test_render_joint_draws_the_route_after_the_whole_set(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from affordnav.cli import main
    from affordnav.explanation.joint import explain_joint
    from affordnav.scene import io

    joint_scene = Path(__file__).resolve().parent.parent / "examples" / "joint" / "scene.owl"
    scene = io.read(joint_scene)
    joint = explain_joint(scene)
    ax = render.figure(scene, joint).axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "route if chair_1 moved and cart_1 moved (cost 10)" in legend
    drawn = [line for line in ax.lines if line.get_color() == render.HYPOTHETICAL_COLOUR]
    assert len(drawn) == 1 and len(drawn[0].get_xdata()) == len(joint.resulting_path)

    out = tmp_path / "joint.png"
    assert main(["render", str(joint_scene), "--joint", "-o", str(out)]) == 0
    assert capsys.readouterr().out.splitlines()[0] == joint.sentence
    assert _has_colour(imread(out), render.HYPOTHETICAL_COLOUR)
    single = tmp_path / "single.png"  # no single change helps: nothing dashed
    assert main(["render", str(joint_scene), "-o", str(single)]) == 0
    assert not _has_colour(imread(single), render.HYPOTHETICAL_COLOUR)
    assert main(["render", str(joint_scene), "--max-changes", "2", "-o", str(single)]) == 2
    assert "add --joint" in capsys.readouterr().err


# -- the format the suffix names; bounded cost on any map ---------------------------------

MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".svg": b"<?xml", ".pdf": b"%PDF", ".jpg": b"\xff\xd8\xff",
         ".jpeg": b"\xff\xd8\xff"}


@pytest.mark.parametrize("suffix", sorted(MAGIC))
def test_the_suffix_names_the_format(tmp_path: Path, suffix: str) -> None:
    scene, exp = demo()
    out = render.render(scene, exp, tmp_path / f"x{suffix}")
    data = out.read_bytes()
    assert data.startswith(MAGIC[suffix]), data[:16]
    if suffix == ".svg":
        assert b"<svg" in data[:2000]


@pytest.mark.parametrize("suffix", [".svg", ".pdf"])
def test_vector_formats_are_deterministic(suffix: str) -> None:
    scene, exp = demo()
    fmt = render.FORMATS[suffix]
    assert render.render_bytes(scene, exp, fmt) == render.render_bytes(scene, exp, fmt)


@pytest.mark.parametrize("name", ["x.gif", "x.bmp", "x", "x.png.txt"])
def test_a_suffix_without_a_writer_is_refused(tmp_path: Path, name: str) -> None:
    scene, exp = demo()
    with pytest.raises(ValueError, match="a picture is written as"):
        render.render(scene, exp, tmp_path / name)
    assert not (tmp_path / name).exists()


def _big(scene_side: int, objects: int = 0) -> tuple[object, Explanation]:
    from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task

    small, exp = demo()
    objs = tuple(SceneObject(f"chair_{i}", "chair", ((i % scene_side, 5 + i // scene_side),),
                             {"movable": i % 2 == 0}) for i in range(objects))
    scene = Scene(GridMap.empty(scene_side, scene_side), small.robot, small.task,
                  small.objects + objs, small.timestep, small.name)  # the explanation's scene
    del Robot, Task
    return scene, exp


@pytest.mark.timeout(300)
@pytest.mark.parametrize(("side", "objects"), [(300, 0), (2000, 0), (300, 9000)])
def test_large_maps_are_drawn_at_a_bounded_resolution(side: int, objects: int) -> None:
    """An empty 300 × 300 map took 3.7 GB, 2000 × 2000 failed (MemoryError): now the
    figure is at most MAX_MAP_INCHES + the margins at 100 dpi, whatever the map."""
    scene, exp = _big(side, objects)
    fig = render.figure(scene, exp)  # type: ignore[arg-type]
    width, height = fig.get_size_inches()
    assert width <= render.MAX_MAP_INCHES + 3.6 + 1e-9
    assert height <= render.MAX_MAP_INCHES + 1.6 + 1e-9
    ax = fig.axes[0]
    assert len(ax.patches) <= render.DETAIL_CELLS + 10  # + the robot's arrow, legend patches
    assert len(ax.texts) <= render.MAX_LABELS + 2
    assert len(ax.lines) <= 2 * render.MAX_LABELS + 10  # no grid line per cell at this size
    png = render.render_png(scene, exp)  # type: ignore[arg-type]
    img = imread(__import__("io").BytesIO(png))
    assert img.shape[0] * img.shape[1] <= (render.MAX_MAP_INCHES + 3.6) * (
        render.MAX_MAP_INCHES + 1.6) * 100 * 100


def test_small_maps_keep_their_look() -> None:
    """Up to 40 cells a side the cell size is what it was (0.3-0.6 inch)."""
    assert render.cell_inches(13, 6) == pytest.approx(0.6)
    assert render.cell_inches(20, 6) == pytest.approx(8.0 / 20)
    assert render.cell_inches(40, 10) == pytest.approx(0.3)
    assert render.cell_inches(2000, 2000) == pytest.approx(render.MAX_MAP_INCHES / 2000)
