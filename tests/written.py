"""Test helpers: every kind of ``.owl`` affordnav writes, each in a fresh folder of its own,
and the tracked example scenes.

Imported by the tests beside it (pytest's default import mode puts this directory on the path).
Every kind is produced through the command line a user types (``affordnav convert``,
``explain --format owl`` …), except the stream, which is a Python API (``Explainer.save``).
The recorded run (``explain --rosbag examples/rosbag/library_run --format owl``) is explained
one timestep every 5 s of the bag, to keep it short.
"""

from __future__ import annotations

from pathlib import Path

from affordnav.cli import main
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
KINDS = ("convert", "explain", "joint", "series", "uncertain", "stream", "rosbag")
EXPLAINED_KINDS = ("explain", "joint", "series", "uncertain")


def tracked_example_scenes() -> list[Path]:
    """``examples/**/*.owl`` under version control (a user's own outputs there never count)."""
    return tracked(EXAMPLES, "*.owl", recursive=True)


def write_kind(kind: str, folder: Path) -> list[Path]:
    """Write one kind into ``folder`` (which must be empty) and return the ``.owl`` files."""
    folder.mkdir(parents=True, exist_ok=True)
    library = EXAMPLES / "library"
    if kind == "convert":
        args = ["convert", str(library / "scene_t000.json"), str(folder / "scene_t000.owl")]
    elif kind == "explain":
        args = ["explain", str(library / "scene_t000.owl"), "--format", "owl",
                "-o", str(folder / "scene_t000.explained.owl")]
    elif kind == "joint":
        args = ["explain", str(EXAMPLES / "joint" / "scene.owl"), "--joint", "--format", "owl",
                "-o", str(folder / "scene.joint.explained.owl")]
    elif kind == "series":
        args = ["explain", "--series", str(EXAMPLES / "series"), "--format", "owl",
                "-o", str(folder)]
    elif kind == "uncertain":
        args = ["explain", str(EXAMPLES / "uncertain" / "library_uncertain.owl"), "--uncertain",
                "--format", "owl", "-o", str(folder / "library_uncertain.explained.owl")]
    elif kind == "rosbag":
        run = EXAMPLES / "rosbag"
        args = ["explain", "--rosbag", str(run / "library_run"), "--topics",
                str(run / "topics.yaml"), "--every", "5", "--format", "owl",
                "-o", str(folder / "timeline")]
        assert main(args) == 0, args
        return sorted((folder / "timeline" / "scenes").glob("*.owl"))
    elif kind == "stream":
        from affordnav.explanation.stream import Explainer
        from affordnav.scene import io

        explainer = Explainer(io.read(library / "scene_t000.owl"))
        explainer.update(io.read(library / "scene_t001.owl"))
        explainer.save(folder / "stream_t001.owl")
        return sorted(folder.glob("*.owl"))
    else:
        raise ValueError(kind)
    assert main(args) == 0, args
    return sorted(folder.glob("*.owl"))


def write_all(base: Path) -> dict[str, list[Path]]:
    """Every kind, each in ``base/<kind>/``."""
    return {kind: write_kind(kind, base / kind) for kind in KINDS}
