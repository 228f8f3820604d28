"""The SHACL shapes graph (``shapes/scene.shapes.ttl``), parsed once."""

from __future__ import annotations

from functools import cache

from rdflib import Graph

from affordnav.resources import shapes_path


@cache
def shapes_graph() -> Graph:
    """The parsed shapes (cached; do not modify)."""
    graph = Graph()
    graph.parse(shapes_path(), format="turtle")
    return graph
