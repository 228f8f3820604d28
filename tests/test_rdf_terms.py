"""The quickly built rdflib terms (``affordnav.rdf_terms``) are rdflib's own, on any text."""

from __future__ import annotations

from urllib.parse import quote

import pyoxigraph as ox
from hypothesis import given
from hypothesis import strategies as st
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import XSD

from affordnav.rdf_terms import iri, plain_literal, string_literal, to_rdflib

# any code point, lone surrogates included (rdflib keeps them as they are)
TEXT = st.text(st.characters(exclude_categories=()))


def _same_term(mine: object, reference: object) -> None:
    assert type(mine) is type(reference)
    assert str(mine) == str(reference)
    for slot in ("_language", "_datatype", "_value", "_ill_typed"):
        assert getattr(mine, slot, None) == getattr(reference, slot, None), slot
        assert type(getattr(mine, slot, None)) is type(getattr(reference, slot, None)), slot
    assert mine == reference and hash(mine) == hash(reference)
    assert mine.n3() == reference.n3()  # type: ignore[attr-defined]


@given(TEXT)
def test_plain_and_string_literals_are_rdflibs(text: str) -> None:
    _same_term(plain_literal(text), Literal(text))
    _same_term(string_literal(text), Literal(text, datatype=XSD.string))
    assert plain_literal(text) != string_literal(text)  # two different RDF terms


@given(st.text().map(lambda t: "https://w3id.org/affordnav/scene/" + quote(t, safe="")))
def test_an_iri_is_rdflibs(text: str) -> None:
    """For the valid IRIs it is given (names percent-encoded, or read by pyoxigraph)."""
    _same_term(iri(text), URIRef(text))


@given(TEXT)
def test_a_graph_finds_the_quick_terms_under_rdflibs(text: str) -> None:
    g = Graph()
    s = URIRef("urn:s")
    g.add((s, URIRef("urn:plain"), plain_literal(text)))
    g.add((s, URIRef("urn:typed"), string_literal(text)))
    assert (s, URIRef("urn:plain"), Literal(text)) in g
    assert (s, URIRef("urn:typed"), Literal(text, datatype=XSD.string)) in g
    assert (s, URIRef("urn:plain"), Literal(text, datatype=XSD.string)) not in g


def test_pyoxigraph_strings_come_back_typed() -> None:
    term = to_rdflib(ox.Literal("a b"))
    _same_term(term, Literal("a b", datatype=XSD.string))
    _same_term(to_rdflib(ox.NamedNode("http://example.org/x")), URIRef("http://example.org/x"))
    _same_term(to_rdflib(ox.Literal("7", datatype=ox.NamedNode(str(XSD.integer)))),
               Literal("7", datatype=XSD.integer))
