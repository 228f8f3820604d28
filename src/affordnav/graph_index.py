"""Direct reads of an rdflib graph's in-memory subject index, and a direct fill of it.

``Graph.objects(s, p)`` goes through rdflib's generic triple-pattern machinery, several
microseconds per call; reading a scene of 10 000 objects makes ≈ 200 000 such calls. For a
plain ``Graph`` over rdflib's own ``Memory``/``SimpleMemory`` store the same answers, in the
same order, are one dictionary lookup away. Everything else (an aggregate view, a
``Dataset``, another store) reads through rdflib as before.

Filling a fresh ``SimpleMemory`` graph through rdflib costs ≈ 4 µs a statement: its ``add``
finds a new key by raising and catching ``KeyError``, six times per statement. :func:`fill`
writes the same three indexes with ``setdefault`` instead (the same dictionaries, in the
same order); any other store is filled through its own ``add``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from rdflib import Graph
from rdflib.plugins.stores.memory import Memory, SimpleMemory
from rdflib.term import Node

__all__ = ["Index", "fill", "graph_of", "predicate_index", "subject_index"]

#: subject → predicate → objects (in the order they were added)
Index = Mapping[Node, Mapping[Node, Iterable[Node]]]


def subject_index(graph: Graph) -> Index | None:
    """The subject → predicate → objects index of ``graph``'s ``Memory`` store, if that store
    holds exactly this graph's triples; else None (a ``ReadOnlyGraphAggregate`` or a
    ``Dataset`` keeps its triples elsewhere: its own store is empty or holds more)."""
    return _index(graph, "spo")


def predicate_index(graph: Graph) -> Index | None:
    """The predicate → object → subjects index, as :func:`subject_index` (None likewise):
    for a reader that wants the statements of a few predicates only."""
    return _index(graph, "pos")


def _index(graph: Graph, name: str) -> Index | None:
    if type(graph) is not Graph:
        return None
    store = graph.store
    if type(store) is SimpleMemory:  # holds one graph's triples by construction
        found = getattr(store, f"_SimpleMemory__{name}", None)
        return found if isinstance(found, dict) else None
    if type(store) is not Memory:
        return None
    found = getattr(store, f"_Memory__{name}", None)
    if not isinstance(found, dict):
        return None
    contexts = list(store.contexts())
    if len(contexts) > 1 or (contexts and contexts[0] is not graph):
        return None
    return found


def fill(graph: Graph, triples: Iterable[tuple[Node, Node, Node]]) -> None:
    """Add ``triples`` (rdflib terms, as ``Graph.add`` takes them) to ``graph``: straight into
    the three indexes of a ``SimpleMemory`` store, else through the store's ``add``."""
    store = graph.store
    indexes: list[Any] = []
    if type(store) is SimpleMemory:
        indexes = [getattr(store, f"_SimpleMemory__{name}", None) for name in ("spo", "pos", "osp")]
    if len(indexes) != 3 or not all(type(i) is dict for i in indexes):
        add = store.add
        for triple in triples:
            add(triple, graph)
        return
    spo, pos, osp = indexes
    for s, p, o in triples:
        # SimpleMemory.add's three nested dictionaries, each statement's value 1
        spo.setdefault(s, {}).setdefault(p, {})[o] = 1
        pos.setdefault(p, {}).setdefault(o, {})[s] = 1
        osp.setdefault(o, {}).setdefault(s, {})[p] = 1


def graph_of(triples: Iterable[tuple[Node, Node, Node]]) -> Graph:
    """A new graph holding ``triples`` in rdflib's plain in-memory store, without rdflib's
    default prefixes (an ABox, inferences, a stream's parts: no quad contexts needed)."""
    graph = Graph(store="SimpleMemory", bind_namespaces="none")
    fill(graph, triples)
    return graph
