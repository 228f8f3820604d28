"""A picture of one explained timestep: map, objects and states, robot, paths, sentence.

Drawn with matplotlib's object API on an Agg canvas (no display, no pyplot state) and written
atomically as PNG, SVG, PDF or JPEG, the format the file name's suffix names. Cells are unit
squares centred on ``(x, y)`` with y growing downwards, as in the scene model. Each object
type has its own colour and marker; an unfulfilled affordance is hatched, a fulfilled one
plain, and objects are labelled with their id and state. The baseline path is solid, the top
factor's hypothetical path (or, for a joint explanation, the route after the whole set of
changes) dashed; with no route the goal is crossed out.

The cost of a picture is bounded whatever the map: the map's longer side is at most
MAX_MAP_INCHES (cells shrink to fit), cell borders and integer ticks are drawn only while
cells are large enough to see them, object cells beyond DETAIL_CELLS are painted as one image
instead of one patch each, and at most MAX_LABELS objects are labelled (those of the reported
factors first). A 2000 × 2000 map thus costs what a 40 × 40 one does.
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrow, Patch, Rectangle

from affordnav import arguments
from affordnav.errors import ArgumentError
from affordnav.explanation.joint import JointExplanation
from affordnav.explanation.result import Explanation, check_belongs
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.knowledge.model import AffordanceInfo
from affordnav.scene.model import Cell, Scene, SceneObject

#: colours and markers for the types the TBox gives none (an:displayColour, an:displayMarker)
_SPARE = [("#bcbd22", "v"), ("#e377c2", "X"), ("#7f7f7f", "h"), ("#ff7f0e", "p")]
BASELINE_COLOUR = "#1f77b4"
HYPOTHETICAL_COLOUR = "#ff7f0e"
NO_ROUTE_COLOUR = "#b00000"

#: the longer side of the map in the figure, inches (at 100 dpi: 1200 pixels)
MAX_MAP_INCHES = 12.0
#: cells per side up to which cell borders and every integer tick are drawn
GRID_LINES_UP_TO = 80
#: object cells drawn as individual patches (with hatching and markers) up to this many
DETAIL_CELLS = 4000
#: objects labelled with id and state at most (the reported factors' objects first)
MAX_LABELS = 40
#: the file formats ``render`` writes, by suffix (matplotlib's writers)
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf", ".jpg": "jpeg", ".jpeg": "jpeg"}


def format_for(path: str | Path, name: str = "path") -> str:
    """The picture format a file name asks for; an ArgumentError naming the parameter
    ``name`` (a ValueError) for a suffix we do not write."""
    suffix = arguments.path(name, path, "the path of a picture").suffix.lower()
    if suffix not in FORMATS:
        known = ", ".join(FORMATS)
        raise ArgumentError(name, f"a picture is written as {known}; "
                                  f"{suffix or '(no suffix)'!r} is none of them")
    return FORMATS[suffix]


def type_styles(types: set[str], kb: KnowledgeBase | None = None) -> dict[str, tuple[str, str]]:
    """Colour and marker per object type: the TBox's (an:displayColour, an:displayMarker)
    whatever else is in the scene; the spare ones, in name order, for a type it gives none,
    so a picture never depends on the order objects were listed."""
    known = (kb or bundled()).vocabulary.types
    styles: dict[str, tuple[str, str]] = {}
    spares = 0
    for t in sorted(types):
        info = known.get(t)
        colour, marker = (info.colour, info.marker) if info else (None, None)
        if colour is None or marker is None:
            spare_colour, spare_marker = _SPARE[spares % len(_SPARE)]
            spares += 1
            colour, marker = colour or spare_colour, marker or spare_marker
        styles[t] = (colour, marker)
    return styles


def render(
    scene: Scene, explanation: Explanation | JointExplanation, out_path: str | Path,
    kb: KnowledgeBase | None = None,
) -> Path:
    """Draw ``explanation`` over ``scene`` and write it atomically in the format of the
    file's suffix (:data:`FORMATS`; ValueError for another); return the path. The words
    (state names, verbs) come from ``kb`` (default: the bundled knowledge base)."""
    from affordnav.writing.atomic import atomic_write_bytes, check_target

    check_target(out_path)  # a bad target is refused before the drawing
    fmt = format_for(out_path, "out_path")
    data = render_bytes(scene, explanation, fmt, kb=kb)
    return atomic_write_bytes(Path(out_path), data)


def render_png(
    scene: Scene, explanation: Explanation | JointExplanation, dpi: int = 100,
    kb: KnowledgeBase | None = None,
) -> bytes:
    """The picture as PNG bytes."""
    return render_bytes(scene, explanation, "png", dpi, kb)


def render_bytes(scene: Scene, explanation: Explanation | JointExplanation, fmt: str = "png",
                 dpi: int = 100, kb: KnowledgeBase | None = None) -> bytes:
    """The picture as bytes of ``fmt`` ("png", "svg", "pdf" or "jpeg"); deterministic."""
    arguments.instance("scene", scene, Scene, "a Scene (affordnav.load_scene reads one)")
    if not isinstance(explanation, Explanation | JointExplanation):
        raise ArgumentError("explanation", "expected an Explanation or a JointExplanation, got "
                                           f"{arguments.shown(explanation)}")
    arguments.choice("fmt", fmt, tuple(dict.fromkeys(FORMATS.values())))
    metadata: dict[str, object] = {"Software": None} if fmt == "png" else {}
    if fmt == "svg":
        metadata = {"Date": None}
    elif fmt == "pdf":
        metadata = {"CreationDate": None, "ModDate": None, "Producer": None}
    # a fixed salt makes SVG element ids (clip paths) the same on every run
    with rc_context({"svg.hashsalt": "affordnav"}):
        fig = figure(scene, explanation, kb)
        buffer = io.BytesIO()
        FigureCanvasAgg(fig)
        fig.savefig(buffer, format=fmt, dpi=dpi, metadata=metadata or None)
    return buffer.getvalue()


def cell_inches(width: int, height: int) -> float:
    """The side of one cell in the figure: 0.3–0.6 in, smaller where the map must fit."""
    side = max(width, height)
    return min(max(0.3, min(0.6, 8.0 / side)), MAX_MAP_INCHES / side)


def figure(
    scene: Scene, explanation: Explanation | JointExplanation, kb: KnowledgeBase | None = None
) -> Figure:
    """The matplotlib figure (for callers that want to embed or restyle it) of a single-change
    or a joint explanation of ``scene`` (an ArgumentError for another scene's or timestep's)."""
    check_belongs("explanation", explanation.scene_name, explanation.timestep, scene)
    kb = kb or bundled()
    labels = kb.vocabulary.affordances
    w, h = scene.map.width, scene.map.height
    cell_in = cell_inches(w, h)
    fig = Figure(figsize=(w * cell_in + 3.6, h * cell_in + 1.6), layout="constrained")
    ax = fig.add_subplot()
    _draw_map(ax, scene)
    handles = _draw_objects(ax, scene, explanation, kb)
    handles += _draw_paths(ax, scene, explanation, labels)
    handles += _draw_poses(ax, scene)
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)  # y grows downwards, as in the scene model
    ax.set_aspect("equal")
    if max(w, h) <= GRID_LINES_UP_TO:
        ax.set_xticks(range(w))
        ax.set_yticks(range(h))
    ax.tick_params(labelsize=7, length=0)
    ax.set_title(
        f"{scene.name}, t = {scene.timestep}: {explanation.status.value.replace('_', ' ')}",
        fontsize=10,
    )
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
              frameon=False)
    caption = textwrap.fill(explanation.sentence, width=max(40, int(w * cell_in * 12 + 30)))
    fig.supxlabel(caption, fontsize=10, style="italic")
    return fig


def _draw_map(ax: Axes, scene: Scene) -> None:
    ax.imshow(
        scene.map.walls.astype(float), cmap="Greys", vmin=0.0, vmax=1.25,
        extent=(-0.5, scene.map.width - 0.5, scene.map.height - 0.5, -0.5),
        interpolation="nearest", zorder=0,
    )
    if max(scene.map.width, scene.map.height) > GRID_LINES_UP_TO:
        return  # cell borders would be a grey carpet (and one artist per line)
    for x in range(scene.map.width + 1):
        ax.axvline(x - 0.5, color="#dddddd", linewidth=0.5, zorder=0.5)
    for y in range(scene.map.height + 1):
        ax.axhline(y - 0.5, color="#dddddd", linewidth=0.5, zorder=0.5)


def _state_text(obj: SceneObject, labels: Mapping[str, AffordanceInfo]) -> tuple[str, bool]:
    """The object's states in words ("closed, not moved") and whether any is unfulfilled."""
    words = []
    for name, state in sorted(obj.affordances.items()):
        info = labels.get(name)
        if info is not None:
            words.append(info.fulfilled_label if state else info.unfulfilled_label)
        else:
            words.append(f"{name} {'yes' if state else 'no'}")
    return ", ".join(words), not all(obj.affordances.values())


def _reported(explanation: Explanation | JointExplanation) -> list[str]:
    """The ids of the objects the explanation is about: its factors' by rank, or the joint
    set's members."""
    if isinstance(explanation, JointExplanation):
        return [m.object_id for m in explanation.members]
    return [f.candidate.object_id for f in sorted(explanation.factors, key=lambda f: f.rank)]


def _labelled(scene: Scene, explanation: Explanation | JointExplanation) -> set[str]:
    """The ids of the objects that get a label: all, or the factors' first (MAX_LABELS)."""
    if len(scene.objects) <= MAX_LABELS:
        return {o.id for o in scene.objects}
    order = _reported(explanation)
    order += [o.id for o in scene.objects]
    return set(list(dict.fromkeys(order))[:MAX_LABELS])


def _draw_objects(
    ax: Axes, scene: Scene, explanation: Explanation | JointExplanation, kb: KnowledgeBase,
) -> list[Patch | Line2D]:
    labels = kb.vocabulary.affordances
    types = kb.vocabulary.types
    styles = type_styles({o.type for o in scene.objects}, kb)
    detailed = sum(len(o.cells) for o in scene.objects) <= DETAIL_CELLS
    labelled = _labelled(scene, explanation)
    layer = None if detailed else np.zeros((scene.map.height, scene.map.width, 4))
    for obj in scene.objects:
        colour, marker = styles[obj.type]
        states, blocked = _state_text(obj, labels)
        if layer is not None:
            rgba = to_rgba(colour, 0.55 if blocked else 0.25)
            for x, y in obj.cells:
                layer[y, x] = rgba
        else:
            for x, y in obj.cells:
                ax.add_patch(Rectangle(
                    (x - 0.5, y - 0.5), 1, 1, facecolor=colour, alpha=0.55 if blocked else 0.25,
                    edgecolor=colour, hatch="////" if blocked else None, linewidth=1.2,
                    zorder=1,
                ))
                ax.plot(x, y, marker=marker, color=colour, markersize=7,
                        markeredgecolor="black", markeredgewidth=0.6, linestyle="none", zorder=4)
        if obj.id not in labelled:
            continue
        lx, ly = min(obj.cells, key=lambda c: (c[1], c[0]))
        if layer is not None:  # one marker per labelled object
            ax.plot(lx, ly, marker=marker, color=colour, markersize=7, markeredgecolor="black",
                    markeredgewidth=0.6, linestyle="none", zorder=4)
        ax.annotate(
            f"{obj.id}\n{states}" if states else obj.id, (lx, ly - 0.5),
            textcoords="offset points", xytext=(0, 2), ha="center", va="bottom", fontsize=6.5,
            zorder=6, bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": colour,
                            "alpha": 0.85, "lw": 0.6},
        )
    if layer is not None:
        ax.imshow(layer, extent=(-0.5, scene.map.width - 0.5, scene.map.height - 0.5, -0.5),
                  interpolation="nearest", zorder=1)
    handles: list[Patch | Line2D] = [
        Line2D([], [], marker=styles[t][1], color=styles[t][0], markeredgecolor="black",
               linestyle="none", label=types[t].label if t in types else t.replace("_", " "))
        for t in sorted(styles)
    ]
    if scene.objects:
        handles.append(Patch(facecolor="#999999", alpha=0.55,
                             hatch="////" if detailed else None, edgecolor="#555555",
                             label="affordance unfulfilled"))
        handles.append(Patch(facecolor="#999999", alpha=0.25, edgecolor="#555555",
                             label="all fulfilled"))
    if len(labelled) < len(scene.objects):
        handles.append(Patch(facecolor="none", edgecolor="none",
                             label=f"labels: {len(labelled)} of {len(scene.objects)} objects"))
    return handles


def _line(ax: Axes, path: tuple[Cell, ...], shift: float = 0.0, **style: object) -> None:
    xs = [c[0] + shift for c in path]
    ys = [c[1] + shift for c in path]
    ax.plot(xs, ys, **style)  # type: ignore[arg-type]


def _draw_paths(
    ax: Axes, scene: Scene, explanation: Explanation | JointExplanation,
    labels: Mapping[str, AffordanceInfo],
) -> list[Patch | Line2D]:
    handles: list[Patch | Line2D] = []
    if explanation.baseline_path:
        _line(ax, explanation.baseline_path, color=BASELINE_COLOUR, linewidth=2.5,
              solid_capstyle="round", zorder=3)
        cost = explanation.baseline_cost
        label = "route now" + ("" if math.isinf(cost) else f" (cost {cost:g})")
        handles.append(Line2D([], [], color=BASELINE_COLOUR, linewidth=2.5, label=label))
    else:  # the goal crossed out, as the legend shows it, and said in words
        gx, gy = scene.task.goal
        ax.plot(gx, gy, linestyle="none", marker="x", markersize=16, markeredgewidth=3,
                color=NO_ROUTE_COLOUR, zorder=5.5)
        ax.text(0.5, 0.02, "no route", transform=ax.transAxes, ha="center", va="bottom",
                fontsize=11, fontweight="bold", color=NO_ROUTE_COLOUR, zorder=7,
                bbox={"fc": "white", "ec": NO_ROUTE_COLOUR, "alpha": 0.9})
        handles.append(Line2D([], [], color=NO_ROUTE_COLOUR, linestyle="none", marker="x",
                              markersize=9, markeredgewidth=2,
                              label="no route now (goal out of reach)"))
    after = changed_route(explanation, labels)
    if after is not None:
        path, label = after
        # shifted a little so it stays visible where it runs along the baseline
        _line(ax, path, 0.12, color=HYPOTHETICAL_COLOUR, linewidth=2.0,
              linestyle=(0, (4, 2)), zorder=3.5)
        handles.append(Line2D([], [], color=HYPOTHETICAL_COLOUR, linewidth=2.0,
                              linestyle=(0, (4, 2)), label=label))
    return handles


def changed_route(
    explanation: Explanation | JointExplanation, labels: Mapping[str, AffordanceInfo]
) -> tuple[tuple[Cell, ...], str] | None:
    """The route after the reported change (the top factor's, or the joint set's) and its
    legend label, or None when there is none to draw."""
    if isinstance(explanation, JointExplanation):
        if not explanation.members or not explanation.resulting_path:
            return None
        changes = " and ".join(f"{m.object_id} {_done(m.affordance, labels)}"
                               for m in explanation.members)
        return explanation.resulting_path, (
            f"route if {changes} (cost {explanation.resulting_cost:g})")
    if not explanation.factors:
        return None
    top = min(explanation.factors, key=lambda f: f.rank)
    if not top.hypothetical_path:
        return None
    c = top.candidate
    return top.hypothetical_path, (
        f"route if {c.object_id} {_done(c.affordance, labels)} (cost {c.hypothetical_cost:g})")


def _done(affordance: str, labels: Mapping[str, AffordanceInfo]) -> str:
    """The affordance as fulfilled, in words: "opened", "stepped aside"."""
    info = labels.get(affordance)
    return info.past_participle if info is not None else affordance.replace("_", " ")


def _draw_poses(ax: Axes, scene: Scene) -> list[Patch | Line2D]:
    sx, sy = scene.task.start
    gx, gy = scene.task.goal
    rx, ry = scene.robot.cell
    dx, dy = scene.robot.heading.vector
    ax.plot(sx, sy, marker="o", markersize=13, markerfacecolor="none", markeredgecolor="#006400",
            markeredgewidth=2, linestyle="none", zorder=5)
    ax.plot(gx, gy, marker="*", markersize=17, color="gold", markeredgecolor="black",
            linestyle="none", zorder=5)
    ax.plot(rx, ry, marker="o", markersize=11, color="black", linestyle="none", zorder=6)
    ax.add_patch(FancyArrow(rx, ry, 0.55 * dx, 0.55 * dy, width=0.08, head_width=0.32,
                            head_length=0.25, color="black", zorder=6))
    return [
        Line2D([], [], marker="o", markersize=9, color="black", linestyle="none",
               label=f"robot (heading {scene.robot.heading.value})"),
        Line2D([], [], marker="o", markersize=10, markerfacecolor="none",
               markeredgecolor="#006400", markeredgewidth=2, linestyle="none", label="start"),
        Line2D([], [], marker="*", markersize=13, color="gold", markeredgecolor="black",
               linestyle="none", label=f"goal ({scene.task.goal_label})"),
    ]
