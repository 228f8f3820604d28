"""Admissible unfulfilled affordances of a reasoned scene, enumerated by SPARQL.

The candidate set is the answer of ``ontology/queries/admissible-candidates.rq`` over the
scene ABox, the rules' inferred triples and the TBox — not a Python loop over objects.

Two engines answer the same query: pyoxigraph (default; a Rust SPARQL store, about ten times
faster here, which matters when a robot re-explains every timestep) and rdflib (the
reference). A test checks they return the same rows.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Literal as Engine

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.graph import ReadOnlyGraphAggregate
from rdflib.paths import AlternativePath, InvPath, MulPath, SequencePath
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.sparql import Query
from rdflib.term import Node

from affordnav import resources
from affordnav.knowledge.tbox import Vocabulary

QUERY_NAME = "admissible-candidates"


@dataclass(frozen=True)
class CandidatePair:
    """An admissible intervention h(x, a): object id and affordance name."""

    object_id: str
    affordance: str
    object_iri: str
    affordance_iri: str


@cache
def _rdflib_query() -> Query:
    return prepareQuery(resources.query_text(QUERY_NAME))


@cache
def _query_text() -> str:
    return resources.query_text(QUERY_NAME)


@cache
def _query_predicates() -> frozenset[Node] | None:
    """The predicates the candidate query can match; only scene triples with these are
    loaded into the store (a triple with another predicate matches no pattern, so the answer
    is the same, and loading is the costly part)."""
    return predicates_of(_rdflib_query())


def predicates_of(query: Query) -> frozenset[Node] | None:
    """Every predicate a prepared query's triple patterns and paths name; None when some
    pattern could match any predicate (a variable, a negated property set)."""
    found: set[Node] = set()

    def add_path(p: object) -> bool:
        if isinstance(p, URIRef):
            found.add(p)
            return True
        if isinstance(p, (InvPath, MulPath)):
            return add_path(p.arg if isinstance(p, InvPath) else p.path)
        if isinstance(p, (SequencePath, AlternativePath)):
            return all(add_path(a) for a in p.args)
        return False  # a variable, a negated property set, anything unforeseen

    def walk(node: object) -> bool:
        if isinstance(node, Mapping):
            for key, value in node.items():
                if key == "triples":
                    if not all(add_path(pred) for _s, pred, _o in value):
                        return False
                elif not walk(value):
                    return False
        elif isinstance(node, list | tuple):
            return all(walk(x) for x in node)
        return True

    return frozenset(found) if walk(query.algebra) else None


class _Converter:
    """rdflib terms → pyoxigraph terms, memoised (scene graphs repeat the same IRIs a lot)."""

    def __init__(self) -> None:
        self._memo: dict[Node, ox.NamedNode | ox.BlankNode | ox.Literal] = {}

    def __len__(self) -> int:
        return len(self._memo)

    def term(self, t: Node) -> ox.NamedNode | ox.BlankNode | ox.Literal:
        hit = self._memo.get(t)
        if hit is not None:
            return hit
        out: ox.NamedNode | ox.BlankNode | ox.Literal
        if isinstance(t, URIRef):
            out = ox.NamedNode(str(t))
        elif isinstance(t, BNode):
            out = ox.BlankNode(str(t))
        elif isinstance(t, Literal):
            if t.language:
                out = ox.Literal(str(t), language=t.language)
            elif t.datatype is not None:
                out = ox.Literal(str(t), datatype=ox.NamedNode(str(t.datatype)))
            else:
                out = ox.Literal(str(t))
        else:
            raise TypeError(f"cannot convert RDF term {t!r}")
        self._memo[t] = out
        return out

    def quads_of(self, graph: Graph, predicates: frozenset[Node] | None) -> list[ox.Quad]:
        """The graph's triples with one of ``predicates`` (all of them for None) as quads."""
        if predicates is None:
            return self.quads(graph)
        out: list[ox.Quad] = []
        for pred in predicates:
            out.extend(self.quads(graph.triples((None, pred, None))))
        return out

    def quads(self, graph: Iterable[tuple[Node, Node, Node]]) -> list[ox.Quad]:
        term = self.term
        return [ox.Quad(term(s), term(p), term(o)) for s, p, o in graph]  # type: ignore[arg-type]


_TBOX_GRAPH = ox.NamedNode("urn:affordnav:tbox")
_MEMO_LIMIT = 500_000


class _TBoxStore:
    """One pyoxigraph store holding the TBox in a named graph, loaded once per TBox graph.

    Each query loads the scene triples into the default graph, asks with the union of all
    graphs as the default graph, and clears the default graph again; a lock keeps threads
    from sharing a half-loaded scene.
    """

    def __init__(self, tbox: Graph) -> None:
        self.tbox = tbox
        self.size = len(tbox)
        self.store = ox.Store()
        conv = _Converter()
        self.store.bulk_extend(
            [ox.Quad(q.subject, q.predicate, q.object, _TBOX_GRAPH) for q in conv.quads(tbox)]
        )
        self.lock = threading.Lock()
        # terms recur from one timestep to the next (object, cell, class IRIs): keep the
        # converted ones, within a bound
        self.conv = _Converter()

    def rows(self, abox: Graph, inferred: Graph) -> list[tuple[str, str, str, str]]:
        with self.lock:
            conv = self.conv
            if len(conv) > _MEMO_LIMIT:
                conv = self.conv = _Converter()
            needed = _query_predicates()
            self.store.bulk_extend(conv.quads_of(abox, needed))
            self.store.bulk_extend(conv.quads_of(inferred, needed))
            try:
                solutions = self.store.query(_query_text(), use_default_graph_as_union=True)
                return [
                    (
                        sol["objectId"].value,
                        sol["object"].value,
                        sol["affordance"].value,
                        sol["affordanceClass"].value,
                    )
                    for sol in solutions  # type: ignore[union-attr]
                ]
            finally:
                self.store.clear_graph(ox.DefaultGraph())


_stores: dict[int, _TBoxStore] = {}


def _store_for(tbox: Graph) -> _TBoxStore:
    hit = _stores.get(id(tbox))
    if hit is None or hit.tbox is not tbox or hit.size != len(tbox):
        hit = _TBoxStore(tbox)
        _stores.clear()
        _stores[id(tbox)] = hit
    return hit


def _rows_oxigraph(abox: Graph, inferred: Graph, tbox: Graph) -> list[tuple[str, str, str, str]]:
    return _store_for(tbox).rows(abox, inferred)


def _rows_rdflib(abox: Graph, inferred: Graph, tbox: Graph) -> list[tuple[str, str, str, str]]:
    union = ReadOnlyGraphAggregate([abox, inferred, tbox])
    return [
        tuple(str(v) for v in row)  # type: ignore[misc, union-attr]
        for row in union.query(_rdflib_query())
    ]


def admissible_candidates(
    abox: Graph,
    inferred: Graph,
    tbox: Graph,
    vocab: Vocabulary,
    engine: Engine["oxigraph", "rdflib"] = "oxigraph",
) -> list[CandidatePair]:
    """The admissible (object, affordance) pairs, in object-id then affordance order."""
    rows = (_rows_oxigraph if engine == "oxigraph" else _rows_rdflib)(abox, inferred, tbox)
    by_iri = {str(info.iri): name for name, info in vocab.affordances.items()}
    pairs: set[CandidatePair] = set()
    for object_id, obj, aff, aff_class in rows:
        name = by_iri.get(aff_class)
        if name is None:  # a superclass such as an:Affordance itself matched
            continue
        pairs.add(CandidatePair(object_id, name, obj, aff))
    return sorted(pairs, key=lambda p: (p.object_id, p.affordance))
