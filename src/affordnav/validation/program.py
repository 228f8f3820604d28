"""The shapes graph compiled into a program, and running it on a data graph.

``compile_shapes(shapes, ontology)`` reads every shape and constraint from the shapes graph
once — no constraint is known to this code by name — into an immutable, picklable
``ShapesProgram``; ``ShapesProgram.validate(data)`` evaluates it on an rdflib ``Graph`` or a
pyoxigraph ``Store`` and returns the ``Finding`` s (validation results). The semantics are
SHACL 1.0 Core and SHACL-SPARQL as pyshacl 0.40 implements them (the project's reference),
with the ontology mixed in the way pyshacl's ``ont_graph`` does (``inoculate.py``).

Supported: every SHACL Core component (``sh:class``, ``sh:datatype``, ``sh:nodeKind``,
``sh:minCount``/``sh:maxCount``, the four value ranges, ``sh:minLength``/``sh:maxLength``,
``sh:pattern`` with ``sh:flags``, ``sh:languageIn``, ``sh:uniqueLang``, ``sh:in``,
``sh:hasValue``, ``sh:equals``/``sh:disjoint``/``sh:lessThan``/``sh:lessThanOrEquals``,
``sh:not``/``sh:and``/``sh:or``/``sh:xone``, ``sh:node``, ``sh:property``, qualified value
shapes, ``sh:closed``/``sh:ignoredProperties``), every target (``sh:targetClass`` with the
subclass closure, implicit class targets, ``sh:targetNode``, ``sh:targetSubjectsOf``,
``sh:targetObjectsOf``), every property path, ``sh:severity``, ``sh:deactivated``,
``sh:message``, and SPARQL-based constraints (``sparql.py``). Anything else that would change
the outcome (custom constraint components, SHACL-AF targets and rules, JavaScript) is refused
when compiling, with a ``ShapesError`` naming the shape: never silently skipped.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
import threading
from collections.abc import Callable, Collection, Iterable, Iterator, Mapping, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, field
from typing import Any, TypeVar

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD
from rdflib.term import Node

from affordnav.errors import ShapesError
from affordnav.gc_pause import paused_gc
from affordnav.knowledge.frozen import FrozenDict
from affordnav.store_pool import StorePool
from affordnav.validation import components as cc
from affordnav.validation import paths, terms
from affordnav.validation import sparql_syntax as syntax
from affordnav.validation.components import Finding, Shape, Targets
from affordnav.validation.data import (
    Converter,
    DataSource,
    OxigraphSource,
    RdflibSource,
    View,
    source_of,
)
from affordnav.validation.inoculate import inoculated
from affordnav.validation.sparql import (
    Row,
    SparqlComponent,
    SparqlConstraint,
    SparqlShapeError,
    compile_constraint,
)

__all__ = ["Finding", "ShapesError", "ShapesProgram", "compile_shapes"]


_WHOLE_INTEGERS = frozenset(XSD[n] for n in (
    "integer", "nonNegativeInteger", "positiveInteger", "nonPositiveInteger", "negativeInteger",
    "long", "int", "short", "byte", "unsignedLong", "unsignedInt", "unsignedShort",
    "unsignedByte"))
#: parameters that ask for something this engine (like pyshacl without advanced mode) lacks
_UNSUPPORTED = {
    SH.target: "custom targets (sh:target, SHACL Advanced Features)",
    SH.rule: "SHACL rules (sh:rule, SHACL Advanced Features)",
    SH.expression: "node expressions (sh:expression, SHACL Advanced Features)",
    SH.js: "JavaScript constraints (sh:js)",
}
_RANGES = {
    SH.minExclusive: SH.MinExclusiveConstraintComponent,
    SH.minInclusive: SH.MinInclusiveConstraintComponent,
    SH.maxExclusive: SH.MaxExclusiveConstraintComponent,
    SH.maxInclusive: SH.MaxInclusiveConstraintComponent,
}
_PAIRS = {
    SH.equals: SH.EqualsConstraintComponent,
    SH.disjoint: SH.DisjointConstraintComponent,
    SH.lessThan: SH.LessThanConstraintComponent,
    SH.lessThanOrEquals: SH.LessThanOrEqualsConstraintComponent,
}
_SHAPE_EXPECTING = (SH.property, SH.node, SH["not"], SH.qualifiedValueShape)
_LIST_EXPECTING = (SH["and"], SH["or"], SH.xone)
_TBOX_GRAPH_PREFIX = "urn:x-affordnav:shacl-ontology:"
_FOCUS_GRAPH = ox.NamedNode(syntax.FOCUS_GRAPH)
#: the ontology, less what a caller's store states itself, for one validation (``Evaluation``)
_ONTOLOGY_SCRATCH = ox.NamedNode("urn:x-affordnav:shacl-ontology-scratch")


@dataclass(frozen=True, eq=False)
class ShapesProgram:
    """Every shape of a shapes graph, compiled; immutable (its tables refuse changes) and
    picklable.

    ``validate`` may run in several threads at once (each call has its own state; the
    pyoxigraph copy of the ontology is built once per process, under a lock).
    """

    shapes: FrozenDict[Node, Shape]
    top: tuple[Node, ...]  #: shapes with targets, in a fixed order
    predicates: frozenset[Node]  #: predicates the core constraints and targets read
    sparql_predicates: frozenset[str] | None  #: predicates SPARQL can read (None: all)
    ontology: frozenset[tuple[Node, Node, Node]]  #: the inoculated ontology statements
    ontology_index: FrozenDict[Node, FrozenDict[Node, tuple[Node, ...]]]
    ontology_about: FrozenDict[Node, tuple[tuple[Node, Node], ...]]
    shapes_about: FrozenDict[Node, tuple[tuple[Node, Node], ...]]  #: blank nodes of the shapes
    data_bindings: tuple[tuple[str, str], ...]  #: prefixes default messages render data with
    shapes_bindings: tuple[tuple[str, str], ...]
    #: where the ontology goes in a caller's pyoxigraph store (named by its content)
    ontology_graph: str
    #: per top-level shape, the predicates its evaluation can read (its targets, paths,
    #: constraints and the shapes it refers to), None when that cannot be bounded (sh:closed,
    #: a SPARQL query with a variable predicate): ``validate(changed_predicates=…)``
    reads: FrozenDict[Node, frozenset[str] | None] = field(default_factory=FrozenDict)
    #: every top-level shape says ``ans:validatedPerObject true``: a stream may validate
    #: the changed objects alone (docs/stream.md); else it validates the whole scene
    per_object: bool = False
    _cache: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_cache"] = {}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def validate(
        self, data: Graph | ox.Store | DataSource, *, focus_nodes: Iterable[Node] | None = None,
        changed_predicates: Collection[str] | None = None,
    ) -> list[Finding]:
        """Every validation result of ``data``. ``focus_nodes`` restricts the top-level focus
        nodes to those (every shape targeting one of them still checks it).

        ``changed_predicates`` is for a caller that knows the data conformed before and that
        only statements with these predicates (full IRIs) were added or removed since: a
        top-level shape that reads none of them (``reads``) cannot change its verdict and
        is skipped."""
        skip: frozenset[Node] = frozenset()
        if changed_predicates is not None:
            changed = frozenset(changed_predicates)
            skip = frozenset(n for n in self.top
                             if (r := self.reads.get(n, None)) is not None and not r & changed)
        with paused_gc():  # indexes of the whole data graph: gc_pause.py
            return Evaluation(self, source_of(data), focus_nodes, skip).run()

    def has_shape(self, node: Node) -> bool:
        shape = self.shapes.get(node)
        return shape is not None and not shape.deactivated

    def severity_of(self, node: Node) -> Node:
        return self.shapes[node].severity

    def message_of(self, node: Node) -> str | None:
        """A shape's first ``sh:message`` (sorted), for messages made outside the engine."""
        shape = self.shapes.get(node)
        if shape is None or not shape.messages:
            return None
        return str(sorted(shape.messages, key=str)[0])

    def _memo(self, key: str, build: Callable[[], T]) -> T:
        """``build()``, once per process and program (``_cache`` is not pickled)."""
        found = self._cache.get(key)
        if found is None:
            with _LOCK:  # re-entrant: one memo's build may ask for another
                found = self._cache.get(key)
                if found is None:
                    found = self._cache[key] = build()
        return found

    def _ontology_quads(self) -> tuple[list[ox.Quad], Converter]:
        """The ontology statements SPARQL can read, as pyoxigraph quads in the named graph
        ``ontology_graph``."""

        def build() -> tuple[list[ox.Quad], Converter]:
            conv, graph = Converter(), ox.NamedNode(self.ontology_graph)
            wanted = self.sparql_predicates
            quads = [ox.Quad(conv(s), conv(p), conv(o), graph)  # type: ignore[arg-type]
                     for s, p, o in self.ontology if wanted is None or str(p) in wanted]
            return quads, conv

        return self._memo("quads", build)

    def _ontology_pool(self) -> tuple[StorePool, Converter]:
        """Stores holding the ontology in the named graph ``ontology_graph``, lent to one
        validation at a time (the data and focus graphs cleared on return)."""

        def build() -> tuple[StorePool, Converter]:
            quads, conv = self._ontology_quads()

            def store() -> ox.Store:
                made = ox.Store()
                made.extend(quads)
                return made

            return StorePool(store, (ox.DefaultGraph(), _FOCUS_GRAPH)), conv

        return self._memo("pool", build)

    def _ontology_lines(self) -> frozenset[str]:
        """The ontology's statements without a blank node, as the N-Triples lines
        ``RdflibSource.load_into`` writes for the same statement in the data.

        With the ontology in a graph of its own, a statement in both graphs would match twice
        (pyoxigraph's default graph of several graphs keeps each graph's copy), where the
        data graph pyshacl validates holds it once: the data's copy is not loaded."""

        def build() -> frozenset[str]:
            conv, wanted = Converter(), self.sparql_predicates
            lines = (conv.line(s, p, o) for s, p, o in self.ontology
                     if wanted is None or str(p) in wanted)
            return frozenset(line for line in lines if line is not None)

        return self._memo("lines", build)


_LOCK = threading.RLock()
T = TypeVar("T")


# -- running -------------------------------------------------------------------------------


class Evaluation:
    """One validation: the data view, memoised nested checks and the SPARQL store."""

    def __init__(self, program: ShapesProgram, source: DataSource,
                 focus_nodes: Iterable[Node] | None, skip: frozenset[Node] = frozenset()) -> None:
        self.program = program
        self.skip = skip  #: top-level shapes whose verdict cannot have changed
        self.source = source
        self.view = View(source, program.predicates, program.ontology_index,
                         program.ontology_about)
        self._focus = None if focus_nodes is None else list(dict.fromkeys(focus_nodes))
        self.wanted = None if self._focus is None else set(self._focus)
        self._depth = 0
        self._memo: dict[tuple[Node, Node], tuple[bool, tuple[Finding, ...]]] = {}
        self._active: set[tuple[Node, Node]] = set()
        self._store: ox.Store | None = None
        self._conv: Converter | None = None
        self._default_graph: list[Any] | None = None
        self._scratch_ontology = False
        self._loans = ExitStack()
        self._data_renderer: terms.Renderer | None = None
        self._shapes_renderer: terms.Renderer | None = None

    def run(self) -> list[Finding]:
        out: list[Finding] = []
        with self._loans:  # a pooled store goes back (or, after an error, is dropped)
            try:
                for node in self.program.top:
                    if node in self.skip:
                        continue
                    shape = self.program.shapes[node]
                    if self._focus is None:
                        focus = self.targets(shape)
                    else:  # a few focus nodes: ask each, not the target sets of the data
                        focus = [f for f in self._focus if self.targeted(shape, f)]
                    if focus:
                        out.extend(self.validate(shape, focus)[1])
            finally:
                self._close_store()
        return out

    def targets(self, shape: Shape) -> list[Node]:
        t = shape.targets
        found: dict[Node, None] = dict.fromkeys(t.nodes)
        view = self.view
        for cls in t.classes:
            found.update(dict.fromkeys(view.instances(cls)))
        for p in t.subjects_of:
            found.update(dict.fromkeys(s for s, _o in view.subject_objects(p)))
        for p in t.objects_of:
            found.update(dict.fromkeys(o for _s, o in view.subject_objects(p)))
        return list(found)

    def targeted(self, shape: Shape, node: Node) -> bool:
        """Whether ``node`` is one of ``targets(shape)``."""
        t = shape.targets
        view = self.view
        return (node in t.nodes
                or any(view.is_instance(node, cls) for cls in t.classes)
                or any(view.objects(node, p) for p in t.subjects_of)
                or any(view.subjects(node, p) for p in t.objects_of))

    # Context
    def shape(self, node: Node) -> Shape:
        return self.program.shapes[node]

    def validate(self, shape: Shape, focus: Sequence[Node]) -> tuple[bool, list[Finding]]:
        if shape.deactivated or not focus:
            return True, []
        view = self.view
        path = shape.path
        fvs: list[tuple[Node, Collection[Node]]]
        if path is None:
            fvs = [(f, (f,)) for f in focus]
        elif isinstance(path, paths.Predicate):  # the common case, without a call per node
            table = view.index[path.iri]
            fvs = [(f, table.get(f, ())) for f in focus]
        else:
            fvs = [(f, paths.values(path, f, view.objects, view.subjects)) for f in focus]
        conforms = True
        out: list[Finding] = []
        for component in shape.components:
            ok, found = component.evaluate(self, shape, fvs)
            conforms = conforms and ok
            out.extend(found)
        return conforms, out

    def conforms(self, shape: Shape, node: Node) -> tuple[bool, tuple[Finding, ...]]:
        """Whether ``node`` conforms to ``shape``, and the results (memoised). A shape met
        again for the same node while checking it (recursion, which SHACL leaves undefined)
        counts as conforming."""
        key = (shape.node, node)
        found = self._memo.get(key)
        if found is not None:
            return found
        if key in self._active:
            return True, ()
        self._active.add(key)
        self._depth += 1
        try:
            ok, results = self.validate(shape, [node])
        finally:
            self._depth -= 1
            self._active.discard(key)
        found = self._memo[key] = (ok, tuple(results))
        return found

    def render_data(self, node: Node) -> str:
        if self._data_renderer is None:
            self._data_renderer = terms.Renderer(
                self.program.data_bindings, self.view.predicate_objects, self.view.items)
        return self._data_renderer(node)

    def render_shapes(self, node: Node) -> str:
        if self._shapes_renderer is None:
            about = self.program.shapes_about

            def items(head: Node) -> list[Node]:
                out: list[Node] = []
                seen: set[Node] = set()
                while head != RDF.nil and head not in seen:
                    seen.add(head)
                    pairs = about.get(head, ())
                    first = next((o for p, o in pairs if p == RDF.first), None)
                    if first is None:
                        break
                    out.append(first)
                    head = next((o for p, o in pairs if p == RDF.rest), RDF.nil)
                return out

            self._shapes_renderer = terms.Renderer(
                self.program.shapes_bindings, lambda n: about.get(n, ()), items)
        return self._shapes_renderer(node)

    # SPARQL
    def sparql_rows(
        self, constraint: SparqlConstraint, focus: Sequence[Node]
    ) -> dict[Node, list[Row]]:
        """The query rows of each focus node (see ``sparql.py`` for the three ways)."""
        analysis = constraint.analysis
        top = self._depth == 0
        if analysis.free and top and self.wanted is None:
            wanted = set(focus)
            rows: dict[Node, list[Row]] = {}
            for row in self._query(constraint.free):
                this = row.get(syntax.THIS)
                if this is not None and this in wanted:
                    rows.setdefault(this, []).append(row)
            return rows
        if analysis.injectable:
            return self._injected(constraint, focus)
        rows = {}
        for f in focus:
            rows.update(self._injected(constraint, [f]))
        return rows

    def _injected(
        self, constraint: SparqlConstraint, focus: Sequence[Node]
    ) -> dict[Node, list[Row]]:
        store = self._sparql_store()
        assert self._conv is not None
        conv = self._conv
        head = f"<{syntax.FOCUS_GRAPH}> <{syntax.FOCUS_GRAPH}> "
        tail = f" <{syntax.FOCUS_GRAPH}> .\n"
        text = "".join(head + conv.text(f) + tail for f in focus if not isinstance(f, BNode))
        if text:
            store.load(text, format=ox.RdfFormat.N_QUADS, lenient=True)
        blanks = [f for f in focus if isinstance(f, BNode)]
        if blanks:
            store.extend([ox.Quad(_FOCUS_GRAPH, _FOCUS_GRAPH, conv(f), _FOCUS_GRAPH)
                          for f in blanks])
        rows: dict[Node, list[Row]] = {}
        try:
            for row in self._query(constraint.injected):
                this = row.get(syntax.THIS)
                if this is not None:
                    rows.setdefault(this, []).append(row)
        finally:
            store.remove_graph(_FOCUS_GRAPH)
        return rows

    def _query(self, text: str) -> list[Row]:
        store = self._sparql_store()
        assert self._conv is not None
        back = self._conv.rdflib
        result = store.query(text, default_graph=self._default_graph)
        names = [v.value for v in result.variables]  # type: ignore[union-attr]
        out: list[Row] = []
        for solution in result:  # type: ignore[union-attr]
            row: Row = {}
            for i, name in enumerate(names):
                term = solution[i]
                if term is not None:
                    row[name] = back(term)
            out.append(row)
        return out

    def _sparql_store(self) -> ox.Store:
        """The store the SPARQL constraints run on: the data in the default graph and the
        ontology in a named graph, queried as the two together."""
        if self._store is not None:
            return self._store
        program = self.program
        if isinstance(self.source, OxigraphSource):
            store, conv = self.source.store, Converter(keep_blank_ids=True)
            self._default_graph = [ox.DefaultGraph(), self._ontology_beside(store)]
        else:
            # a store lent by the program's pool already holds the ontology in its own graph:
            # cheaper than loading the ontology into a fresh store, for a few focus nodes and
            # for a whole scene alike (docs/performance.md)
            pool, ontology_conv = program._ontology_pool()
            store = self._loans.enter_context(pool.loan())
            self._default_graph = [ox.DefaultGraph(), ox.NamedNode(program.ontology_graph)]
            conv = Converter()
            conv.seed(ontology_conv)
            wanted = program.sparql_predicates
            predicates = None if wanted is None else {URIRef(p) for p in wanted}
            in_ontology = program._ontology_lines()
            if isinstance(self.source, RdflibSource):
                self.source.load_into(store, conv, predicates, skip=in_ontology)
            else:
                store.bulk_extend(
                    ox.Quad(conv(s), conv(p), conv(o))  # type: ignore[arg-type]
                    for s, p, o in self.source.triples(predicates)
                    if conv.line(s, p, o) not in in_ontology
                )
        self._store, self._conv = store, conv
        return store

    def _ontology_beside(self, store: ox.Store) -> ox.NamedNode:
        """The named graph of a caller's store that holds the ontology for this validation.

        The ontology's own graph (added once, named by its content) unless the default graph
        already holds some of its statements: those would then match twice, so this
        validation reads a scratch copy without them, removed again when it ends."""
        graph = ox.NamedNode(self.program.ontology_graph)
        quads, _conv = self.program._ontology_quads()
        stated = {q for q in quads if ox.Quad(q.subject, q.predicate, q.object) in store}
        if not stated:
            if not any(True for _ in store.quads_for_pattern(None, None, None, graph)):
                store.extend(quads)
            return graph
        store.extend(ox.Quad(q.subject, q.predicate, q.object, _ONTOLOGY_SCRATCH)
                     for q in quads if q not in stated)
        self._scratch_ontology = True
        return _ONTOLOGY_SCRATCH

    def _close_store(self) -> None:
        if self._store is not None and isinstance(self.source, OxigraphSource):
            self._store.remove_graph(_FOCUS_GRAPH)
            if self._scratch_ontology:
                self._store.remove_graph(_ONTOLOGY_SCRATCH)
        self._store = None


# -- compiling -----------------------------------------------------------------------------


#: components that read only the value nodes their shape's path reaches (or the focus node)
_READS_VALUES = (
    cc.DatatypeConstraint, cc.NodeKindConstraint, cc.MinCountConstraint, cc.MaxCountConstraint,
    cc.RangeConstraint, cc.LengthConstraint, cc.PatternConstraint, cc.LanguageInConstraint,
    cc.UniqueLangConstraint, cc.InConstraint, cc.HasValueConstraint,
)
#: components that evaluate other shapes on the value nodes
_REFERS = (cc.NotConstraint, cc.LogicalConstraint, cc.NodeConstraint, cc.PropertyConstraint,
           cc.QualifiedValueConstraint)


def _direct_reads(shapes: Mapping[Node, Shape], shape: Shape) -> tuple[set[str] | None, set[Node]]:
    """The predicates ``shape`` itself reads (None: unbounded) and the shapes it refers to."""
    reads = {str(RDF.type), str(RDFS.subClassOf)}  # targets, sh:class, instance tests
    refers: set[Node] = set()
    t = shape.targets
    reads.update(str(p) for p in (*t.subjects_of, *t.objects_of))
    if shape.path is not None:
        reads.update(str(p) for p in paths.predicates(shape.path))
    for component in shape.components:
        if isinstance(component, _READS_VALUES + (cc.ClassConstraint,)):
            continue
        if isinstance(component, cc.PairConstraint):
            reads.update(str(p) for p in component.properties)
        elif isinstance(component, SparqlComponent):
            for c in component.constraints:
                if c.analysis.predicates is None:
                    return None, refers
                reads.update(c.analysis.predicates)
        elif isinstance(component, _REFERS):
            fields = (getattr(component, f.name) for f in dataclasses.fields(component))
            refers.update(n for n in _nodes_in(fields) if n in shapes)
        else:  # sh:closed reads every statement of its focus; an unknown component, anything
            return None, refers
    return reads, refers


def _nodes_in(values: Iterable[object]) -> Iterator[Node]:
    for v in values:
        if isinstance(v, tuple | list | frozenset | set):
            yield from _nodes_in(v)
        elif isinstance(v, Node):
            yield v


def _reads(shapes: Mapping[Node, Shape], top: Node) -> frozenset[str] | None:
    """Everything ``top``'s evaluation can read: its own and every shape it reaches."""
    out: set[str] = set()
    seen = {top}
    todo = [top]
    while todo:
        reads, refers = _direct_reads(shapes, shapes[todo.pop()])
        if reads is None:
            return None
        out |= reads
        for n in refers - seen:
            seen.add(n)
            todo.append(n)
    return frozenset(out)


#: a shape's promise that a change to one object can make it fail only at that object's own
#: nodes, judged on the scene's context and that object's statements (shapes/scene.shapes.ttl
#: defines it; docs/stream.md)
VALIDATED_PER_OBJECT = URIRef("https://w3id.org/affordnav/shapes#validatedPerObject")


def compile_shapes(shapes: Graph, ontology: Graph, *, source: str = "<shapes>") -> ShapesProgram:
    """Compile ``shapes`` (with ``ontology`` as pyshacl's ``ont_graph``) into a program.

    Pure: reads only its arguments. ``source`` names the shapes file in errors. Raises
    ``ShapesError`` for a shape the engine cannot run as written.
    """
    return _Compiler(shapes, source).compile(ontology)


class _ShapeProblem(ValueError):
    """A shape the discovery cannot take: ``term`` names it (a ``ShapesError`` names it too)."""

    def __init__(self, term: Node, reason: str) -> None:
        super().__init__(reason)
        self.term = term
        self.reason = reason


def _shape_nodes(g: Graph) -> tuple[set[Node], dict[Node, Node]]:
    """pyshacl's shape discovery: (node shapes, property shapes → their sh:path)."""
    declared_node = set(g.subjects(RDF.type, SH.NodeShape))
    declared_property = set(g.subjects(RDF.type, SH.PropertyShape))
    property_paths: dict[Node, Node] = {}
    for s in declared_node:
        if (s, SH.path, None) in g:
            raise _ShapeProblem(s, "a sh:NodeShape cannot have a sh:path")
    for s in declared_property:
        if s in declared_node:
            raise _ShapeProblem(s, "a shape cannot be both a sh:NodeShape and a sh:PropertyShape")
        values = list(g.objects(s, SH.path))
        if len(values) != 1:
            raise _ShapeProblem(
                s, f"a sh:PropertyShape needs exactly one sh:path (has {len(values)})")
        property_paths[s] = values[0]
    subjects: set[Node] = set()
    for p in (SH.targetClass, SH.targetNode, SH.targetObjectsOf, SH.targetSubjectsOf, SH.property,
              SH.node):
        subjects.update(g.subjects(p, None))
    expected: set[Node] = set()
    for p in _SHAPE_EXPECTING:
        expected.update(g.objects(None, p))
    for p in _LIST_EXPECTING:
        for owner, head in g.subject_objects(p):
            try:
                members = _items(g, head)
            except ValueError as exc:
                raise _ShapeProblem(owner, f"{p}: {exc}") from None
            if not members:
                raise _ShapeProblem(owner, f"{p} needs a non-empty RDF list of shapes")
            expected.update(members)
    node_shapes = set(declared_node)
    for s in [*subjects, *expected]:
        if s in node_shapes or s in property_paths:
            continue
        values = list(g.objects(s, SH.path))
        if not values:
            node_shapes.add(s)
        elif len(values) > 1:
            raise _ShapeProblem(s, "a property shape cannot have more than one sh:path")
        else:
            property_paths[s] = values[0]
    return node_shapes, property_paths


def _items(g: Graph, head: Node) -> list[Node]:
    try:
        return list(g.items(head))
    except ValueError as exc:
        raise ValueError(f"{head}: not a well-formed RDF list ({exc})") from None


class _Compiler:
    def __init__(self, g: Graph, source: str) -> None:
        self.g = g
        self.source = source

    def error(self, term: Node | str, reason: str) -> ShapesError:
        return ShapesError(self.source, str(term), reason)

    def compile(self, ontology: Graph) -> ShapesProgram:
        g = self.g
        for cc_node in g.subjects(RDF.type, SH.ConstraintComponent):
            raise self.error(cc_node, "custom constraint components (sh:ConstraintComponent) "
                             "are not supported")
        for p, what in _UNSUPPORTED.items():
            for s in g.subjects(p, None):
                raise self.error(s, f"{what} are not supported")
        try:
            node_shapes, property_paths = _shape_nodes(g)
        except _ShapeProblem as exc:
            raise self.error(exc.term, exc.reason) from None
        # pyshacl adds owl:Class rdfs:subClassOf rdfs:Class to every shapes graph it reads
        # (its "system triples"), so a shape that is an owl:Class has an implicit class
        # target too (docs/shapes.md)
        class_types = {RDFS.Class, OWL.Class, *g.subjects(RDFS.subClassOf, RDFS.Class)}
        shapes: dict[Node, Shape] = {}
        for node in sorted(node_shapes | set(property_paths), key=_order):
            shapes[node] = self.shape(node, property_paths.get(node), class_types)
        for shape in shapes.values():  # every referenced shape must exist
            for p in (*_SHAPE_EXPECTING, *_LIST_EXPECTING):
                for value in g.objects(shape.node, p):
                    members = _items(g, value) if p in _LIST_EXPECTING else [value]
                    for m in members:
                        if m not in shapes:
                            raise self.error(shape.node, f"{p} names {m}, which is not a shape")
                        if p == SH.property and not shapes[m].is_property:
                            raise self.error(shape.node, f"sh:property {m} is not a property shape")
                        if p == SH.node and shapes[m].is_property:
                            raise self.error(shape.node, f"sh:node {m} is a property shape")
        top = tuple(n for n, s in shapes.items() if s.targets and not s.deactivated)
        predicates: set[Node] = {RDF.type, RDFS.subClassOf}
        sparql_predicates: set[str] | None = {str(RDF.type)}
        for shape in shapes.values():
            predicates.update(shape.targets.subjects_of, shape.targets.objects_of)
            if shape.path is not None:
                predicates.update(paths.predicates(shape.path))
            for component in shape.components:
                if isinstance(component, cc.PairConstraint):
                    predicates.update(component.properties)
                if isinstance(component, SparqlComponent):
                    for c in component.constraints:
                        if c.analysis.predicates is None or sparql_predicates is None:
                            sparql_predicates = None
                        else:
                            sparql_predicates |= c.analysis.predicates
        onto = inoculated(ontology)
        index: dict[Node, dict[Node, list[Node]]] = {}
        about: dict[Node, list[tuple[Node, Node]]] = {}
        for ts, tp, to in sorted(onto, key=lambda t: (str(t[0]), str(t[1]), str(t[2]))):
            about.setdefault(ts, []).append((tp, to))
            if tp in predicates:
                index.setdefault(tp, {}).setdefault(ts, []).append(to)
        shapes_about: dict[Node, list[tuple[Node, Node]]] = {}
        for ss, sp, so in g:
            if isinstance(ss, BNode):
                shapes_about.setdefault(ss, []).append((sp, so))
        return ShapesProgram(
            shapes=FrozenDict(shapes),
            top=top,
            predicates=frozenset(predicates),
            sparql_predicates=None if sparql_predicates is None else frozenset(sparql_predicates),
            ontology=onto,
            ontology_index=FrozenDict({p: FrozenDict({s: tuple(o) for s, o in t.items()})
                                       for p, t in index.items()}),
            ontology_about=FrozenDict({s: tuple(po) for s, po in about.items()}),
            shapes_about=FrozenDict({s: tuple(po) for s, po in shapes_about.items()}),
            data_bindings=tuple(terms.data_bindings(ontology)),
            shapes_bindings=tuple(terms.graph_bindings(g)),
            ontology_graph=f"{_TBOX_GRAPH_PREFIX}{_digest(onto)}",
            reads=FrozenDict({n: _reads(shapes, n) for n in top}),
            per_object=bool(top) and all(self.per_object(n) for n in top),
        )

    def per_object(self, node: Node) -> bool:
        """Whether ``node`` says ``ans:validatedPerObject true`` (a ShapesError if it says
        something else)."""
        value = self.one(node, VALIDATED_PER_OBJECT)
        if value is None:
            return False
        if not isinstance(value, Literal) or not isinstance(value.value, bool):
            raise self.error(node, "ans:validatedPerObject must be an xsd:boolean")
        return value.value

    def one(self, node: Node, p: Node) -> Node | None:
        values = list(self.g.objects(node, p))
        if len(values) > 1:
            raise self.error(node, f"has {len(values)} values of {p}; at most one is allowed")
        return values[0] if values else None

    def shape(self, node: Node, path_node: Node | None, class_types: set[Node]) -> Shape:
        g = self.g
        predicates = set(g.predicates(node, None))
        if any(str(p).startswith(str(SH) + "js") for p in predicates):
            raise self.error(node, "JavaScript-based SHACL (SHACL-JS) is not supported")
        deactivated_node = self.one(node, SH.deactivated)
        if deactivated_node is not None and not isinstance(deactivated_node, Literal):
            raise self.error(node, "sh:deactivated must be a literal")
        deactivated = isinstance(deactivated_node, Literal) and bool(deactivated_node.value)
        severities = list(g.objects(node, SH.severity))
        severity = sorted(severities, key=str)[0] if severities else SH.Violation
        messages: list[Literal] = []
        for m in g.objects(node, SH.message):
            if not isinstance(m, Literal):
                raise self.error(node, "sh:message must be a literal")
            messages.append(m)
        messages.sort(key=str)
        path = None
        if path_node is not None:
            try:
                path = paths.compile_path(g, path_node)
            except paths.PathError as exc:
                raise self.error(node, f"sh:path: {exc}") from None
        implicit = (node,) if set(g.objects(node, RDF.type)) & class_types else ()
        targets = Targets(
            nodes=tuple(g.objects(node, SH.targetNode)),
            classes=tuple(dict.fromkeys([*g.objects(node, SH.targetClass), *implicit])),
            subjects_of=tuple(g.objects(node, SH.targetSubjectsOf)),
            objects_of=tuple(g.objects(node, SH.targetObjectsOf)),
        )
        base = Shape(node, path_node is not None, path, path_node, severity, tuple(messages),
                     deactivated, targets)
        try:
            found = tuple(self.components(node, base, predicates))
        except (ValueError, re.error, SparqlShapeError) as exc:
            raise self.error(node, str(exc)) from None
        return Shape(node, base.is_property, path, path_node, severity, tuple(messages),
                     deactivated, targets, found)

    def components(self, node: Node, shape: Shape, predicates: set[Node]) -> Iterable[Any]:
        g = self.g

        def values(p: Node) -> list[Node]:
            return list(g.objects(node, p))

        def need_property(name: str) -> None:
            if not shape.is_property:
                raise ValueError(f"{name} is only allowed on a property shape")

        if SH["class"] in predicates:
            yield cc.ClassConstraint(tuple(values(SH["class"])))
        if SH.datatype in predicates:
            found = values(SH.datatype)
            if len(found) != 1:
                raise ValueError("at most one sh:datatype is allowed")
            yield cc.DatatypeConstraint(found[0])
        if SH.nodeKind in predicates:
            found = values(SH.nodeKind)
            if len(found) != 1:
                raise ValueError("at most one sh:nodeKind is allowed")
            yield cc.NodeKindConstraint(found[0])
        for p, component in ((SH.minCount, cc.MinCountConstraint),
                             (SH.maxCount, cc.MaxCountConstraint)):
            if p in predicates:
                found = values(p)
                need_property(str(p))
                if len(found) != 1:
                    raise ValueError(f"at most one {p} is allowed")
                (n,) = found
                if not isinstance(n, Literal) or n.datatype != XSD.integer or not isinstance(
                    n.value, int
                ) or n.value < 0:
                    raise ValueError(f"{p} must be a non-negative xsd:integer")
                yield component(int(n.value))
        for p, iri in _RANGES.items():
            if p in predicates:
                bounds = values(p)
                if not all(isinstance(b, Literal) for b in bounds):
                    raise ValueError(f"{p} must be a literal")
                yield cc.RangeConstraint(iri, tuple(bounds))  # type: ignore[arg-type]
        for p, iri in ((SH.minLength, SH.MinLengthConstraintComponent),
                       (SH.maxLength, SH.MaxLengthConstraintComponent)):
            if p in predicates:
                found = values(p)
                if len(found) != 1:
                    raise ValueError(f"at most one {p} is allowed")
                (n,) = found
                if (not isinstance(n, Literal) or getattr(n, "ill_typed", False)
                        or n.datatype not in _WHOLE_INTEGERS or not isinstance(n.value, int)
                        or n.value < 0):
                    raise ValueError(f"{p} must be a non-negative integer literal")
                yield cc.LengthConstraint(iri, n)
        if SH.pattern in predicates:
            patterns = values(SH.pattern)
            if not all(isinstance(p, Literal) for p in patterns):
                raise ValueError("sh:pattern must be a literal")
            values_of = [getattr(p, "value", None) for p in patterns]
            if any(v is not None and not isinstance(v, str) for v in values_of):
                # sh:pattern true, 1.5: pyshacl stops with a TypeError
                raise ValueError("sh:pattern must be a string literal (a regular expression)")
            flags_values = values(SH.flags)
            flags = 0
            if flags_values:
                text = str(getattr(flags_values[0], "value", flags_values[0])).lower()
                flags |= re.I if "i" in text else 0
                flags |= re.M if "m" in text else 0
            compiled: list[re.Pattern[str]] = []
            for pattern in patterns:
                assert isinstance(pattern, Literal)
                value = pattern.value
                source = str(value) if value is not None and len(value) > 1 else str(pattern)
                try:
                    compiled.append(re.compile(source, flags))
                except re.error as exc:  # say which parameter: "missing ), ..." alone did not
                    raise ValueError(
                        f"sh:pattern {source!r} is not a regular expression: {exc}") from None
            yield cc.PatternConstraint(tuple(patterns), tuple(compiled))  # type: ignore[arg-type]
        if SH.languageIn in predicates:
            found = values(SH.languageIn)
            if len(found) != 1:
                raise ValueError("at most one sh:languageIn is allowed")
            languages = []
            for lang in _items(g, found[0]):
                if not isinstance(lang, Literal) or not isinstance(lang.value, str):
                    raise ValueError("sh:languageIn members must be string literals")
                languages.append(str(lang.value).lower())
            yield cc.LanguageInConstraint(found[0], frozenset(languages))
        if SH.uniqueLang in predicates:
            need_property("sh:uniqueLang")
            found = values(SH.uniqueLang)
            if len(found) != 1 or not isinstance(found[0], Literal) or not isinstance(
                found[0].value, bool
            ):
                raise ValueError("sh:uniqueLang must be one xsd:boolean")
            yield cc.UniqueLangConstraint(bool(found[0].value))
        for p, iri in _PAIRS.items():
            if p in predicates:
                if p in (SH.lessThan, SH.lessThanOrEquals):
                    need_property(str(p))
                props = tuple(set(values(p)))
                if not all(isinstance(x, URIRef) for x in props):
                    raise ValueError(f"{p} must name a property (an IRI)")
                yield cc.PairConstraint(iri, props)
        if SH["in"] in predicates:
            found = values(SH["in"])
            if len(found) != 1:
                raise ValueError("at most one sh:in is allowed")
            members: set[Node] = set()
            for item in _items(g, found[0]):
                members.add(item)
            yield cc.InConstraint(tuple(members))
        if SH.hasValue in predicates:
            yield cc.HasValueConstraint(tuple(set(values(SH.hasValue))))
        if SH.closed in predicates or SH.ignoredProperties in predicates:
            closed = values(SH.closed)
            if len(closed) != 1 or not isinstance(closed[0], Literal):
                raise ValueError(
                    "sh:closed must be one xsd:boolean (sh:ignoredProperties needs it)")
            ignored: set[Node] = set()
            for head in values(SH.ignoredProperties):
                ignored.update(_items(g, head))
            allowed: set[Node] = set()
            for prop in values(SH.property):
                allowed.update(g.objects(prop, SH.path))
            yield cc.ClosedConstraint(bool(closed[0].value), frozenset(ignored), frozenset(allowed))
        if SH["not"] in predicates:
            yield cc.NotConstraint(tuple(values(SH["not"])))
        for p, iri in ((SH["and"], SH.AndConstraintComponent), (SH["or"], SH.OrConstraintComponent),
                       (SH.xone, SH.XoneConstraintComponent)):
            if p in predicates:
                lists = values(p)
                yield cc.LogicalConstraint(iri, tuple(tuple(_items(g, h)) for h in lists))
        if SH.node in predicates:
            yield cc.NodeConstraint(tuple(values(SH.node)))
        if SH.property in predicates:
            yield cc.PropertyConstraint(tuple(values(SH.property)))
        qualified = {SH.qualifiedValueShape, SH.qualifiedMinCount, SH.qualifiedMaxCount,
                     SH.qualifiedValueShapesDisjoint}
        if predicates & qualified and shape.is_property:  # pyshacl ignores them on node shapes
            yield self.qualified(node)
        if SH.sparql in predicates:
            yield SparqlComponent(tuple(
                compile_constraint(g, node, c, shape.path) for c in values(SH.sparql)))

    def qualified(self, node: Node) -> cc.QualifiedValueConstraint:
        g = self.g
        shapes_ = tuple(set(g.objects(node, SH.qualifiedValueShape)))
        if not shapes_:
            raise ValueError("sh:qualifiedMinCount/MaxCount need a sh:qualifiedValueShape")

        def count(p: Node) -> int | None:
            found = set(g.objects(node, p))
            if not found:
                return None
            if len(found) > 1:
                raise ValueError(f"at most one {p} is allowed")
            (n,) = found
            if not isinstance(n, Literal) or not isinstance(n.value, int):
                raise ValueError(f"{p} must be an integer literal")
            return int(n.value)

        low, high = count(SH.qualifiedMinCount), count(SH.qualifiedMaxCount)
        if low is None and high is None:
            raise ValueError("a qualified value shape needs sh:qualifiedMinCount or MaxCount")
        disjoint = any(isinstance(d, Literal) and isinstance(d.value, bool) and d.value
                       for d in g.objects(node, SH.qualifiedValueShapesDisjoint))
        siblings: list[tuple[Node, ...]] = []
        for value_shape in shapes_:
            found: set[Node] = set()
            if disjoint:
                for parent in g.subjects(SH.property, node):
                    for sibling_property in g.objects(parent, SH.property):
                        for sibling in g.objects(sibling_property, SH.qualifiedValueShape):
                            if sibling != value_shape:
                                found.add(sibling)
            siblings.append(tuple(found))
        return cc.QualifiedValueConstraint(shapes_, low, high, disjoint, tuple(siblings))


def _digest(triples: Iterable[tuple[Node, Node, Node]]) -> str:
    """A content hash of a set of statements whose blank nodes are numbered freshly: blank
    nodes hash by their statements' other terms only."""
    h = hashlib.sha256()
    for line in sorted("\t".join("_" if isinstance(t, BNode) else t.n3() for t in triple)
                       for triple in triples):
        h.update(line.encode("utf-8", "surrogatepass") + b"\n")
    return h.hexdigest()[:16]


def _order(node: Node) -> tuple[int, str]:
    return (0 if isinstance(node, URIRef) else 1, str(node))

