"""RDF/XML parsed by pyoxigraph into exactly the rdflib graph rdflib's own parser builds.

rdflib's RDF/XML parser is pure Python (≈ 50 µs per statement: 11 s CPU for a 10 000-object
scene, measured by ``benchmarks/bench_rdfxml.py``); pyoxigraph's is Rust (≈ 4 µs, and ≈ 12 µs
more to make the rdflib terms). The two read the same documents into the same RDF 1.1
graph, but an rdflib graph keeps two distinctions RDF 1.1 does not, and pyoxigraph drops
them:

- a plain literal (``<p>v</p>``) and an ``xsd:string``-typed one (``rdf:datatype=
  "…#string"``) are different rdflib terms; pyoxigraph gives ``xsd:string`` for both;
- rdflib keeps a language tag's case as written; pyoxigraph writes it in lower case.

So the screen (:func:`affordnav.inputs.rdfxml.screen`, one expat pass that runs anyway)
feeds a :class:`Recorder`, which keeps :class:`DocumentFacts`: every ``xsd:string``-typed
property element as (predicate, text), the namespace declarations, and the first construct
whose statements this module cannot promise to be rdflib's — a language tag with upper case,
``rdf:li`` (its predicate is ``rdf:_n``), ``rdf:parseType="Literal"`` (each parser writes the
XML literal its own way), a reified typed literal, an RDF/XML syntax attribute or ``rdf:``
element where the grammar does not allow it (pyoxigraph is more lenient than rdflib there),
an IRI reference with dot segments or a base whose scheme Python's ``urljoin`` does not
resolve against (rdflib resolves with ``urljoin``, pyoxigraph by RFC 3986). :func:`parse`
makes an ``xsd:string`` literal typed exactly when its (predicate, text) was typed in the
document, and declines — returns None, and the caller parses with rdflib — whenever that
cannot be exact: a construct above, one (predicate, text) both typed and plain (pyoxigraph
then gives more such statements than the document has typed elements), or a document
pyoxigraph refuses (rdflib's parser then gives the error message, or the graph where it is
more lenient, as before). ``tests/test_rdfxml_parsers.py`` checks on every tracked RDF/XML
file and on thousands of mutated documents that the graph, its literals' datatypes and
``ill_typed`` flags, its namespace bindings and the accept/refuse verdict are rdflib's.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from urllib.parse import uses_netloc, uses_relative

import pyoxigraph as ox
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.term import Node

from affordnav.graph_index import fill
from affordnav.rdf_terms import plain_literal, string_literal, to_rdflib

__all__ = ["DocumentFacts", "Recorder", "parse"]

XSD_STRING = "http://www.w3.org/2001/XMLSchema#string"
XML_NAMESPACE = "http://www.w3.org/XML/1998/namespace"
_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
#: schemes ``urllib.parse.urljoin`` resolves relative references against
_JOINABLE = frozenset(uses_relative) & frozenset(uses_netloc)


@dataclass
class DocumentFacts:
    """What the screen saw that pyoxigraph's statements do not tell (module docstring)."""

    #: (predicate IRI, text) of each property element typed ``xsd:string``, with its count
    typed_strings: Counter[tuple[str, str]] = field(default_factory=Counter)
    #: (prefix or None, namespace) of each ``xmlns`` declaration, in document order
    namespaces: list[tuple[str | None, str]] = field(default_factory=list)
    #: why pyoxigraph's statements cannot be matched to the document's, if they cannot
    unmatched: str | None = None


def _name(local: str) -> str:
    """An ``rdf:`` name as the screen's expat spells it (``"namespace local"``)."""
    return f"{_RDF} {local}"


_RDF_ROOT = _name("RDF")
_SYNTAX = frozenset(_name(n) for n in (
    "about", "ID", "nodeID", "resource", "datatype", "parseType", "bagID", "aboutEach",
    "aboutEachPrefix", "li", "RDF", "Description"))
_ON_NODES = frozenset(_name(n) for n in ("about", "ID", "nodeID"))
_ON_PROPERTIES = frozenset(_name(n) for n in ("ID", "nodeID", "resource", "datatype",
                                              "parseType"))
_OBJECT_SYNTAX = frozenset(_name(n) for n in ("nodeID", "resource", "datatype", "parseType"))
_NODE_NAMES = frozenset(_name(n) for n in ("Description", "Statement", "List", "Bag", "Seq",
                                           "Alt", "Property"))
_PROPERTY_NAMES = frozenset(_name(n) for n in ("type", "first", "rest", "value", "subject",
                                               "predicate", "object"))
_ABOUT, _ID, _DATATYPE, _PARSE_TYPE = (_name(n) for n in ("about", "ID", "datatype",
                                                          "parseType"))
_RESOURCE = _name("resource")
_LANG, _BASE = f"{XML_NAMESPACE} lang", f"{XML_NAMESPACE} base"
_XML_PREFIX = XML_NAMESPACE + " "


_HIERARCHICAL = re.compile(r"(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://(?P<authority>[^/?#]*)"
                           r"(?P<path>[^?#]*)")


def _joinable(base: str) -> bool:
    """Whether ``urljoin`` resolves against ``base`` as RFC 3986 does: a scheme it joins
    for, an authority (``file:///`` may leave it empty), a path without empty or dot
    segments (``urljoin`` and RFC 3986 part ways on those)."""
    match = _HIERARCHICAL.match(base)
    if match is None or match["scheme"].lower() not in _JOINABLE:
        return False
    if not match["authority"] and match["scheme"].lower() != "file":
        return False
    return "//" not in match["path"] and not _dot_segments(base)


_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*:")


def _dot_segments(reference: str) -> bool:
    """Whether the path of an IRI reference has a ``.`` or ``..`` segment (RFC 3986 removes
    them, ``urljoin`` and rdflib's names do not always)."""
    if "/." not in reference and ":." not in reference and not reference.startswith("."):
        return False  # a dot segment follows a "/", the scheme's ":" or starts the path
    path = reference.split("#", 1)[0].split("?", 1)[0]
    scheme = _SCHEME.match(path)
    if scheme:
        path = path[scheme.end():]
    return any(segment in (".", "..") for segment in path.split("/"))


@lru_cache(maxsize=65536)  # the same IRIs recur throughout a scene
def _unlike_rfc(reference: str) -> bool:
    """Whether ``urljoin`` may resolve ``reference`` unlike RFC 3986: dot segments, or a
    relative reference with an empty segment (``urljoin`` drops those, RFC 3986 keeps them)."""
    if _dot_segments(reference):
        return True
    return _SCHEME.match(reference) is None and "//" in reference.split("#", 1)[0]


class Recorder:
    """Collects :class:`DocumentFacts` from the screen's expat events (names expanded as
    ``"namespace local"``)."""

    def __init__(self) -> None:
        self.facts = DocumentFacts()
        self._children: list[str] = []  # per open element: what its children are
        self._typed: str | None = None  # predicate of the open xsd:string element
        self._text: list[str] = []

    def unmatched(self, reason: str) -> None:
        if self.facts.unmatched is None:
            self.facts.unmatched = reason

    def namespace(self, prefix: str | None, uri: str | None) -> None:
        self.facts.namespaces.append((prefix, uri or ""))
        if uri and (":" not in uri or _dot_segments(uri)):
            self.unmatched("a relative namespace name, or one with dot segments")

    def start(self, name: str, attributes: Sequence[str], values: Sequence[str]) -> None:
        children = self._children
        if self.facts.unmatched is not None:
            children.append("")
            return
        if self._typed is not None:
            self.unmatched("an element inside an xsd:string literal")
        syntax: list[str] = []
        datatype = parse_type = None
        properties = False
        for attr, value in zip(attributes, values, strict=True):
            if attr in _SYNTAX:
                syntax.append(attr)
                if attr == _DATATYPE:
                    datatype = value
                elif attr == _PARSE_TYPE:
                    parse_type = value
                elif (attr == _ABOUT or attr == _RESOURCE) and _unlike_rfc(value):
                    self.unmatched("an IRI reference urljoin resolves unlike RFC 3986")
            elif attr.startswith(_XML_PREFIX):
                if attr == _LANG and value != value.lower():
                    self.unmatched("a language tag with upper case")
                elif attr == _BASE and not (_joinable(value) if ":" in value else
                                            not _unlike_rfc(value)):
                    self.unmatched("an xml:base urljoin does not resolve as RFC 3986 does")
            else:
                properties = True
        expected = children[-1] if children else "root"
        if expected == "root" and name == _RDF_ROOT:
            if syntax or properties:
                self.unmatched("attributes on rdf:RDF")
            children.append("node")
        elif expected == "root" or expected == "node":
            if name.startswith(_RDF) and name not in _NODE_NAMES:
                self.unmatched("an rdf: name as a node element")
            if len(syntax) > 1 or (syntax and syntax[0] not in _ON_NODES):
                self.unmatched("RDF/XML syntax attributes the grammar does not allow here")
            children.append("property")
        else:
            self._property_element(name, syntax, datatype, parse_type, properties)

    def _property_element(self, name: str, syntax: list[str], datatype: str | None,
                          parse_type: str | None, properties: bool) -> None:
        if name.startswith(_RDF) and name not in _PROPERTY_NAMES and \
                not name[len(_RDF) + 1:].lstrip("_").isdigit():
            self.unmatched("an rdf: name as a property element")
        if syntax and (sum(1 for a in syntax if a in _OBJECT_SYNTAX) > 1
                       or any(a not in _ON_PROPERTIES for a in syntax)):
            self.unmatched("RDF/XML syntax attributes the grammar does not allow here")
        if parse_type is not None and parse_type not in ("Resource", "Collection"):
            self.unmatched("an XML literal (rdf:parseType)")
        self._children.append("property" if parse_type == "Resource" else "node")
        if datatype is None:
            return
        if ":" not in datatype or _dot_segments(datatype):
            self.unmatched("a relative rdf:datatype, or one with dot segments")
        elif datatype == XSD_STRING:
            if _ID in syntax:
                self.unmatched("a reified xsd:string literal")
            if properties:
                self.unmatched("property attributes on a typed literal")
            namespace, _, local = name.partition(" ")
            self._typed = namespace + local
            self._text = []

    def end(self) -> None:
        if self._children:
            self._children.pop()
        if self._typed is not None:
            self.facts.typed_strings[(self._typed, "".join(self._text))] += 1
            self._typed = None

    def text(self, chunk: str) -> None:
        if self._typed is not None:
            self._text.append(chunk)


def parse(data: bytes, base: str | None, facts: DocumentFacts) -> Graph | None:
    """The graph rdflib's RDF/XML parser would build from ``data``, or None where this
    parser cannot promise that (module docstring); ``data`` was screened into ``facts``."""
    if facts.unmatched is not None or base is None or not _joinable(base):
        return None
    graph = Graph(store="SimpleMemory")
    # rdflib's handler binds the XML namespace first (expatreader's workaround), then each
    # declaration as the parser meets it, never overriding an existing binding
    graph.bind("xml", XML_NAMESPACE, override=False)
    for prefix, namespace in facts.namespaces:
        graph.bind(prefix, namespace or "", override=False)
    typed = facts.typed_strings
    seen: Counter[tuple[str, str]] = Counter()
    # terms recur (classes, properties, cells, booleans): each made once; an xsd:string
    # literal is keyed with its predicate, which decides whether it was typed
    terms: dict[object, URIRef | BNode | Literal] = {}
    strings: dict[tuple[str, str], Literal] = {}
    get, literal = terms.get, ox.Literal

    def statements() -> Iterator[tuple[Node, Node, Node]]:
        for quad in ox.parse(data, format=ox.RdfFormat.RDF_XML, base_iri=base):
            s, p, o = quad.subject, quad.predicate, quad.object
            subject = get(s)
            if subject is None:
                subject = terms[s] = to_rdflib(s)  # type: ignore[assignment]
            predicate = get(p)
            if predicate is None:
                predicate = terms[p] = to_rdflib(p)  # type: ignore[assignment]
            if type(o) is literal and o.datatype == _OX_XSD_STRING and not o.language:
                key = (p.value, o.value)
                obj: URIRef | BNode | Literal | None = strings.get(key)
                if obj is None:
                    obj = strings[key] = (string_literal(o.value) if key in typed
                                          else plain_literal(o.value))
                if key in typed:
                    seen[key] += 1
            else:
                obj = get(o)
                if obj is None:
                    obj = terms[o] = to_rdflib(o)  # type: ignore[assignment]
            yield subject, predicate, obj  # type: ignore[misc]

    try:
        fill(graph, statements())  # straight into the store's indexes (graph_index.py)
    except (SyntaxError, ValueError):
        return None
    if seen != typed:  # a typed (predicate, text) also occurs plain, or is not a statement
        return None
    return graph


_OX_XSD_STRING = ox.NamedNode(XSD_STRING)
