"""SPARQL-based constraints (SHACL 1.0 §5): compiled from ``sh:select``, run in pyoxigraph.

Each ``sh:sparql`` constraint is compiled once: the prefixes (pyshacl's ``rdf``/``rdfs``/
``owl`` defaults, then ``sh:prefixes``/``sh:declare``), ``$PATH`` replaced by the shape's
path, and the query analysed (``sparql_syntax.analyse``) for how ``$this`` may be bound:

- a full validation runs a *free* query once per shape and keeps the rows of its focus nodes;
- with ``focus_nodes`` (or when the free form would not be equivalent) the focus nodes are
  *injected* into every group that mentions ``$this`` and the query runs once;
- a query that is neither (LIMIT, an aggregate not grouped by ``$this``) runs once per focus
  node with that node injected, which is SHACL's pre-binding.

Rows become results exactly as pyshacl 0.40 makes them: ``?this``/``?path``/``?value`` give
the focus node, ``sh:resultPath`` and ``sh:value`` (a node shape's default value is the focus
node), ``?failure`` one result, identical rows once, and every ``{?var}``/``{$var}`` in the
constraint's and the shape's ``sh:message`` replaced by the row's value.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import pyoxigraph as ox
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD
from rdflib.term import Node

from affordnav.validation import paths
from affordnav.validation import sparql_syntax as syntax
from affordnav.validation.components import Context, Finding, FocusValues, Shape

Row = dict[str, Node]

_DEFAULT_PREFIXES = {"rdf": str(RDF), "rdfs": str(RDFS), "owl": str(OWL)}


class SparqlShapeError(ValueError):
    """A malformed SPARQL-based constraint (the caller names the shape)."""


@dataclass(frozen=True)
class SparqlConstraint:
    """One ``sh:sparql`` value of a shape, ready to run."""

    node: Node  #: the constraint node (sh:sourceConstraint)
    free: str  #: the query as written (prefixes included)
    injected: str  #: the query with the focus pattern injected
    analysis: syntax.Analysis
    messages: tuple[Literal, ...]
    deactivated: bool


class SparqlRunner(Protocol):
    """Runs a constraint's query for some focus nodes (``program.Evaluation``)."""

    def sparql_rows(
        self, constraint: SparqlConstraint, focus: Sequence[Node]
    ) -> dict[Node, list[Row]]:
        ...


@dataclass(frozen=True)
class SparqlComponent:
    """All ``sh:sparql`` constraints of one shape."""

    constraints: tuple[SparqlConstraint, ...]
    iri: URIRef = SH.SPARQLConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        runner: SparqlRunner = ctx  # type: ignore[assignment]
        focus = [f for f, _values in fvs]
        out: list[Finding] = []
        for c in self.constraints:
            if c.deactivated:
                continue
            rows = runner.sparql_rows(c, focus)
            for f in focus:
                out.extend(findings(c, shape, f, rows.get(f, ())))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return ""


def compile_constraint(
    sg: Graph, shape: Node, node: Node, path: paths.Path | None
) -> SparqlConstraint:
    """The ``sh:sparql`` value ``node`` of ``shape`` (SparqlShapeError if malformed)."""
    selects = list(sg.objects(node, SH.select))
    if len(selects) != 1:
        raise SparqlShapeError(f"sh:sparql {node} needs exactly one sh:select (has {len(selects)})")
    (select,) = selects
    if not isinstance(select, Literal) or not isinstance(select.value, str):
        raise SparqlShapeError("sh:select must be a string literal")
    messages: list[Literal] = []
    for m in sg.objects(node, SH.message):
        if not isinstance(m, Literal) or not isinstance(m.value, str):
            raise SparqlShapeError("the sh:message of a SPARQL constraint must be a string")
        messages.append(m)
    deactivated_values = list(sg.objects(node, SH.deactivated))
    deactivated = False
    if deactivated_values:
        d = deactivated_values[0]
        if not isinstance(d, Literal) or not isinstance(d.value, bool):
            raise SparqlShapeError("sh:deactivated must be an xsd:boolean")
        deactivated = bool(d.value)
    prefixes = collect_prefixes(sg, node)
    text = _substitute_path(str(select.value), path)
    try:
        parsed = syntax.parse(text, prefixes)
    except syntax.SparqlSyntaxError as exc:
        raise SparqlShapeError(f"sh:select cannot be read: {exc}") from None
    analysis = syntax.analyse(parsed)
    if analysis.forbidden:
        raise SparqlShapeError(f"sh:select contains {analysis.forbidden}, which SHACL forbids")
    prologue = "".join(f"PREFIX {p}: <{ns}>\n" for p, ns in prefixes.items())
    free, injected = prologue + text, prologue + syntax.inject_focus(parsed)
    for query in (free, injected):
        try:
            ox.Store().query(query)
        except SyntaxError as exc:
            reason = " ".join(str(exc).split())
            raise SparqlShapeError(f"sh:select is not valid SPARQL 1.1: {reason}") from None
    return SparqlConstraint(node, free, injected, analysis, tuple(messages), deactivated)


def collect_prefixes(sg: Graph, node: Node) -> dict[str, str]:
    """pyshacl's prefixes for a constraint: rdf/rdfs/owl, then its sh:prefixes declarations."""
    prefixes = dict(_DEFAULT_PREFIXES)
    holders = list(sg.objects(node, SH.prefixes))
    if not holders:
        return prefixes
    graph_declares = set(sg.objects(sg.identifier, SH.declare)) if sg.identifier else set()
    ontologies = set(sg.subjects(RDF.type, OWL.Ontology))
    ontology_declares = {d for o in ontologies for d in sg.objects(o, SH.declare)}
    for holder in holders:
        own = set(sg.objects(holder, SH.declare))
        declares = (own | graph_declares) if own and holder in ontologies else (
            graph_declares | ontology_declares | own)
        for dec in sorted(declares, key=str):
            if isinstance(dec, Literal):
                raise SparqlShapeError("sh:declare values must be IRIs or blank nodes")
            names = list(sg.objects(dec, SH.prefix))
            spaces = list(sg.objects(dec, SH.namespace))
            if len(names) != 1 or not isinstance(names[0], Literal) or not isinstance(
                names[0].value, str
            ):
                raise SparqlShapeError("each sh:declare needs exactly one string sh:prefix")
            if len(spaces) != 1 or not isinstance(spaces[0], Literal):
                raise SparqlShapeError("each sh:declare needs exactly one literal sh:namespace")
            space = spaces[0]
            if space.datatype not in (XSD.anyURI, XSD.string, None) and not isinstance(
                space.value, str
            ):
                raise SparqlShapeError("sh:namespace must be an xsd:anyURI literal")
            prefixes[str(names[0].value)] = str(space.value)
    return prefixes


def _substitute_path(text: str, path: paths.Path | None) -> str:
    """``$PATH`` → the shape's path in SPARQL syntax (token by token, never inside strings)."""
    tokens = [t for t in syntax.tokenize(text) if t.kind == "var" and t.var == "PATH"]
    if not tokens:
        return text
    if path is None:
        raise SparqlShapeError("sh:select uses $PATH but the shape has no sh:path")
    rendered = paths.sparql(path)
    for tok in reversed(tokens):
        text = text[: tok.start] + rendered + text[tok.end :]
    return text


# -- rows to results -----------------------------------------------------------------------


def _format(message: str, bound: Iterable[tuple[str, Node]]) -> str:
    for var, val in bound:
        pattern = "{[?$]" + re.escape(var) + "}"
        try:
            message = re.sub(pattern, str(val), message)
        except re.error:  # a value with a backslash escape re does not know
            message = re.sub(pattern, lambda _m, v=str(val): v, message)  # type: ignore[misc]
    return message


def findings(
    constraint: SparqlConstraint, shape: Shape, focus: Node, rows: Iterable[Row]
) -> list[Finding]:
    """The results of ``constraint`` for ``focus`` from its query rows (pyshacl's rules)."""
    default_value = None if shape.is_property else focus
    seen: set[object] = set()
    out: list[Finding] = []
    failed = False
    for row in rows:
        rest = dict(row)
        if not constraint.analysis.projects_this:
            rest.pop(syntax.THIS, None)  # only there because the rewrite projected it
        failure = rest.pop("failure", None)
        if failure is not None:
            if failed:
                continue
            failed = True
            out.append(_finding(constraint, shape, focus, default_value, None, rest.items()))
            continue
        path = rest.pop("path", None)
        value = rest.pop("value", None)
        this = rest.pop(syntax.THIS, None)
        key = (this, path, value, tuple(sorted(rest.items())))
        if key in seen:
            continue
        seen.add(key)
        if value is None:
            value = default_value
        bound = list(rest.items())
        bound.extend((k, v) for k, v in (("this", this), ("path", path), ("value", value))
                     if v is not None)
        out.append(_finding(constraint, shape, this or focus, value, path, bound))
    return out


def _finding(
    constraint: SparqlConstraint,
    shape: Shape,
    focus: Node,
    value: Node | None,
    path: Node | None,
    bound: Iterable[tuple[str, Node]],
) -> Finding:
    bound = list(bound)
    messages = [Literal(_format(str(m.value), bound)) for m in constraint.messages
                if m not in shape.messages]
    messages.extend(Literal(_format(str(m.value), bound)) for m in shape.messages)
    if path is None and shape.is_property:
        path = shape.path_node
    return Finding(focus, shape.node, SH.SPARQLConstraintComponent, shape.severity,
                   tuple(messages), value, path, constraint.node)

