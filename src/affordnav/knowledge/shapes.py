"""The SHACL shapes of the bundled knowledge base (``shapes/scene.shapes.ttl``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from affordnav.knowledge.base import bundled

if TYPE_CHECKING:
    from rdflib import Graph


def shapes_graph() -> Graph:
    """The parsed bundled shapes (shared: do not modify)."""
    return bundled().shapes
