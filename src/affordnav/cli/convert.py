"""``affordnav convert IN OUT``: JSON interchange ⇄ OWL scene, by file suffix."""

from __future__ import annotations

import argparse
import os
from dataclasses import replace
from pathlib import Path

from affordnav.cli import COMMANDS
from affordnav.errors import OutputError
from affordnav.scene import io
from affordnav.scene.model import GridMap, Scene
from affordnav.validation import load


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "convert",
        help=COMMANDS["convert"],
        description="Read IN (validated) and write OUT atomically; the format follows each "
        "file's suffix. OUT may not be IN.",
    )
    p.add_argument("input", metavar="IN")
    p.add_argument("output", metavar="OUT")
    p.add_argument("--no-validate", action="store_true", help="skip SHACL validation of IN")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    src, dst = Path(args.input), Path(args.output)
    io.scene_format(dst)
    if dst.exists() and src.exists() and os.path.samefile(src, dst):
        raise OutputError(str(dst), "output is the input file; refusing to overwrite it")
    from affordnav.cli import knowledge

    kb = knowledge(args)
    scene = load.load(src, validate=not args.no_validate, engine="native", kb=kb)
    scene = _rebase_ros_map(scene, src.parent, dst.parent)
    io.save(scene, dst, kb)
    print(f"{src} -> {dst}")
    return 0


def _rebase_ros_map(scene: Scene, src_dir: Path, dst_dir: Path) -> Scene:
    """Keep a relative ROS map reference pointing at the same file from the new location."""
    ref = scene.map.ros_map
    if ref is None or os.path.isabs(ref) or src_dir.resolve() == dst_dir.resolve():
        return scene
    moved = os.path.relpath(src_dir / ref, dst_dir)
    return replace(scene, map=GridMap(scene.map.walls, ros_map=moved))
