"""Bundled SELECT queries over one reasoned scene: the ABox, the rules' inferences, the TBox.

The pipeline asks the scene questions in SPARQL — which affordances are admissible
interventions (``admissible-candidates.rq``), which objects a passability criterion clears
(e.g. ``passable-all-fulfilled.rq``) — and this module answers them with one of two engines:
pyoxigraph (default; a Rust store, about ten times faster here, which matters when a robot
re-explains every timestep) or rdflib (the reference). A test checks they return the same rows.

pyoxigraph keeps stores per TBox graph with the TBox in a named graph (a ``StorePool``: a store
is rebuilt every few dozen scenes, since oxigraph's in-memory store slows down with every
statement ever removed from it); each question loads the scene triples whose predicates the
query can match into the default graph (loading is the costly part; a triple with another
predicate matches no pattern, so the answer is the same), asks with the union of all graphs as
the default graph, and the default graph is cleared again.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Iterable, Mapping, Sequence
from functools import lru_cache
from typing import TYPE_CHECKING
from typing import Literal as Engine

import pyoxigraph as ox
from rdflib import Graph, URIRef
from rdflib.graph import ReadOnlyGraphAggregate
from rdflib.paths import AlternativePath, InvPath, MulPath, SequencePath
from rdflib.term import Node

from affordnav.errors import InvalidScene
from affordnav.store_pool import StorePool
from affordnav.validation.data import Converter, NotRdf, RdflibSource

if TYPE_CHECKING:
    from rdflib.plugins.sparql.sparql import Query

Row = tuple[str, ...]
QueryEngine = Engine["oxigraph", "rdflib"]


@lru_cache(maxsize=64)
def prepared(text: str) -> Query:
    """The query parsed by rdflib, once per text."""
    from rdflib.plugins.sparql import prepareQuery

    return prepareQuery(text)


@lru_cache(maxsize=64)
def _outline(text: str) -> tuple[tuple[str, ...], frozenset[str] | None]:
    """The query's projected variables and the predicates it can match (None: any), read from
    rdflib's algebra once per query text and kept in the knowledge-base cache, so that a run
    answered by pyoxigraph need not load rdflib's SPARQL parser at all."""
    from affordnav.knowledge import cache

    name = "query-outline-" + hashlib.sha256(text.encode()).hexdigest()[:32]
    hit = cache.read(name)
    if hit is None:
        query = prepared(text)
        preds = predicates_of(query)
        hit = (tuple(str(v) for v in query.algebra["PV"]),
               None if preds is None else frozenset(str(p) for p in preds))
        cache.write(name, hit)
    return hit


def _variables(text: str) -> tuple[str, ...]:
    return _outline(text)[0]


@lru_cache(maxsize=64)
def _query_predicates(text: str) -> frozenset[Node] | None:
    preds = _outline(text)[1]
    return None if preds is None else frozenset(URIRef(p) for p in preds)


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


_TBOX_GRAPH = ox.NamedNode("urn:affordnav:tbox")
_MEMO_LIMIT = 500_000


def _value(term: object) -> str:
    return str(getattr(term, "value", term))


class _TBoxStore:
    """Pooled pyoxigraph stores holding a TBox in a named graph (see the module docstring)."""

    def __init__(self, tbox: Graph) -> None:
        self.tbox = tbox
        self.size = len(tbox)
        conv = Converter()
        quads = [ox.Quad(conv(s), conv(p), conv(o), _TBOX_GRAPH)  # type: ignore[arg-type]
                 for s, p, o in tbox]

        def build() -> ox.Store:
            store = ox.Store()
            store.bulk_extend(quads)
            return store

        self.pool = StorePool(build, (ox.DefaultGraph(),))
        self.lock = threading.Lock()
        # terms recur from one timestep to the next (object, cell, class IRIs): keep the
        # converted ones, within a bound. Seeded with the TBox's conversions, so that a scene's
        # blank nodes are numbered after the TBox's (with a fresh numbering a scene's first
        # blank node was the TBox's first restriction in the union of the two)
        self._tbox_conv = conv
        self.conv = self._new_converter()

    def _new_converter(self) -> Converter:
        made = Converter()
        made.seed(self._tbox_conv)
        return made

    def rows(self, texts: Sequence[str], graphs: Iterable[Graph]) -> list[list[Row]]:
        """Each query's rows, the scene loaded once for all of them."""
        needed: set[Node] | None = set()
        for text in texts:
            preds = _query_predicates(text)
            needed = None if preds is None or needed is None else needed | preds
        with self.lock, self.pool.loan() as store:  # the pool clears the default graph
            conv = self.conv
            if len(conv) > _MEMO_LIMIT + len(self._tbox_conv):
                conv = self.conv = self._new_converter()
            for g in graphs:  # as N-Triples text, which pyoxigraph reads fastest
                try:
                    RdflibSource(g).load_into(store, conv, needed)
                except NotRdf as exc:  # a caller's graph: it names no file
                    raise InvalidScene("<graph>", str(exc)) from None
            return [self._select(store, text) for text in texts]

    @staticmethod
    def _select(store: ox.Store, text: str) -> list[Row]:
        """One query's rows; its result iterator is gone before the scene is cleared (a live
        one keeps a snapshot of the store, which makes the clear copy it)."""
        names = _variables(text)
        solutions = store.query(text, use_default_graph_as_union=True)
        return [
            tuple("" if (term := sol[n]) is None else _value(term) for n in names)
            for sol in solutions  # type: ignore[union-attr]
        ]


_stores: dict[int, _TBoxStore] = {}
_stores_lock = threading.Lock()


def _store_for(tbox: Graph) -> _TBoxStore:
    with _stores_lock:
        hit = _stores.get(id(tbox))
        if hit is None or hit.tbox is not tbox or hit.size != len(tbox):
            hit = _TBoxStore(tbox)
            _stores.clear()
            _stores[id(tbox)] = hit
        return hit


def select(
    text: str,
    abox: Graph,
    inferred: Graph,
    tbox: Graph,
    engine: QueryEngine = "oxigraph",
) -> list[Row]:
    """The rows of the SELECT query ``text`` over scene, inferences and TBox together, each a
    tuple of the projected variables' values as text ("" where unbound)."""
    return select_all([text], abox, inferred, tbox, engine)[0]


def select_all(
    texts: Sequence[str],
    abox: Graph,
    inferred: Graph,
    tbox: Graph,
    engine: QueryEngine = "oxigraph",
) -> list[list[Row]]:
    """:func:`select` for several queries over the same scene (loaded into the store once)."""
    if engine == "oxigraph":
        return _store_for(tbox).rows(texts, (abox, inferred))
    union = ReadOnlyGraphAggregate([abox, inferred, tbox])
    return [[
        tuple("" if v is None else str(v) for v in row)  # type: ignore[union-attr]
        for row in union.query(prepared(text))
    ] for text in texts]
