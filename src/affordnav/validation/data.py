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

import json
import re
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from typing import Protocol, runtime_checkable
from urllib.parse import quote

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS
from rdflib.term import Node

from affordnav.graph_index import predicate_index, statements_by_predicate, subject_index
from affordnav.rdf_terms import ENGINE_BLANK_PREFIX, OxTerm, to_rdflib

Index = dict[Node, dict[Node, list[Node]]]
_RDF_TYPE, _SUBCLASS_OF = RDF.type, RDFS.subClassOf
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


class NotRdf(ValueError):
    """A statement of an rdflib graph that RDF cannot hold (rdflib keeps generalised
    statements: a literal subject, a literal or blank predicate), so no SPARQL store can
    load it; ``shacl.validate`` reports it as the data's defect."""

    def __init__(self, term: Node, position: str) -> None:
        allowed = "an IRI or a blank node" if position == "subject" else "an IRI"
        super().__init__(f"a statement has {term.n3()} as its {position}, which in RDF is "
                         f"{allowed}")


class RdflibSource:
    """An rdflib ``Graph`` as a ``DataSource``.

    Objects are taken as the subject index holds them, which matters: two equal literals may
    differ in ``ill_typed`` (``"yes"^^xsd:boolean`` reads as ``"false"``), and the store's
    other indexes keep only the first.
    """

    def __init__(self, graph: Graph) -> None:
        self.graph = graph
        self._spo = subject_index(graph)

    def index(self, predicates: Collection[Node]) -> Index:
        """Each IRI and blank node comes out as one Python object (interned by its string),
        so the engine's later dictionary lookups succeed on identity instead of calling
        rdflib's Python-level ``__eq__``."""
        by_name = {str(p): p for p in predicates}
        out: Index = {p: {} for p in predicates}
        tables = {name: out[p] for name, p in by_name.items()}
        interned: dict[tuple[type, str], Node] = {}

        def intern(node: Node) -> Node:
            kind = type(node)
            if kind is URIRef or kind is BNode:
                key = (kind, str.__str__(node))
                found = interned.get(key)
                if found is None:
                    found = interned[key] = node
                return found
            return node

        if self._spo is not None:
            plain = str.__str__
            for s, by_predicate in self._spo.items():
                subject = None
                for p, objects in by_predicate.items():
                    table = tables.get(plain(p))
                    if table is None or not objects:
                        continue
                    if subject is None:
                        subject = intern(s)
                    row = []
                    for o in objects:  # ``intern`` inlined: a call per object was 1/3 of this
                        kind = type(o)
                        row.append(interned.setdefault((kind, plain(o)), o)
                                   if kind is URIRef or kind is BNode else o)
                    table[subject] = row
            return out
        for s, p, o in self.graph:
            table = tables.get(str(p))
            if table is not None:
                s, o = intern(s), intern(o)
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

    def load_into(self, store: ox.Store, conv: Converter,
                  predicates: Collection[Node] | None, *,
                  skip: Collection[str] = frozenset()) -> None:
        """Add ``triples(predicates)`` to ``store``'s default graph, except the statements
        whose N-Triples line is in ``skip`` (those the store holds in another graph).

        As N-Triples text, which pyoxigraph parses much faster than it builds ``Quad``
        objects holding literals; only statements with a blank node go as objects, so that
        the blank nodes keep the ids ``conv`` gave them."""
        wanted = None if predicates is None else {str(p) for p in predicates}
        lines: list[str] = []
        quads: list[ox.Quad] = []
        plain = str.__str__
        # one conversion per term object: a graph's terms recur (classes, cells, booleans)
        # and all stay alive for the loop, so their ids name them; a dictionary keyed by int
        # skips rdflib's Python-level hashing, and exact type tests skip its ABC isinstance
        texts: dict[int, str | None] = {}  #: None for a blank node
        convert = conv.text

        def text(t: Node) -> str | None:
            kind = type(t)
            if kind is BNode or (kind is not URIRef and kind is not Literal
                                 and isinstance(t, BNode)):
                found = None
            else:
                found = convert(t)
            texts[id(t)] = found
            return found

        missing = object()
        pos = None if predicates is None else predicate_index(self.graph)
        if pos is not None:  # a few predicates: only their statements are visited
            for p in predicates:  # type: ignore[union-attr]
                by_object = pos.get(p)
                if not by_object:
                    continue
                predicate = texts[id(p)] if id(p) in texts else text(p)
                for o, subjects in by_object.items():
                    found = texts.get(id(o), missing)
                    if found is missing:
                        found = text(o)
                    for s in subjects:
                        named = texts.get(id(s), missing)
                        if named is missing:
                            named = text(s)
                        if type(s) is Literal:  # generalised RDF: rdflib holds it, RDF does not
                            raise NotRdf(s, "subject")
                        if named is None or found is None:  # a blank node
                            quads.append(ox.Quad(conv(s), conv(p), conv(o)))  # type: ignore[arg-type]
                            continue
                        line = f"{named} {predicate} {found} .\n"  # as Converter.line
                        if not skip or line not in skip:
                            lines.append(line)
            self._load(store, lines, quads)
            return
        groups = None if predicates is None else statements_by_predicate(self.graph)
        # the same loop over the subject index grouped once per graph; written out twice, as a
        # generator of (subject, object) pairs shared by both cost 10-15 % of this load
        if groups is not None:
            for p in predicates:  # type: ignore[union-attr]
                statements = groups.get(plain(p))
                if not statements:
                    continue
                predicate = texts[id(p)] if id(p) in texts else text(p)
                for s, objects in statements:
                    named = texts.get(id(s), missing)
                    if named is missing:
                        named = text(s)
                    if type(s) is Literal:
                        raise NotRdf(s, "subject")
                    for o in objects:
                        found = texts.get(id(o), missing)
                        if found is missing:
                            found = text(o)
                        if named is None or found is None:  # a blank node
                            quads.append(ox.Quad(conv(s), conv(p), conv(o)))  # type: ignore[arg-type]
                            continue
                        line = f"{named} {predicate} {found} .\n"  # as Converter.line
                        if not skip or line not in skip:
                            lines.append(line)
            self._load(store, lines, quads)
            return
        if self._spo is not None:
            pairs: Iterable[tuple[Node, Mapping[Node, Iterable[Node]]]] = self._spo.items()
        else:
            grouped: dict[Node, dict[Node, list[Node]]] = {}
            for s, p, o in self.triples(predicates):
                grouped.setdefault(s, {}).setdefault(p, []).append(o)
            pairs = grouped.items()
        #: per predicate object (they recur): its text if it is wanted, else "" (not wanted)
        kept: dict[int, str] = {}
        for s, by_predicate in pairs:
            subject: str | None | object = missing
            for p, objects in by_predicate.items():
                predicate = kept.get(id(p))
                if predicate is None:
                    if not isinstance(p, URIRef):
                        raise NotRdf(p, "predicate")
                    predicate = kept[id(p)] = (
                        (texts[id(p)] if id(p) in texts else text(p)) or ""
                        if wanted is None or plain(p) in wanted else "")
                if not predicate:
                    continue
                if subject is missing:
                    if isinstance(s, Literal):
                        raise NotRdf(s, "subject")
                    subject = texts[id(s)] if id(s) in texts else text(s)
                if subject is None:  # a blank subject
                    quads.extend(ox.Quad(conv(s), conv(p), conv(o))  # type: ignore[arg-type]
                                 for o in objects)
                    continue
                for o in objects:
                    found = texts.get(id(o), missing)
                    if found is missing:
                        found = text(o)
                    if found is None:
                        quads.append(ox.Quad(conv(s), conv(p), conv(o)))  # type: ignore[arg-type]
                    else:
                        line = f"{subject} {predicate} {found} .\n"  # as Converter.line
                        if not skip or line not in skip:
                            lines.append(line)
        self._load(store, lines, quads)

    @staticmethod
    def _load(store: ox.Store, lines: list[str], quads: list[ox.Quad]) -> None:
        if lines:
            store.load("".join(lines), format=ox.RdfFormat.N_TRIPLES, lenient=True)
        if quads:
            store.bulk_extend(quads)


# -- pyoxigraph ----------------------------------------------------------------------------


_IRI_UNSAFE = re.compile(r'[\x00-\x20<>"{}|^`\\]')
#: the characters ``json.dumps(..., ensure_ascii=False)`` escapes; text without them is
#: quoted as it is (an N-Triples string literal, ≈ 4× faster than the call)
_JSON_ESCAPED = re.compile(r'["\\\x00-\x1f]')


def _iri_text(iri: str) -> str:
    """``<iri>`` in N-Triples syntax (characters IRIREF excludes written as \\u escapes)."""
    if _IRI_UNSAFE.search(iri):
        iri = _IRI_UNSAFE.sub(lambda m: f"\\u{ord(m.group()):04X}", iri)
    return f"<{iri}>"


class Converter:
    """rdflib terms → pyoxigraph terms (or N-Triples text), remembering the way back.

    A SPARQL result must name the data's own term (same lexical form, same ``ill_typed``),
    but a pyoxigraph store canonicalises literals (``"1.50"^^xsd:decimal`` comes back as
    ``"1.5"``, language tags in lower case). IRIs come back as equal IRIs; blank nodes through
    the ids given here; literals through ``back``, which the first literal not found there
    fills with the canonical form of every literal converted so far (a round trip through a
    scratch store). ``keep_blank_ids`` keeps blank node labels (for terms read from a store),
    else blank nodes are numbered, under ``ENGINE_BLANK_PREFIX``.
    """

    def __init__(self, *, keep_blank_ids: bool = False) -> None:
        # IRIs and blank nodes are keyed by their plain string (C-level hashing and equality;
        # rdflib's own term __eq__ is Python code), literals by (lexical, datatype, language)
        self._iris: dict[str, ox.NamedNode] = {}
        self._blanks: dict[str, ox.BlankNode] = {}
        self._literals: dict[tuple[str, str | None, str | None], ox.Literal] = {}
        self._texts: dict[object, str] = {}
        self._datatypes: dict[str, ox.NamedNode] = {}
        self._converted: list[tuple[str, Node]] = []  #: (N-Triples text, term) of literals
        self.back: dict[OxTerm, Node] = {}
        self._blank = 0
        self._keep = keep_blank_ids
        self._learned = 0  #: how many of ``_converted`` ``back`` knows the canonical form of

    def __len__(self) -> int:
        """How many terms it remembers (callers that keep one bound it)."""
        return len(self._texts) + len(self._iris) + len(self._literals) + len(self._blanks)

    def seed(self, other: Converter) -> None:
        """Start from ``other``'s conversions (the ontology's, say)."""
        self._iris.update(other._iris)
        self._blanks.update(other._blanks)
        self._literals.update(other._literals)
        self._texts.update(other._texts)
        self._datatypes.update(other._datatypes)
        self._converted.extend(other._converted)
        for k, v in other.back.items():
            self.back.setdefault(k, v)
        self._blank = max(self._blank, other._blank)

    def __call__(self, t: Node) -> OxTerm:
        kind = type(t)
        if kind is URIRef:
            key = str.__str__(t)
            hit: OxTerm | None = self._iris.get(key)
            if hit is None:
                try:
                    hit = ox.NamedNode(key)
                except ValueError:  # rdflib takes any string; oxigraph wants a valid IRI
                    hit = ox.NamedNode("urn:x-affordnav:iri:" + quote(key, safe=""))
                self._iris[key] = hit
                self.back.setdefault(hit, t)
            return hit
        if kind is BNode:
            key = str.__str__(t)
            hit = self._blanks.get(key)
            if hit is None:
                if self._keep:
                    hit = ox.BlankNode(key)
                else:
                    self._blank += 1
                    hit = ox.BlankNode(f"{ENGINE_BLANK_PREFIX}b{self._blank}")
                self._blanks[key] = hit
                self.back.setdefault(hit, t)
            return hit
        if isinstance(t, Literal):
            lkey = self._literal_key(t)
            lit = self._literals.get(lkey)
            if lit is None:
                lexical, dt, lang = lkey
                if lang:
                    lit = ox.Literal(lexical, language=lang)
                elif dt is not None:
                    dt_node = self._datatypes.get(dt)
                    if dt_node is None:
                        dt_node = self._datatypes[dt] = ox.NamedNode(dt)
                    lit = ox.Literal(lexical, datatype=dt_node)
                else:
                    lit = ox.Literal(lexical)
                self._literals[lkey] = lit
                self.back.setdefault(lit, t)
                self.text(t)
            return lit
        if isinstance(t, (URIRef, BNode)):  # a subclass of either
            return self(URIRef(str(t)) if isinstance(t, URIRef) else BNode(str(t)))
        raise TypeError(f"cannot convert RDF term {t!r}")

    @staticmethod
    def _literal_key(t: Literal) -> tuple[str, str | None, str | None]:
        datatype = t.datatype
        return (str.__str__(t), None if datatype is None else str.__str__(datatype), t.language)

    def text(self, t: Node) -> str:
        """The N-Triples text of an IRI or a literal."""
        if type(t) is URIRef:
            key: object = str.__str__(t)
            found = self._texts.get(key)
            if found is None:
                found = self._texts[key] = _iri_text(key)  # type: ignore[arg-type]
            return found
        if isinstance(t, Literal):
            key = self._literal_key(t)
            found = self._texts.get(key)
            if found is None:
                lexical, dt, lang = key
                quoted = (f'"{lexical}"' if not _JSON_ESCAPED.search(lexical)
                          else json.dumps(lexical, ensure_ascii=False))
                if lang:
                    found = f"{quoted}@{lang.lower()}"  # rdflib and pyoxigraph: case-blind
                elif dt is not None:
                    found = f"{quoted}^^{_iri_text(dt)}"
                else:
                    found = quoted
                self._texts[key] = found
                self._converted.append((found, t))
            return found
        if isinstance(t, URIRef):
            return self.text(URIRef(str(t)))
        raise TypeError(f"no N-Triples text for {t!r}")

    def line(self, s: Node, p: Node, o: Node) -> str | None:
        """The N-Triples line of a statement, as ``RdflibSource.load_into`` writes it; None
        if it has a blank node (those go to a store as ``Quad`` objects)."""
        if isinstance(s, BNode) or isinstance(o, BNode):
            return None
        return f"{self.text(s)} {self.text(p)} {self.text(o)} .\n"

    def rdflib(self, term: OxTerm) -> Node:
        found = self.back.get(term)
        if found is not None:
            return found
        if isinstance(term, ox.Literal) and self._learned < len(self._converted):
            self._learn_canonical_forms()
            found = self.back.get(term)
            if found is not None:
                return found
        return to_rdflib(term)

    def _learn_canonical_forms(self) -> None:
        """The canonical forms of the literals converted since the last call: once was not
        enough, a focus node converted after the first lookup (a literal of the ontology,
        met as a value node) came back as pyoxigraph's term, not as the one it was."""
        literals, start = self._converted, self._learned
        self._learned = len(literals)
        scratch = ox.Store()
        scratch.load("".join(f"<urn:x-affordnav:{i}> <urn:x-affordnav:p> {text} .\n"
                             for i, (text, _t) in enumerate(literals[start:], start)),
                     format=ox.RdfFormat.N_TRIPLES, lenient=True)
        for q in scratch:
            i = int(q.subject.value.rsplit(":", 1)[1])
            self.back.setdefault(q.object, literals[i][1])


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
            table = self.index[_SUBCLASS_OF]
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
        return any(cls in self.supers(t) for t in self.objects(node, _RDF_TYPE))

    def instances(self, cls: Node) -> set[Node]:
        """The nodes ``sh:targetClass cls`` reaches (subclass instances included)."""
        found = self._instances.get(cls)
        if found is None:
            if self._subclasses is None:
                self._subclasses = {}
                for s, objects in self.index[_SUBCLASS_OF].items():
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
                found.update(self.subjects(c, _RDF_TYPE))
            self._instances[cls] = found
        return found

    def label(self, node: Node) -> Node | None:
        return self.source.label(node)

