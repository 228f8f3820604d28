"""pyoxigraph's RDF/XML parse gives rdflib's graph: same statements, same terms, same verdict.

``parse_rdfxml`` lets pyoxigraph build the graph where ``inputs/oxigraph_rdfxml.py`` can
promise rdflib's (plain and ``xsd:string`` literals told apart, language tags as written,
the namespace bindings); rdflib's parser (``parser="rdflib"``) is the reference. Checked on
every tracked RDF/XML file (each must take the fast path, or the speed-up would be lost
without a sound) and on mutated scenes and random XML from the fuzzer's strategies: both
parsers accept with equal graphs, or both refuse with the same message.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.compare import to_isomorphic

from affordnav.errors import SceneError
from affordnav.inputs import oxigraph_rdfxml, rdfxml
from test_fuzz import OWL_BYTES, byte_mutations, owl_mutations, random_xml
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
OWL_FILES = tracked(ROOT, "*.owl", recursive=True)
SETTINGS = dict(deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def outcome(data: bytes, parser: str) -> tuple[str, object]:
    try:
        graph = rdfxml.parse_rdfxml(data, "scene.owl", "file:///d/scene.owl",
                                    parser=parser)  # type: ignore[arg-type]
    except SceneError as exc:
        return "refused", str(exc)
    return "graph", (canonical(graph), sorted(graph.namespaces()),
                     sorted((p, o, o.ill_typed, o.datatype, o.language)  # blank ids differ
                            for _s, p, o in graph if isinstance(o, Literal)))


def canonical(graph: Graph) -> tuple[object, ...]:
    """The graph up to blank node names: its statements without blank nodes, its size and
    rdflib's isomorphism digest (None where rdflib cannot hash a term it parsed, such as an
    invalid IRI; the statements without blank nodes still compare)."""
    ground = frozenset(t for t in graph if not any(isinstance(x, BNode) for x in t))
    try:
        digest: object = to_isomorphic(graph).graph_digest()
    except Exception:  # noqa: BLE001 - rdflib's N3 serialisation of an invalid IRI
        digest = None
    return ground, len(graph), digest


def assert_same(data: bytes) -> None:
    fast, reference = outcome(data, "auto"), outcome(data, "rdflib")
    assert fast[0] == reference[0], (fast, reference)
    assert fast[1] == reference[1]


def test_the_file_list_is_not_empty() -> None:
    assert len(OWL_FILES) >= 20


@pytest.mark.parametrize("path", OWL_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_tracked_file_takes_the_fast_path_to_the_same_graph(path: Path) -> None:
    data = path.read_bytes()
    facts = rdfxml.screen(data, path.name)
    fast = oxigraph_rdfxml.parse(data, path.resolve().as_uri(), facts)
    assert fast is not None, facts.unmatched
    reference = rdfxml.parse_rdfxml(data, path.name, path.resolve().as_uri(), parser="rdflib")
    assert to_isomorphic(fast) == to_isomorphic(reference)
    assert sorted(fast.namespaces()) == sorted(reference.namespaces())
    # plain and xsd:string literals stay apart (an affordnav scene has both)
    assert {type(o.datatype) for o in fast.objects() if isinstance(o, Literal)} == \
        {type(o.datatype) for o in reference.objects() if isinstance(o, Literal)}


DOC = ('<?xml version="1.0"?>\n'
       '<!DOCTYPE rdf:RDF [<!ENTITY xsd "http://www.w3.org/2001/XMLSchema#">]>\n'
       '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:x="urn:x#" '
       'xmlns="urn:default#">\n<rdf:Description rdf:about="urn:a">{}</rdf:Description>\n'
       '</rdf:RDF>\n')


@pytest.mark.parametrize("body, fast_path", [
    ('<x:p rdf:datatype="&xsd;string">v</x:p><x:p>w</x:p>', True),
    ('<x:p rdf:datatype="&xsd;string">v</x:p><x:p>v</x:p>', False),  # typed and plain
    ('<x:p rdf:datatype="&xsd;string">v</x:p><x:p rdf:datatype="&xsd;string">v</x:p>', True),
    ('<x:p xml:lang="en">v</x:p><x:q xml:lang="EN-gb">v</x:q>', False),  # tag case
    ('<x:p xml:lang="en-gb" rdf:datatype="&xsd;string">v</x:p>', True),
    ('<x:p rdf:parseType="Literal"><b>v</b></x:p>', False),
    ('<x:p rdf:parseType="Resource"><x:q rdf:datatype="&xsd;string">v</x:q></x:p>', True),
    ('<x:p rdf:parseType="Collection"><rdf:Description rdf:about="urn:b"/></x:p>', True),
    ('<rdf:li rdf:datatype="&xsd;string">v</rdf:li>', False),
    ('<x:p rdf:datatype="string">v</x:p>', False),  # relative datatype
    ('<x:p rdf:datatype="&xsd;string"><![CDATA[a<b]]>&amp;c&#10;d</x:p>', False),  # ox refuses
    ('<x:p rdf:datatype="&xsd;string">a&amp;b&#10;c&lt;</x:p>', True),
    ('<x:p rdf:datatype="&xsd;integer"> 05 </x:p><x:q rdf:datatype="&xsd;boolean">yes</x:q>',
     True),
    ('<x:p rdf:ID="r" rdf:datatype="&xsd;string">v</x:p>', False),  # reified
    ('<x:p rdf:ID="r">v</x:p>', True),
    ('<x:p rdf:resource="#rel"/><x:q rdf:nodeID="b1"/><x:r x:s="plain"/>', True),
    ('<x:p rdf:datatype="&xsd;string"><x:q>nested</x:q></x:p>', False),
    ('<p rdf:datatype="&xsd;string">default namespace</p>', True),
])
def test_hand_written_documents(body: str, fast_path: bool) -> None:
    data = DOC.format(body).encode()
    facts = rdfxml.screen(data, "doc.owl")
    assert (oxigraph_rdfxml.parse(data, "file:///d/doc.owl", facts) is not None) == fast_path
    assert_same(data)


def test_a_typed_string_is_typed_and_a_plain_one_plain() -> None:
    data = DOC.format('<x:p rdf:datatype="&xsd;string">v</x:p><x:q>w</x:q>').encode()
    graph = rdfxml.parse_rdfxml(data, "doc.owl", "file:///d/doc.owl")
    p, q = URIRef("urn:x#p"), URIRef("urn:x#q")
    assert graph.value(URIRef("urn:a"), p) == Literal("v", datatype=URIRef(
        "http://www.w3.org/2001/XMLSchema#string"))
    assert graph.value(URIRef("urn:a"), q) == Literal("w")
    assert isinstance(graph, Graph)


@settings(max_examples=int(os.environ.get("AFFORDNAV_RDFXML_EXAMPLES", 300)), **SETTINGS)
@given(owl_mutations())
def test_mutated_scenes(data: bytes) -> None:
    assert_same(data)


@settings(max_examples=int(os.environ.get("AFFORDNAV_RDFXML_EXAMPLES", 200)), **SETTINGS)
@given(byte_mutations(OWL_BYTES))
def test_byte_mutated_scenes(data: bytes) -> None:
    assert_same(data)


@settings(max_examples=int(os.environ.get("AFFORDNAV_RDFXML_EXAMPLES", 300)), **SETTINGS)
@given(random_xml())
def test_random_xml(data: bytes) -> None:
    assert_same(b'<?xml version="1.0"?>\n' + data)
