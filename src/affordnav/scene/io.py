"""Read and write a scene in any supported format, chosen by the file suffix.

``.owl``/``.rdf``/``.xml``: an RDF/XML ABox (scene/owl_io.py); ``.json``: the interchange
format (scene/json_io.py). Nothing here validates: see ``affordnav.validation.load``.
"""

from __future__ import annotations

from pathlib import Path

from affordnav import arguments
from affordnav.errors import InvalidScene, SceneError
from affordnav.knowledge.base import KnowledgeBase, or_bundled
from affordnav.scene.model import Scene

OWL_SUFFIXES = (".owl", ".rdf", ".xml")
JSON_SUFFIXES = (".json",)


def scene_format(path: str | Path) -> str:
    """``"owl"`` or ``"json"``; a SceneError for any other suffix."""
    suffix = Path(path).suffix.lower()
    if suffix in OWL_SUFFIXES:
        return "owl"
    if suffix in JSON_SUFFIXES:
        return "json"
    raise SceneError(
        Path(path).name, f"unknown scene format {suffix or '(no suffix)'!r} (use .owl or .json)"
    )


def read(path: str | Path, kb: KnowledgeBase | None = None) -> Scene:
    """Read a scene file in the format its suffix names (not validated: that is
    :func:`affordnav.validation.load.load`). Raises SceneError."""
    path = arguments.path("path", path)
    if scene_format(path) == "owl":
        from affordnav.scene.owl_io import load_scene

        return load_scene(path, kb if kb is None else or_bundled(kb))
    from affordnav.scene.json_io import load_json_scene

    return load_json_scene(path)


def save(scene: Scene, path: str | Path, kb: KnowledgeBase | None = None) -> None:
    """Write a scene atomically in the format of ``path``'s suffix."""
    arguments.instance("scene", scene, Scene, "a Scene (affordnav.load_scene reads one)")
    path = arguments.path("path", path)
    kb = kb if kb is None else or_bundled(kb)  # checked; the JSON writer needs none
    fmt = scene_format(path)
    if fmt == "owl":
        from affordnav.scene.owl_io import save_scene

        try:
            save_scene(scene, path, kb)
        except ValueError as exc:  # a name the TBox lacks, text XML cannot carry
            reason = exc.reason if isinstance(exc, InvalidScene) else " ".join(str(exc).split())
            raise SceneError(Path(path).name, f"cannot be written as OWL: {reason}") from None
        return
    from affordnav.scene.json_io import dumps
    from affordnav.writing.atomic import atomic_write_text

    atomic_write_text(Path(path), dumps(scene))
