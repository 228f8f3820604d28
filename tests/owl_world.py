"""Test helpers: load a written .owl into a fresh owlready2 World, and check it with HermiT.

Imported by the tests beside it (pytest's default import mode puts this directory on the path).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def owlready_world(path: Path, tbox_dir: Path | None = None) -> Any:
    """``(owlready2, world, ontology)`` for ``path``, imports resolved in ``tbox_dir`` (default:
    the bundled ontology directory) and nowhere else."""
    import owlready2

    from affordnav.resources import ontology_dir

    saved = list(owlready2.onto_path)
    owlready2.onto_path[:] = [str(tbox_dir or ontology_dir())]
    try:
        world = owlready2.World()
        onto = world.get_ontology(path.resolve().as_uri()).load()
    finally:
        owlready2.onto_path[:] = saved
    return owlready2, world, onto


def hermit(path: Path, tbox_dir: Path | None = None) -> None:
    """Run HermiT on ``path`` in a fresh World; raises if it is inconsistent."""
    owlready2, world, onto = owlready_world(path, tbox_dir)
    from affordnav.reasoning.java import configure_owlready

    configure_owlready()
    try:
        with onto:
            owlready2.sync_reasoner(world, infer_property_values=False, debug=0)
    finally:
        world.close()
