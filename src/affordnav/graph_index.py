"""Direct reads of an rdflib graph's in-memory subject index.

``Graph.objects(s, p)`` goes through rdflib's generic triple-pattern machinery, several
microseconds per call; reading a scene of 10 000 objects makes ≈ 200 000 such calls. For a
plain ``Graph`` over rdflib's own ``Memory``/``SimpleMemory`` store the same answers, in the
same order, are one dictionary lookup away. Everything else (an aggregate view, a
``Dataset``, another store) reads through rdflib as before.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from rdflib import Graph
from rdflib.plugins.stores.memory import Memory, SimpleMemory
from rdflib.term import Node

__all__ = ["Index", "subject_index"]

#: subject → predicate → objects (in the order they were added)
Index = Mapping[Node, Mapping[Node, Iterable[Node]]]


def subject_index(graph: Graph) -> Index | None:
    """The subject → predicate → objects index of ``graph``'s ``Memory`` store, if that store
    holds exactly this graph's triples; else None (a ``ReadOnlyGraphAggregate`` or a
    ``Dataset`` keeps its triples elsewhere: its own store is empty or holds more)."""
    if type(graph) is not Graph:
        return None
    store = graph.store
    if type(store) is SimpleMemory:  # holds one graph's triples by construction
        spo = getattr(store, "_SimpleMemory__spo", None)
        return spo if isinstance(spo, dict) else None
    if type(store) is not Memory:
        return None
    spo = getattr(store, "_Memory__spo", None)
    if not isinstance(spo, dict):
        return None
    contexts = list(store.contexts())
    if len(contexts) > 1 or (contexts and contexts[0] is not graph):
        return None
    return spo
