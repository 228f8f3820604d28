"""``affordnav info SCENE``: a readable table of the scene's objects, states and relations."""

from __future__ import annotations

import argparse

from affordnav.cli import COMMANDS
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.outputs import table
from affordnav.scene.model import Scene
from affordnav.scene.relations import relation_in
from affordnav.validation import load


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "info",
        help=COMMANDS["info"],
    )
    p.add_argument("scene", metavar="SCENE")
    p.add_argument("--no-validate", action="store_true", help="skip SHACL validation")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge

    kb = knowledge(args)
    scene = load.load(args.scene, validate=not args.no_validate, engine="native", kb=kb)
    print(describe(scene, kb))
    return 0


def cell_text(cell: tuple[int, int]) -> str:
    """A cell as every text output writes it, ``(x, y)`` (JSON writes ``[x, y]``)."""
    return f"({cell[0]}, {cell[1]})"


def describe(scene: Scene, kb: KnowledgeBase | None = None) -> str:
    """The scene as text: a header and one table row per (object, affordance)."""
    vocab = (kb or bundled()).vocabulary
    m, r, t = scene.map, scene.robot, scene.task
    lines = [
        f"scene {scene.name}, timestep {scene.timestep}",
        f"map {m.width}x{m.height}, {int(m.walls.sum())} wall cells"
        + (f" (ROS map {m.ros_map})" if m.ros_map else ""),
        f"robot at {cell_text(r.cell)} heading {r.heading.value}",
        f"task {cell_text(t.start)} -> {cell_text(t.goal)} ({t.goal_label})",
        "",
    ]
    header = ("object", "type", "cells", "affordance", "state", "direction", "distance")
    rows: list[tuple[str, ...]] = []
    for obj in scene.objects:
        rel = relation_in(scene, obj.id, vocab.relations)
        cells = " ".join(cell_text(c) for c in obj.cells)
        label = vocab.types[obj.type].label if obj.type in vocab.types else obj.type
        for name, state in obj.affordances.items():
            info = vocab.affordances.get(name)
            fulfilled = "fulfilled" if info is None else info.fulfilled_label
            unfulfilled = "unfulfilled" if info is None else info.unfulfilled_label
            shown = fulfilled if state else unfulfilled
            if name in obj.probabilities:  # P(fulfilled), named by the fulfilled state
                shown += f", P({fulfilled}) = {obj.probabilities[name]:.2f}"
            rows.append(
                (obj.id, label, cells, name, shown, rel.direction, f"{rel.distance} "
                 f"({rel.distance_cells:.1f})")
            )
    if not rows:
        lines.append("no objects")
        return "\n".join(lines)
    head, rule, *body = table.aligned(header, rows)
    lines += [head, rule.rstrip(), *body]
    return "\n".join(lines)
