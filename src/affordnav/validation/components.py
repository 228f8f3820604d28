"""Compiled shapes and the SHACL Core constraint components, evaluated generically.

Each component is an immutable object built once from the shapes graph (``program.py`` reads
it) with an ``evaluate`` that takes the value nodes of each focus node and returns whether
they conform and the validation results. The rules are SHACL 1.0 §4 as pyshacl 0.40 (the
reference) implements them, including its default message texts for shapes without
``sh:message``; where pyshacl crashes (``sh:lessThan`` on a blank node, incomparable
literals) the value is reported as a violation, as the specification says.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from rdflib import BNode, Literal, URIRef
from rdflib.namespace import RDF, RDFS, SH
from rdflib.term import Node

from affordnav.validation import paths, terms
from affordnav.validation.data import View

FocusValues = Sequence[tuple[Node, Collection[Node]]]


@dataclass(frozen=True)
class Finding:
    """One validation result (``sh:ValidationResult``)."""

    focus: Node
    shape: Node  #: sh:sourceShape
    component: URIRef  #: sh:sourceConstraintComponent
    severity: Node
    messages: tuple[Literal, ...]
    value: Node | None = None
    path: Node | None = None  #: sh:resultPath: an IRI, or a path blank node of the shapes
    constraint: Node | None = None  #: sh:sourceConstraint (SPARQL-based constraints)
    details: tuple[Finding, ...] = ()  #: sh:detail (sh:node)


@dataclass(frozen=True)
class Targets:
    nodes: tuple[Node, ...] = ()
    classes: tuple[Node, ...] = ()  #: sh:targetClass and the implicit class target
    subjects_of: tuple[Node, ...] = ()
    objects_of: tuple[Node, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.nodes or self.classes or self.subjects_of or self.objects_of)


class Component(Protocol):
    @property
    def iri(self) -> URIRef:
        """sh:sourceConstraintComponent of its results."""

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        ...

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        ...


@dataclass(frozen=True)
class Shape:
    node: Node
    is_property: bool
    path: paths.Path | None
    path_node: Node | None  #: the sh:path value in the shapes graph
    severity: Node
    messages: tuple[Literal, ...]
    deactivated: bool
    targets: Targets
    components: tuple[Component, ...] = field(default=())


class Context(Protocol):
    """What a component may ask of the running validation (``program.Evaluation``)."""

    view: View

    def shape(self, node: Node) -> Shape:
        ...

    def validate(self, shape: Shape, focus: Sequence[Node]) -> tuple[bool, list[Finding]]:
        ...

    def conforms(self, shape: Shape, node: Node) -> tuple[bool, tuple[Finding, ...]]:
        ...

    def render_data(self, node: Node) -> str:
        ...

    def render_shapes(self, node: Node) -> str:
        ...


def result(
    ctx: Context,
    shape: Shape,
    component: Component,
    focus: Node,
    value: Node | None = None,
    *,
    path: Node | None = None,
    iri: URIRef | None = None,
    details: tuple[Finding, ...] = (),
) -> Finding:
    """A result with the shape's messages, or the component's default message if it has none."""
    messages = shape.messages or (Literal(component.default_message(ctx, shape, focus, value)),)
    return Finding(
        focus, shape.node, iri or component.iri, shape.severity, messages, value,
        path if path is not None else (shape.path_node if shape.is_property else None),
        None, details,
    )


def _focus_text(ctx: Context, node: Node) -> str:
    try:
        return ctx.render_data(node)
    except (LookupError, ValueError):
        return str(node)


# -- value type ----------------------------------------------------------------------------


@dataclass(frozen=True)
class ClassConstraint:
    classes: tuple[Node, ...]
    iri: URIRef = SH.ClassConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = []
        view = ctx.view
        for cls in self.classes:
            for f, values in fvs:
                for v in values:
                    if not view.is_instance(v, cls):
                        out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        if len(self.classes) < 2:
            return f"Value does not have class {ctx.render_shapes(self.classes[0])}"
        rules = ", ".join(ctx.render_shapes(c) for c in self.classes)
        return f"Value class is not in classes ({rules})"


@dataclass(frozen=True)
class DatatypeConstraint:
    datatype: Node
    iri: URIRef = SH.DatatypeConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        datatype = self.datatype
        out = [result(ctx, shape, self, f, v) for f, values in fvs for v in values
               if not terms.has_datatype(v, datatype)]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return f"Value is not Literal with datatype {ctx.render_shapes(self.datatype)}"


_KINDS: dict[Node, tuple[type, ...]] = {
    SH.BlankNode: (BNode,),
    SH.IRI: (URIRef,),
    SH.Literal: (Literal,),
    SH.BlankNodeOrIRI: (BNode, URIRef),
    SH.BlankNodeOrLiteral: (BNode, Literal),
    SH.IRIOrLiteral: (URIRef, Literal),
}


@dataclass(frozen=True)
class NodeKindConstraint:
    kind: Node
    iri: URIRef = SH.NodeKindConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        allowed = _KINDS.get(self.kind, ())
        out = [result(ctx, shape, self, f, v) for f, values in fvs for v in values
               if not isinstance(v, allowed)]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return f"Value is not of Node Kind {ctx.render_shapes(self.kind)}"


# -- cardinality ---------------------------------------------------------------------------


def _path_text(ctx: Context, shape: Shape) -> str:
    assert shape.path_node is not None
    return ctx.render_shapes(shape.path_node)


@dataclass(frozen=True)
class MinCountConstraint:
    count: int
    iri: URIRef = SH.MinCountConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        if self.count == 0:
            return True, []
        out = [result(ctx, shape, self, f) for f, values in fvs if len(values) < self.count]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        focus_text, path_text = _focus_text(ctx, focus), _path_text(ctx, shape)
        return f"Less than {self.count} values on {focus_text}->{path_text}"


@dataclass(frozen=True)
class MaxCountConstraint:
    count: int
    iri: URIRef = SH.MaxCountConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = [result(ctx, shape, self, f) for f, values in fvs if len(values) > self.count]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        focus_text, path_text = ctx.render_data(focus), _path_text(ctx, shape)
        return f"More than {self.count} values on {focus_text}->{path_text}"


# -- value range ---------------------------------------------------------------------------

_RANGE: dict[URIRef, tuple[str, Callable[[int], bool]]] = {
    SH.MinExclusiveConstraintComponent: (">", lambda c: c > 0),
    SH.MinInclusiveConstraintComponent: (">=", lambda c: c >= 0),
    SH.MaxExclusiveConstraintComponent: ("<", lambda c: c < 0),
    SH.MaxInclusiveConstraintComponent: ("<=", lambda c: c <= 0),
}


@dataclass(frozen=True)
class RangeConstraint:
    iri: URIRef
    bounds: tuple[Literal, ...]

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        accept = _RANGE[self.iri][1]
        out = []
        for bound in self.bounds:
            for f, values in fvs:
                for v in values:
                    if not terms.in_range(v, bound, accept):
                        out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        op = _RANGE[self.iri][0]
        if len(self.bounds) < 2:
            return f"Value is not {op} {ctx.render_shapes(self.bounds[0])}"
        rules = ", ".join(ctx.render_shapes(b) for b in self.bounds)
        return f"Value is not {op} in ({rules})"


# -- string based --------------------------------------------------------------------------


@dataclass(frozen=True)
class LengthConstraint:
    iri: URIRef  #: Min- or MaxLengthConstraintComponent
    rule: Literal

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        n = int(self.rule.value)
        minimum = self.iri == SH.MinLengthConstraintComponent
        if minimum and n == 0:
            return True, []
        out = []
        for f, values in fvs:
            for v in values:
                if isinstance(v, BNode):
                    ok = False
                else:
                    length = len(terms.string_value(v))
                    ok = length >= n if minimum else length <= n
                if not ok:
                    out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        op = ">=" if self.iri == SH.MinLengthConstraintComponent else "<="
        return f"String length not {op} {ctx.render_data(self.rule)}"


@dataclass(frozen=True)
class PatternConstraint:
    patterns: tuple[Literal, ...]
    compiled: tuple[re.Pattern[str], ...]
    iri: URIRef = SH.PatternConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = []
        for regex in self.compiled:
            for f, values in fvs:
                for v in values:
                    if isinstance(v, BNode) or not regex.search(terms.string_value(v)):
                        out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        if len(self.patterns) < 2:
            return f"Value does not match pattern '{self.patterns[0].value}'"
        rules = "', '".join(str(p.value) for p in self.patterns)
        return f"Value does not match every pattern in ('{rules}')"


@dataclass(frozen=True)
class LanguageInConstraint:
    list_node: Node
    languages: frozenset[str]  #: lower-cased
    iri: URIRef = SH.LanguageInConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        wildcard = "*" in self.languages
        out = []
        for f, values in fvs:
            for v in values:
                lang = v.language if isinstance(v, Literal) else None
                ok = bool(lang) and (
                    wildcard
                    or str(lang).lower() in self.languages
                    or str(lang).split("-")[0].lower() in self.languages
                )
                if not ok:
                    out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return f"String language is not in {ctx.render_shapes(self.list_node)}"


@dataclass(frozen=True)
class UniqueLangConstraint:
    unique: bool
    iri: URIRef = SH.UniqueLangConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        if not self.unique:
            return True, []
        out: list[Finding] = []
        for f, values in fvs:
            seen: set[str] = set()
            duplicated: set[str] = set()
            for v in values:
                if isinstance(v, Literal) and v.language:
                    low = str(v.language).lower()
                    (duplicated if low in seen else seen).add(low)
            out.extend(result(ctx, shape, self, f) for _ in duplicated)
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return "More than one String shares the same Language"


# -- property pairs ------------------------------------------------------------------------


@dataclass(frozen=True)
class PairConstraint:
    """sh:equals, sh:disjoint, sh:lessThan, sh:lessThanOrEquals."""

    iri: URIRef
    properties: tuple[Node, ...]  #: in pyshacl's (set) order

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out: list[Finding] = []
        conforms = True
        view = ctx.view
        for prop in self.properties:
            for f, values in fvs:
                others = set(view.objects(f, prop))
                mine = set(values)
                if self.iri == SH.EqualsConstraintComponent:
                    bad = [*(mine - others), *(others - mine)]
                elif self.iri == SH.DisjointConstraintComponent:
                    bad = list(mine & others)
                else:
                    strict = self.iri == SH.LessThanConstraintComponent
                    bad = [v for v in mine for o in others if not _ordered(v, o, strict)]
                conforms = conforms and not bad
                out.extend(result(ctx, shape, self, f, v) for v in bad)
        return conforms, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        op = {
            SH.EqualsConstraintComponent: "!=",
            SH.DisjointConstraintComponent: "==",
            SH.LessThanConstraintComponent: "<=",
            SH.LessThanOrEqualsConstraintComponent: "<",
        }[self.iri]
        props = ", ".join(ctx.render_shapes(p) for p in self.properties)
        value_text = ctx.render_data(value) if value is not None else "None"
        return f"Value of {ctx.render_data(focus)}->{props} {op} {value_text}"


def _ordered(a: Node, b: Node, strict: bool) -> bool:
    """``a < b`` (``a <= b``) as sh:lessThan compares; False where they cannot be compared."""
    if isinstance(a, BNode) or isinstance(b, BNode):
        return False
    x, x_text = _comparable(a)
    y, y_text = _comparable(b)
    if x_text != y_text:  # an IRI or string against a number, date, ...: not comparable
        return False
    try:
        return bool(x < y) if strict else bool(x <= y)  # type: ignore[operator]
    except (TypeError, ArithmeticError):  # ArithmeticError: a NaN against a decimal
        return False


def _comparable(node: Node) -> tuple[object, bool]:
    """What sh:lessThan compares for ``node`` and whether that is text: an IRI and a literal
    with a string value compare as Python strings, any other literal by rdflib's ordering.
    (Every rdflib term is a ``str``, so "is text" cannot be asked of the term itself: a
    number against an IRI once compared as two strings and passed.)"""
    if isinstance(node, URIRef):
        return str(node), True
    if isinstance(node, Literal) and isinstance(node.value, str):
        return node.value, True
    return node, False


# -- other ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class InConstraint:
    members: tuple[Node, ...]  #: in pyshacl's (set) order
    iri: URIRef = SH.InConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        allowed = set(self.members)
        out = [result(ctx, shape, self, f, v) for f, values in fvs for v in values
               if v not in allowed]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        listed = [ctx.render_shapes(m) for m in self.members]
        shown = ctx.render_data(value) if value is not None else "None"
        return f"Value {shown} not in list {listed}"


@dataclass(frozen=True)
class HasValueConstraint:
    values: tuple[Node, ...]  #: in pyshacl's (set) order
    iri: URIRef = SH.HasValueConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = [result(ctx, shape, self, f) for hv in self.values for f, values in fvs
               if hv not in values]
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        listed = [ctx.render_shapes(v) for v in self.values]
        if shape.is_property:
            return (f"Node {ctx.render_data(focus)}->{_path_text(ctx, shape)} does not contain a "
                    f"value in the set: {listed}")
        return f"Node {ctx.render_data(focus)} value is not a in the set of values: {listed}"


_ALWAYS_IGNORED = (RDF.type, RDFS.Resource)


@dataclass(frozen=True)
class ClosedConstraint:
    closed: bool
    ignored: frozenset[Node]
    allowed_paths: frozenset[Node]  #: sh:path values of the shape's sh:property shapes
    iri: URIRef = SH.ClosedConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        if not self.closed:
            return True, []
        out = []
        for f, values in fvs:
            for v in values:
                for p, o in ctx.view.predicate_objects(v):
                    if (p, o) == _ALWAYS_IGNORED or p in self.ignored or p in self.allowed_paths:
                        continue
                    out.append(result(ctx, shape, self, f, o, path=p))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        shown = ctx.render_data(value) if value is not None else "None"
        return f"Node {ctx.render_data(focus)} is closed. It cannot have value: {shown}"


# -- logical and shape-based ---------------------------------------------------------------


@dataclass(frozen=True)
class NotConstraint:
    shapes: tuple[Node, ...]
    iri: URIRef = SH.NotConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = []
        for node in self.shapes:
            other = ctx.shape(node)
            for f, values in fvs:
                for v in values:
                    if ctx.conforms(other, v)[0]:
                        out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        shown = _focus_text(ctx, value) if value is not None else "None"
        if len(self.shapes) == 1:
            return f"Node {shown} must not conform to shape {ctx.render_shapes(self.shapes[0])}"
        listed = " , ".join(ctx.render_shapes(n) for n in self.shapes)
        return f"Node {shown} must not conform to any shapes in {listed}"


_LOGIC_TEXT = {
    SH.AndConstraintComponent: "all shapes in",
    SH.OrConstraintComponent: "one or more shapes in",
    SH.XoneConstraintComponent: "exactly one shape in",
}


@dataclass(frozen=True)
class LogicalConstraint:
    """sh:and, sh:or, sh:xone: one tuple of member shapes per list (pyshacl's order)."""

    iri: URIRef
    members: tuple[tuple[Node, ...], ...]  #: each list's members, in list order

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = []
        for members in self.members:
            # sh:and and sh:or see each member once; sh:xone counts a repeated member twice
            listed = members if self.iri == SH.XoneConstraintComponent else dict.fromkeys(members)
            shapes = [ctx.shape(m) for m in listed]
            if not shapes:
                continue
            for f, values in fvs:
                for v in values:
                    passed = sum(1 for s in shapes if ctx.conforms(s, v)[0])
                    if self.iri == SH.AndConstraintComponent:
                        ok = passed == len(shapes)
                    elif self.iri == SH.OrConstraintComponent:
                        ok = passed > 0
                    else:
                        ok = passed == 1
                    if not ok:
                        out.append(result(ctx, shape, self, f, v))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        def one(members: tuple[Node, ...]) -> str:
            return " , ".join(ctx.render_shapes(m) for m in members)

        if len(self.members) < 2:
            listed = one(self.members[0])
        else:
            listed = " and ".join(f"({one(m)})" for m in self.members)
        shown = _focus_text(ctx, value) if value is not None else "None"
        return f"Node {shown} must conform to {_LOGIC_TEXT[self.iri]} {listed}"


@dataclass(frozen=True)
class NodeConstraint:
    shapes: tuple[Node, ...]
    iri: URIRef = SH.NodeConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        out = []
        for node in self.shapes:
            other = ctx.shape(node)
            for f, values in fvs:
                for v in values:
                    ok, details = ctx.conforms(other, v)
                    if not ok or details:
                        out.append(result(ctx, shape, self, f, v, details=details))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        if len(self.shapes) < 2:
            text = f"Value does not conform to Shape {ctx.render_shapes(self.shapes[0])}."
        else:
            rules = "', '".join(ctx.render_shapes(s) for s in self.shapes)
            text = f"Value must conform to every Shape in ('{rules}')."
        return text + " See details for more information."


@dataclass(frozen=True)
class PropertyConstraint:
    shapes: tuple[Node, ...]
    iri: URIRef = SH.PropertyConstraintComponent

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        conforms = True
        out: list[Finding] = []
        if not any(values for _f, values in fvs):
            return True, []
        for node in self.shapes:
            other = ctx.shape(node)
            for _f, values in fvs:
                for v in values:
                    ok, found = ctx.validate(other, [v])
                    conforms = conforms and ok
                    out.extend(found)
        return conforms, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        return ""  # never used: the nested shapes report their own results


_QUALIFIED_MAX = SH.QualifiedMaxCountConstraintComponent
_QUALIFIED_MIN = SH.QualifiedMinCountConstraintComponent


@dataclass(frozen=True)
class QualifiedValueConstraint:
    shapes: tuple[Node, ...]  #: sh:qualifiedValueShape values (pyshacl's set order)
    min_count: int | None
    max_count: int | None
    disjoint: bool
    siblings: tuple[tuple[Node, ...], ...]  #: per value shape, the sibling shapes
    iri: URIRef = URIRef(str(SH) + "QualifiedValueShapeConstraintComponent")  # never reported

    def evaluate(self, ctx: Context, shape: Shape, fvs: FocusValues) -> tuple[bool, list[Finding]]:
        total = sum(len(values) for _f, values in fvs)
        if not self.disjoint and total < 1 and (self.min_count is None or self.min_count < 1):
            return True, []
        out = []
        for node, siblings in zip(self.shapes, self.siblings, strict=True):
            other = ctx.shape(node)
            sibling_shapes = [ctx.shape(s) for s in siblings]
            for f, values in fvs:
                n = 0
                for v in values:
                    if ctx.conforms(other, v)[0] and not any(
                        ctx.conforms(s, v)[0] for s in sibling_shapes
                    ):
                        n += 1
                if self.max_count is not None and n > self.max_count:
                    out.append(result(ctx, shape, self, f, iri=_QUALIFIED_MAX))
                if self.min_count is not None and n < self.min_count:
                    out.append(result(ctx, shape, self, f, iri=_QUALIFIED_MIN))
        return not out, out

    def default_message(self, ctx: Context, shape: Shape, focus: Node, value: Node | None) -> str:
        listed = ",".join(ctx.render_shapes(s) for s in self.shapes)
        count = ""
        if self.min_count is not None:
            count += f" MinCount {self.min_count}"
        if self.max_count is not None:
            count += f" MaxCount {self.max_count}"
        if len(self.shapes) > 1:
            return f"Focus node does not conform to shapes{count}: ({listed})"
        return f"Focus node does not conform to shape{count}: {listed}"
