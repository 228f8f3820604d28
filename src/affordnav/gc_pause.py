"""Python's cyclic garbage collector paused while a large acyclic structure is built.

Building an ABox allocates a few objects per RDF statement (terms, tuples, index
dictionaries), all of which stay alive. CPython's collector runs on allocation counts, and
every full collection walks every tracked object of the process (with the TBox, the compiled
shapes and rules and the imported libraries, ≈ 350 000 objects), so building a graph paid
for walking everything else several times over: `scene_to_graph` took 30–50 % longer with
the collector on (measured 2026-12-17: 300 paper scenes 3.9 → 2.7 ms each, a 10 000-object
scene 3.9 → 2.5 s CPU). What is built inside the pause holds no reference cycles, so reference
counting frees it as before; cycles made elsewhere meanwhile are collected after the pause.

Where it pauses: building an ABox (``scene/owl_io.py``), parsing an RDF/XML file and reading
the scene off the graph (same module), the native rule engine's fact store
(``reasoning/rules/native.py``), and a validation's indexes (``validation/program.py``).
Measured with ``gc.callbacks`` on ``affordnav explain`` of a 10 000-object RDF/XML scene
(2026-12-17, load ≈ 3): 10 full collections and 2.65 s in the collector before the parse,
the reader and the rules paused, 1–2 full collections and 1.3 s after (18.2 → 16.8 s CPU).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["frozen_heap", "paused_gc"]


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


@contextmanager
def frozen_heap() -> Iterator[None]:
    """The objects alive now left out of the collector's walks for the block.

    For a command that has loaded its one input and works on it until it ends: what is
    loaded stays alive, so walking it again in every full collection is wasted (≈ 0.9 s for a
    10 000-object RDF/XML scene, measured 2026-12-17). ``gc.unfreeze`` afterwards hands the
    objects back to the collector, so a caller that goes on (the tests call the CLI in
    process) loses nothing.
    """
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
