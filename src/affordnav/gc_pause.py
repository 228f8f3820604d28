"""Python's cyclic garbage collector paused while a large acyclic structure is built.

Building an ABox allocates a few objects per RDF statement (terms, tuples, index
dictionaries), all of which stay alive. CPython's collector runs on allocation counts, and
every full collection walks every tracked object of the process (with the TBox, the compiled
shapes and rules and the imported libraries, ≈ 350 000 objects), so building a graph paid
for walking everything else several times over: `scene_to_graph` took 30–50 % longer with
the collector on (measured 2026-12-17: 300 paper scenes 3.9 → 2.7 ms each, a 10 000-object
scene 3.9 → 2.5 s CPU). What is built inside the pause holds no reference cycles, so reference
counting frees it as before; cycles made elsewhere meanwhile are collected after the pause.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["paused_gc"]


@contextmanager
def paused_gc() -> Iterator[None]:
    """The collector off for the block (left as it is if the caller had turned it off)."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
