"""How SHACL Core compares and renders RDF terms, as the reference (pyshacl 0.40) does.

Both engines must agree term by term, so the fiddly rules live in one place:

- ``has_datatype``: ``sh:datatype`` — the literal's datatype IRI matches and, for the XSD
  types rdflib parses, the literal is well-typed (``"yes"^^xsd:boolean`` is not) and its
  Python value has the expected type;
- ``compare``: the value-range and ``sh:lessThan`` comparisons, through rdflib's literal
  ordering (``Literal.eq``, ``>``), which raises ``TypeError`` for incomparable values (and
  ``decimal.InvalidOperation`` for a NaN against a decimal);
- ``string_value``: the string ``sh:pattern`` and the length constraints test;
- ``Renderer``: pyshacl's ``stringify_node``, used in the default messages of shapes that
  have no ``sh:message`` (``Less than 1 values on <x>->ex:p``), with the namespace bindings
  pyshacl sees.
"""

from __future__ import annotations

import datetime
from collections.abc import Callable, Iterable, Sequence
from decimal import Decimal

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD, NamespaceManager
from rdflib.term import Node

_XSD_STRING, _LANG_STRING = str(XSD.string), str(RDF.langString)
_RDFS_LITERAL, _RDFS_DATATYPE = str(RDFS.Literal), str(RDFS.Datatype)
#: by the datatype IRI as a plain string: lookups compare in C, not through rdflib's __eq__
_DATATYPE_VALUE: dict[str, type | tuple[type, ...]] = {
    _XSD_STRING: (str, bytes),
    _LANG_STRING: (str, bytes),
    str(XSD.integer): int,
    str(XSD.float): float,
    str(XSD.decimal): Decimal,
    str(XSD.boolean): bool,
    str(XSD.date): datetime.date,
    str(XSD.time): datetime.time,
    str(XSD.dateTime): datetime.datetime,
}
_plain = str.__str__


def _value_fits(literal: Literal, datatype: str) -> bool:
    kind = _DATATYPE_VALUE.get(datatype)
    return kind is None or isinstance(literal.value, kind)


def has_datatype(v: Node, datatype: Node) -> bool:
    """Whether ``v`` satisfies ``sh:datatype datatype`` (pyshacl's rules)."""
    if not isinstance(v, Literal):
        return False
    rule = _plain(datatype)
    dt = v.datatype
    if dt is not None and _plain(dt) == rule:
        if getattr(v, "ill_typed", None) is True:
            return False
        return _value_fits(v, rule)
    if rule == _RDFS_LITERAL:
        return True
    if rule == _RDFS_DATATYPE and dt:
        return True
    if dt is None and v.language is None and rule == _XSD_STRING:
        return _value_fits(v, rule)
    if rule == _LANG_STRING and v.language:
        return _value_fits(v, rule)
    return False


_FORCE_VALUE_COMPARE = (datetime.datetime, datetime.time)


def compare(a: Literal, b: Literal) -> int:
    """-1, 0 or 1 for literals ``a`` and ``b`` (``TypeError``/``NotImplementedError`` if they
    cannot be compared), as pyshacl's ``compare_literal``."""
    if a.eq(b):
        return 0
    if a.value.__class__ in _FORCE_VALUE_COMPARE:
        if a.value == b.value:
            return 0
        if a.value > b.value:
            return 1
    elif a > b:
        return 1
    return -1


def in_range(v: Node, bound: Literal, accept: Callable[[int], bool]) -> bool:
    """A value-range constraint: ``accept(compare(v, bound))`` for comparable literals."""
    if not isinstance(v, Literal):
        return False
    if isinstance(bound.value, str) != isinstance(v.value, str):
        return False
    try:
        return accept(compare(v, bound))
    except (TypeError, NotImplementedError, ArithmeticError):
        # ArithmeticError: a NaN against an xsd:decimal (decimal.InvalidOperation), which
        # no order holds for: a violation, as SHACL says of values that cannot be compared
        return False


def string_value(v: Node) -> str:
    """The string ``sh:pattern``, ``sh:minLength`` and ``sh:maxLength`` look at."""
    if isinstance(v, Literal) and v.value is not None:
        dt = v.datatype
        if dt is None or _plain(dt) in (_LANG_STRING, _XSD_STRING):
            return str(v.value)
    return str(v)


# -- rendering, for default messages ------------------------------------------------------


def _manager(bindings: Iterable[tuple[str, str]]) -> NamespaceManager:
    """A namespace manager holding exactly ``bindings`` (unique prefixes and namespaces)."""
    manager = NamespaceManager(Graph(bind_namespaces="none"), bind_namespaces="none")
    for prefix, namespace in bindings:
        manager.bind(prefix, URIRef(namespace), override=True, replace=True)
    return manager


def _final(manager: NamespaceManager) -> list[tuple[str, str]]:
    manager.bind("sh", SH, override=False, replace=False)  # as stringify_node does
    return [(p, str(n)) for p, n in manager.namespaces()]


def data_bindings(ontology: Graph) -> list[tuple[str, str]]:
    """The prefixes of the data graph pyshacl renders with: a fresh rdflib ``Graph``'s, plus
    the ontology's prefixes not bound yet (``inoculate`` binds them)."""
    manager = Graph().namespace_manager
    have = {p for p, _ in manager.namespaces()}
    for prefix, namespace in ontology.namespace_manager.namespaces():
        if prefix not in have:
            manager.bind(prefix, namespace)
    return _final(manager)


def graph_bindings(graph: Graph) -> list[tuple[str, str]]:
    """The prefixes pyshacl renders shapes-graph terms with."""
    manager = NamespaceManager(Graph(bind_namespaces="none"), bind_namespaces="none")
    for prefix, namespace in graph.namespace_manager.namespaces():
        manager.bind(prefix, namespace, override=True, replace=True)
    return _final(manager)


class Renderer:
    """pyshacl's ``stringify_node`` over one graph (the data or the shapes).

    ``about(node)`` gives a blank node's ``(predicate, object)`` statements and ``items``
    an RDF list's members, so the renderer works on any graph access.
    """

    def __init__(
        self,
        bindings: Sequence[tuple[str, str]],
        about: Callable[[Node], Iterable[tuple[Node, Node]]],
        items: Callable[[Node], list[Node]],
    ) -> None:
        self._manager = _manager(bindings)
        self._about = about
        self._items = items
        self._blank: dict[Node, str] = {}

    def __call__(self, node: Node, recursion: int = 0) -> str:
        if isinstance(node, Literal):
            return self._literal(node)
        if isinstance(node, BNode):
            return self._blank_node(node, recursion + 1)
        if isinstance(node, URIRef):
            try:
                return node.n3(namespace_manager=self._manager)
            except Exception:  # noqa: BLE001 - rdflib raises anything for odd IRIs
                return str(node)
        return str(node)

    def _literal(self, node: Literal) -> str:
        value = None if node.value is None else str(node.value)
        lexical = str(node)
        if value is not None:
            cut = value.find(" object at 0x")
            if cut > 0:
                value = value[:cut]
        text = f'"{lexical}"'
        if value is not None and value != lexical:
            text += f" = {value}"
        lang = f", lang={node.language}" if node.language else ""
        datatype = f", datatype={self(node.datatype)}" if node.datatype else ""
        return f"Literal({text}{lang}{datatype})"

    def _blank_node(self, node: BNode, recursion: int) -> str:
        if recursion >= 12:
            return "<http://recursion.too.deep>"
        cached = self._blank.get(node)
        if cached is not None:
            return cached
        statements = list(self._about(node))
        predicates = list(dict.fromkeys(p for p, _ in statements))
        if not predicates:
            return "[ ]"
        if RDF.first in predicates:
            texts = [self(item, recursion + 1) for item in self._items(node)]
            return "( {} )".format(" ".join(texts))
        by_predicate: dict[str, str] = {}
        for p in predicates:
            p_text = p.n3(namespace_manager=self._manager) if isinstance(p, URIRef) else str(p)
            objects = [o for q, o in statements if q == p]
            texts = sorted(
                "<self>" if p == OWL.sameAs and o == node else self(o, recursion + 1)
                for o in objects
            )
            by_predicate[p_text] = ", ".join(texts) if len(texts) > 1 else texts[0]
        if len(by_predicate) > 1:
            body = " ; ".join(f"{pt} {ot}" for pt, ot in sorted(by_predicate.items()))
        else:
            ((pt, ot),) = by_predicate.items()
            body = f"{pt} {ot}"
        text = f"[ {body} ]"
        self._blank[node] = text
        return text
