"""RDF/XML parsed defensively: screened by expat before a parser sees a byte, errors in one line.

Nothing is fetched: external entities and DTDs are refused, ``owl:imports`` are not followed.
The screen (:func:`screen`) gives the whole document to expat in one call (linear in its
size: no handler keeps any data) and refuses, before rdflib builds anything:

- DTD tricks: external entities or DTDs, parameter entities, entities that refer to other
  entities (billion laughs), entities longer than MAX_ENTITY_CHARS (Protégé's namespace
  abbreviations stay allowed);
- oversized structure: nesting deeper than MAX_DEPTH, a start tag of more than MAX_TAG_CHARS
  characters (expat 2.5 under rdflib's 64 KiB feeding rescans an unfinished tag from its
  start, so a 50 MiB attribute takes minutes), more than MAX_STATEMENTS elements and property
  attributes (each can be an RDF statement, and a statement is what costs rdflib's memory:
  ≈ 2 KiB each), a text node of more than MAX_LITERAL_CHARS characters, an integer literal of
  more than MAX_INTEGER_CHARS characters (Python refuses to convert 4 300 digits and more)
  or outside MIN_INTEGER..MAX_INTEGER (pyoxigraph's 64 bits: the native SHACL engine would
  see an ill-typed literal, so a shape comparing it would pass it silently), a number
  literal (xsd:integer and its derived types, xsd:decimal, xsd:double, xsd:float) that Python
  reads as a number but XSD does not (``1_000``, Arabic-Indic digits, ``inf``): rdflib, and so
  both SHACL engines and the planner, took ``"0.5_0"^^xsd:double`` for 0.5, where OWL
  reasoners (Protégé's) and pyoxigraph see an ill-typed literal, and more than
  MAX_NAMESPACES distinct namespace declarations (rdflib's binding of each is linear in
  those before it);
- encodings the parser cannot read (a multi-byte codec named in the XML declaration).

What a file that is not RDF/XML holds instead (JSON, Turtle) is told from a bounded prefix.

rdflib's RDF/XML handler joins a literal's text with ``data += chunk``, and expat hands text
over line by line (and at every character reference), so a literal of n lines cost O(n²):
800 000 lines took 200 s. The parser here is rdflib's with expat's text buffering switched
on (``buffer_text``, 1 MiB), which hands the handler a few large chunks instead: linear.
Where pyoxigraph's parser (Rust) can build the very same graph, it does
(:mod:`affordnav.inputs.oxigraph_rdfxml`, with what the screen saw); rdflib's parser is the
fallback and the reference.
"""

from __future__ import annotations

import json
import re
import xml.parsers.expat
from collections.abc import Callable
from decimal import Decimal
from functools import lru_cache
from typing import Any, Literal
from xml.sax import SAXParseException

from rdflib import Graph
from rdflib import plugin as rdflib_plugin
from rdflib.parser import InputSource, Parser
from rdflib.plugins.parsers.rdfxml import RDFXMLParser, create_parser

from affordnav.errors import SceneError
from affordnav.inputs import oxigraph_rdfxml
from affordnav.inputs.oxigraph_rdfxml import DocumentFacts

#: an internal DTD entity may abbreviate a namespace (Protégé does so), nothing longer
MAX_ENTITY_CHARS = 512
#: element nesting (a scene is ~4 deep)
MAX_DEPTH = 256
#: characters of one start tag, name and attributes
MAX_TAG_CHARS = 1024 * 1024
#: elements plus property attributes: an upper bound on the RDF statements of the document
#: (a scene has ≈ 21 per object: ≈ 35 000 objects; keeps peak memory under 2 GiB)
MAX_STATEMENTS = 750_000
#: characters of one text node: room for the an:occupancyRows of the largest map
#: (4 000 000 cells plus one newline per row)
MAX_LITERAL_CHARS = 8_000_000
#: characters of an xsd:integer literal (and its derived types): 64-bit values need 20
MAX_INTEGER_CHARS = 32
#: the values an xsd:integer literal may have: pyoxigraph (the native SHACL engine's SPARQL)
#: holds an integer in 64 bits and treats a larger one as ill-typed, so a filter on it is
#: silently false (a cell at column 2^63 passed the native engine and failed pyshacl)
MIN_INTEGER = -(2**63)
MAX_INTEGER = 2**63 - 1
#: distinct (prefix, namespace) declarations: rdflib binds each into a trie whose top level
#: it scans per binding, so n namespaces cost n² (32 000 took 107 s); a scene declares ≈ 10
MAX_NAMESPACES = 1024
#: bytes of a non-XML file looked at to tell what it holds
SNIFF_BYTES = 64 * 1024

_RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
#: the root element of an OWL/XML document (as expat names it)
_OWL_XML_ROOT = "http://www.w3.org/2002/07/owl# Ontology"
_XML = "http://www.w3.org/XML/1998/namespace"
_XSD = "http://www.w3.org/2001/XMLSchema#"
#: attributes of the RDF/XML syntax itself: they make no statement of their own
_SYNTAX_ATTRIBUTES = frozenset(
    f"{_RDF} {name}" for name in
    ("about", "resource", "datatype", "nodeID", "ID", "parseType", "bagID", "aboutEach",
     "aboutEachPrefix")
)
_DATATYPE = f"{_RDF} datatype"
_INTEGER_TYPES = frozenset(
    _XSD + name for name in
    ("integer", "int", "long", "short", "byte", "nonNegativeInteger", "positiveInteger",
     "nonPositiveInteger", "negativeInteger", "unsignedLong", "unsignedInt", "unsignedShort",
     "unsignedByte")
)
#: the number datatypes whose text is checked against XSD's lexical space (the kind, or the
#: integer family)
_NUMBER_TYPES = {
    **{t: "integer" for t in _INTEGER_TYPES},
    _XSD + "decimal": "decimal", _XSD + "double": "double", _XSD + "float": "float",
}
_WHITESPACE = b"\xef\xbb\xbf \t\r\n"


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def screen(data: bytes, source: str) -> DocumentFacts:
    """Refuse DTD tricks and oversized structure (module docstring) before anything parses;
    what the pass saw that pyoxigraph's parser needs (``oxigraph_rdfxml.DocumentFacts``)."""
    recorder = oxigraph_rdfxml.Recorder()
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.namespace_prefixes = True  # names are "namespace local prefix"
    parser.SetParamEntityParsing(xml.parsers.expat.XML_PARAM_ENTITY_PARSING_NEVER)
    parser.ordered_attributes = True
    parser.buffer_text = True
    parser.buffer_size = 1 << 20
    depth = 0
    statements = 0
    text_chars = 0
    number: str | None = None  # the current element's number datatype (_NUMBER_TYPES)
    integer_chars = 0
    number_text: list[str] = []  # its text so far (at most MAX_INTEGER_CHARS non-blanks of
    number_chars = 0  # an integer; of another number the first _NUMBER_PROBE_CHARS)

    def refuse(reason: str) -> None:
        raise SceneError(source, f"refused: {reason}")

    def doctype(name: str, system_id: str | None, public_id: str | None, _subset: int) -> None:
        if system_id or public_id:
            refuse(f"the DOCTYPE loads an external DTD ({system_id or public_id}); affordnav "
                   "loads none")

    def entity(
        name: str,
        is_parameter: int,
        value: str | None,
        _base: str | None,
        system_id: str | None,
        public_id: str | None,
        notation: str | None,
    ) -> None:
        if is_parameter:
            refuse(f"the DOCTYPE declares a parameter entity %{name}; affordnav allows none")
        if value is None or system_id or public_id or notation:
            refuse(f"the DOCTYPE declares an external entity &{name}; (XXE); affordnav "
                   "allows none")
        assert value is not None  # external entities were refused above
        if "&" in value or "%" in value or "<" in value:
            refuse(f"the entity &{name}; refers to other entities (entity expansion attack)")
        if len(value) > MAX_ENTITY_CHARS:
            refuse(
                f"the entity &{name}; is {len(value)} characters long (at most {MAX_ENTITY_CHARS})"
            )

    def start(name: str, attributes: list[str]) -> None:
        nonlocal depth, statements, text_chars, number, integer_chars, number_chars
        number_text.clear()
        depth += 1
        if depth > MAX_DEPTH:
            refuse(f"elements are nested more than {MAX_DEPTH} deep (line "
                   f"{parser.CurrentLineNumber}); a scene is a flat list of individuals")
        # an expanded name is never shorter than the written one: the exact length only
        # when this upper bound could exceed the limit
        if len(name) + sum(map(len, attributes)) > MAX_TAG_CHARS:
            size = _written_len(name) + sum(
                _written_len(a) if i % 2 == 0 else len(a) for i, a in enumerate(attributes)
            )
            if size > MAX_TAG_CHARS:
                refuse(f"the start tag <{_qname(name)[:40]}> at line "
                       f"{parser.CurrentLineNumber} is {size} characters long (at most "
                       f"{MAX_TAG_CHARS})")
        names = [_expanded(a) for a in attributes[0::2]]
        if depth == 1 and _expanded(name) == _OWL_XML_ROOT and not any(
                n.startswith(_RDF) for n in names):
            # OWL/XML (Protégé's "OWL/XML Syntax"): its root is owl:Ontology with OWL/XML's
            # own attributes; read as RDF/XML it fails deep inside, or parses into nonsense
            raise SceneError(source, wrong_format("OWL/XML"))
        statements += 1 + sum(map(_makes_statement, names))
        if statements > MAX_STATEMENTS:
            refuse(f"more than {MAX_STATEMENTS} XML elements and property attributes, each an "
                   "RDF statement (the limit of a scene file)")
        text_chars = integer_chars = number_chars = 0
        number = None
        if _DATATYPE in names:
            datatype = attributes[2 * names.index(_DATATYPE) + 1]
            number = _NUMBER_TYPES.get(datatype)
        recorder.start(_expanded(name), names, attributes[1::2])

    def end(_name: str) -> None:
        nonlocal depth, text_chars, number, integer_chars, number_chars
        if number is not None and number_chars <= _NUMBER_PROBE_CHARS:
            _check_number(number, "".join(number_text), parser.CurrentLineNumber, refuse)
        number_text.clear()
        depth -= 1
        recorder.end()
        text_chars = integer_chars = number_chars = 0
        number = None

    def text(chunk: str) -> None:
        nonlocal text_chars, integer_chars, number_chars
        text_chars += len(chunk)
        if text_chars > MAX_LITERAL_CHARS:
            refuse(f"a text node at line {parser.CurrentLineNumber} is longer than "
                   f"{MAX_LITERAL_CHARS} characters (the limit of one literal)")
        recorder.text(chunk)
        if number == "integer":
            integer_chars += len(chunk) - sum(chunk.count(c) for c in " \t\r\n")
            if integer_chars > MAX_INTEGER_CHARS:
                refuse(f"the integer literal at line {parser.CurrentLineNumber} has "
                       f"{integer_chars} digits (at most {MAX_INTEGER_CHARS})")
        if number is not None:
            number_chars += len(chunk)
            if number_chars <= _NUMBER_PROBE_CHARS:
                number_text.append(chunk)

    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = text
    declared: set[tuple[str | None, str | None]] = set()

    def namespace(prefix: str | None, uri: str | None) -> None:
        if (prefix, uri) not in declared:
            declared.add((prefix, uri))
            if len(declared) > MAX_NAMESPACES:
                refuse(f"more than {MAX_NAMESPACES} distinct XML namespace declarations (line "
                       f"{parser.CurrentLineNumber}); a scene needs about ten")
        recorder.namespace(prefix, uri)

    parser.StartNamespaceDeclHandler = namespace
    try:
        parser.Parse(data, True)
    except LookupError as exc:  # <?xml encoding="..."?> names no codec Python knows
        refuse(f"the XML declaration names an unknown encoding ({_one_line(exc)})")
    except (ValueError, UnicodeError) as exc:  # a codec expat cannot use (multi-byte, idna)
        if not isinstance(exc, UnicodeError) and "encoding" not in str(exc):
            raise
        refuse(f"the XML declaration names the encoding {_declared_encoding(data)!r}, which "
               f"the XML parser cannot read ({_one_line(exc)[:120]}); save the file as UTF-8")
    except xml.parsers.expat.ExpatError as exc:
        if "amplification" in str(exc):  # expat's own billion-laughs guard
            refuse(f"entity expansion attack ({_one_line(exc)})")
        recorder.unmatched("not well-formed")  # rdflib's parse says where and why
    return recorder.facts


_BLANK = "[ \t\r\n]*"  # XSD collapses these around a number, and no other character
_DECIMAL = r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)"
#: XSD 1.1's lexical spaces, whitespace collapsed (xsd:float as xsd:double)
_LEXICAL = {
    "integer": re.compile(f"{_BLANK}[+-]?[0-9]+{_BLANK}"),
    "decimal": re.compile(f"{_BLANK}{_DECIMAL}{_BLANK}"),
    "double": re.compile(f"{_BLANK}({_DECIMAL}([eE][+-]?[0-9]+)?|[+-]?INF|NaN){_BLANK}"),
}
_LEXICAL["float"] = _LEXICAL["double"]
#: how Python (and so rdflib) reads each kind
_PYTHON_READS: dict[str, Callable[[str], object]] = {
    "integer": int, "decimal": Decimal, "double": float, "float": float}
#: characters of a number literal that are read to tell an XSD form from what only Python
#: reads: the forms Python alone takes (``1_000``, other scripts' digits, ``infinity``) are
#: short, and a longer text that is no XSD number is ill-typed to rdflib too
_NUMBER_PROBE_CHARS = 64


def _check_number(kind: str, text: str, line: int, refuse: Callable[[str], None]) -> None:
    """Refuse a number literal that Python reads but XSD does not, and an integer outside
    MIN_INTEGER..MAX_INTEGER; text that neither reads (``abc``) is ill-typed to rdflib
    too, and so the shapes' to report."""
    if _LEXICAL[kind].fullmatch(text):
        if kind == "integer" and not MIN_INTEGER <= int(text) <= MAX_INTEGER:
            refuse(f"the integer literal {text.strip()} at line {line} is outside the 64-bit "
                   f"range {MIN_INTEGER}..{MAX_INTEGER} that every scene value fits in")
        return
    try:
        value = _PYTHON_READS[kind](text.strip(" \t\r\n"))
    except (ValueError, ArithmeticError):
        return
    refuse(f"the xsd:{kind} literal {text.strip()!r} at line {line} is not written as XSD "
           f"writes numbers (ASCII digits, an optional sign{_XSD_EXTRAS[kind]}); rdflib would "
           f"read it as {value}, an OWL reasoner and pyoxigraph as ill-typed")


_XSD_EXTRAS = {"integer": "", "decimal": ", a point",
               "double": ", a point, an exponent; INF, -INF, NaN",
               "float": ", a point, an exponent; INF, -INF, NaN"}


@lru_cache(maxsize=4096)  # a document uses few distinct names, each many times
def _makes_statement(attribute: str) -> bool:
    """Whether an (expanded) attribute name is a property attribute: one RDF statement."""
    return attribute not in _SYNTAX_ATTRIBUTES and not attribute.startswith(_XML)


@lru_cache(maxsize=4096)
def _expanded(name: str) -> str:
    """``"namespace local"`` of an expat name that may end in its prefix."""
    parts = name.split(" ")
    return " ".join(parts[:2]) if len(parts) == 3 else name


def _written_len(name: str) -> int:
    """The length of a name as written (``prefix:local``), not as expat expands it."""
    parts = name.split(" ")
    if len(parts) == 3:
        return len(parts[2]) + 1 + len(parts[1])
    return len(parts[-1])


def _qname(name: str) -> str:
    """The name as written (``owl:Ontology``) from expat's ``"namespace local prefix"``."""
    parts = name.split(" ")
    if len(parts) == 3:
        return f"{parts[2]}:{parts[1]}"
    return parts[-1]


_ENCODING = re.compile(rb"""^\s*<\?xml[^>]*?encoding\s*=\s*["']([^"']{1,60})["']""")


def _declared_encoding(data: bytes) -> str:
    match = _ENCODING.match(data.lstrip(b"\xef\xbb\xbf")[:512])
    return match.group(1).decode("ascii", "replace") if match else "?"


def sniff_other_format(data: bytes) -> str | None:
    """What a file that is not RDF/XML holds instead, if recognisable ("JSON", "Turtle",
    "OWL Functional Syntax", "Manchester OWL Syntax").

    Only the first SNIFF_BYTES are looked at, so a large file costs no more than a small one.
    """
    head = data[:SNIFF_BYTES]
    stripped = head.lstrip(_WHITESPACE)
    if stripped[:1] in (b"{", b"["):
        if len(data) <= SNIFF_BYTES:
            try:
                json.loads(data.decode("utf-8-sig"))
            except ValueError:
                pass
            else:
                return "JSON"
        elif re.match(rb'\{\s*"', stripped):  # an object with a string key: not XML, JSON
            return "JSON"
    text = head.decode("utf-8-sig", errors="replace")
    start = _strip_comments(text)
    if _FUNCTIONAL_START.match(start):
        return "OWL Functional Syntax"
    if _MANCHESTER_START.match(start):
        return "Manchester OWL Syntax"
    if _TURTLE_START.match(start):
        return "Turtle"
    # a prefix cut after its last complete statement: bounded, and parses if it is Turtle
    cut = text.rfind(" .\n")
    if cut < 0:
        return None
    try:
        probe = Graph()
        probe.parse(data=text[: cut + 3], format="turtle")
    except Exception:  # noqa: BLE001 - any failure just means "not Turtle"
        return None
    return "Turtle" if len(probe) else None


_TURTLE_START = re.compile(r"\s*(@prefix|@base|PREFIX\s|BASE\s)", re.IGNORECASE)
#: the first statement of the OWL API's (and Protégé's) other syntaxes: ``Prefix(:=<...>)``
#: and ``Ontology(<...>`` in the functional syntax, ``Prefix: : <...>`` and
#: ``Ontology: <...>`` in the Manchester syntax (case matters in both)
_FUNCTIONAL_START = re.compile(r"\s*(Prefix|Ontology)\s*\(")
_MANCHESTER_START = re.compile(r"\s*(Prefix|Ontology)\s*:")


def _strip_comments(text: str) -> str:
    """``text`` without leading blank and ``#`` comment lines."""
    lines = text.splitlines()
    i = 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        i += 1
    return "\n".join(lines[i:])


class BufferedRDFXMLParser(RDFXMLParser):
    """rdflib's RDF/XML parser with expat's text buffering on (module docstring)."""

    def parse(self, source: InputSource, sink: Graph, **args: Any) -> None:
        reader = create_parser(source, sink)
        reset = reader.reset  # type: ignore[attr-defined]

        def buffered_reset() -> None:
            reset()
            expat = reader._parser  # type: ignore[attr-defined]  # created by reset()
            expat.buffer_text = True
            expat.buffer_size = 1 << 20

        reader.reset = buffered_reset  # type: ignore[attr-defined]
        _memoize_absolutize(reader.getContentHandler())
        self._parser = reader
        reader.parse(source)


def _memoize_absolutize(handler: Any) -> None:
    """Resolve each (base, IRI reference) pair once.

    rdflib's handler calls ``urljoin`` for every ``rdf:about``, ``rdf:resource``,
    ``rdf:datatype`` and property name, and a scene names the same few hundred classes,
    properties and cells again and again: ``urljoin`` was ≈ 30 % of the parse. The result
    is a pure function of the pair, so a dictionary of the pairs seen (no larger than the
    graph's own terms) gives the same IRIs."""
    plain = handler.absolutize
    memo: dict[tuple[str | None, str], Any] = {}

    def absolutize(uri: str) -> Any:
        key = (handler.current.base, uri)
        found = memo.get(key)
        if found is None:
            found = memo[key] = plain(uri)
        return found

    handler.absolutize = absolutize


#: the rdflib format name of :class:`BufferedRDFXMLParser`
BUFFERED_XML = "affordnav-rdfxml"
rdflib_plugin.register(BUFFERED_XML, Parser, __name__, "BufferedRDFXMLParser")


def parse_rdfxml(data: bytes, source: str, base: str | None = None, *,
                 parser: Literal["auto", "rdflib"] = "auto") -> Graph:
    """Parse RDF/XML bytes into a Graph; every failure is a one-line SceneError.

    The graph is rdflib's parser's; ``"auto"`` lets pyoxigraph build it where it can promise
    exactly that graph (:mod:`affordnav.inputs.oxigraph_rdfxml`, ≈ 3× faster), ``"rdflib"``
    always parses with rdflib (the reference the tests compare with)."""
    if not data.strip():
        raise SceneError(source, "the file is empty; an RDF/XML scene was expected")
    facts = screen(data, source)
    if parser == "auto":
        fast = oxigraph_rdfxml.parse(data, base, facts)
        if fast is not None:
            return fast
    graph = Graph(store="SimpleMemory")
    try:
        graph.parse(data=data, format=BUFFERED_XML, publicID=base)
    except SAXParseException as exc:
        other = sniff_other_format(data)
        if other:
            raise SceneError(source, _wrong_format(other)) from None
        msg = exc.getMessage()
        where = f"line {exc.getLineNumber()}, column {exc.getColumnNumber()}"
        if msg in ("no element found", "unclosed token", "unclosed CDATA section"):
            last_line = data.count(b"\n") + 1
            if (exc.getLineNumber() or 0) >= last_line - 1:
                raise SceneError(source, f"the XML is truncated ({msg} at {where})") from None
        if not data.lstrip(_WHITESPACE).startswith(b"<"):
            raise SceneError(
                source, f"not XML, so not an RDF/XML scene ({msg} at {where})"
            ) from None
        raise SceneError(source, f"malformed XML: {msg} at {where}") from None
    except Exception as exc:  # noqa: BLE001 - rdflib raises many types for non-RDF XML
        other = sniff_other_format(data)
        if other:
            raise SceneError(source, _wrong_format(other)) from None
        if not data.lstrip(_WHITESPACE).startswith(b"<"):
            raise SceneError(
                source, f"not XML, so not an RDF/XML scene ({_one_line(exc)[:200]})"
            ) from None
        raise SceneError(source, f"XML but not RDF/XML: {_one_line(exc)[:200]}") from None
    return graph


def _wrong_format(kind: str) -> str:
    return wrong_format(kind)


def wrong_format(kind: str, what: str = "scene") -> str:
    """The reason a file holding ``kind`` (:func:`sniff_other_format`, or ``"OWL/XML"``) is
    refused; ``what`` the file is read as (``"scene"``, ``"TBox"``)."""
    if kind == "JSON" and what == "scene":
        return "holds JSON, not RDF/XML; name it .json to read it as the JSON scene format"
    named = " (JSON-LD?)" if kind == "JSON" else ""
    owl = "" if kind == "OWL/XML" else ", though it is named like an OWL file"
    if what != "scene":
        owl = f"; affordnav reads a {what} only in RDF/XML"
    return (
        f"holds {kind}{named}, not RDF/XML{owl}; "
        "save it as RDF/XML (Protégé: File > Save as > RDF/XML Syntax)"
    )
