"""The hand-written validator of commit b489efd, kept only so that benchmarks/bench_validate.py
can measure the generic engine against it. The package does not use it: it re-implemented the
bundled SPARQL shapes in Python (one function per shape IRI), which is what the generic engine
replaced. Its functions follow the shapes as they were at that commit.
"""
from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from decimal import Decimal
from functools import cache
from typing import Any

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS, SH, XSD
from rdflib.term import Node

from affordnav.graph_index import subject_index
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled

_RDF_TYPE = RDF.type
_ADMITS = vocab.AN.admitsAffordance
_VERB = vocab.AN.verb
_SCHEMA_PREDICATES = (RDFS.subClassOf, _ADMITS, _VERB)
_NUMERIC = frozenset({XSD.integer, XSD.double, XSD.decimal, XSD.float})
_LOCAL = re.compile("^.*[#/]")
_CAMEL = re.compile("([a-z0-9])([A-Z])")


class NativeUnsupported(RuntimeError):
    """The shapes use something the native validator does not implement."""


@dataclass(frozen=True)
class NativeFinding:
    """One validation result, as pyshacl would report it."""

    focus: Node
    shape: URIRef
    message: str
    component: Node
    value: Node | None = None
    severity: Node = SH.Violation
    path: Node | None = None


# -- the combined graph as dictionaries ---------------------------------------------------


Index = dict[Node, dict[Node, list[Node]]]


def _index(graph: Graph, predicates: Iterable[Node]) -> Index:
    """predicate → subject → objects (each once) of ``graph``, for ``predicates``.

    A plain in-memory graph is read straight from its store's subject index (~20× faster
    than ``Graph.triples``, which pays two generators per triple); any other graph through
    iterating the graph. Both give the object terms ``Graph.objects(s, p)`` gives, which
    matters: two equal literals may differ in ``ill_typed`` (``"yes"^^xsd:boolean`` is
    normalised to ``"false"``), and the store's predicate index keeps only the first.
    """
    wanted = set(predicates)
    out: Index = {p: {} for p in wanted}
    spo = subject_index(graph)
    if spo is not None:
        for s, by_predicate in spo.items():
            for p, objects in by_predicate.items():
                if p in wanted and objects:
                    out[p][s] = list(objects)
        return out
    for s, p, o in graph:
        table = out.get(p)
        if table is not None:
            found = table.get(s)
            if found is None:
                table[s] = [o]
            elif o not in found:
                found.append(o)
    return out


def _merge(into: Index, extra: Index) -> None:
    """Add ``extra``'s statements to ``into`` (a statement in both is kept once)."""
    for p, table in extra.items():
        target = into.setdefault(p, {})
        for s, objects in table.items():
            have = target.get(s)
            if have is None:
                target[s] = list(objects)
            else:
                have.extend(o for o in objects if o not in have)


@dataclass(frozen=True)
class _Schema:
    """Class facts of the combined graph that the shapes look up."""

    supers: Mapping[Node, frozenset[Node]]  #: c → {c' | c rdfs:subClassOf* c'}, c itself included
    direct_supers: Mapping[Node, tuple[Node, ...]]
    admits: Mapping[Node, frozenset[Node]]  #: c → admitted by c or a superclass
    has_other_subclass: frozenset[Node]  #: classes with a subclass other than themselves
    verbs: frozenset[Node]  #: subjects of an:verb (the affordance classes)
    #: leaf object types: admit an affordance (themselves or a superclass), have no other
    #: subclass and are strictly below an:SemanticObject (ans:ObjectTypeShape)
    leaf_types: frozenset[Node]
    _below: dict[Node, frozenset[Node]] = field(default_factory=dict, compare=False)

    def below(self, c: Node) -> frozenset[Node]:
        """{c' | c' rdfs:subClassOf* c}, c itself included."""
        found = self._below.get(c)
        if found is None:
            found = frozenset({d for d, ups in self.supers.items() if c in ups} | {c})
            self._below[c] = found
        return found

    def supers_of(self, c: Node) -> frozenset[Node]:
        return self.supers.get(c) or frozenset((c,))

    def admitted(self, c: Node) -> frozenset[Node]:
        found = self.admits.get(c)
        if found is not None:
            return found
        return frozenset()


def _schema(index: Index) -> _Schema:
    direct: dict[Node, tuple[Node, ...]] = {
        s: tuple(objs) for s, objs in index.get(RDFS.subClassOf, {}).items()
    }
    supers: dict[Node, frozenset[Node]] = {}
    for start in direct:
        seen = {start}
        stack = [start]
        while stack:
            for d in direct.get(stack.pop(), ()):
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
        supers[start] = frozenset(seen)
    own_admits = index.get(_ADMITS, {})
    classes = set(direct) | set(own_admits)
    admits: dict[Node, frozenset[Node]] = {}
    for c in classes:
        ups = supers.get(c) or frozenset((c,))
        admits[c] = frozenset(a for u in ups for a in own_admits.get(u, ()))
    other_sub = frozenset(o for s, objs in direct.items() for o in objs if s != o)
    leaf = frozenset(
        c
        for c in direct  # strictly below anything needs an rdfs:subClassOf statement
        if admits.get(c)
        and c not in other_sub
        and any(vocab.SemanticObject in supers.get(d, (d,)) for d in direct[c])
    )
    return _Schema(supers, direct, admits, other_sub, frozenset(index.get(_VERB, {})), leaf)


@dataclass
class _View:
    """The scene ABox ∪ TBox, read through dictionaries."""

    index: Index
    schema: _Schema
    _inverse: dict[Node, dict[Node, list[Node]]] = field(default_factory=dict)
    _instances: dict[Node, set[Node]] = field(default_factory=dict)

    def objects(self, s: Node, p: Node) -> list[Node]:
        return self.index[p].get(s, [])

    def subjects(self, p: Node, o: Node) -> list[Node]:
        table = self._inverse.get(p)
        if table is None:
            table = {}
            for s, objects in self.index[p].items():
                for obj in objects:
                    table.setdefault(obj, []).append(s)
            self._inverse[p] = table
        return table.get(o, [])

    def all_objects(self, p: Node) -> set[Node]:
        return {o for objects in self.index[p].values() for o in objects}

    def types(self, s: Node) -> list[Node]:
        return self.index[_RDF_TYPE].get(s, [])

    def is_instance(self, node: Node, cls: Node) -> bool:
        """SHACL instance: ``node rdf:type/rdfs:subClassOf* cls``."""
        return node in self.instances(cls)

    def instances(self, cls: Node) -> set[Node]:
        """SHACL instances of ``cls`` (the nodes ``sh:targetClass cls`` reaches); cached."""
        found = self._instances.get(cls)
        if found is None:
            found = set()
            for c in self.schema.below(cls):
                found.update(self.subjects(_RDF_TYPE, c))
            self._instances[cls] = found
        return found


# -- the shapes ---------------------------------------------------------------------------


_CORE_PARAMETERS = {
    RDF.type,
    SH.name,
    SH.description,
    SH.message,
    SH.severity,
    SH.targetClass,
    SH.targetObjectsOf,
    SH.path,
    SH.minCount,
    SH.maxCount,
    SH.datatype,
    SH["class"],
    SH.minInclusive,
    SH.maxInclusive,
    SH.pattern,
    SH.minLength,
}
_SPARQL_PARAMETERS = {
    RDF.type,
    SH.name,
    SH.description,
    SH.message,
    SH.severity,
    SH.targetClass,
    SH.targetObjectsOf,
    SH.sparql,
}


@dataclass(frozen=True)
class _Shape:
    """What the evaluator needs of one shape of the shapes graph."""

    iri: URIRef
    message: str
    severity: Node
    target_classes: tuple[Node, ...]
    target_objects_of: tuple[Node, ...]
    # core (property shapes)
    path: Node | None = None
    path_node: Node | None = None  #: the sh:path node as the report shows it
    inverse: bool = False
    min_count: int | None = None
    max_count: int | None = None
    datatype: Node | None = None
    classes: tuple[Node, ...] = ()
    min_inclusive: Literal | None = None
    max_inclusive: Literal | None = None
    pattern: re.Pattern[str] | None = None
    min_length: int | None = None
    # SPARQL
    sparql: Callable[[_View, set[Node]], Iterator[Row]] | None = None


#: (this, bindings as the query projects them); "value" is the result's sh:value
Row = tuple[Node, dict[str, Node]]


@cache
def shapes() -> tuple[_Shape, ...]:
    """The shapes of ``shapes/scene.shapes.ttl``, ready for native evaluation (cached)."""
    from affordnav.knowledge.base import bundled

    sg = bundled().shapes
    found: list[_Shape] = []
    candidates = {s for s in sg.subjects(RDF.type, SH.PropertyShape)} | {
        s for s in sg.subjects(RDF.type, SH.NodeShape)
    }
    for iri in sorted(c for c in candidates if isinstance(c, URIRef)):
        found.append(_read_shape(sg, iri))
    return tuple(found)


def _one(sg: Graph, s: Node, p: Node) -> Node | None:
    values = list(sg.objects(s, p))
    if len(values) > 1:
        raise NativeUnsupported(f"{s}: more than one {p}")
    return values[0] if values else None


def _read_shape(sg: Graph, iri: URIRef) -> _Shape:
    predicates = set(sg.predicates(iri, None))
    message = _one(sg, iri, SH.message)
    common: dict[str, Any] = dict(
        iri=iri,
        message=str(message) if message is not None else "",
        severity=_one(sg, iri, SH.severity) or SH.Violation,
        target_classes=tuple(sorted(sg.objects(iri, SH.targetClass))),
        target_objects_of=tuple(sorted(sg.objects(iri, SH.targetObjectsOf))),
    )
    if SH.sparql in predicates:
        if predicates - _SPARQL_PARAMETERS or len(list(sg.objects(iri, SH.sparql))) != 1:
            raise NativeUnsupported(f"{iri}: a SPARQL shape with other parameters")
        function = _SPARQL.get(str(iri).rsplit("#", 1)[-1])
        if function is None:
            raise NativeUnsupported(f"{iri}: no native implementation of its SPARQL query")
        constraint = _one(sg, iri, SH.sparql)
        text = _one(sg, constraint, SH.message) if constraint is not None else None
        if text is not None:
            common["message"] = str(text)
        return _Shape(**common, sparql=function)
    unknown = predicates - _CORE_PARAMETERS
    if unknown or SH.path not in predicates:
        raise NativeUnsupported(f"{iri}: unsupported parameters {sorted(map(str, unknown))}")
    path = _one(sg, iri, SH.path)
    inverse = False
    path_node = path
    if isinstance(path, BNode):
        inner = _one(sg, path, SH.inversePath)
        if inner is None or set(sg.predicates(path, None)) != {SH.inversePath}:
            raise NativeUnsupported(f"{iri}: only IRI and inverse paths are supported")
        path, inverse = inner, True
    pattern = _one(sg, iri, SH.pattern)
    if pattern is not None:
        lit = pattern if isinstance(pattern, Literal) else None
        regex = str(lit.value) if lit is not None and lit.value is not None else str(pattern)
        compiled: re.Pattern[str] | None = re.compile(regex)
    else:
        compiled = None
    min_inc, max_inc = _one(sg, iri, SH.minInclusive), _one(sg, iri, SH.maxInclusive)
    return _Shape(
        **common,
        path=path,
        path_node=path_node,
        inverse=inverse,
        min_count=_int_param(_one(sg, iri, SH.minCount)),
        max_count=_int_param(_one(sg, iri, SH.maxCount)),
        datatype=_one(sg, iri, SH.datatype),
        classes=tuple(sg.objects(iri, SH["class"])),
        min_inclusive=min_inc if isinstance(min_inc, Literal) else None,
        max_inclusive=max_inc if isinstance(max_inc, Literal) else None,
        pattern=compiled,
        min_length=_int_param(_one(sg, iri, SH.minLength)),
    )


def _int_param(node: Node | None) -> int | None:
    return int(node.value) if isinstance(node, Literal) else None


@cache
def _predicates() -> tuple[Node, ...]:
    """Every predicate a shape reads, the schema predicates and rdf:type."""
    wanted: set[Node] = {RDF.type, *_SCHEMA_PREDICATES, *_SPARQL_READS}
    for shape in shapes():
        wanted.update(shape.target_objects_of)
        if shape.path is not None:
            wanted.add(shape.path)
    return tuple(sorted(wanted, key=str))


_TBOXES: dict[str, tuple[Index, _Schema]] = {}


def _tbox(kb: KnowledgeBase | None) -> tuple[Index, _Schema]:
    """The TBox's statements for the predicates read, and its schema facts (once per KB)."""
    kb = kb or bundled()
    hit = _TBOXES.get(kb.digest)
    if hit is None:
        index = _index(kb.tbox, _predicates())
        hit = _TBOXES[kb.digest] = (index, _schema(index))
    return hit


def _view(graph: Graph, kb: KnowledgeBase | None = None) -> _View:
    tbox_index, tbox_schema = _tbox(kb)
    index = _index(graph, _predicates())
    own_schema = any(index[p] for p in _SCHEMA_PREDICATES)  # the scene says something
    _merge(index, tbox_index)
    return _View(index, _schema(index) if own_schema else tbox_schema)


# -- evaluation ---------------------------------------------------------------------------


def check(
    graph: Graph, focus_nodes: Iterable[Node] | None = None, kb: KnowledgeBase | None = None
) -> list[NativeFinding]:
    """Every violation of the scene shapes in ``graph`` (scene ABox; the TBox of ``kb`` is
    added here).

    ``focus_nodes`` keeps only the results about those nodes (each is still checked against
    every shape that targets it).
    """
    view = _view(graph, kb)
    wanted = set(focus_nodes) if focus_nodes is not None else None
    findings: list[NativeFinding] = []
    known: dict[tuple[tuple[Node, ...], tuple[Node, ...]], set[Node]] = {}
    for shape in shapes():
        key = (shape.target_classes, shape.target_objects_of)
        targets = known.get(key)
        if targets is None:
            targets = set()
            for cls in shape.target_classes:
                targets |= view.instances(cls)
            for p in shape.target_objects_of:
                targets |= view.all_objects(p)
            if wanted is not None:
                targets &= wanted
            known[key] = targets
        if not targets:
            continue
        if shape.sparql is not None:
            findings.extend(_run_sparql(view, shape, targets))
        else:
            findings.extend(_run_core(view, shape, targets))
    return findings


ValueCheck = Callable[[_View, Node], bool]


def _value_checks(shape: _Shape) -> tuple[tuple[Node, ValueCheck], ...]:
    """(constraint component, test of one value node) for each value constraint of a shape."""
    checks: list[tuple[Node, ValueCheck]] = []
    if shape.datatype is not None:
        datatype = shape.datatype
        checks.append((SH.DatatypeConstraintComponent, lambda _v, v: _has_datatype(v, datatype)))
    for cls in shape.classes:
        checks.append((SH.ClassConstraintComponent, _class_check(cls)))
    if shape.min_inclusive is not None:
        low = shape.min_inclusive
        checks.append((SH.MinInclusiveConstraintComponent, lambda _v, v: _in_range(v, low, 1)))
    if shape.max_inclusive is not None:
        high = shape.max_inclusive
        checks.append((SH.MaxInclusiveConstraintComponent, lambda _v, v: _in_range(v, high, -1)))
    if shape.pattern is not None:
        pattern = shape.pattern
        checks.append(
            (
                SH.PatternConstraintComponent,
                lambda _v, v: not isinstance(v, BNode) and bool(pattern.search(_as_string(v))),
            )
        )
    if shape.min_length:  # sh:minLength 0 always passes
        length = shape.min_length
        checks.append(
            (
                SH.MinLengthConstraintComponent,
                lambda _v, v: not isinstance(v, BNode) and len(_as_string(v)) >= length,
            )
        )
    return tuple(checks)


def _class_check(cls: Node) -> ValueCheck:
    """sh:class: a non-literal that is a SHACL instance of ``cls``."""

    def ok(view: _View, v: Node) -> bool:
        return not isinstance(v, Literal) and view.is_instance(v, cls)

    return ok


def _run_core(view: _View, shape: _Shape, targets: set[Node]) -> Iterator[NativeFinding]:
    """sh:minCount, sh:maxCount and the value constraints of one property shape."""
    assert shape.path is not None
    path, inverse = shape.path, shape.inverse
    low = shape.min_count
    high = shape.max_count
    checks = _value_checks(shape)

    def result(focus: Node, component: Node, value: Node | None = None) -> NativeFinding:
        return NativeFinding(
            focus, shape.iri, shape.message, component, value, shape.severity, shape.path_node
        )

    table = view.index[path]
    for focus in targets:
        # index lists hold each statement once, so they are already value-node sets
        values = view.subjects(path, focus) if inverse else table.get(focus, ())
        n = len(values)
        if low is not None and n < low:
            yield result(focus, _MIN_COUNT)
        if high is not None and n > high:
            yield result(focus, _MAX_COUNT)
        for v in values:
            for component, ok in checks:
                if not ok(view, v):
                    yield result(focus, component, v)


_MIN_COUNT = SH.MinCountConstraintComponent
_MAX_COUNT = SH.MaxCountConstraintComponent
_XSD_STRING, _XSD_INTEGER, _XSD_BOOLEAN = XSD.string, XSD.integer, XSD.boolean
_XSD_FLOAT, _XSD_DECIMAL = XSD.float, XSD.decimal
_RDFS_LITERAL, _RDFS_DATATYPE, _LANG_STRING = RDFS.Literal, RDFS.Datatype, RDF.langString


def _has_datatype(v: Node, datatype: Node) -> bool:
    """sh:datatype as pyshacl 0.40 decides it (well-typed for the XSD types it knows)."""
    if not isinstance(v, Literal):
        return False
    if v.datatype == datatype:
        if getattr(v, "ill_typed", None) is True:
            return False
        return _value_fits(v.value, datatype)
    if datatype == _RDFS_LITERAL:
        return True
    if datatype == _RDFS_DATATYPE and v.datatype:
        return True
    if v.datatype is None and v.language is None and datatype == _XSD_STRING:
        return _value_fits(v.value, datatype)
    if datatype == _LANG_STRING and v.language:
        return _value_fits(v.value, datatype)
    return False


#: the Python value pyshacl requires of a well-typed literal; other datatypes: any value
_VALUE_TYPES: dict[Node, type | tuple[type, ...]] = {
    _XSD_STRING: (str, bytes),
    _LANG_STRING: (str, bytes),
    _XSD_INTEGER: int,
    _XSD_BOOLEAN: bool,
    _XSD_FLOAT: float,
    _XSD_DECIMAL: Decimal,
}


def _value_fits(value: object, datatype: Node) -> bool:
    kind = _VALUE_TYPES.get(datatype)
    return kind is None or isinstance(value, kind)


def _in_range(v: Node, bound: Literal, sign: int) -> bool:
    """sh:minInclusive (``sign`` 1: v >= bound) or sh:maxInclusive (-1: v <= bound)."""
    if not isinstance(v, Literal):
        return False
    if isinstance(v.value, str) != isinstance(bound.value, str):
        return False
    a, b = v.value, bound.value
    if (
        v.datatype in _NUMERIC
        and bound.datatype in _NUMERIC
        and type(a) in (int, float)
        and type(b) in (int, float)
        and not (isinstance(a, float) and math.isnan(a))
    ):
        return bool(a >= b) if sign > 0 else bool(a <= b)
    # anything unusual: exactly pyshacl's comparison
    from pyshacl.rdfutil.compare import compare_literal

    try:
        cmp = compare_literal(v, bound)
    except (TypeError, NotImplementedError):
        return False
    return bool(cmp >= 0) if sign > 0 else bool(cmp <= 0)


def _as_string(v: Node) -> str:
    """The string sh:pattern and sh:minLength test."""
    if (
        isinstance(v, Literal)
        and v.value is not None
        and (v.datatype is None or v.datatype == _LANG_STRING or v.datatype == _XSD_STRING)
    ):
        return str(v.value)
    return str(v)


def _run_sparql(view: _View, shape: _Shape, targets: set[Node]) -> Iterator[NativeFinding]:
    """Rows of the shape's query for its targets, deduplicated and formatted as in bulk mode."""
    assert shape.sparql is not None
    seen: set[tuple[Node, tuple[tuple[str, Node], ...]]] = set()
    for this, bound in shape.sparql(view, targets):
        key = (this, tuple(sorted(bound.items())))
        if key in seen:
            continue
        seen.add(key)
        message = shape.message
        for var, val in (("this", this), *bound.items()):
            for sigil in "?$":
                message = message.replace("{" + sigil + var + "}", str(val))
        yield NativeFinding(
            this,
            shape.iri,
            message,
            SH.SPARQLConstraintComponent,
            bound.get("value", this),
            shape.severity,
        )


# -- the SPARQL shapes, one function each (see the queries in shapes/scene.shapes.ttl) ------


def _local(iri: Node) -> str:
    """``REPLACE(STR(?t), "^.*[#/]", "")``."""
    return _LOCAL.sub("", str(iri))


def _name_list(names: list[str]) -> str:
    """``IF(?n = 0, "none", IF(?n = 1, ?first, …))`` of the type and class shapes."""
    n = len(names)
    if n == 0:
        return "none"
    first, last = min(names), max(names)
    if n == 1:
        return first
    if n == 2:
        return f"{first}, {last}"
    return f"{first}, ..., {last}"


def _integer(node: Node) -> int | None:
    """The value of a well-typed ``xsd:integer`` literal (what the queries' filters accept)."""
    if isinstance(node, Literal) and node.datatype == XSD.integer:
        value = node.value
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    return None


def _str(node: Node) -> str | None:
    """SPARQL ``STR``: lexical form or IRI; None (an error) for a blank node."""
    return None if isinstance(node, BNode) else str(node)


def _maps(view: _View) -> Iterator[tuple[Node, Node, int, Node, int, list[Node]]]:
    """``?map a an:GridMap ; an:width ?w ; an:height ?h`` with positive integer w, h."""
    for m in view.subjects(_RDF_TYPE, vocab.GridMap):
        for w in view.objects(m, vocab.width):
            wv = _integer(w)
            if wv is None or wv <= 0:
                continue
            for h in view.objects(m, vocab.height):
                hv = _integer(h)
                if hv is None or hv <= 0:
                    continue
                yield m, w, wv, h, hv, view.objects(m, vocab.occupancyRows)


def _map_source(view: _View, targets: set[Node]) -> Iterator[Row]:
    linked = view.all_objects(vocab.hasMap)
    for this in targets:
        if this not in linked and vocab.GridMap not in view.types(this):
            continue
        values = set(view.objects(this, vocab.occupancyRows)) | set(
            view.objects(this, vocab.rosMap)
        )
        if len(values) != 1:
            yield this, {"n": Literal(len(values))}


def _map_grid(view: _View, targets: set[Node]) -> Iterator[Row]:
    for this in targets:
        for rows in view.objects(this, vocab.occupancyRows):
            text = _str(rows)
            for w in view.objects(this, vocab.width):
                wv = _integer(w)
                if wv is None or wv <= 0:
                    continue
                for h in view.objects(this, vocab.height):
                    hv = _integer(h)
                    if hv is None or hv <= 0 or text is None:
                        continue
                    pattern = _grid_pattern(str(w), str(hv - 1))
                    if pattern is not None and not pattern.search(text):
                        yield this, {"w": w, "h": h}


@cache
def _grid_pattern(w: str, h_minus_1: str) -> re.Pattern[str] | None:
    """The query's REGEX; None where Python refuses it (a REGEX error: the row is dropped).

    rdflib lets that error escape (a width of 10**12 exceeds re's repetition limit) and
    pyshacl fails; SPARQL says an erroring FILTER drops the row, which is what happens here.
    """
    try:
        return re.compile("^([#.]{" + w + "}\n){" + h_minus_1 + "}[#.]{" + w + "}$")
    except (re.error, OverflowError):
        return None


def _cell_coordinates(
    view: _View, this: Node, prop: URIRef
) -> Iterator[tuple[Node, Node, int, Node, int]]:
    """Each ``(cell, x, int x, y, int y)`` of the cells ``this`` reaches by ``prop`` whose
    column and row are integers (a pair per combination, as the SPARQL join gives)."""
    for cell in view.objects(this, prop):
        for x in view.objects(cell, vocab.column):
            xv = _integer(x)
            if xv is None:
                continue
            for y in view.objects(cell, vocab.row):
                yv = _integer(y)
                if yv is not None:
                    yield cell, x, xv, y, yv


def _placement(prop: URIRef) -> Callable[[_View, set[Node]], Iterator[Row]]:
    def rows(view: _View, targets: set[Node]) -> Iterator[Row]:
        maps = list(_maps(view))
        for this in targets:
            for _cell, x, xv, y, yv in _cell_coordinates(view, this, prop):
                for _m, w, wv, h, hv, grids in maps:
                    if xv < 0 or yv < 0 or xv >= wv or yv >= hv:
                        problem = f"outside the {w}x{h} map"
                        yield this, {"x": x, "y": y, "problem": Literal(problem)}
                        continue
                    for grid in grids:
                        text = _str(grid)
                        if (
                            text is not None
                            and len(text) == hv * (wv + 1) - 1
                            and text[yv * (wv + 1) + xv] == "#"
                        ):
                            yield this, {"x": x, "y": y, "problem": Literal("a wall")}

    return rows


def _object_type(view: _View, targets: set[Node]) -> Iterator[Row]:
    leaf_types = view.schema.leaf_types
    for this in targets:
        leaf = {t for t in view.types(this) if t in leaf_types}
        if len(leaf) != 1:
            names = [_local(t) for t in leaf]
            yield this, {"n": Literal(len(leaf)), "types": Literal(_name_list(names))}


def _object_id_unique(view: _View, targets: set[Node]) -> Iterator[Row]:
    for this in targets:
        for oid in view.objects(this, vocab.objectId):
            for other in view.subjects(vocab.objectId, oid):
                if other != this:
                    yield this, {"id": oid, "other": other}


def _object_cell_in_map(view: _View, targets: set[Node]) -> Iterator[Row]:
    maps = list(_maps(view))
    for this in targets:
        for cell, x, xv, y, yv in _cell_coordinates(view, this, vocab.occupiesCell):
            for _m, w, wv, h, hv, _grids in maps:
                if xv < 0 or yv < 0 or xv >= wv or yv >= hv:
                    yield this, {"value": cell, "x": x, "y": y, "w": w, "h": h}


def _admitted_affordance(view: _View, targets: set[Node]) -> Iterator[Row]:
    schema = view.schema
    for this in targets:
        values = view.objects(this, vocab.hasAffordance)
        if not values:
            continue
        for t in view.types(this):
            admitted = schema.admitted(t)
            if not admitted:
                continue
            for value in values:
                for a in view.types(value):
                    if a in schema.verbs and a not in admitted:
                        affordance = _CAMEL.sub(r"\1_\2", _local(a)).lower()
                        yield (
                            this,
                            {
                                "value": value,
                                "affordance": Literal(affordance),
                                "type": Literal(_local(t)),
                            },
                        )


def _affordance_class(view: _View, targets: set[Node]) -> Iterator[Row]:
    verbs = view.schema.verbs
    for this in targets:
        classes = {a for a in view.types(this) if a in verbs}
        if len(classes) != 1:
            names = [_local(a) for a in classes]
            yield this, {"n": Literal(len(classes)), "classes": Literal(_name_list(names))}


_SPARQL: dict[str, Callable[[_View, set[Node]], Iterator[Row]]] = {
    "MapSourceShape": _map_source,
    "MapGridShape": _map_grid,
    "RobotPlacementShape": _placement(vocab.atCell),
    "TaskStartPlacementShape": _placement(vocab.startCell),
    "TaskGoalPlacementShape": _placement(vocab.goalCell),
    "ObjectTypeShape": _object_type,
    "ObjectIdUniqueShape": _object_id_unique,
    "ObjectCellInMapShape": _object_cell_in_map,
    "AdmittedAffordanceShape": _admitted_affordance,
    "AffordanceClassShape": _affordance_class,
}
#: predicates the SPARQL functions read besides shape paths and targets
_SPARQL_READS = (
    vocab.occupancyRows,
    vocab.rosMap,
    vocab.width,
    vocab.height,
    vocab.column,
    vocab.row,
    vocab.atCell,
    vocab.startCell,
    vocab.goalCell,
    vocab.objectId,
    vocab.occupiesCell,
    vocab.hasAffordance,
    vocab.hasMap,
)
