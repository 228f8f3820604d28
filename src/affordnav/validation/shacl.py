"""SHACL validation of scene ABoxes, with one readable line per violation.

The shapes (``shapes/scene.shapes.ttl``) are checked by pyshacl with the TBox as
``ont_graph``: pyshacl mixes the TBox's classes (with their ``rdfs:subClassOf`` axioms and
annotations such as ``an:admitsAffordance``) into a copy of the scene graph, so
``sh:targetClass an:SemanticObject`` reaches an ``an:Door`` and the SPARQL constraints can
read what a type affords. Without it pyshacl silently skips subclass instances.

pyshacl evaluates a SPARQL constraint once per focus node (and hands it to rdflib as text,
whose parser costs ~0.15 s per query). By default the SPARQL shapes are therefore run here
instead, each query once per scene with ``$this`` free, keeping the rows whose ``?this`` is
one of the shape's focus nodes; the queries are written to bind ``$this`` through the
shape's targets, so both ways give the same results (``bulk_sparql=False`` runs everything
in pyshacl; a test compares the two). ``_PreparedGraph`` parses each query text once.

One check cannot be written in SHACL: whether the robot, start or goal stands on a wall of
a *ROS map* (the grid is in a PGM image, not in RDF). ``_geometry_check`` does it in Python
and reports it under the same shape IRIs, in the same message format, in the same report.

``engine="native"`` evaluates the same shapes in plain Python instead
(``affordnav.validation.native``: same results and messages, ~2 ms at 100 objects instead of
~0.5 s); the explainer validates every timestep that way, files are loaded with pyshacl.

Each message reads ``<file>: <label> <<IRI>> <reason>``; the list is sorted.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any
from typing import Literal as TypingLiteral

from rdflib import BNode, Graph, Literal, Namespace, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.sparql import Query
from rdflib.term import Node

from affordnav.errors import SceneError
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled

ANS = Namespace("https://w3id.org/affordnav/shapes#")
#: the sh:sourceConstraintComponent of results found by the Python geometry check
GEOMETRY_CHECK = ANS.GeometryCheck

#: "shacl": pyshacl (reference); "native": validation_native (same report, plain Python)
Engine = TypingLiteral["shacl", "native"]

_CURIES = {
    str(vocab.AN): "an:",
    str(XSD): "xsd:",
    str(RDFS): "rdfs:",
    str(RDF): "rdf:",
}


@dataclass(frozen=True)
class ValidationResult:
    """The outcome of validating one scene: ``messages`` has one sorted line per violation."""

    conforms: bool
    messages: list[str]
    report_graph: Graph


@lru_cache(maxsize=256)
def _prepared(text: str) -> Query:
    return prepareQuery(text)


class _PreparedGraph(Graph):
    """A Graph whose SPARQL queries given as text are parsed once and then reused."""

    def query(self, query_object: Any, *args: Any, **kwargs: Any) -> Any:
        if isinstance(query_object, str):
            query_object = _prepared(query_object)
        return super().query(query_object, *args, **kwargs)


@dataclass(frozen=True)
class _SparqlShape:
    """A node shape with one sh:sparql constraint, run by ``_bulk_sparql``."""

    shape: URIRef
    query: str
    message: str
    severity: Node
    target_classes: tuple[URIRef, ...]
    target_objects_of: tuple[URIRef, ...]


_BULK_TARGETS = {SH.targetClass, SH.targetObjectsOf}
_OTHER_TARGETS = {SH.targetNode, SH.targetSubjectsOf, SH.target}


def _split_shapes(sg: Graph | None = None) -> tuple[Graph, tuple[_SparqlShape, ...]]:
    """The shapes pyshacl runs (all but the bulk SPARQL ones), and the bulk SPARQL shapes."""
    return _split(sg if sg is not None else bundled().shapes)


@lru_cache(maxsize=4)
def _split(sg: Graph) -> tuple[Graph, tuple[_SparqlShape, ...]]:
    bulk: list[_SparqlShape] = []
    for shape in sorted({s for s in sg.subjects(SH.sparql, None) if isinstance(s, URIRef)}):
        constraints = list(sg.objects(shape, SH.sparql))
        if len(constraints) != 1 or any((shape, t, None) in sg for t in _OTHER_TARGETS):
            continue  # left to pyshacl
        (constraint,) = constraints
        prefixes = "".join(
            f"PREFIX {sg.value(d, SH.prefix)}: <{sg.value(d, SH.namespace)}>\n"
            for holder in sg.objects(constraint, SH.prefixes)
            for d in sg.objects(holder, SH.declare)
        )
        message = sg.value(constraint, SH.message) or sg.value(shape, SH.message)
        bulk.append(
            _SparqlShape(
                shape=shape,
                query=prefixes + str(sg.value(constraint, SH.select)),
                message=str(message),
                severity=sg.value(shape, SH.severity) or SH.Violation,
                target_classes=tuple(sorted(sg.objects(shape, SH.targetClass))),  # type: ignore[arg-type]
                target_objects_of=tuple(sorted(sg.objects(shape, SH.targetObjectsOf))),  # type: ignore[arg-type]
            )
        )
    skip = {b.shape for b in bulk}
    core = Graph()
    for prefix, namespace in sg.namespace_manager.namespaces():
        core.bind(prefix, namespace)
    dropped: set[Node] = set(skip)
    frontier: list[Node] = list(skip)
    while frontier:  # the blank-node trees (sh:sparql constraints) hanging off the shapes
        node = frontier.pop()
        for o in sg.objects(node, None):
            if isinstance(o, BNode) and o not in dropped:
                dropped.add(o)
                frontier.append(o)
    for triple in sg:
        if triple[0] not in dropped:
            core.add(triple)
    return core, tuple(bulk)


def _bulk_sparql(
    graph: Graph, shapes: Iterable[_SparqlShape], focus: list[URIRef] | None
) -> Iterator[_Finding]:
    """Each SPARQL shape's query once, with ``$this`` free, rows kept for its focus nodes."""
    wanted = set(focus) if focus is not None else None
    for shape in shapes:
        targets: set[Node] = set()
        for cls in shape.target_classes:
            for sub in graph.transitive_subjects(RDFS.subClassOf, cls):
                targets.update(graph.subjects(RDF.type, sub))
        for prop in shape.target_objects_of:
            targets.update(graph.objects(None, prop))
        if wanted is not None:
            targets &= wanted
        if not targets:
            continue
        seen: set[tuple[Node, ...]] = set()
        for row in graph.query(shape.query):
            bound = row.asdict()  # type: ignore[union-attr]
            this = bound.get("this")
            if this not in targets:
                continue
            key = tuple(sorted(bound.items()))
            if key in seen:
                continue
            seen.add(key)
            message = shape.message
            for var, val in bound.items():
                for sigil in "?$":
                    message = message.replace("{" + sigil + str(var) + "}", str(val))
            yield _Finding(
                this,
                shape.shape,
                message,
                SH.SPARQLConstraintComponent,
                bound.get("value", this),
                shape.severity,
            )


def validate(
    data: Graph | str | os.PathLike[str],
    source: str | None = None,
    *,
    base_dir: str | os.PathLike[str] | None = None,
    focus_nodes: Iterable[URIRef] | None = None,
    bulk_sparql: bool = True,
    engine: Engine = "shacl",
    kb: KnowledgeBase | None = None,
) -> ValidationResult:
    """Validate a scene graph or scene file against the shapes; report every violation.

    ``source`` names the file in the messages (default: the path, or ``"<graph>"``).
    ``base_dir`` is where an ``an:rosMap`` path is resolved (default: the file's directory,
    else the directory of ``source``). ``focus_nodes`` restricts validation to those
    individuals (e.g. only the objects that changed since the last timestep); shapes
    targeting other individuals are then not evaluated. ``bulk_sparql=False`` leaves the
    SPARQL shapes to pyshacl (per focus node: the slower reference behaviour); with
    ``focus_nodes`` they are always left to pyshacl, which is then the faster way.

    ``engine="shacl"`` (the default, the knowledge engineers' reference semantics) runs
    pyshacl; ``engine="native"`` evaluates the same shapes in plain Python
    (``affordnav.validation.native``, ~200× faster, same report and messages) for callers
    that validate every timestep.
    """
    if engine not in ("shacl", "native"):
        raise ValueError(f"unknown validation engine {engine!r} (use 'shacl' or 'native')")
    if isinstance(data, Graph):
        scene_graph = data
        name = source if source is not None else "<graph>"
        directory = Path(base_dir) if base_dir is not None else _dir_of(source)
    else:
        from affordnav.scene.io import scene_format

        path = Path(data)
        name = source if source is not None else str(data)
        directory = Path(base_dir) if base_dir is not None else path.parent
        scene_graph = _read_graph(path, scene_format(path) if path.suffix else "owl")

    focus = list(focus_nodes) if focus_nodes is not None else None
    if engine == "native":
        return _validate_native(scene_graph, name, directory, focus, kb)

    try:
        return _validate_shacl(scene_graph, name, directory, focus, bulk_sparql, kb or bundled())
    except (RecursionError, OverflowError, TypeError):
        # rdflib's SPARQL evaluation breaks inside pyshacl on a few ill-formed literals
        # (an "abc"^^xsd:integer coordinate, a width of 10**12; docs/shapes.md): report what
        # SPARQL defines there, which the native engine computes, rather than crash.
        return _validate_native(scene_graph, name, directory, focus, kb)


def _validate_shacl(
    scene_graph: Graph, name: str, directory: Path, focus: list[URIRef] | None,
    bulk_sparql: bool, kb: KnowledgeBase,
) -> ValidationResult:
    """``validate`` with pyshacl, the reference semantics."""
    import pyshacl

    # a private copy: pyshacl mixes the TBox into the graph it validates
    combined = _PreparedGraph()
    combined.addN((s, p, o, combined) for s, p, o in scene_graph)
    # with a few focus nodes, per-node evaluation is cheaper than whole-scene queries
    use_bulk = bulk_sparql and focus is None
    core, bulk = _split_shapes(kb.shapes) if use_bulk else (kb.shapes, ())
    conforms, report, _text = pyshacl.validate(
        combined,
        shacl_graph=core,
        ont_graph=kb.tbox,
        inference="none",
        inplace=True,
        advanced=False,
        allow_infos=False,
        allow_warnings=False,
        focus_nodes=list[str | URIRef](focus) if focus is not None else None,
    )
    assert isinstance(report, Graph)
    extra: list[_Finding] = []
    if bulk:
        if not any(True for _ in combined.triples((None, RDF.type, OWL.Class))):
            combined += kb.tbox  # pyshacl mixes the TBox in place today; do not rely on it
        extra.extend(_bulk_sparql(combined, bulk, focus))
    extra.extend(_geometry_check(scene_graph, directory, focus))
    if extra:
        _add_results(report, extra)
        conforms = False
    messages = sorted(_message_lines(report, scene_graph, name))
    return ValidationResult(bool(conforms), messages, report)


def _validate_native(
    scene_graph: Graph, name: str, directory: Path, focus: list[URIRef] | None,
    kb: KnowledgeBase | None = None,
) -> ValidationResult:
    """``validate`` with the plain-Python evaluator: the same report, without pyshacl."""
    from affordnav.validation.native import check

    findings = [
        _Finding(f.focus, f.shape, f.message, f.component, f.value, f.severity, f.path)
        for f in check(scene_graph, focus, kb)
    ]
    findings.extend(_geometry_check(scene_graph, directory, focus))
    report = Graph()
    node = BNode()
    report.add((node, RDF.type, SH.ValidationReport))
    report.add((node, SH.conforms, Literal(not findings)))
    if findings:
        _add_results(report, findings)
    messages = sorted(
        _line(scene_graph, name, f.focus, Literal(f.message), f.component, f.value)
        for f in findings
    )
    return ValidationResult(not findings, messages, report)


def _dir_of(source: str | None) -> Path:
    return Path(source).parent if source else Path(".")


def _read_graph(path: Path, fmt: str) -> Graph:
    """The ABox graph of a scene file; SceneError if it cannot be read."""
    if fmt == "json":
        from affordnav.scene.json_io import load_json_scene
        from affordnav.scene.owl_io import scene_to_graph

        return scene_to_graph(load_json_scene(path))
    from affordnav.scene.owl_io import read_scene_graph

    return read_scene_graph(path)


# -- messages ------------------------------------------------------------------------------


def _message_lines(report: Graph, data: Graph, source: str) -> Iterator[str]:
    for result in report.subjects(RDF.type, SH.ValidationResult):
        yield _line(
            data,
            source,
            report.value(result, SH.focusNode),
            report.value(result, SH.resultMessage),
            report.value(result, SH.sourceConstraintComponent),
            report.value(result, SH.value),
        )


def _line(
    data: Graph,
    source: str,
    focus: Node | None,
    message: Node | None,
    component: Node | None,
    value: Node | None,
) -> str:
    """The one-line message of one validation result (both engines use this)."""
    text = " ".join(str(message).split()) if message is not None else "violates a shape"
    if (
        value is not None
        and value != focus
        and component not in (SH.SPARQLConstraintComponent, GEOMETRY_CHECK)
    ):
        text += f" (found {_show(value)})"
    return f"{source}: {_individual(data, focus)} {text}"


def _individual(data: Graph, node: Node | None) -> str:
    """``label <IRI>`` of an individual, as the messages name it."""
    if node is None:
        return "<unknown>"
    found = data.value(node, RDFS.label)
    shown = f"<{node}>" if isinstance(node, URIRef) else f"_:{node}"
    if found is None:
        text = str(node)
        label = text[max(text.rfind("#"), text.rfind("/")) + 1 :] or text
    else:
        label = str(found)
    return f"{' '.join(label.split())} {shown}"


def _show(node: Node) -> str:
    if isinstance(node, Literal):
        text = " ".join(str(node).split()) if "\n" not in str(node) else repr(str(node))
        if node.datatype is not None:
            return f'"{text}" ({_curie(str(node.datatype))})'
        return f'"{text}"'
    return f"<{node}>"


def _curie(iri: str) -> str:
    for namespace, prefix in _CURIES.items():
        if iri.startswith(namespace):
            return prefix + iri[len(namespace) :]
    return f"<{iri}>"


# -- the geometry check (ROS maps) ---------------------------------------------------------


@dataclass(frozen=True)
class _Finding:
    focus: Node
    shape: URIRef
    message: str
    component: Node = GEOMETRY_CHECK
    value: Node | None = None
    severity: Node = SH.Violation
    path: Node | None = None  #: sh:resultPath (an IRI, or a blank node such as an inverse path)


_PLACEMENTS = (
    (vocab.Robot, vocab.atCell, ANS.RobotPlacementShape, "stands at an:atCell"),
    (vocab.NavigationTask, vocab.startCell, ANS.TaskStartPlacementShape, "starts at an:startCell"),
    (vocab.NavigationTask, vocab.goalCell, ANS.TaskGoalPlacementShape, "leads to an:goalCell"),
)


def _geometry_check(data: Graph, directory: Path, focus: list[URIRef] | None) -> Iterator[_Finding]:
    """Walls and size of ROS maps, which live in a PGM image rather than in the graph."""
    from affordnav.scene.ros_map import load_ros_map

    for grid_node in set(data.subjects(RDF.type, vocab.GridMap)):
        refs = list(data.objects(grid_node, vocab.rosMap))
        size = (_int(data.value(grid_node, vocab.width)), _int(data.value(grid_node, vocab.height)))
        if len(refs) != 1 or list(data.objects(grid_node, vocab.occupancyRows)):
            continue  # the map source shape reports this
        if None in size:
            continue  # the width/height shapes report this
        width, height = size
        assert width is not None and height is not None
        written = str(refs[0])
        try:
            grid = load_ros_map(directory / written, as_written=written)
        except SceneError as exc:
            if focus is None or grid_node in focus:
                yield _Finding(
                    grid_node,
                    ANS.MapGridShape,
                    f"an:rosMap {written!r} cannot be read: {exc.reason}",
                )
            continue
        if (grid.width, grid.height) != (width, height):
            if focus is None or grid_node in focus:
                yield _Finding(
                    grid_node,
                    ANS.MapGridShape,
                    f"the ROS map {written!r} is {grid.width}x{grid.height} cells, but an:width "
                    f"{width} and an:height {height} say {width}x{height}",
                )
            continue
        for cls, prop, shape, verb in _PLACEMENTS:
            for holder in set(data.subjects(RDF.type, cls)):
                if focus is not None and holder not in focus:
                    continue
                for cell in data.objects(holder, prop):
                    x, y = _int(data.value(cell, vocab.column)), _int(data.value(cell, vocab.row))
                    if x is None or y is None or not grid.contains((x, y)):
                        continue  # a non-integer or outside cell is the shapes' to report
                    if grid.is_wall((x, y)):
                        yield _Finding(holder, shape, f"{verb} ({x}, {y}), which is a wall")


def _copy_path(report: Graph, result: Node, path: Node) -> None:
    """sh:resultPath of a blank-node path (e.g. ``[ sh:inversePath an:hasRobot ]``)."""
    sg = bundled().shapes
    copy = BNode()
    report.add((result, SH.resultPath, copy))
    for p, o in sg.predicate_objects(path):
        report.add((copy, p, o))


def _int(node: Node | None) -> int | None:
    if isinstance(node, Literal) and node.datatype == XSD.integer:
        value = node.toPython()
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    return None


def _add_results(report: Graph, findings: list[_Finding]) -> None:
    reports = list(report.subjects(RDF.type, SH.ValidationReport))
    for r in reports:
        report.set((r, SH.conforms, Literal(False)))
    for finding in findings:
        result = BNode()
        report.add((result, RDF.type, SH.ValidationResult))
        report.add((result, SH.focusNode, finding.focus))
        report.add((result, SH.sourceShape, finding.shape))
        report.add((result, SH.sourceConstraintComponent, finding.component))
        report.add((result, SH.resultSeverity, finding.severity))
        report.add((result, SH.resultMessage, Literal(finding.message)))
        if finding.value is not None:
            report.add((result, SH.value, finding.value))
        if isinstance(finding.path, URIRef):
            report.add((result, SH.resultPath, finding.path))
        elif finding.path is not None:
            _copy_path(report, result, finding.path)
        for r in reports:
            report.add((r, SH.result, result))
