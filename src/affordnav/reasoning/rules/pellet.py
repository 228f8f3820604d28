"""The ``--reasoner pellet`` engine: the same question answered by Pellet through owlready2.

Pellet is a complete OWL 2 DL + DL-safe SWRL reasoner, so it is the reference the native
engine is tested against. Each call builds a fresh owlready2 ``World`` (never
``default_world``), loads the TBox and the ABox from N-Triples we serialise ourselves with
every ``owl:imports`` removed — the TBox is supplied explicitly, so owlready2 never resolves an
import and never touches the network — runs ``sync_reasoner_pellet(world, …)`` on the Java
found by :mod:`affordnav.reasoning.java`, and reads back the same facts
:mod:`affordnav.reasoning.rules.native` reports: entailed facts over the rule-head vocabulary about
named individuals, not stated in the input. Pellet adds only direct types and skips property values
whose inverse is stated, so types are closed over the world's (inferred) class hierarchy and
property values over ``owl:inverseOf`` before comparing.

Limitation: owlready2 reads only class memberships and property values back from Pellet, not
individual equality, so ``owl:sameAs`` / ``owl:differentFrom`` facts derived by rule heads are
not reported by this engine (their consequences, e.g. types copied to equal individuals, are).
"""

from __future__ import annotations

import contextlib
import io
from collections import defaultdict
from collections.abc import Iterator

from rdflib import OWL, RDF, RDFS, Graph, Literal, URIRef
from rdflib.term import Node

from affordnav.errors import ReasonerError
from affordnav.knowledge.rules import RuleVocabulary as Vocabulary
from affordnav.knowledge.swrl import without_disabled_rules
from affordnav.reasoning.rules.native import Fact
from affordnav.reasoning.rules.values import canonical

_ABOX_FALLBACK_IRI = "urn:x-affordnav-rules:abox"


def _ntriples(graph: Graph) -> bytes:
    """``graph`` as N-Triples without ``owl:imports`` (imports are supplied explicitly)."""
    copy = Graph()
    for triple in graph:
        if triple[1] != OWL.imports:
            copy.add(triple)
    data = copy.serialize(format="nt", encoding="utf-8")
    return data if isinstance(data, bytes) else data.encode("utf-8")


def _ontology_iri(graph: Graph, fallback: str) -> str:
    for s in graph.subjects(RDF.type, OWL.Ontology):
        if isinstance(s, URIRef):
            return str(s)
    return fallback


def _one_line(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    for ln in lines:
        if "Exception" in ln or "ERROR" in ln or "Error" in ln:
            return ln[:300]
    return (lines[-1] if lines else "no message")[:300]


@contextlib.contextmanager
def _local_onto_path() -> Iterator[None]:
    """Put the bundled ontology directory first on owlready2's ``onto_path`` meanwhile."""
    import owlready2

    from affordnav.resources import ontology_dir

    saved = list(owlready2.onto_path)
    owlready2.onto_path[:] = [str(ontology_dir())]
    try:
        yield
    finally:
        owlready2.onto_path[:] = saved


def _stated(graphs: list[Graph], vocab: Vocabulary) -> set[Fact]:
    out: set[Fact] = set()
    for g in graphs:
        for cls in vocab.head_classes:
            out.update((s, RDF.type, cls) for s in g.subjects(RDF.type, cls))
        for p in vocab.head_properties:
            out.update((s, p, canonical(o)) for s, o in g.subject_objects(p))
    return out


def _entailed(world_graph: Graph, vocab: Vocabulary) -> set[Fact]:
    """Facts over the head vocabulary in a reasoned world's rdflib view."""
    parents: dict[Node, set[Node]] = defaultdict(set)
    for c, d in world_graph.subject_objects(RDFS.subClassOf):
        if isinstance(c, URIRef) and isinstance(d, URIRef):
            parents[c].add(d)
    for c, d in world_graph.subject_objects(OWL.equivalentClass):
        if isinstance(c, URIRef) and isinstance(d, URIRef):
            parents[c].add(d)
            parents[d].add(c)

    def ancestors(cls: Node) -> set[Node]:
        seen = {cls}
        stack = [cls]
        while stack:
            for nxt in parents.get(stack.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        return seen

    facts: set[Fact] = set()
    if vocab.head_classes:
        memo: dict[Node, set[Node]] = {}
        for x, t in world_graph.subject_objects(RDF.type):
            if not isinstance(x, URIRef) or not isinstance(t, URIRef):
                continue
            if t not in memo:
                memo[t] = ancestors(t)
            for cls in memo[t] & vocab.head_classes:
                facts.add((x, RDF.type, cls))
    inverses: dict[Node, set[URIRef]] = defaultdict(set)
    for p, q in world_graph.subject_objects(OWL.inverseOf):
        if isinstance(p, URIRef) and isinstance(q, URIRef):
            inverses[p].add(q)
            inverses[q].add(p)
    symmetric = set(world_graph.subjects(RDF.type, OWL.SymmetricProperty))
    wanted = set(vocab.head_properties)
    sources = wanted | {q for p in wanted for q in inverses.get(p, ())}
    for p in sources:
        for s, o in world_graph.subject_objects(p):
            if not isinstance(s, URIRef) or not isinstance(o, (URIRef, Literal)):
                continue
            if p in wanted:
                if isinstance(o, Literal):  # Pellet writes every owl:real value as a decimal
                    facts.add((s, p, canonical(o)))
                    continue
                facts.add((s, p, o))
                if p in symmetric and isinstance(o, URIRef):
                    facts.add((o, p, s))
            if isinstance(o, URIRef):
                for q in inverses.get(p, ()):
                    if q in wanted:
                        facts.add((o, q, s))
    return facts


def infer_pellet(abox: Graph, tbox: Graph, vocab: Vocabulary) -> Graph:
    """Run Pellet on ``tbox`` + ``abox``; return the facts :func:`native.evaluate` reports."""
    try:
        import owlready2
        from owlready2 import OwlReadyInconsistentOntologyError, OwlReadyJavaError
    except ImportError as exc:  # pragma: no cover - owlready2 is a dependency
        raise ReasonerError(f"Pellet needs owlready2: {exc}") from exc
    from affordnav.reasoning.java import configure_owlready

    configure_owlready()
    tbox = without_disabled_rules(tbox)
    world = owlready2.World()
    try:
        with _local_onto_path():
            tbox_iri = _ontology_iri(tbox, "urn:x-affordnav-rules:tbox")
            world.get_ontology(tbox_iri).load(fileobj=io.BytesIO(_ntriples(tbox)),
                                              format="ntriples")
            abox_iri = _ontology_iri(abox, _ABOX_FALLBACK_IRI)
            if abox_iri == tbox_iri:
                abox_iri = _ABOX_FALLBACK_IRI
            world.get_ontology(abox_iri).load(fileobj=io.BytesIO(_ntriples(abox)),
                                              format="ntriples")
            owlready2.sync_reasoner_pellet(world, infer_property_values=True,
                                           infer_data_property_values=True, debug=0)
        entailed = _entailed(world.as_rdflib_graph(), vocab)
    except OwlReadyInconsistentOntologyError as exc:
        raise ReasonerError(f"Pellet: the ontology is inconsistent ({_one_line(str(exc))})") \
            from None
    except OwlReadyJavaError as exc:
        raise ReasonerError(f"Pellet failed: {_one_line(str(exc))}") from None
    except OSError as exc:
        raise ReasonerError(f"Pellet could not start Java: {exc}") from None
    finally:
        with contextlib.suppress(Exception):
            world.close()
    out = Graph()
    for fact in entailed - _stated([abox, tbox], vocab):
        out.add(fact)
    return out
