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

The graphs this package builds (:func:`graph_of`, the ABox writer) use
:class:`LazyIndexMemory`: only the subject index is filled, and the predicate and object
indexes are built from it the first time a lookup needs them. An explain reads its ABox by
subject only, and two of the three indexes were two thirds of the fill (1.9 of 2.7 ms at 100
objects).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from typing import Any

from rdflib import Graph
from rdflib.plugins.stores.memory import Memory, SimpleMemory
from rdflib.term import Node

__all__ = ["Index", "LazyIndexMemory", "fill", "graph_of", "predicate_index",
           "statements_by_predicate", "subject_index", "subjects_with"]

#: subject → predicate → objects (in the order they were added)
Index = Mapping[Node, Mapping[Node, Iterable[Node]]]


class LazyIndexMemory(SimpleMemory):
    """rdflib's ``SimpleMemory`` whose predicate → object → subject and object → subject →
    predicate indexes are built when a lookup first needs them, then kept up to date.

    Until then ``add`` writes the subject index only. ``SimpleMemory`` reads the other two
    in ``triples`` (a pattern without a subject), ``add`` and ``remove`` alone, so those
    three build them first. The answers are the same; the order of a lookup by predicate or
    object may differ from ``SimpleMemory``'s (statements by subject first)."""

    def __init__(self, configuration: str | None = None, identifier: Any = None) -> None:
        super().__init__(configuration, identifier)
        #: whether the predicate and object indexes hold every statement
        self.indexed = False
        #: the statements grouped by predicate (its text), until the next change
        self.by_predicate: dict[str, list[tuple[Node, Iterable[Node]]]] | None = None

    def build_indexes(self) -> None:
        """Fill the predicate and object indexes from the subject index (once)."""
        if self.indexed:
            return
        pos: dict[Node, dict[Node, dict[Node, int]]] = {}
        osp: dict[Node, dict[Node, dict[Node, int]]] = {}
        for s, by_predicate in self._SimpleMemory__spo.items():  # type: ignore[attr-defined]
            for p, objects in by_predicate.items():
                by_object = pos.setdefault(p, {})
                for o in objects:
                    by_object.setdefault(o, {})[s] = 1
                    osp.setdefault(o, {}).setdefault(s, {})[p] = 1
        self._SimpleMemory__pos = pos
        self._SimpleMemory__osp = osp
        self.indexed = True

    def add(self, triple: Any, context: Any, quoted: bool = False) -> None:
        self.by_predicate = None
        if self.indexed:
            super().add(triple, context, quoted)
            return
        s, p, o = triple
        self._SimpleMemory__spo.setdefault(s, {}).setdefault(p, {})[o] = 1  # type: ignore[attr-defined]

    def remove(self, triple_pattern: Any, context: Any = None) -> None:
        self.by_predicate = None
        self.build_indexes()
        super().remove(triple_pattern, context)

    def triples(self, triple_pattern: Any, context: Any = None) -> Any:
        if not self.indexed and triple_pattern[0] is None and (
                triple_pattern[1] is not None or triple_pattern[2] is not None):
            self.build_indexes()
        return super().triples(triple_pattern, context)


def subject_index(graph: Graph) -> Index | None:
    """The subject → predicate → objects index of ``graph``'s ``Memory`` store, if that store
    holds exactly this graph's triples; else None (a ``ReadOnlyGraphAggregate`` or a
    ``Dataset`` keeps its triples elsewhere: its own store is empty or holds more)."""
    return _index(graph, "spo")


def predicate_index(graph: Graph) -> Index | None:
    """The predicate → object → subjects index, as :func:`subject_index` (None likewise, and
    None while a :class:`LazyIndexMemory` has not built it: the reader then goes by subject
    rather than build it): for a reader that wants the statements of a few predicates only."""
    return _index(graph, "pos")


def _index(graph: Graph, name: str) -> Index | None:
    if type(graph) is not Graph:
        return None
    store = graph.store
    if type(store) is LazyIndexMemory and name != "spo" and not store.indexed:
        return None
    if type(store) is SimpleMemory or type(store) is LazyIndexMemory:  # one graph's triples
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


def subjects_with(graph: Graph, predicate: Node, obj: Node) -> Iterator[Node]:
    """The subjects of the statements ``(?, predicate, obj)`` of ``graph``, as
    ``graph.subjects(predicate, obj)`` gives them (the order aside). A
    :class:`LazyIndexMemory` without its predicate index is scanned by subject instead of
    building that index: for a reader that asks once (the maps, the objects of a class)."""
    store = graph.store
    if type(graph) is Graph and type(store) is LazyIndexMemory and not store.indexed:
        spo = store._SimpleMemory__spo  # type: ignore[attr-defined]
        return (s for s, by_predicate in spo.items() if obj in by_predicate.get(predicate, ()))
    return graph.subjects(predicate, obj)


def statements_by_predicate(
    graph: Graph,
) -> Mapping[str, list[tuple[Node, Iterable[Node]]]] | None:
    """A :class:`LazyIndexMemory` graph's statements per predicate (keyed by its IRI) as
    (subject, its objects) pairs, for a reader of a few predicates when the predicate index
    is not built: one pass over the subject index, kept until the graph changes (an explain
    loads its ABox into two stores). None for any other graph."""
    store = graph.store
    if type(graph) is not Graph or type(store) is not LazyIndexMemory or store.indexed:
        return None
    if store.by_predicate is None:
        grouped: dict[int, list[tuple[Node, Iterable[Node]]]] = {}
        named: dict[int, Node] = {}
        for s, by_predicate in store._SimpleMemory__spo.items():  # type: ignore[attr-defined]
            for p, objects in by_predicate.items():
                pairs = grouped.get(id(p))
                if pairs is None:
                    pairs = grouped[id(p)] = []
                    named[id(p)] = p
                pairs.append((s, objects))
        merged: dict[str, list[tuple[Node, Iterable[Node]]]] = {}
        for key, pairs in grouped.items():  # equal predicates held as distinct objects
            merged.setdefault(str.__str__(named[key]), []).extend(pairs)
        store.by_predicate = merged
    return store.by_predicate


def fill(graph: Graph, triples: Iterable[tuple[Node, Node, Node]]) -> None:
    """Add ``triples`` (rdflib terms, as ``Graph.add`` takes them) to ``graph``: straight into
    the three indexes of a ``SimpleMemory`` store, else through the store's ``add``."""
    store = graph.store
    indexes: list[Any] = []
    if type(store) is LazyIndexMemory and not store.indexed:
        store.by_predicate = None
        spo = store._SimpleMemory__spo  # type: ignore[attr-defined]
        for s, p, o in triples:
            spo.setdefault(s, {}).setdefault(p, {})[o] = 1
        return
    if type(store) is SimpleMemory or type(store) is LazyIndexMemory:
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
    """A new graph holding ``triples`` in rdflib's plain in-memory store (its other indexes
    built when first needed), without rdflib's default prefixes (an ABox, inferences, a
    stream's parts: no quad contexts needed)."""
    graph = Graph(store=LazyIndexMemory(), bind_namespaces="none")
    fill(graph, triples)
    return graph
