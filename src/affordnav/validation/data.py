"""How the SHACL engine reads a data graph: one small interface, two adapters.

The engine asks a ``DataSource`` for three things: an index of the statements with the
predicates the shapes read (predicate → subject → objects), every statement of one subject
(``sh:closed``), and the statements to load into pyoxigraph for the SPARQL constraints. Terms
are rdflib terms throughout, so messages and the report graph come out the same whatever
holds the data:

- ``RdflibSource`` wraps an rdflib ``Graph`` (a plain in-memory graph is read straight from its
  store's subject index, ~20× faster than ``Graph.triples``);
- ``OxigraphSource`` wraps a pyoxigraph ``Store`` holding the scene in its default graph;
  its SPARQL runs on the store itself (``OxigraphSource.store``), with no copy.

``View`` is what the shapes see: the data plus the ontology statements pyshacl's
``ont_graph`` mixes in (``inoculate.py``), with the lookups the constraints need.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from typing import Protocol, runtime_checkable

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS
from rdflib.plugins.stores.memory import Memory
from rdflib.term import Node

Index = dict[Node, dict[Node, list[Node]]]
Triple = tuple[Node, Node, Node]


@runtime_checkable
class DataSource(Protocol):
    """A data graph the engine can validate."""

    def index(self, predicates: Collection[Node]) -> Index:
        """predicate → subject → objects (each once) for ``predicates`` (all of them keyed)."""

    def predicate_objects(self, subject: Node) -> Iterable[tuple[Node, Node]]:
        """Every statement about ``subject``."""

    def triples(self, predicates: Collection[Node] | None) -> Iterator[Triple]:
        """The statements with one of ``predicates`` (None: all), for the SPARQL store."""

    def label(self, node: Node) -> Node | None:
        """One ``rdfs:label`` of ``node``, for messages."""


# -- rdflib --------------------------------------------------------------------------------


def _memory_spo(graph: Graph) -> Mapping[Node, Mapping[Node, Iterable[Node]]] | None:
    """The subject → predicate → objects index of ``graph``'s ``Memory`` store, if that store
    holds exactly this graph's triples; else None."""
    store = graph.store
    if type(store) is not Memory:
        return None
    spo = getattr(store, "_Memory__spo", None)
    if not isinstance(spo, dict):
        return None
    contexts = list(store.contexts())
    if len(contexts) > 1 or (contexts and contexts[0] is not graph):
        return None
    return spo


class RdflibSource:
    """An rdflib ``Graph`` as a ``DataSource``.

    Objects are taken as the subject index holds them, which matters: two equal literals may
    differ in ``ill_typed`` (``"yes"^^xsd:boolean`` reads as ``"false"``), and the store's
    other indexes keep only the first.
    """

    def __init__(self, graph: Graph) -> None:
        self.graph = graph
        self._spo = _memory_spo(graph)

    def index(self, predicates: Collection[Node]) -> Index:
        wanted = set(predicates)
        out: Index = {p: {} for p in wanted}
        if self._spo is not None:
            for s, by_predicate in self._spo.items():
                for p, objects in by_predicate.items():
                    if p in wanted and objects:
                        out[p][s] = list(objects)
            return out
        for s, p, o in self.graph:
            table = out.get(p)
            if table is not None:
                found = table.get(s)
                if found is None:
                    table[s] = [o]
                elif o not in found:
                    found.append(o)
        return out

    def predicate_objects(self, subject: Node) -> Iterable[tuple[Node, Node]]:
        if self._spo is not None:
            by_predicate = self._spo.get(subject, {})
            return [(p, o) for p, objects in by_predicate.items() for o in objects]
        return list(self.graph.predicate_objects(subject))

    def triples(self, predicates: Collection[Node] | None) -> Iterator[Triple]:
        wanted = None if predicates is None else set(predicates)
        if self._spo is not None:
            for s, by_predicate in self._spo.items():
                for p, objects in by_predicate.items():
                    if wanted is None or p in wanted:
                        for o in objects:
                            yield s, p, o
            return
        if wanted is None:
            yield from self.graph
        else:
            for p in wanted:
                yield from self.graph.triples((None, p, None))

    def label(self, node: Node) -> Node | None:
        return self.graph.value(node, RDFS.label)


# -- pyoxigraph ----------------------------------------------------------------------------


OxTerm = ox.NamedNode | ox.BlankNode | ox.Literal


def to_rdflib(term: OxTerm | ox.Triple | ox.DefaultGraph) -> Node:
    """A pyoxigraph term as an rdflib term (``xsd:string`` literals keep their datatype)."""
    if isinstance(term, ox.NamedNode):
        return URIRef(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    if isinstance(term, ox.Literal):
        if term.language:
            return Literal(term.value, lang=term.language)
        return Literal(term.value, datatype=URIRef(term.datatype.value))
    raise TypeError(f"cannot use {term!r} as an RDF 1.1 term")


class Converter:
    """rdflib terms → pyoxigraph terms, memoised, remembering the way back.

    A SPARQL result must name the data's own term (same lexical form, same ``ill_typed``),
    but a pyoxigraph store canonicalises literals (``"1.50"^^xsd:decimal`` comes back as
    ``"1.5"``, language tags in lower case). ``rdflib`` maps a result term back through the
    terms converted so far; the first time a literal is not found, the canonical form of every
    converted literal is learnt by a round trip through a scratch store.
    ``keep_blank_ids`` keeps blank node labels (for terms read from a store), else blank
    nodes are numbered.
    """

    def __init__(self, *, keep_blank_ids: bool = False) -> None:
        self._to: dict[Node, OxTerm] = {}
        self.back: dict[OxTerm, Node] = {}
        self._blank = 0
        self._keep = keep_blank_ids
        self._canonical = False

    def seed(self, other: Converter) -> None:
        """Start from ``other``'s conversions (the ontology's, say)."""
        self._to.update(other._to)
        for k, v in other.back.items():
            self.back.setdefault(k, v)
        self._blank = max(self._blank, other._blank)

    def __call__(self, t: Node) -> OxTerm:
        hit = self._to.get(t)
        if hit is not None:
            return hit
        out: OxTerm
        if isinstance(t, URIRef):
            out = ox.NamedNode(str(t))
        elif isinstance(t, BNode):
            if self._keep:
                out = ox.BlankNode(str(t))
            else:
                self._blank += 1
                out = ox.BlankNode(f"b{self._blank}")
        elif isinstance(t, Literal):
            if t.language:
                out = ox.Literal(str(t), language=t.language)
            elif t.datatype is not None:
                out = ox.Literal(str(t), datatype=ox.NamedNode(str(t.datatype)))
            else:
                out = ox.Literal(str(t))
        else:
            raise TypeError(f"cannot convert RDF term {t!r}")
        self._to[t] = out
        self.back.setdefault(out, t)
        return out

    def rdflib(self, term: OxTerm) -> Node:
        found = self.back.get(term)
        if found is None and isinstance(term, ox.Literal) and not self._canonical:
            self._learn_canonical_forms()
            found = self.back.get(term)
        return found if found is not None else to_rdflib(term)

    def _learn_canonical_forms(self) -> None:
        self._canonical = True
        literals = [(t, o) for t, o in self._to.items() if isinstance(o, ox.Literal)]
        scratch = ox.Store()
        p = ox.NamedNode("urn:x-affordnav:p")
        scratch.extend(ox.Quad(ox.NamedNode(f"urn:x-affordnav:{i}"), p, o)
                       for i, (_t, o) in enumerate(literals))
        for q in scratch:
            i = int(q.subject.value.rsplit(":", 1)[1])
            self.back.setdefault(q.object, literals[i][0])


class OxigraphSource:
    """A pyoxigraph ``Store`` holding the scene triples in its default graph."""

    def __init__(self, store: ox.Store) -> None:
        self.store = store
        self._terms: dict[OxTerm, Node] = {}

    def _term(self, t: OxTerm) -> Node:
        hit = self._terms.get(t)
        if hit is None:
            hit = self._terms[t] = to_rdflib(t)
        return hit

    def index(self, predicates: Collection[Node]) -> Index:
        out: Index = {p: {} for p in predicates}
        for p in predicates:
            if not isinstance(p, URIRef):
                continue
            table = out[p]
            for q in self.store.quads_for_pattern(None, ox.NamedNode(str(p)), None,
                                                  ox.DefaultGraph()):
                s = self._term(q.subject)  # type: ignore[arg-type]
                found = table.get(s)
                o = self._term(q.object)  # type: ignore[arg-type]
                if found is None:
                    table[s] = [o]
                elif o not in found:
                    found.append(o)
        return out

    def predicate_objects(self, subject: Node) -> Iterable[tuple[Node, Node]]:
        if isinstance(subject, Literal):
            return []
        s = (ox.NamedNode(str(subject)) if isinstance(subject, URIRef)
             else ox.BlankNode(str(subject)))
        return [
            (self._term(q.predicate), self._term(q.object))  # type: ignore[arg-type]
            for q in self.store.quads_for_pattern(s, None, None, ox.DefaultGraph())
        ]

    def triples(self, predicates: Collection[Node] | None) -> Iterator[Triple]:
        for q in self.store.quads_for_pattern(None, None, None, ox.DefaultGraph()):
            p = self._term(q.predicate)
            if predicates is None or p in predicates:
                yield self._term(q.subject), p, self._term(q.object)  # type: ignore[arg-type]

    def label(self, node: Node) -> Node | None:
        for _p, o in self.predicate_objects(node):
            if _p == RDFS.label:
                return o
        return None


def source_of(data: Graph | ox.Store | DataSource) -> DataSource:
    if isinstance(data, Graph):
        return RdflibSource(data)
    if isinstance(data, ox.Store):
        return OxigraphSource(data)
    if isinstance(data, DataSource):
        return data
    raise TypeError(f"cannot validate {type(data).__name__}: give an rdflib Graph or a "
                    "pyoxigraph Store")


# -- what the shapes see -------------------------------------------------------------------


class View:
    """The data graph plus the inoculated ontology, read through dictionaries.

    ``index`` holds the merged statements for the predicates the shapes read; inverse tables,
    class closures and instance sets are built on first use and kept for this validation.
    """

    def __init__(
        self,
        source: DataSource,
        predicates: Collection[Node],
        ontology_index: Mapping[Node, Mapping[Node, Sequence[Node]]],
        ontology_about: Mapping[Node, Sequence[tuple[Node, Node]]],
    ) -> None:
        self.source = source
        self._ontology_about = ontology_about
        index = source.index(predicates)
        for p, table in ontology_index.items():
            if p not in index:
                continue
            target = index[p]
            for s, objects in table.items():
                have = target.get(s)
                if have is None:
                    target[s] = list(objects)
                else:
                    have.extend(o for o in objects if o not in have)
        self.index = index
        self._inverse: dict[Node, dict[Node, list[Node]]] = {}
        self._supers: dict[Node, frozenset[Node]] = {}
        self._instances: dict[Node, set[Node]] = {}
        self._subclasses: dict[Node, list[Node]] | None = None

    def objects(self, s: Node, p: Node) -> Sequence[Node]:
        table = self.index.get(p)
        if table is None:
            raise KeyError(f"the engine did not index {p}")
        return table.get(s, ())

    def subjects(self, o: Node, p: Node) -> Sequence[Node]:
        table = self._inverse.get(p)
        if table is None:
            table = {}
            for s, objects in self.index[p].items():
                for obj in objects:
                    table.setdefault(obj, []).append(s)
            self._inverse[p] = table
        return table.get(o, ())

    def subject_objects(self, p: Node) -> Iterator[tuple[Node, Node]]:
        for s, objects in self.index[p].items():
            for o in objects:
                yield s, o

    def predicate_objects(self, s: Node) -> list[tuple[Node, Node]]:
        found = list(self.source.predicate_objects(s))
        extra = self._ontology_about.get(s)
        if extra:
            have = set(found)
            found.extend(po for po in extra if po not in have)
        return found

    def items(self, head: Node) -> list[Node]:
        """The members of the RDF list ``head`` (stops at a cycle)."""
        out: list[Node] = []
        seen: set[Node] = set()
        node: Node | None = head
        while node is not None and node != RDF.nil and node not in seen:
            seen.add(node)
            pairs = self.predicate_objects(node)
            first = next((o for p, o in pairs if p == RDF.first), None)
            if first is None:
                break
            out.append(first)
            node = next((o for p, o in pairs if p == RDF.rest), None)
        return out

    def supers(self, cls: Node) -> frozenset[Node]:
        """``{c | cls rdfs:subClassOf* c}``, ``cls`` included."""
        found = self._supers.get(cls)
        if found is None:
            seen = {cls}
            stack = [cls]
            table = self.index[RDFS.subClassOf]
            while stack:
                for d in table.get(stack.pop(), ()):
                    if d not in seen:
                        seen.add(d)
                        stack.append(d)
            found = self._supers[cls] = frozenset(seen)
        return found

    def is_instance(self, node: Node, cls: Node) -> bool:
        """SHACL instance: ``node rdf:type/rdfs:subClassOf* cls``."""
        if isinstance(node, Literal):
            return False
        return any(cls in self.supers(t) for t in self.objects(node, RDF.type))

    def instances(self, cls: Node) -> set[Node]:
        """The nodes ``sh:targetClass cls`` reaches (subclass instances included)."""
        found = self._instances.get(cls)
        if found is None:
            if self._subclasses is None:
                self._subclasses = {}
                for s, objects in self.index[RDFS.subClassOf].items():
                    for o in objects:
                        self._subclasses.setdefault(o, []).append(s)
            below = {cls}
            stack = [cls]
            while stack:
                for d in self._subclasses.get(stack.pop(), ()):
                    if d not in below:
                        below.add(d)
                        stack.append(d)
            found = set()
            for c in below:
                found.update(self.subjects(c, RDF.type))
            self._instances[cls] = found
        return found

    def label(self, node: Node) -> Node | None:
        return self.source.label(node)

