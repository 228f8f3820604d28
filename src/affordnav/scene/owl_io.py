"""Scenes as OWL ABoxes in RDF/XML: the layout of docs/architecture.md, both directions.

``scene_to_graph`` builds the ABox graph of one timestep (relations computed from the robot
pose), ``graph_to_scene`` reads one back (relations ignored and recomputed on use).
``save_scene`` writes a deterministic, Protégé-style RDF/XML file atomically; ``load_scene``
parses one defensively — nothing is fetched, DTD entity tricks (XXE, billion laughs) are
refused before rdflib sees the bytes. Validation is a later stage (``affordnav.validation``).

Object order is the order of the scene's ``an:hasObject`` statements in the file (rdflib
keeps insertion order); the writer emits them in ``Scene.objects`` order.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from functools import cache, lru_cache
from pathlib import Path
from urllib.parse import quote, unquote

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD
from rdflib.term import Node

from affordnav.errors import InvalidScene, SceneError
from affordnav.gc_pause import paused_gc
from affordnav.graph_index import LazyIndexMemory, fill, subject_index
from affordnav.inputs.files import read_input
from affordnav.inputs.rdfxml import (  # noqa: F401 - the limits are documented under owl_io
    MAX_DEPTH,
    MAX_ENTITY_CHARS,
    MAX_INTEGER_CHARS,
    MAX_LITERAL_CHARS,
    MAX_STATEMENTS,
    MAX_TAG_CHARS,
    parse_rdfxml,
)
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.rdf_terms import iri, plain_literal, string_literal
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.relations import relation_terms

MAX_SCENE_BYTES = 256 * 1024 * 1024
Triple = tuple[Node, Node, Node]

_RESERVED = {"scene", "map", "robot", "task", "goal_landmark"}
_CELL_NAME = re.compile(r"cell_-?\d+_-?\d+")
#: a scene's ontology IRI, ``<base><name>/t<NNN>``, or that of a document derived from it
#: (``…/t000/explained``: an explanation written back beside the scene keeps its name)
_SCENE_IRI = re.compile(
    re.escape(vocab.SCENE_BASE) + r"(?P<name>[^/#]+)/t(?P<t>-?\d+)(?:/[A-Za-z][\w-]*)?$"
)
#: a character XML 1.0 cannot carry (the complement of its Char production, written as the
#: excluded ranges: a negated class over the whole of Unicode costs ~6 ms to compile)
_NOT_XML_CHAR = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
_NCNAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*$")
_PREFIXES = {
    "rdf": str(RDF),
    "rdfs": str(RDFS),
    "owl": str(OWL),
    "xsd": str(XSD),
    "an": str(vocab.AN),
}


# -- names ---------------------------------------------------------------------------------


def scene_iri(scene: Scene) -> str:
    """``https://w3id.org/affordnav/scene/<name>/t<NNN>``."""
    return f"{vocab.SCENE_BASE}{quote(scene.name, safe='')}/t{scene.timestep:03d}"


def object_local_name(object_id: str) -> str:
    """The percent-encoded local name of an object; never contains ``__`` nor a reserved name.

    Keeping ``__`` out of object names makes ``<id>__<affordance>`` unambiguous; reserved
    names (``robot``, ``cell_1_2``, …) get their first character percent-encoded.
    """
    if not object_id:
        raise InvalidScene("scene", "an object id must not be empty")
    encoded = quote(object_id, safe="")
    encoded = re.sub(r"_(?=_)", "%5F", encoded)
    if encoded in _RESERVED or _CELL_NAME.fullmatch(encoded):
        encoded = f"%{ord(encoded[0]):02X}{encoded[1:]}"
    return encoded


def _cell_name(cell: tuple[int, int]) -> str:
    return f"cell_{cell[0]}_{cell[1]}"


def _scene_name_from_iri(iri: str, source: str) -> tuple[str, int | None]:
    match = _SCENE_IRI.match(iri)
    if match:
        return unquote(match["name"]), int(match["t"])
    return Path(source).stem or "scene", None


# -- scene → graph -------------------------------------------------------------------------


def scene_to_graph(scene: Scene, kb: KnowledgeBase | None = None) -> Graph:
    """The ABox of ``scene`` exactly as docs/architecture.md lays it out; type and affordance
    classes come from ``kb`` (default: the bundled knowledge base).

    A scene whose ABox would exceed MAX_STATEMENTS statements is an InvalidScene: the limit
    that bounds an RDF/XML file's memory bounds an in-memory or JSON scene's too.
    """
    check_abox_size(scene)
    with paused_gc():  # the graph holds no cycles: gc_pause.py
        return _build(scene, kb)[0]


def abox_statements(scene: Scene) -> int:
    """The number of statements :func:`scene_to_graph` makes of ``scene`` (exactly)."""
    cells = {scene.robot.cell, scene.task.start, scene.task.goal}
    total = 3 + 7 + 6 + 5 + 7 + 4  # header, scene, map, robot, task, goal landmark
    for obj in scene.objects:
        cells.update(obj.cells)
        total += 8 + len(set(obj.cells))
        total += sum(6 + (name in obj.probabilities) for name in obj.affordances)
    return total + 5 * len(cells)


def check_abox_size(scene: Scene, source: str | None = None) -> None:
    """An InvalidScene if the scene's ABox would hold more than MAX_STATEMENTS statements."""
    size = abox_statements(scene)
    if size > MAX_STATEMENTS:
        raise InvalidScene(
            source or scene.name, f"the scene's ABox would hold {size} RDF statements, more "
            f"than the {MAX_STATEMENTS} a scene may have (about 35 000 objects; the limit "
            "keeps a command's memory under 2 GiB)"
        )


def _build(scene: Scene, kb: KnowledgeBase | None = None) -> tuple[Graph, list[URIRef]]:
    """The ABox graph and its individuals in reading order (for the writer).

    The statements are collected in a list in the order they are written and added in one
    ``addN`` (rdflib keeps insertion order, which the writer follows); terms that repeat
    (integers, booleans, classes, properties) are built once per process. A robot builds
    this graph every timestep.
    """
    voc = (kb or bundled()).vocabulary
    onto = URIRef(scene_iri(scene))
    ns = str(onto) + "#"
    # SimpleMemory: no quad contexts (an ABox needs none), several times faster to fill, and
    # its predicate and object indexes built only if a reader needs them (graph_index.py);
    # rdflib's default bindings would cost more than the graph
    g = Graph(store=LazyIndexMemory(), bind_namespaces="none")
    for prefix, namespace in _PREFIXES.items():
        g.bind(prefix, namespace)

    order: list[URIRef] = []
    triples: list[tuple[Node, Node, Node]] = []
    add = triples.append

    def individual(local: str, cls: URIRef, label: str) -> URIRef:
        node = iri(ns + local)
        order.append(node)
        add((node, _TYPE, _NAMED_INDIVIDUAL))
        add((node, _TYPE, cls))
        add((node, _LABEL, plain_literal(label)))
        return node

    def text(value: str) -> Literal:
        _check_xml_text(value, scene.name)
        return string_literal(value)

    cells: dict[tuple[int, int], URIRef] = {}

    def cell(c: tuple[int, int]) -> URIRef:
        node = cells.get(c)
        if node is None:
            node = cells[c] = iri(ns + _cell_name(c))
        return node

    add((onto, _TYPE, OWL.Ontology))
    add((onto, OWL.imports, _ONTOLOGY))
    add((onto, _LABEL, plain_literal(f"{scene.name} at t={scene.timestep}")))

    s = individual("scene", vocab.Scene, f"scene {scene.name} t={scene.timestep}")
    add((s, vocab.timestep, _integer(scene.timestep)))
    m = individual("map", vocab.GridMap, "map")
    r = individual("robot", vocab.Robot, "robot")
    k = individual("task", vocab.NavigationTask, "task")
    add((s, vocab.hasMap, m))
    add((s, vocab.hasRobot, r))
    add((s, vocab.hasTask, k))

    add((m, vocab.width, _integer(scene.map.width)))
    add((m, vocab.height, _integer(scene.map.height)))
    if scene.map.ros_map is not None:
        add((m, vocab.rosMap, text(scene.map.ros_map)))
    else:
        add((m, vocab.occupancyRows, string_literal(scene.map.rows_text())))

    add((r, vocab.atCell, cell(scene.robot.cell)))
    add((r, vocab.heading, string_literal(scene.robot.heading.value)))

    add((k, vocab.startCell, cell(scene.task.start)))
    add((k, vocab.goalCell, cell(scene.task.goal)))
    add((k, vocab.goalLabel, text(scene.task.goal_label)))
    landmark_class = voc.landmarks.get(scene.task.goal_label, str(vocab.Landmark))
    lm = individual("goal_landmark", _class(landmark_class), scene.task.goal_label)
    add((k, vocab.goalLandmark, lm))
    add((lm, vocab.occupiesCell, cell(scene.task.goal)))

    for index, obj in enumerate(scene.objects):
        if obj.type not in voc.types:
            raise InvalidScene(scene.name, f"object {obj.id!r}: unknown object type {obj.type!r}")
        if not obj.id:
            raise InvalidScene(scene.name, f"objects[{index}]: an object id must not be empty")
        _check_xml_text(obj.id, scene.name)
        local = object_local_name(obj.id)
        o = individual(local, _class(voc.type_iri(obj.type)), obj.id)
        add((s, vocab.hasObject, o))
        add((o, vocab.objectId, string_literal(obj.id)))
        for c in obj.cells:
            add((o, vocab.occupiesCell, cell(c)))
        for name, state in obj.affordances.items():
            if name not in voc.affordances:
                raise InvalidScene(scene.name, f"object {obj.id!r}: unknown affordance {name!r}")
            a = individual(f"{local}__{name}", _class(voc.affordance_iri(name)), f"{obj.id} {name}")
            add((o, vocab.hasAffordance, a))
            add((a, vocab.affordanceOf, o))
            add((a, vocab.fulfilled, _TRUE if state else _FALSE))
            if name in obj.probabilities:
                add((a, vocab.stateProbability, _double(obj.probabilities[name])))
        triples.extend(relation_triples(o, *relation_terms(obj, scene.robot, voc.relations)))

    for c, node in sorted(cells.items(), key=lambda item: (item[0][1], item[0][0])):
        order.append(node)
        add((node, _TYPE, _NAMED_INDIVIDUAL))
        add((node, _TYPE, vocab.Cell))
        add((node, _LABEL, plain_literal(f"cell ({c[0]}, {c[1]})")))
        add((node, vocab.column, _integer(c[0])))
        add((node, vocab.row, _integer(c[1])))
    # straight into the store's indexes: Graph.addN would check each term's type, and these
    # were built here (graph_index.fill)
    fill(g, triples)
    return g, [onto, *order]


_TYPE, _LABEL, _NAMED_INDIVIDUAL = RDF.type, RDFS.label, OWL.NamedIndividual
_XSD_INTEGER, _XSD_DOUBLE = XSD.integer, XSD.double
_ONTOLOGY = URIRef(vocab.ONTOLOGY_IRI)
_TRUE, _FALSE = Literal(True), Literal(False)


@lru_cache(maxsize=4096)
def _integer(value: int) -> Literal:
    """``value`` as an xsd:integer literal (built once; literals are immutable)."""
    return Literal(value, datatype=_XSD_INTEGER)


@lru_cache(maxsize=256)
def _class(iri: str) -> URIRef:
    return URIRef(iri)


@lru_cache(maxsize=64)
def _term(local: str) -> URIRef:
    """``an:<local>`` (directions and distances)."""
    return vocab.AN[local]


def relation_triples(node: Node, direction: str, distance: str, cells: float
                     ) -> tuple[Triple, Triple, Triple]:
    """An object's three statements about its relation to the robot (``an:hasDirection``,
    ``an:hasDistance``, ``an:distanceToRobot``; ``scene.relations.relation_terms``) as the
    ABox holds them. A stream rebuilds every object's when the robot moves, so the terms come
    from caches."""
    return ((node, vocab.hasDirection, _term(direction)),
            (node, vocab.hasDistance, _term(distance)),
            (node, vocab.distanceToRobot, _distance(cells)))


@lru_cache(maxsize=8192)
def _distance(cells: float) -> Literal:
    """:func:`_double` of a distance in cells (they recur on a grid: square roots of
    integers)."""
    return _double(cells)


def _double(value: float) -> Literal:
    """An xsd:double whose lexical form round-trips the float exactly.

    Only finite numbers: owlready2 writes ``"INF"`` back as the invalid ``"inf"``, so no
    file affordnav writes holds an infinite (or NaN) literal.
    """
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{value!r} is not a finite number; affordnav writes none")
    return Literal(repr(value), datatype=_XSD_DOUBLE)


def _check_xml_text(value: str, source: str = "scene") -> None:
    """An :class:`InvalidScene` (a ValueError) for text that XML 1.0 cannot carry."""
    bad = _NOT_XML_CHAR.search(value)
    if bad:
        shown = repr(value) if len(value) <= 60 else repr(value[:57]) + "..."
        raise InvalidScene(
            source, f"{shown} holds the character U+{ord(bad.group()):04X}, which XML cannot "
            "carry"
        )


# -- graph → RDF/XML -----------------------------------------------------------------------


def graph_to_rdfxml(graph: Graph, base: str | None = None, order: Iterable[Node] = ()) -> bytes:
    """Deterministic RDF/XML in Protégé's layout: one element per subject.

    Subjects come in ``order``, then the ontology header, then the rest sorted by IRI;
    each subject's statements in the order they were added to the graph.

    Subjects under ``base#`` are written relative (``rdf:about="#door_1"``) with ``xml:base``
    set to ``base``. Only named predicates with an XML-name local part can be written.
    """
    prefixes = dict(_PREFIXES)
    for prefix, namespace in graph.namespace_manager.namespaces():
        if prefix and str(namespace) not in prefixes.values() and prefix not in prefixes:
            prefixes[prefix] = str(namespace)
    by_namespace = {ns: p for p, ns in prefixes.items()}
    used: set[str] = {"rdf"}

    def qname(iri: URIRef) -> str:
        text = str(iri)
        cut = max(text.rfind("#"), text.rfind("/")) + 1
        namespace, local = text[:cut], text[cut:]
        if not _NCNAME.match(local):
            raise ValueError(f"cannot write the predicate or class <{text}> as an XML name")
        if namespace not in by_namespace:
            prefix = f"ns{len(by_namespace) + 1}"
            by_namespace[namespace] = prefix
            prefixes[prefix] = namespace
        used.add(by_namespace[namespace])
        return f"{by_namespace[namespace]}:{local}"

    local_base = base + "#" if base else None

    def ref(node: Node) -> str:
        if isinstance(node, BNode):
            return f'rdf:nodeID="{_attr(str(node))}"'
        text = str(node)
        if local_base and text.startswith(local_base) and text != local_base:
            text = text[len(base or "") :]
        return f'rdf:resource="{_attr(text)}"'

    def about(node: Node) -> str:
        return ref(node).replace("rdf:resource=", "rdf:about=", 1)

    body: list[str] = []
    for subject in _subjects_in_order(graph, order):
        types = [t for t in graph.objects(subject, RDF.type) if isinstance(t, URIRef)]
        if OWL.Ontology in types:
            element = "owl:Ontology"
            types.remove(OWL.Ontology)
        elif OWL.NamedIndividual in types:
            element = "owl:NamedIndividual"
            types.remove(OWL.NamedIndividual)
        else:
            element = "rdf:Description"
        used.add(element.split(":")[0])
        body.append("")
        if isinstance(subject, URIRef):
            body.append(f"    <!-- {_comment(str(subject))} -->")
            body.append("")
        body.append(f"    <{element} {about(subject)}>")
        for t in types:
            body.append(f"        <rdf:type {ref(t)}/>")
        for p, o in graph.predicate_objects(subject):
            if p == RDF.type and isinstance(o, URIRef):
                continue
            if not isinstance(p, URIRef):
                raise ValueError(f"cannot write the predicate {p!r}")
            name = qname(p)
            if isinstance(o, Literal):
                _check_xml_text(str(o))
                attrs = ""
                if o.language:
                    attrs = f' xml:lang="{_attr(o.language)}"'
                elif o.datatype is not None:
                    attrs = f' rdf:datatype="{_attr(str(o.datatype))}"'
                body.append(f"        <{name}{attrs}>{_text(str(o))}</{name}>")
            else:
                body.append(f"        <{name} {ref(o)}/>")
        body.append(f"    </{element}>")

    head = ['<?xml version="1.0" encoding="utf-8"?>']
    decls = [f'xmlns:{p}="{_attr(prefixes[p])}"' for p in sorted(used)]
    if base:
        decls.insert(0, f'xml:base="{_attr(base)}"')
    head.append("<rdf:RDF " + "\n     ".join(decls) + ">")
    return ("\n".join(head + body + ["</rdf:RDF>", ""])).encode("utf-8")


def _subjects_in_order(graph: Graph, order: Iterable[Node]) -> Iterator[Node]:
    seen: set[Node] = set()
    headers = sorted(graph.subjects(RDF.type, OWL.Ontology), key=str)
    rest = sorted(set(graph.subjects()), key=lambda n: (isinstance(n, BNode), str(n)))
    for s in [*order, *headers, *rest]:
        if s not in seen and (s, None, None) in graph:
            seen.add(s)
            yield s


def _text(value: str) -> str:
    return (
        value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\r", "&#13;")
    )


def _attr(value: str) -> str:
    return _text(value).replace('"', "&quot;").replace("\n", "&#10;").replace("\t", "&#9;")


def _comment(value: str) -> str:
    return value.replace("--", "-&#45;")


# -- saving --------------------------------------------------------------------------------


def scene_to_owl_bytes(scene: Scene, kb: KnowledgeBase | None = None) -> bytes:
    """The RDF/XML file content of ``scene``."""
    with paused_gc():
        graph, order = _build(scene, kb)
    return graph_to_rdfxml(graph, base=scene_iri(scene), order=order)


def save_scene(scene: Scene, path: str | Path, kb: KnowledgeBase | None = None) -> None:
    """Write ``scene`` as an RDF/XML ``.owl`` file, atomically (OutputError on failure).

    A ROS map reference (``scene.map.ros_map``) is written as it is: relative to the file.
    A ``catalog-v001.xml`` beside the file maps the TBox import to the local TBox (merged into
    one that is already there), so Protégé opens the scene offline (writing/catalog.py).
    """
    from affordnav.writing.atomic import atomic_write_bytes
    from affordnav.writing.catalog import check_catalog_beside, ensure_catalog_beside

    data = scene_to_owl_bytes(scene, kb)
    check_catalog_beside(path, kb)  # refuse before writing anything
    atomic_write_bytes(path, data)
    ensure_catalog_beside(path, kb)


# -- parsing -------------------------------------------------------------------------------


def parse_owl_bytes(data: bytes, source: str, base: str | None = None) -> Graph:
    """Parse RDF/XML bytes into a Graph; every failure is a one-line SceneError.

    Nothing is fetched: owl:imports are not followed and external entities are refused; the
    document is screened before rdflib parses it (:mod:`affordnav.inputs.rdfxml`).
    """
    with paused_gc():  # a parsed graph holds no cycles; ≈ 1 s of collections at 10 000 objects
        return parse_rdfxml(data, source, base)


def read_scene_graph(path: str | Path) -> Graph:
    """Read and parse a scene file (no validation); one-line SceneError on any failure."""
    p = Path(path)
    data = read_input(p, limit=MAX_SCENE_BYTES, what="scene file", source=str(path))
    graph = parse_owl_bytes(data, str(path), base=p.resolve().as_uri())
    check_scene_document(graph, str(path))
    return graph


def check_scene_document(graph: Graph, source: str) -> URIRef:
    """The scene individual; a SceneError unless the graph is one scene importing the TBox."""
    scenes = sorted({s for s in graph.subjects(RDF.type, vocab.Scene) if isinstance(s, URIRef)})
    if not scenes:
        raise SceneError(source, "RDF, but not an affordnav scene: no individual of class an:Scene")
    if len(scenes) > 1:
        raise SceneError(source, f"holds {len(scenes)} an:Scene individuals; a file holds one")
    tbox = URIRef(vocab.ONTOLOGY_IRI)
    if not any(True for _ in graph.subjects(OWL.imports, tbox)):
        raise SceneError(
            source, f"the scene ontology does not import the affordnav TBox (owl:imports <{tbox}>)"
        )
    known = _catalog_iris()
    for imported in sorted({str(o) for o in graph.objects(None, OWL.imports)}):
        if imported not in known:
            raise SceneError(
                source,
                f"imports <{imported[:200]}>, which is not in affordnav's ontology catalog; "
                "imports are resolved only through the catalog and never fetched",
            )
    return scenes[0]


@cache
def _catalog_iris() -> frozenset[str]:
    """The ontology IRIs the bundled OASIS catalog maps to local files (the TBox, alignments)."""
    import xml.etree.ElementTree as ET

    from affordnav.resources import catalog_path

    names = {vocab.ONTOLOGY_IRI}
    root = ET.parse(catalog_path()).getroot()  # our own file, not user input
    names.update(el.get("name", "") for el in root.iter() if el.tag.endswith("}uri"))
    return frozenset(names - {""})


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _reason_of(exc: ValueError) -> str:
    """The reason of a model error, without the ``scene:`` its InvalidScene starts with."""
    return exc.reason if isinstance(exc, InvalidScene) else _one_line(exc)


# -- graph → scene -------------------------------------------------------------------------


class _Reader:
    """Reads the scene model out of an ABox graph, raising one-line SceneErrors."""

    def __init__(self, graph: Graph, source: str) -> None:
        self.g = graph
        self.source = source
        self._spo = subject_index(graph)  # ≈ 200 000 reads at 10 000 objects: graph_index.py

    def objects(self, node: Node, prop: Node) -> list[Node]:
        """``graph.objects(node, prop)``, in the same order."""
        if self._spo is not None:
            by_predicate = self._spo.get(node)
            return list(by_predicate.get(prop, ())) if by_predicate is not None else []
        return list(self.g.objects(node, prop))

    def fail(self, node: Node, reason: str) -> SceneError:
        return SceneError(self.source, f"{self.name(node)}: {reason}")

    def name(self, node: Node) -> str:
        label = self.g.value(node, RDFS.label)
        return f"{label} <{node}>" if label is not None else f"<{node}>"

    def one(self, node: Node, prop: URIRef) -> Node:
        values = self.objects(node, prop)
        if len(values) != 1:
            raise self.fail(node, f"needs exactly one {_curie(prop)}, found {len(values)}")
        return values[0]

    def literal(self, node: Node, prop: URIRef) -> Literal:
        value = self.one(node, prop)
        if not isinstance(value, Literal):
            raise self.fail(node, f"{_curie(prop)} must be a literal, found <{value}>")
        return value

    def integer(self, node: Node, prop: URIRef) -> int:
        value = self.literal(node, prop)
        python = value.toPython()
        if isinstance(python, bool) or not isinstance(python, int):
            raise self.fail(node, f"{_curie(prop)} must be an xsd:integer, found {value.n3()}")
        return python

    def string(self, node: Node, prop: URIRef) -> str:
        return str(self.literal(node, prop))

    def cell(self, node: Node) -> tuple[int, int]:
        return (self.integer(node, vocab.column), self.integer(node, vocab.row))


def _curie(iri: URIRef) -> str:
    text = str(iri)
    for prefix, namespace in _PREFIXES.items():
        if text.startswith(namespace):
            return f"{prefix}:{text[len(namespace) :]}"
    return f"<{text}>"


def graph_to_scene(
    graph: Graph, source: str, base_dir: str | Path | None = None,
    kb: KnowledgeBase | None = None,
) -> Scene:
    """The scene of an ABox graph. Relations in the graph are ignored (recomputed on use;
    :func:`restate_relations` makes the graph state them too).

    ``source`` names the file in errors; an ``an:rosMap`` path is resolved against
    ``base_dir`` (default: the directory of ``source``).
    """
    with paused_gc():  # the model and the reader's tables hold no cycles: gc_pause.py
        return _graph_to_scene(graph, source, base_dir, kb)


def restate_relations(graph: Graph, scene: Scene, kb: KnowledgeBase | None = None) -> int:
    """Make a parsed ABox state each object's relations to the robot (``an:hasDirection``,
    ``an:hasDistance``, ``an:distanceToRobot``) as affordnav computes them for ``scene``, the
    model read from ``graph``; the number of objects whose statements changed.

    A file's own relation statements are whatever its writer stated: another TBox's distance
    bands, a robot moved in Protégé since, nothing at all. The model, the sentences and the
    stream recompute them, and the rules and queries read the ABox as parsed, so without
    this an edited radius reached some paths and not others. Objects whose statements already
    agree (every file affordnav writes, under the same TBox) are not touched."""
    relations = (kb or bundled()).vocabulary.relations
    stated = _Reader(graph, "").objects
    scene_node = next(s for s in graph.subjects(RDF.type, vocab.Scene) if isinstance(s, URIRef))
    nodes: dict[str, Node] = {}
    for node in stated(scene_node, vocab.hasObject):
        for object_id in stated(node, vocab.objectId):
            nodes[str(object_id)] = node
    changed = 0
    for obj in scene.objects:
        node = nodes[obj.id]
        wanted = relation_triples(node, *relation_terms(obj, scene.robot, relations))
        if all(stated(node, p) == [o] for _s, p, o in wanted):
            continue
        for _s, p, _o in wanted:
            graph.remove((node, p, None))
        for triple in wanted:
            graph.add(triple)
        changed += 1
    return changed


def _graph_to_scene(
    graph: Graph, source: str, base_dir: str | Path | None, kb: KnowledgeBase | None,
) -> Scene:
    voc = (kb or bundled()).vocabulary
    rd = _Reader(graph, source)
    scene_node = check_scene_document(graph, source)
    onto = next(iter(graph.subjects(OWL.imports, URIRef(vocab.ONTOLOGY_IRI))))
    name, _ = _scene_name_from_iri(str(onto), source)
    timestep = rd.integer(scene_node, vocab.timestep)
    directory = Path(base_dir) if base_dir is not None else Path(source).parent
    grid = _read_map(rd, rd.one(scene_node, vocab.hasMap), directory)

    robot_node = rd.one(scene_node, vocab.hasRobot)
    heading_text = rd.string(robot_node, vocab.heading)
    try:
        heading = Heading(heading_text)
    except ValueError:
        raise rd.fail(
            robot_node, f"an:heading {heading_text!r} is not north/east/south/west"
        ) from None
    robot = Robot(rd.cell(rd.one(robot_node, vocab.atCell)), heading)

    task_node = rd.one(scene_node, vocab.hasTask)
    task = Task(
        start=rd.cell(rd.one(task_node, vocab.startCell)),
        goal=rd.cell(rd.one(task_node, vocab.goalCell)),
        goal_label=rd.string(task_node, vocab.goalLabel),
    )

    type_names = {info.iri: info.name for info in voc.types.values()}
    affordance_names = {info.iri: info.name for info in voc.affordances.values()}
    objects = []
    for node in _ordered_unique(rd.objects(scene_node, vocab.hasObject)):
        asserted = {type_names[str(t)] for t in rd.objects(node, RDF.type)
                    if str(t) in type_names}
        # the most specific of them: a chair stays a chair when the TBox adds an office
        # chair below it, and an object typed both is an office chair
        implied = {s for t in asserted for s in voc.types[t].supertypes}
        types = sorted(asserted - implied)
        if len(types) != 1:
            raise rd.fail(node, f"needs exactly one object type, found {sorted(types) or 'none'}")
        object_id = rd.string(node, vocab.objectId)
        cells = tuple(rd.cell(c) for c in _ordered_unique(rd.objects(node, vocab.occupiesCell)))
        states: dict[str, bool] = {}
        probabilities: dict[str, float] = {}
        owned = _ordered_unique(
            [*rd.objects(node, vocab.hasAffordance), *graph.subjects(vocab.affordanceOf, node)]
        )
        for a in owned:
            names = [
                affordance_names[str(t)]
                for t in rd.objects(a, RDF.type)
                if str(t) in affordance_names
            ]
            if len(names) != 1:
                raise rd.fail(a, f"needs exactly one affordance class, found {names or 'none'}")
            state = rd.literal(a, vocab.fulfilled).toPython()
            if not isinstance(state, bool):
                raise rd.fail(a, "an:fulfilled must be an xsd:boolean (true or false)")
            states[names[0]] = state
            probability = list(rd.objects(a, vocab.stateProbability))
            if probability:
                value = rd.literal(a, vocab.stateProbability).toPython()
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise rd.fail(a, "an:stateProbability must be an xsd:double")
                probabilities[names[0]] = float(value)
        try:
            objects.append(SceneObject(object_id, types[0], cells, states, probabilities))
        except ValueError as exc:
            raise rd.fail(node, _reason_of(exc)) from None
    try:
        return Scene(grid, robot, task, tuple(objects), timestep, name)
    except ValueError as exc:
        raise SceneError(source, _reason_of(exc)) from None


def _ordered_unique(nodes: Iterable[Node]) -> list[Node]:
    seen: dict[Node, None] = {}
    for n in nodes:
        seen.setdefault(n, None)
    return list(seen)


def _read_map(rd: _Reader, node: Node, directory: Path) -> GridMap:
    width = rd.integer(node, vocab.width)
    height = rd.integer(node, vocab.height)
    rows = list(rd.objects(node, vocab.occupancyRows))
    ros = list(rd.objects(node, vocab.rosMap))
    if len(rows) + len(ros) != 1:
        raise rd.fail(node, "needs exactly one of an:occupancyRows and an:rosMap")
    if ros:
        from affordnav.scene.ros_map import load_ros_map

        written = str(ros[0])
        grid = load_ros_map(directory / written, as_written=written)
    else:
        try:
            grid = GridMap.from_rows(str(rows[0]).split("\n"))
        except ValueError as exc:
            raise rd.fail(node, f"an:occupancyRows: {_reason_of(exc)}") from None
    if (grid.width, grid.height) != (width, height):
        raise rd.fail(
            node,
            f"the grid is {grid.width}x{grid.height} but an:width/an:height say {width}x{height}",
        )
    return grid


# -- loading -------------------------------------------------------------------------------


def load_scene(path: str | Path, kb: KnowledgeBase | None = None) -> Scene:
    """Read an RDF/XML scene file (not validated: :func:`affordnav.validation.load.load`
    validates). Raises SceneError (unreadable, not a scene)."""
    return graph_to_scene(read_scene_graph(path), str(path), kb=kb)


def scene_from_owl_bytes(
    data: bytes, source: str = "<bytes>", base_dir: str | Path = ".",
    kb: KnowledgeBase | None = None,
) -> Scene:
    """A scene from RDF/XML bytes (as ``load_scene`` does for a file; not validated)."""
    graph = parse_owl_bytes(data, source)
    check_scene_document(graph, source)
    return graph_to_scene(graph, source, base_dir=base_dir, kb=kb)


def scene_from_owl_text(text: str, source: str = "<text>", base_dir: str | Path = ".") -> Scene:
    """A scene from an RDF/XML string (not validated)."""
    return scene_from_owl_bytes(text.encode("utf-8"), source, base_dir)
