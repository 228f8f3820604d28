"""pyoxigraph terms as rdflib terms: the one converter every engine shares.

pyoxigraph (Rust) parses and queries; rdflib holds the graphs the rest of affordnav reads.
"""

from __future__ import annotations

import pyoxigraph as ox
from rdflib import BNode, Literal, URIRef
from rdflib.term import Node

__all__ = ["OxTerm", "to_rdflib"]

OxTerm = ox.NamedNode | ox.BlankNode | ox.Literal


def to_rdflib(term: OxTerm | ox.Triple | ox.DefaultGraph) -> Node:
    """A pyoxigraph term as an rdflib term (``xsd:string`` literals keep their datatype)."""
    if isinstance(term, ox.NamedNode):
        return URIRef(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    if isinstance(term, ox.Literal):
        if term.language:
            return Literal(term.value, lang=term.language)
        return Literal(term.value, datatype=URIRef(term.datatype.value))
    raise TypeError(f"cannot use {term!r} as an RDF 1.1 term")
