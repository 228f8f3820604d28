"""Reusable pyoxigraph stores: fixed statements (a TBox) loaded once, lent for one use at a time.

Loading a TBox into a fresh in-memory ``pyoxigraph.Store`` costs milliseconds (≈ 3 ms for the
bundled one, 1 000 statements), more than most of the SPARQL queries asked of a scene. A
``StorePool`` builds a store once and lends it out again and again: the borrower adds its
scratch statements to the pool's scratch graphs, asks its questions, and the pool clears
those graphs when the store comes back.

A store is not reused forever. Oxigraph's in-memory storage keeps the history of every
removed statement, so each add-and-clear cycle leaves a store slower than before (measured
with pyoxigraph 0.5 on 150 statements per cycle: a query that finds nothing takes 0.02 ms on
a fresh store and 3 ms after 8 000 cycles; the clear itself grows the same way). The pool
therefore retires a store after ``renew_after`` loans and builds a new one: with the default
the rebuild costs ≈ 3 ms / 32 per loan and the accumulated history stays small (measured on
the paper environments, 2026-12-17: the candidate stage of 500 scenes, repeated four times,
took 6.4 → 11.4 ms per scene with one store for ever, ≈ 2 ms with a store per 24–48 scenes).
A store whose borrower raised is retired at once, since its scratch state is unknown.

Thread-safe: two threads never hold the same store (a second borrower gets a new one).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import pyoxigraph as ox

__all__ = ["DEFAULT_RENEW_AFTER", "StorePool"]

ScratchGraph = ox.NamedNode | ox.DefaultGraph

#: loans before a store is rebuilt (see the module docstring)
DEFAULT_RENEW_AFTER = 32
#: idle stores kept per pool (one per thread that validates at the same time, in practice)
_MAX_IDLE = 4


class StorePool:
    """Stores made by ``build``, lent by ``loan()`` and cleaned of ``scratch`` graphs after
    each loan; each store serves at most ``renew_after`` loans."""

    def __init__(
        self,
        build: Callable[[], ox.Store],
        scratch: Sequence[ScratchGraph],
        *,
        renew_after: int = DEFAULT_RENEW_AFTER,
    ) -> None:
        if renew_after < 1:
            raise ValueError("renew_after must be at least 1")
        self._build = build
        self._scratch = tuple(scratch)
        self.renew_after = renew_after
        self._idle: list[tuple[ox.Store, int]] = []
        self._lock = threading.Lock()
        self.builds = 0  #: stores built so far (for tests and benchmarks)

    @contextmanager
    def loan(self) -> Iterator[ox.Store]:
        """A store holding only the fixed statements (its scratch graphs empty)."""
        with self._lock:
            found = self._idle.pop() if self._idle else None
        if found is None:
            store, uses = self._build(), 0
            with self._lock:
                self.builds += 1
        else:
            store, uses = found
        try:
            yield store
        except BaseException:
            raise  # the store is dropped: its scratch graphs may hold anything
        else:
            uses += 1
            if uses >= self.renew_after:
                return
            for graph in self._scratch:
                if isinstance(graph, ox.DefaultGraph):
                    store.clear_graph(graph)
                else:
                    store.remove_graph(graph)
            with self._lock:
                if len(self._idle) < _MAX_IDLE:
                    self._idle.append((store, uses))

    def clear(self) -> None:
        """Drop every idle store (the next loan builds a new one)."""
        with self._lock:
            self._idle.clear()
