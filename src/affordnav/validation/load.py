"""Loading a scene the way every command does: read the file, then check it against the shapes.

The scene layer only parses (``affordnav.scene.io``); this module adds the SHACL stage, so a
scene that leaves it is known to conform (or the caller asked not to check).
"""

from __future__ import annotations

from pathlib import Path

from rdflib import Graph

from affordnav.errors import InvalidScene, SceneError, ValidationFailed
from affordnav.scene import io
from affordnav.scene.model import Scene
from affordnav.validation.shacl import Engine, validate


def load(path: str | Path, validate: bool = True, engine: Engine = "shacl") -> Scene:
    """Load a scene file; with ``validate`` the SHACL shapes are checked (ValidationFailed)
    by pyshacl (``engine="shacl"``) or by the equivalent native check (``"native"``)."""
    if not validate:
        return io.read(path)
    if io.scene_format(path) == "owl":
        from affordnav.scene.owl_io import graph_to_scene, read_scene_graph

        graph = read_scene_graph(path)
        _raise_unless_conforms(graph, str(path), Path(path).parent, engine)
        return graph_to_scene(graph, str(path))
    scene = io.read(path)
    # a relative an:rosMap is resolved against the scene's directory, not the cwd
    check(scene, Path(path).name, base_dir=Path(path).parent, engine=engine)
    return scene


def scene_from_owl_bytes(
    data: bytes, source: str = "<bytes>", validate: bool = True, base_dir: str | Path = "."
) -> Scene:
    """A scene from RDF/XML bytes, checked as :func:`load` checks a file."""
    from affordnav.scene.owl_io import check_scene_document, graph_to_scene, parse_owl_bytes

    graph = parse_owl_bytes(data, source)
    check_scene_document(graph, source)
    if validate:
        _raise_unless_conforms(graph, source, Path(base_dir))
    return graph_to_scene(graph, source, base_dir=base_dir)


def check(
    scene: Scene, source: str, base_dir: str | Path | None = None, engine: Engine = "shacl"
) -> None:
    """Validate an in-memory scene through its ABox graph; raise ValidationFailed if it fails.

    A type or affordance name the TBox does not know has no class to put in the ABox, so it is
    reported here, every such name at once, as the shapes report an unknown class in an
    ``.owl`` scene (exit code 1). Text that XML cannot carry is a SceneError (exit code 2).
    ``base_dir`` resolves a relative ROS map reference (default: the directory of ``source``).
    """
    from affordnav.scene.owl_io import scene_to_graph

    unknown = unknown_names(scene, source)
    if unknown:
        raise ValidationFailed(source, unknown)
    try:
        graph = scene_to_graph(scene)
    except InvalidScene as exc:
        raise SceneError(source, exc.reason) from None
    except ValueError as exc:
        raise SceneError(source, " ".join(str(exc).split())) from None
    _raise_unless_conforms(graph, source, base_dir, engine)


def _raise_unless_conforms(
    graph: Graph, source: str, base_dir: str | Path | None, engine: Engine = "shacl"
) -> None:
    result = validate(graph, source=source, base_dir=base_dir, engine=engine)
    if not result.conforms:
        raise ValidationFailed(source, result.messages)


def unknown_names(scene: Scene, source: str) -> list[str]:
    """One line per object type or affordance name of ``scene`` that the TBox lacks."""
    from affordnav.knowledge.tbox import load_vocabulary

    voc = load_vocabulary()
    lines = []
    for obj in scene.objects:
        if obj.type not in voc.types:
            known = ", ".join(sorted(voc.types))
            lines.append(f"{source}: {obj.id}: unknown object type {obj.type!r} (known: {known})")
        for name in obj.affordances:
            if name not in voc.affordances:
                known = ", ".join(sorted(voc.affordances))
                lines.append(f"{source}: {obj.id}: unknown affordance {name!r} (known: {known})")
    return lines
