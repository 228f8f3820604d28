"""Loading a scene the way every command does: read the file, then check it against the shapes.

The scene layer only parses (``affordnav.scene.io``); this module adds the SHACL stage, so a
scene that leaves it is known to conform (or the caller asked not to check).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rdflib import Graph

from affordnav import arguments
from affordnav.errors import InvalidScene, SceneError, ValidationFailed
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.scene import io
from affordnav.scene.model import Scene
from affordnav.validation.shacl import Engine, validate


@dataclass(frozen=True, eq=False)
class SceneInput:
    """A scene read once: the model, the ABox graph the rules and queries run on, and the
    name messages cite. ``validated`` tells whether the shapes were checked on this ABox;
    ``built`` that the ABox was written from the model (a ``.json`` scene), not parsed."""

    scene: Scene
    abox: Graph
    source: str
    validated: bool
    built: bool = False


def load_input(
    path: str | Path, *, kb: KnowledgeBase | None = None, validate: bool = True,
    engine: Engine = "native",
) -> SceneInput:
    """Read a scene file once: an ``.owl`` file's graph as parsed is the ABox (it is not
    rebuilt from the model; only its objects' relations to the robot are restated as computed,
    ``owl_io.restate_relations``); a ``.json`` scene's ABox is built once. With ``validate``
    the shapes are checked on that ABox (ValidationFailed), once: on an ``.owl`` file as
    written."""
    from affordnav.scene.owl_io import graph_to_scene, read_scene_graph, restate_relations

    path = scene_path(path)
    kb = or_bundled(kb)
    directory = Path(path).parent
    if io.scene_format(path) == "owl":
        source = str(path)
        graph = read_scene_graph(path)
        if validate:  # the file as written
            _raise_unless_conforms(graph, source, directory, engine, kb)
        scene = graph_to_scene(graph, source, kb=kb)
        restate_relations(graph, scene, kb)  # what the rules and queries read: docs/relations.md
        return SceneInput(scene, graph, source, validate)
    source = Path(path).name
    scene = io.read(path)
    if validate:
        unknown = unknown_names(scene, source, kb)
        if unknown:
            raise ValidationFailed(source, unknown)
    graph = _graph_of(scene, source, kb)
    if validate:
        # a relative an:rosMap is resolved against the scene's directory, not the cwd
        _raise_unless_conforms(graph, source, directory, engine, kb)
    return SceneInput(scene, graph, source, validate, built=True)


def load(
    path: str | Path, validate: bool = True, engine: Engine = "native",
    kb: KnowledgeBase | None = None,
) -> Scene:
    """Load a scene file; with ``validate`` the SHACL shapes are checked (ValidationFailed)
    by the generic engine (``engine="native"``) or by pyshacl (``"pyshacl"``, the reference)."""
    path = scene_path(path)
    if not validate:
        return io.read(path, or_bundled(kb))
    return load_input(path, kb=kb, validate=True, engine=engine).scene


def scene_path(path: object) -> Path:
    """The ``path`` argument of a loader as a Path; an ArgumentError for anything else (a
    Scene, which is loaded already, names itself)."""
    hint = "; it is loaded already" if isinstance(path, Scene) else ""
    return arguments.path("path", path, hint=hint)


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
    scene: Scene, source: str, base_dir: str | Path | None = None, engine: Engine = "native",
    kb: KnowledgeBase | None = None,
) -> Graph:
    """Validate an in-memory scene through its ABox graph; raise ValidationFailed if it fails.

    A type or affordance name the TBox does not know has no class to put in the ABox, so it is
    reported here, every such name at once, as the shapes report an unknown class in an
    ``.owl`` scene (exit code 1). Text that XML cannot carry is a SceneError (exit code 2).
    ``base_dir`` resolves a relative ROS map reference (default: the directory of ``source``).
    """
    kb = kb or bundled()
    unknown = unknown_names(scene, source, kb)
    if unknown:
        raise ValidationFailed(source, unknown)
    graph = _graph_of(scene, source, kb)
    _raise_unless_conforms(graph, source, base_dir, engine, kb)
    return graph


def _graph_of(scene: Scene, source: str, kb: KnowledgeBase) -> Graph:
    """The scene's ABox; text that XML cannot carry is a SceneError."""
    from affordnav.scene.owl_io import scene_to_graph

    try:
        return scene_to_graph(scene, kb)
    except InvalidScene as exc:
        raise SceneError(source, exc.reason) from None
    except ValueError as exc:
        raise SceneError(source, " ".join(str(exc).split())) from None


def _raise_unless_conforms(
    graph: Graph, source: str, base_dir: str | Path | None, engine: Engine = "native",
    kb: KnowledgeBase | None = None,
) -> None:
    result = validate(graph, source=source, base_dir=base_dir, engine=engine, kb=kb)
    if not result.conforms:
        raise ValidationFailed(source, result.messages)


def unknown_names(scene: Scene, source: str, kb: KnowledgeBase | None = None) -> list[str]:
    """One line per object type or affordance name of ``scene`` that the TBox lacks."""
    voc = (kb or bundled()).vocabulary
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
