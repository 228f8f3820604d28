"""Literals as OWL 2 data values: one representative term per value, for the rule engines.

The engines compare data values, not lexical forms (OWL 2 Structural Specification §5.7;
docs/rules.md). rdflib's own normalisation is per datatype, so ``"1"^^xsd:int``,
``"1"^^xsd:integer`` and ``"1.0"^^xsd:decimal`` stayed three different terms, and
``"abc"^^xsd:string`` differed from the plain ``"abc"`` — all of which are one value in OWL 2
(and to Pellet), so a rule constant in one form missed a fact in another. :func:`canonical`
maps every literal of a value to the same term:

- ``owl:real`` family (``xsd:decimal``, ``xsd:integer`` and its derived types): an integral
  value is ``"n"^^xsd:integer``, any other ``"d"^^xsd:decimal`` in its shortest form;
- ``xsd:string``: the plain literal (the same term in RDF 1.1);
- a language tag: in lower case (tags are compared case-insensitively);
- any other datatype: rdflib's canonical form of the value (``"1"^^xsd:boolean`` → ``true``,
  ``"1"^^xsd:double`` → ``1.0``); ``xsd:double`` and ``xsd:float`` stay apart from each
  other and from the decimals, whose value spaces they do not share.

Ill-typed literals are kept as they are (their own, unequal values).
"""

from __future__ import annotations

import re
from decimal import Decimal
from functools import lru_cache

from rdflib import XSD, Literal
from rdflib.term import Node

#: the datatypes whose values are owl:real numbers written as decimals
REAL_DATATYPES = frozenset({
    XSD.decimal, XSD.integer, XSD.long, XSD.int, XSD.short, XSD.byte,
    XSD.nonNegativeInteger, XSD.positiveInteger, XSD.nonPositiveInteger, XSD.negativeInteger,
    XSD.unsignedLong, XSD.unsignedInt, XSD.unsignedShort, XSD.unsignedByte,
})

_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)")


def canonical(value: Node) -> Node:
    """The one term of ``value``'s data value (see module docstring); other terms unchanged."""
    if isinstance(value, Literal):
        return _canonical_literal(value)
    return value


@lru_cache(maxsize=1 << 16)
def _canonical_literal(value: Literal) -> Node:
    datatype = value.datatype
    if datatype is None:
        lang = value.language
        return Literal(str(value), lang=lang.lower()) if lang and lang != lang.lower() else value
    if value.ill_typed:
        return value
    if datatype == XSD.string:
        return Literal(str(value))
    if datatype in REAL_DATATYPES:
        # from the lexical form (owlready2 hands decimals back as Python floats), only if
        # it is one of xsd:decimal's (Python's Decimal also reads "1e0", "1_0", "NaN")
        lexical = str(value).strip()
        if not _DECIMAL.fullmatch(lexical):
            return value
        number = Decimal(lexical)
        if number == number.to_integral_value():
            return Literal(str(int(number)), datatype=XSD.integer)
        return Literal(format(number.normalize(), "f"), datatype=XSD.decimal)
    py = value.toPython()
    if py is not value:
        try:
            return Literal(py, datatype=datatype)
        except Exception:  # a value rdflib cannot re-serialise: keep the original form
            return value
    return value
