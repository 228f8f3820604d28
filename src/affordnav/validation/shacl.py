"""SHACL validation of scene ABoxes, with one readable line per violation.

Two engines give the same report for the same shapes:

- ``engine="native"`` (the default): the generic engine of ``program.py``. It compiles the
  shapes graph (``compile_shapes``) and evaluates every constraint it finds there: SHACL Core
  in Python, each SPARQL-based constraint from its ``sh:select`` text in pyoxigraph. A shape
  added or edited in the shapes file works with no code change.
- ``engine="pyshacl"`` (alias ``"shacl"``): pyshacl, the reference knowledge engineers can
  reproduce with the ``pyshacl`` command (``-e`` the TBox). Its SPARQL shapes whose query may
  run once per scene (``sparql_syntax.analyse``) run that way, through rdflib
  (``bulk_sparql=True``), because pyshacl asks rdflib once per focus node.

Both validate the scene with the TBox mixed in the way pyshacl's ``ont_graph`` does, and both
run one check that SHACL cannot express: whether the robot, start or goal stands on a wall of
a *ROS map* (the grid is in a PGM image, not in RDF) — ``_geometry_check``, reported under the
shapes' own IRIs and messages.

Each message reads ``<file>: <label> <<IRI>> <reason>``; the list is sorted.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Collection, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path
from typing import TYPE_CHECKING, Any
from typing import Literal as TypingLiteral

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, Namespace, URIRef
from rdflib.namespace import RDF, RDFS, SH, XSD
from rdflib.term import Node

from affordnav import arguments
from affordnav.errors import ArgumentError, InvalidScene, SceneError, ShapesError
from affordnav.graph_index import subjects_with
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.validation.components import Finding
from affordnav.validation.data import DataSource, NotRdf, OxigraphSource, RdflibSource
from affordnav.validation.program import Evaluation, ShapesProgram, compile_shapes
from affordnav.validation.sparql import SparqlComponent, findings

if TYPE_CHECKING:
    from rdflib.plugins.sparql.sparql import Query

ANS = Namespace("https://w3id.org/affordnav/shapes#")
#: the sh:sourceConstraintComponent of results found by the Python geometry check
GEOMETRY_CHECK = ANS.GeometryCheck

#: "native": the generic engine (default); "pyshacl" the reference; "shacl" = "pyshacl"
Engine = TypingLiteral["native", "pyshacl", "shacl"]
ENGINES: tuple[str, ...] = ("native", "pyshacl", "shacl")

_CURIES = {
    str(vocab.AN): "an:",
    str(XSD): "xsd:",
    str(RDFS): "rdfs:",
    str(RDF): "rdf:",
}


@dataclass(frozen=True)
class ValidationResult:
    """The outcome of validating one scene: ``messages`` has one sorted line per violation
    (two results that read the same, say so once; the report graph keeps both).

    The report graph may be given as a function that builds it: it is then built on first
    use (``explain`` validates every scene and never reads it; building it, with rdflib's
    namespace bindings, was ≈ 9 % of a validation of a paper environment under the profiler).
    """

    conforms: bool
    messages: list[str]
    report: Graph | Callable[[], Graph] = field(repr=False, compare=False)

    @property
    def report_graph(self) -> Graph:
        """The ``sh:ValidationReport`` graph, as pyshacl's."""
        report = self.report
        if not isinstance(report, Graph):
            report = report()
            object.__setattr__(self, "report", report)
        return report


#: the key the compiled shapes are cached under with a knowledge base (bump on a format change)
PROGRAM_KEY = "shacl-program/1"


def program_of(kb: KnowledgeBase) -> ShapesProgram:
    """The shapes of ``kb`` compiled with its TBox, cached with the knowledge base (in the
    process and on disk, keyed by the content of the TBox, the shapes and this code)."""
    return kb.derived(PROGRAM_KEY, lambda k: compile_shapes(k.shapes, k.tbox,
                                                            source=str(k.shapes_path)))


def bundled_program() -> ShapesProgram:
    """The bundled shapes with the bundled TBox, compiled once."""
    return program_of(bundled())


def validate(
    data: Graph | ox.Store | str | os.PathLike[str],
    source: str | None = None,
    *,
    base_dir: str | os.PathLike[str] | None = None,
    focus_nodes: Iterable[URIRef] | None = None,
    changed_predicates: Collection[str] | None = None,
    bulk_sparql: bool = True,
    engine: Engine = "native",
    kb: KnowledgeBase | None = None,
    shapes: Graph | None = None,
    ontology: Graph | None = None,
    program: ShapesProgram | None = None,
) -> ValidationResult:
    """Validate a scene graph or scene file against the shapes; report every violation.

    ``data`` is a scene file, an rdflib ``Graph`` or a pyoxigraph ``Store`` holding the scene
    in its default graph (the generic engine reads the store directly; pyshacl gets a copy).
    ``source`` names the file in the messages (default: the path, or ``"<graph>"``).
    ``base_dir`` is where an ``an:rosMap`` path is resolved (default: the file's directory,
    else the directory of ``source``). ``focus_nodes`` restricts validation to those
    individuals (e.g. only the objects that changed since the last timestep; an empty list
    checks nothing). ``changed_predicates`` (full IRIs) tells the generic engine that the data
    conformed before and only statements with these predicates changed since: it skips the
    shapes that read none of them (``ShapesProgram.reads``; pyshacl checks every shape).
    ``engine`` picks the generic engine (``"native"``) or pyshacl
    (``"pyshacl"``/``"shacl"``); ``bulk_sparql=False`` leaves every SPARQL shape to pyshacl.

    The shapes and the TBox are those of the knowledge base ``kb`` (default: the bundled
    one), unless ``shapes`` (with ``ontology``, default the knowledge base's TBox) or an
    already compiled ``program`` is given.
    """
    arguments.choice("engine", engine, ENGINES)
    base = or_bundled(kb)
    store: ox.Store | None = None
    if isinstance(data, ox.Store):
        store = data
        scene_graph = _geometry_graph(store) if engine == "native" else _graph_of_store(store)
        name = source if source is not None else "<store>"
        directory = Path(base_dir) if base_dir is not None else _dir_of(source)
    elif isinstance(data, Graph):
        scene_graph = data
        name = source if source is not None else "<graph>"
        directory = Path(base_dir) if base_dir is not None else _dir_of(source)
    else:
        from affordnav.scene.io import scene_format

        if not arguments.is_path(data):
            hint = ("; affordnav.validation.load.check(scene, name) validates one"
                    if type(data).__name__ == "Scene" else "")
            raise ArgumentError("data", "expected the path of a scene file, an rdflib Graph or "
                                        f"a pyoxigraph Store, got {arguments.shown(data)}{hint}")
        path = Path(data)
        name = source if source is not None else str(data)
        directory = Path(base_dir) if base_dir is not None else path.parent
        scene_graph = _read_graph(path, scene_format(path) if path.suffix else "owl", base)

    focus = list(focus_nodes) if focus_nodes is not None else None
    if engine == "native":
        _sg, _og, compiled = _shapes(base, shapes, ontology, program)
        try:
            return _validate_native(compiled, store if store is not None else scene_graph,
                                    scene_graph, name, directory, focus, changed_predicates)
        except NotRdf as exc:
            raise InvalidScene(name, str(exc)) from None
    try:
        shapes_graph, ontology_graph, compiled = _shapes(base, shapes, ontology, program)
    except ShapesError:
        # shapes pyshacl can run but the generic engine refuses (a custom constraint
        # component, say): plain pyshacl, and the geometry check by the shapes' IRIs
        shapes_graph = shapes if shapes is not None else base.shapes
        ontology_graph = ontology if ontology is not None else base.tbox
        return _validate_pyshacl(_GraphShapes(shapes_graph), shapes_graph, ontology_graph,
                                 scene_graph, name, directory, focus, False)
    try:
        return _validate_pyshacl(compiled, shapes_graph, ontology_graph, scene_graph, name,
                                 directory, focus, bulk_sparql)
    except (RecursionError, ArithmeticError, TypeError, ValueError):
        # rdflib's SPARQL evaluation breaks inside pyshacl on a few ill-formed literals
        # (an "abc"^^xsd:integer coordinate, an integer of 5000 digits; docs/shapes.md), and
        # pyshacl's value ranges on a NaN against a decimal (decimal.InvalidOperation):
        # report what SPARQL defines there, which the generic engine computes, rather than
        # crash.
        return _validate_native(compiled, scene_graph, scene_graph, name, directory, focus)


def _graph_of_store(store: ox.Store) -> Graph:
    """The default graph of ``store`` as an rdflib Graph (for pyshacl)."""
    graph = Graph()
    for s, p, o in OxigraphSource(store).triples(None):
        graph.add((s, p, o))
    return graph


#: what the geometry check and the message labels read of a scene
_GEOMETRY_PREDICATES = (RDF.type, RDFS.label, vocab.rosMap, vocab.occupancyRows, vocab.width,
                        vocab.height, vocab.atCell, vocab.startCell, vocab.goalCell,
                        vocab.column, vocab.row)


def _geometry_graph(store: ox.Store) -> Graph:
    """The few statements of ``store`` the geometry check and the messages read."""
    graph = Graph()
    wanted = set(_GEOMETRY_PREDICATES)
    for s, p, o in OxigraphSource(store).triples(wanted):
        graph.add((s, p, o))
    return graph


def _shapes(
    kb: KnowledgeBase, shapes: Graph | None, ontology: Graph | None,
    program: ShapesProgram | None,
) -> tuple[Graph, Graph, ShapesProgram]:
    if shapes is None and ontology is None:
        return kb.shapes, kb.tbox, program or program_of(kb)
    sg = shapes if shapes is not None else kb.shapes
    onto = ontology if ontology is not None else kb.tbox
    return sg, onto, program or compile_shapes(sg, onto)


class _GraphShapes:
    """What the pyshacl path needs of the shapes when the generic engine cannot compile them:
    which shapes exist, their messages and severities (read from the graph)."""

    shapes_about: dict[Node, tuple[tuple[Node, Node], ...]] = {}

    def __init__(self, graph: Graph) -> None:
        self.graph = graph

    def has_shape(self, node: Node) -> bool:
        g = self.graph
        known = (node, RDF.type, SH.NodeShape) in g or (node, RDF.type, SH.PropertyShape) in g
        off = g.value(node, SH.deactivated)
        return known and not (isinstance(off, Literal) and bool(off.value))

    def message_of(self, node: Node) -> str | None:
        messages = sorted(self.graph.objects(node, SH.message), key=str)
        return str(messages[0]) if messages else None

    def severity_of(self, node: Node) -> Node:
        found = sorted(self.graph.objects(node, SH.severity), key=str)
        return found[0] if found else SH.Violation


def _validate_native(
    program: ShapesProgram, data: Graph | ox.Store, scene_graph: Graph, name: str,
    directory: Path, focus: list[URIRef] | None, changed: Collection[str] | None = None,
) -> ValidationResult:
    """``validate`` with the generic engine (``data`` what it reads, ``scene_graph`` what the
    geometry check and the labels read: the same graph, or a part of a store)."""
    found = program.validate(data, focus_nodes=focus, changed_predicates=changed)
    found.extend(_geometry_check(program, scene_graph, directory, focus))
    labels = RdflibSource(scene_graph)
    # each line once: two constraints of one shape failing on the same value with the same
    # sh:message (an ill-typed width fails sh:datatype and sh:minInclusive) said it twice
    messages = sorted({line(labels, name, f) for f in found})
    return ValidationResult(not found, messages, partial(report_graph, program, found))


def line(data: DataSource, source: str, finding: Finding) -> str:
    """The one-line message of one result: ``<file>: <label> <<IRI>> <reason>``."""
    message = min(finding.messages, key=str) if finding.messages else None
    return _line(data, source, finding.focus, message, finding.component, finding.value)


# -- the report graph ----------------------------------------------------------------------


def report_graph(program: ShapesProgram | _GraphShapes, found: Sequence[Finding]) -> Graph:
    """The ``sh:ValidationReport`` of ``found``, shaped as pyshacl's."""
    report = Graph()
    report.bind("sh", SH)
    node = BNode()
    report.add((node, RDF.type, SH.ValidationReport))
    report.add((node, SH.conforms, Literal(not found)))
    copied: set[Node] = set()
    for finding in found:
        report.add((node, SH.result, _add_result(report, program, finding, copied)))
    return report


def _add_result(
    report: Graph, program: ShapesProgram | _GraphShapes, f: Finding, copied: set[Node]
) -> Node:
    r = BNode()
    report.add((r, RDF.type, SH.ValidationResult))
    report.add((r, SH.focusNode, f.focus))
    report.add((r, SH.sourceShape, f.shape))
    report.add((r, SH.sourceConstraintComponent, f.component))
    report.add((r, SH.resultSeverity, f.severity))
    for m in f.messages:
        report.add((r, SH.resultMessage, m))
    if f.value is not None:
        report.add((r, SH.value, f.value))
    for p, o in ((SH.resultPath, f.path), (SH.sourceConstraint, f.constraint)):
        if o is not None:
            report.add((r, p, o))
            _copy_shapes_node(report, program, o, copied)
    _copy_shapes_node(report, program, f.shape, copied)
    for detail in f.details:
        report.add((r, SH.detail, _add_result(report, program, detail, copied)))
    return r


def _copy_shapes_node(
    report: Graph, program: ShapesProgram | _GraphShapes, node: Node, copied: set[Node]
) -> None:
    """A blank node of the shapes graph (a path, a constraint) with what hangs off it."""
    stack = [node]
    while stack:
        n = stack.pop()
        if not isinstance(n, BNode) or n in copied:
            continue
        copied.add(n)
        for p, o in program.shapes_about.get(n, ()):
            report.add((n, p, o))
            stack.append(o)


# -- pyshacl -------------------------------------------------------------------------------


@lru_cache(maxsize=256)
def _prepared(text: str) -> Query:
    # rdflib's SPARQL engine (and pyparsing) load only for pyshacl: ≈ 0.17 s of every command
    from rdflib.plugins.sparql import prepareQuery

    return prepareQuery(text)


class _PreparedGraph(Graph):
    """A Graph whose SPARQL queries given as text are parsed once and then reused
    (rdflib's parser costs ~0.15 s a query and pyshacl hands it the text every time)."""

    def query(self, query_object: Any, *args: Any, **kwargs: Any) -> Any:
        if isinstance(query_object, str):
            query_object = _prepared(query_object)
        return super().query(query_object, *args, **kwargs)


def _bulk_shapes(program: ShapesProgram, shapes: Graph) -> tuple[Graph, list[Any]]:
    """The shapes graph pyshacl gets (without the SPARQL constraints run here), and the
    shapes whose SPARQL constraints are run here, once per scene with ``$this`` free."""
    referenced: set[Node] = set()
    for p in (SH.property, SH.node, SH["not"], SH.qualifiedValueShape):
        referenced.update(shapes.objects(None, p))
    for p in (SH["and"], SH["or"], SH.xone):
        for head in shapes.objects(None, p):
            referenced.update(shapes.items(head))
    bulk = []
    dropped: set[Node] = set()
    for node in program.top:
        shape = program.shapes[node]
        if node in referenced or shape.deactivated:
            continue
        for component in shape.components:
            if isinstance(component, SparqlComponent) and all(
                c.analysis.free for c in component.constraints
            ):
                bulk.append((shape, component))
                dropped.update(c.node for c in component.constraints)
    if not bulk:
        return shapes, []
    keep = Graph()
    for prefix, namespace in shapes.namespace_manager.namespaces():
        keep.bind(prefix, namespace)
    frontier = list(dropped)
    while frontier:  # the blank-node trees of the dropped constraints
        n = frontier.pop()
        for o in shapes.objects(n, None):
            if isinstance(o, BNode) and o not in dropped:
                dropped.add(o)
                frontier.append(o)
    keep.addN((s, p, o, keep) for s, p, o in shapes if s not in dropped and o not in dropped)
    return keep, bulk


def _validate_pyshacl(
    program: ShapesProgram | _GraphShapes, shapes: Graph, ontology: Graph, scene_graph: Graph,
    name: str, directory: Path, focus: list[URIRef] | None, bulk_sparql: bool,
) -> ValidationResult:
    """``validate`` with pyshacl, the reference semantics."""
    import pyshacl

    if focus is not None and not focus:  # pyshacl would take [] for "everything"
        return ValidationResult(True, [], report_graph(program, []))
    # a private copy: pyshacl mixes the TBox into the graph it validates
    combined = _PreparedGraph()
    combined.addN((s, p, o, combined) for s, p, o in scene_graph)
    # with a few focus nodes, per-node evaluation is cheaper than whole-scene queries
    if bulk_sparql and focus is None and isinstance(program, ShapesProgram):
        core, bulk = _bulk_shapes(program, shapes)
    else:
        core, bulk = shapes, []
    if core is shapes:  # pyshacl adds its "system triples" to the shapes graph it is given
        core = _private_copy(shapes)
    conforms, report, _text = pyshacl.validate(
        combined,
        shacl_graph=core,
        ont_graph=ontology,
        inference="none",
        inplace=True,
        advanced=False,
        allow_infos=False,
        allow_warnings=False,
        focus_nodes=list[str | URIRef](focus) if focus is not None else None,
    )
    assert isinstance(report, Graph)
    extra: list[Finding] = []
    if bulk:
        assert isinstance(program, ShapesProgram)
        targets = Evaluation(program, RdflibSource(combined), None)
        for shape, component in bulk:
            wanted = set(targets.targets(shape))
            for c in component.constraints:
                rows: dict[Node, list[dict[str, Node]]] = {}
                for row in combined.query(c.free):
                    bound = row.asdict()
                    this = bound.get("this")
                    if this in wanted:
                        rows.setdefault(this, []).append(bound)
                for f in wanted:
                    extra.extend(findings(c, shape, f, rows.get(f, ())))
    extra.extend(_geometry_check(program, scene_graph, directory, focus))
    if extra:
        _add_results(report, program, extra)
        conforms = False
    messages = sorted(set(_message_lines(report, scene_graph, name)))  # each line once
    return ValidationResult(bool(conforms), messages, report)


def _private_copy(shapes: Graph) -> Graph:
    """A copy of a shapes graph for pyshacl, which adds ``owl:Class rdfs:subClassOf
    rdfs:Class`` and the like to the graph it reads: it was the knowledge base's shared graph
    (or the caller's). Prefixes and the order of every node's values are kept, so that the
    messages pyshacl writes are the ones it wrote on the original."""
    copy = Graph()
    for prefix, namespace in shapes.namespace_manager.namespaces():
        copy.bind(prefix, namespace, override=True, replace=True)
    # node by node and property by property: a whole-graph iteration is in hash order, and
    # the values of a multi-valued parameter would come out in another order
    copy.addN((s, p, o, copy) for s in dict.fromkeys(shapes.subjects())
              for p in dict.fromkeys(shapes.predicates(s)) for o in shapes.objects(s, p))
    return copy


def _add_results(
    report: Graph, program: ShapesProgram | _GraphShapes, found: list[Finding]
) -> None:
    reports = list(report.subjects(RDF.type, SH.ValidationReport))
    for r in reports:
        report.set((r, SH.conforms, Literal(False)))
    copied: set[Node] = set()
    for finding in found:
        result = _add_result(report, program, finding, copied)
        for r in reports:
            report.add((r, SH.result, result))


def _message_lines(report: Graph, data: Graph, source: str) -> Iterator[str]:
    """One line per result of the report (``sh:detail`` results are not lines of their own)."""
    labels = RdflibSource(data)
    for vr in report.subjects(RDF.type, SH.ValidationReport):
        for result in report.objects(vr, SH.result):
            messages = sorted(report.objects(result, SH.resultMessage), key=str)
            yield _line(
                labels,
                source,
                report.value(result, SH.focusNode),
                messages[0] if messages else None,
                report.value(result, SH.sourceConstraintComponent),
                report.value(result, SH.value),
            )


# -- messages ------------------------------------------------------------------------------


def _dir_of(source: str | None) -> Path:
    return Path(source).parent if source else Path(".")


def _read_graph(path: Path, fmt: str, kb: KnowledgeBase | None) -> Graph:
    """The ABox graph of a scene file; SceneError if it cannot be read."""
    if fmt == "json":
        from affordnav.scene.json_io import load_json_scene
        from affordnav.scene.owl_io import scene_to_graph

        return scene_to_graph(load_json_scene(path), kb)
    from affordnav.scene.owl_io import read_scene_graph

    return read_scene_graph(path)


def _line(
    data: DataSource,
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


def _individual(data: DataSource, node: Node | None) -> str:
    """``label <IRI>`` of an individual, as the messages name it."""
    if node is None:
        return "<unknown>"
    found = data.label(node)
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


_PLACEMENTS = (
    (vocab.Robot, vocab.atCell, ANS.RobotPlacementShape),
    (vocab.NavigationTask, vocab.startCell, ANS.TaskStartPlacementShape),
    (vocab.NavigationTask, vocab.goalCell, ANS.TaskGoalPlacementShape),
)


def _geometry_check(
    program: ShapesProgram | _GraphShapes, data: Graph, directory: Path,
    focus: list[URIRef] | None,
) -> Iterator[Finding]:
    """Walls and size of ROS maps, which live in a PGM image rather than in the graph.

    Reported under ``ans:MapGridShape`` and the placement shapes, each only if the shapes
    have it; a wall uses the placement shape's own ``sh:message`` with ``{?x}``, ``{?y}`` and
    ``{?problem}`` filled in, as its SPARQL query fills them for an inline map.
    """
    from affordnav.scene.ros_map import load_ros_map

    def finding(node: Node, shape: URIRef, message: str) -> Finding:
        return Finding(node, shape, GEOMETRY_CHECK, program.severity_of(shape),
                       (Literal(message),))

    grid_shape = program.has_shape(ANS.MapGridShape)
    placements = [p for p in _PLACEMENTS if program.has_shape(p[2])]
    if not grid_shape and not placements:
        return
    for grid_node in sorted(set(subjects_with(data, RDF.type, vocab.GridMap)), key=str):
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
            if grid_shape and (focus is None or grid_node in focus):
                yield finding(grid_node, ANS.MapGridShape,
                              f"an:rosMap {written!r} cannot be read: {exc.reason}")
            continue
        if (grid.width, grid.height) != (width, height):
            if grid_shape and (focus is None or grid_node in focus):
                yield finding(
                    grid_node, ANS.MapGridShape,
                    f"the ROS map {written!r} is {grid.width}x{grid.height} cells, but an:width "
                    f"{width} and an:height {height} say {width}x{height}",
                )
            continue
        for cls, prop, shape in placements:
            template = program.message_of(shape) or "stands on a wall ({?x}, {?y})"
            for holder in sorted(set(subjects_with(data, RDF.type, cls)), key=str):
                if focus is not None and holder not in focus:
                    continue
                for cell in data.objects(holder, prop):
                    x_node, y_node = data.value(cell, vocab.column), data.value(cell, vocab.row)
                    x, y = _int(x_node), _int(y_node)
                    if x is None or y is None or not grid.contains((x, y)):
                        continue  # a non-integer or outside cell is the shapes' to report
                    if grid.is_wall((x, y)):
                        text = template
                        for var, val in (("x", x_node), ("y", y_node), ("problem", "a wall")):
                            text = text.replace("{?" + var + "}", str(val))
                            text = text.replace("{$" + var + "}", str(val))
                        yield finding(holder, shape, text)


def _int(node: Node | None) -> int | None:
    if isinstance(node, Literal) and node.datatype == XSD.integer:
        value = node.toPython()
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    return None
