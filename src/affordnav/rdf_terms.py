"""pyoxigraph terms as rdflib terms: the one converter every engine shares; and the three
rdflib terms that graphs are mostly made of, built quickly.

pyoxigraph (Rust) parses and queries; rdflib holds the graphs the rest of affordnav reads.

rdflib's ``Literal(text)`` runs its generic path (casting to a Python value, normalising,
checking well-formedness): ≈ 2 µs for a plain literal and ≈ 6 µs for an ``xsd:string`` one,
measured 2026-12-17, where the string itself costs ≈ 0.3 µs; ``URIRef(iri)`` checks every
IRI for characters it would warn about (≈ 0.7 µs). An ABox has a label on every individual
and most of its IRIs are new per timestep. :func:`plain_literal`, :func:`string_literal`
and :func:`iri` make the same terms (same lexical form, datatype, language, value and
``ill_typed``: a property test compares them with rdflib's own on arbitrary text) for IRIs
that are known to be valid (built here from escaped names, or read by pyoxigraph, which
refuses invalid ones).

Blank nodes an engine makes up for the ontology's statements (numbered ones in a pyoxigraph
store, the clones of the inoculated ontology) are labelled under :data:`ENGINE_BLANK_PREFIX`,
drawn once per process, so that no blank node of the data (a hand-made ``BNode("b1")``, say)
can be one of them when the two are read as one graph.
"""

from __future__ import annotations

import os

import pyoxigraph as ox
from rdflib import BNode, Literal, URIRef
from rdflib.namespace import XSD
from rdflib.term import Node

__all__ = ["ENGINE_BLANK_PREFIX", "OxTerm", "iri", "plain_literal", "string_literal",
           "to_rdflib"]

OxTerm = ox.NamedNode | ox.BlankNode | ox.Literal
#: the start of every blank node label an engine makes up (64 random bits, per process)
ENGINE_BLANK_PREFIX = "x" + os.urandom(8).hex()


def to_rdflib(term: OxTerm | ox.Triple | ox.DefaultGraph) -> Node:
    """A pyoxigraph term as an rdflib term (``xsd:string`` literals keep their datatype)."""
    if isinstance(term, ox.NamedNode):
        return iri(term.value)
    if isinstance(term, ox.BlankNode):
        return BNode(term.value)
    if isinstance(term, ox.Literal):
        if term.language:
            return Literal(term.value, lang=term.language)
        datatype = term.datatype.value
        if datatype == _XSD_STRING_IRI:
            return string_literal(term.value)
        return Literal(term.value, datatype=URIRef(datatype))
    raise TypeError(f"cannot use {term!r} as an RDF 1.1 term")


_XSD_STRING = XSD.string
_XSD_STRING_IRI = str(XSD.string)


def iri(value: str) -> URIRef:
    """``URIRef(value)`` for an IRI known to be valid (no check, no warning)."""
    return str.__new__(URIRef, value)


def plain_literal(text: str) -> Literal:
    """``Literal(text)``: no datatype, no language."""
    return _literal(text, None, None)


def string_literal(text: str) -> Literal:
    """``Literal(text, datatype=XSD.string)``."""
    return _literal(text, _XSD_STRING, False)


def _literal(text: str, datatype: URIRef | None, ill_typed: bool | None) -> Literal:
    """A literal of a string's own lexical form: its four slots as rdflib's constructor sets
    them for a string value (no language)."""
    made = str.__new__(Literal, text)
    made._language = None
    made._datatype = datatype
    made._value = text
    made._ill_typed = ill_typed
    return made
