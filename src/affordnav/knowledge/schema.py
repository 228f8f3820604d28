"""The TBox axioms the native rule engine applies, compiled once into lookup tables.

The native engine does not implement OWL 2 DL. It applies the fragment of OWL 2 RL that the
affordnav TBox and its scene ABoxes need (see docs/rules.md, "Semantics"):

* class hierarchy: ``rdfs:subClassOf`` and ``owl:equivalentClass`` between named classes, and
  named conjuncts of ``owl:intersectionOf`` on the right-hand side (scm-sco, scm-eqc, scm-int);
  ``C ≡ D₁ ⊓ … ⊓ Dₙ`` with named ``Dᵢ`` also classifies members of all ``Dᵢ`` into ``C``
  (cls-int1);
* property hierarchy: ``rdfs:subPropertyOf`` / ``owl:equivalentProperty`` (prp-spo1, prp-eqp);
* ``owl:inverseOf``, ``owl:SymmetricProperty``, ``owl:TransitiveProperty`` (prp-inv, prp-symp,
  prp-trp);
* ``rdfs:domain`` / ``rdfs:range`` with named classes (prp-dom, prp-rng);
* ``owl:someValuesFrom`` / ``owl:allValuesFrom`` restrictions with a named filler, used as
  classes in their own right (cls-svf1, cls-avf, scm-svf1/2); together with the intersection
  rule this classifies ``Cart ⊑ SemanticObject ⊓ ∃hasAffordance.Movable`` under the defined
  class ``AffordsMoving`` exactly as a DL reasoner does;
* ``owl:oneOf`` enumerations (cls-oo);
* ``owl:disjointWith`` / ``owl:AllDisjointClasses`` only to decide ``differentFrom`` atoms.

Restrictions are given synthetic IRIs (``urn:x-affordnav-rules:some:…``) so they can sit in
the same class tables; they never appear in results.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from urllib.parse import quote

from rdflib import OWL, RDF, RDFS, Graph, URIRef
from rdflib.collection import Collection
from rdflib.term import Node

from affordnav.errors import AffordnavError

#: predicates whose presence in an ABox means it carries schema the engine must read
SCHEMA_PREDICATES: tuple[URIRef, ...] = (
    RDFS.subClassOf, OWL.equivalentClass, RDFS.subPropertyOf, OWL.equivalentProperty,
    OWL.inverseOf, RDFS.domain, RDFS.range, OWL.disjointWith,
)
SCHEMA_TYPES: tuple[URIRef, ...] = (
    OWL.SymmetricProperty, OWL.TransitiveProperty, OWL.AllDisjointClasses,
)
_KEY = "urn:x-affordnav-rules:"


def restriction_key(kind: str, prop: URIRef, filler: URIRef) -> URIRef:
    """The synthetic class name of ``∃prop.filler`` (kind ``some``) or ``∀prop.filler``."""
    return URIRef(f"{_KEY}{kind}:{quote(str(prop), safe='')}:{quote(str(filler), safe='')}")


def is_restriction_key(cls: Node) -> bool:
    return str(cls).startswith(_KEY)


#: at most this many (class, superclass) pairs, (property, superproperty) pairs or disjoint
#: pairs: the tables are closed, so a chain of n subclasses holds n²/2 pairs (a chain of
#: 8 000 classes took 60 s and 4.9 GB); the bundled TBox has 78 and 840
MAX_PAIRS = 1_000_000


class SchemaTooLarge(AffordnavError):
    """The closed tables of an ontology's axioms would exceed :data:`MAX_PAIRS` (exit code 2;
    :func:`affordnav.knowledge.rules.compile_rules` reports it as a TBoxError)."""

    exit_code = 2

    def __init__(self, what: str, found: int) -> None:
        self.what, self.found = what, found
        super().__init__(f"more than {MAX_PAIRS} {what} once closed transitively (a chain "
                         "of n subclasses has n²/2); affordnav refuses such a hierarchy")

    def __reduce__(self) -> tuple[type[SchemaTooLarge], tuple[str, int]]:
        return (type(self), (self.what, self.found))


def _closure(edges: Mapping[URIRef, set[URIRef]],
             nodes: Iterable[URIRef], what: str) -> dict[URIRef, frozenset[URIRef]]:
    """Reflexive-transitive closure of ``edges`` for every node, refused (SchemaTooLarge)
    as soon as it holds more than MAX_PAIRS pairs, so the work stops within the limit."""
    out: dict[URIRef, frozenset[URIRef]] = {}
    total = 0
    for start in nodes:
        seen = {start}
        stack = [start]
        while stack:
            for nxt in edges.get(stack.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
            if total + len(seen) > MAX_PAIRS:
                raise SchemaTooLarge(what, total + len(seen))
        total += len(seen)
        out[start] = frozenset(seen)
    return out


def _reclose(edges: Mapping[URIRef, set[URIRef]], affected: set[URIRef],
             supers: dict[URIRef, frozenset[URIRef]], total: int) -> int:
    """Close ``affected`` again in ``supers`` (in place), reusing the closures of the classes
    outside it, which reach no new edge and so are still whole; the new total of pairs,
    refused (SchemaTooLarge) past MAX_PAIRS."""
    total -= sum(len(supers[x]) for x in affected)
    for x in affected:
        seen = {x}
        stack = [x]
        while stack:
            for nxt in edges.get(stack.pop(), ()):
                if nxt in seen:
                    continue
                if nxt in affected:
                    seen.add(nxt)
                    stack.append(nxt)
                else:
                    seen |= supers[nxt]
        if total + len(seen) > MAX_PAIRS:
            raise SchemaTooLarge("class-superclass pairs", total + len(seen))
        total += len(seen)
        supers[x] = frozenset(seen)
    return total


def _check_pairs(count: int) -> None:
    """Refuse a table of disjoint pairs before it grows past MAX_PAIRS (an upper bound:
    pairs already present are counted again)."""
    if count > MAX_PAIRS:
        raise SchemaTooLarge("pairs of disjoint classes", count)


def _invert(table: Mapping[URIRef, frozenset[URIRef]]) -> dict[URIRef, frozenset[URIRef]]:
    inv: dict[URIRef, set[URIRef]] = defaultdict(set)
    for k, vs in table.items():
        for v in vs:
            inv[v].add(k)
    return {k: frozenset(v) for k, v in inv.items()}


def _list(graph: Graph, node: Node) -> list[Node]:
    try:
        return list(Collection(graph, node))
    except Exception:  # a malformed list is simply not an axiom we can use
        return []


@dataclass(frozen=True)
class Schema:
    """Closed lookup tables; the ``supers``/``subs`` accessors are reflexive."""

    superclasses: Mapping[URIRef, frozenset[URIRef]]
    subclasses: Mapping[URIRef, frozenset[URIRef]]
    superproperties: Mapping[URIRef, frozenset[URIRef]]
    subproperties: Mapping[URIRef, frozenset[URIRef]]
    inverses: Mapping[URIRef, frozenset[URIRef]]
    symmetric: frozenset[URIRef]
    transitive: frozenset[URIRef]
    domains: Mapping[URIRef, frozenset[URIRef]]
    ranges: Mapping[URIRef, frozenset[URIRef]]
    #: ``C ≡ D₁ ⊓ … ⊓ Dₙ``: (C, {Dᵢ}); conjuncts are named classes or restriction keys
    intersections: tuple[tuple[URIRef, frozenset[URIRef]], ...]
    #: ``∃p.D``: (key, p, D)
    some: tuple[tuple[URIRef, URIRef, URIRef], ...]
    #: ``∀p.D``: (key, p, D)
    only: tuple[tuple[URIRef, URIRef, URIRef], ...]
    #: ``C ≡ {a, b, …}``: (C, members)
    enumerations: tuple[tuple[URIRef, frozenset[URIRef]], ...]
    #: pairs of disjoint named classes, closed downwards under subclassing, both orders
    disjoint: frozenset[tuple[URIRef, URIRef]]

    def supers(self, cls: URIRef) -> frozenset[URIRef]:
        return self.superclasses.get(cls, frozenset((cls,)))

    def subs(self, cls: URIRef) -> frozenset[URIRef]:
        return self.subclasses.get(cls, frozenset((cls,)))

    def superprops(self, prop: URIRef) -> frozenset[URIRef]:
        return self.superproperties.get(prop, frozenset((prop,)))

    def subprops(self, prop: URIRef) -> frozenset[URIRef]:
        return self.subproperties.get(prop, frozenset((prop,)))


class _Reader:
    """Collects the axioms of one or more graphs."""

    def __init__(self) -> None:
        self.sub_c: dict[URIRef, set[URIRef]] = defaultdict(set)
        self.sub_p: dict[URIRef, set[URIRef]] = defaultdict(set)
        self.inverse: dict[URIRef, set[URIRef]] = defaultdict(set)
        self.symmetric: set[URIRef] = set()
        self.transitive: set[URIRef] = set()
        self.domain: dict[URIRef, set[URIRef]] = defaultdict(set)
        self.range: dict[URIRef, set[URIRef]] = defaultdict(set)
        self.intersections: set[tuple[URIRef, frozenset[URIRef]]] = set()
        self.some: set[tuple[URIRef, URIRef, URIRef]] = set()
        self.only: set[tuple[URIRef, URIRef, URIRef]] = set()
        self.enumerations: set[tuple[URIRef, frozenset[URIRef]]] = set()
        self.disjoint: set[tuple[URIRef, URIRef]] = set()

    def key(self, g: Graph, expr: Node) -> URIRef | None:
        """A class name for ``expr``: itself if named, a key for a supported restriction."""
        if isinstance(expr, URIRef):
            return expr
        prop = g.value(expr, OWL.onProperty)
        if not isinstance(prop, URIRef):
            return None
        for kind, pred, table in (("some", OWL.someValuesFrom, self.some),
                                  ("all", OWL.allValuesFrom, self.only)):
            filler = g.value(expr, pred)
            if isinstance(filler, URIRef):
                k = restriction_key(kind, prop, filler)
                table.add((k, prop, filler))
                return k
        return None

    def conjuncts(self, g: Graph, expr: Node) -> tuple[list[URIRef], bool]:
        """Class names of the conjuncts of an intersection and whether all were understood."""
        out: list[URIRef] = []
        complete = True
        for lst in g.objects(expr, OWL.intersectionOf):
            for member in _list(g, lst):
                k = self.key(g, member)
                if k is None:
                    complete = False
                else:
                    out.append(k)
        return out, complete and bool(out)

    def supers_of_expr(self, g: Graph, expr: Node) -> list[URIRef]:
        k = self.key(g, expr)
        return [k] if k is not None else self.conjuncts(g, expr)[0]

    def read(self, g: Graph) -> None:
        for c, d in g.subject_objects(RDFS.subClassOf):
            if isinstance(c, URIRef):
                self.sub_c[c].update(self.supers_of_expr(g, d))
        for c, d in g.subject_objects(OWL.equivalentClass):
            for named, expr in ((c, d), (d, c)):
                if not isinstance(named, URIRef):
                    continue
                k = self.key(g, expr)
                if k is not None:
                    self.sub_c[named].add(k)
                    self.sub_c[k].add(named)
                    continue
                conj, complete = self.conjuncts(g, expr)
                self.sub_c[named].update(conj)
                if complete:
                    self.intersections.add((named, frozenset(conj)))
                for lst in g.objects(expr, OWL.oneOf):
                    members = frozenset(m for m in _list(g, lst) if isinstance(m, URIRef))
                    self.enumerations.add((named, members))
        for p, q in g.subject_objects(RDFS.subPropertyOf):
            if isinstance(p, URIRef) and isinstance(q, URIRef):
                self.sub_p[p].add(q)
        for p, q in g.subject_objects(OWL.equivalentProperty):
            if isinstance(p, URIRef) and isinstance(q, URIRef):
                self.sub_p[p].add(q)
                self.sub_p[q].add(p)
        for p, q in g.subject_objects(OWL.inverseOf):
            if isinstance(p, URIRef) and isinstance(q, URIRef):
                self.inverse[p].add(q)
                self.inverse[q].add(p)
        self.symmetric.update(p for p in g.subjects(RDF.type, OWL.SymmetricProperty)
                              if isinstance(p, URIRef))
        self.transitive.update(p for p in g.subjects(RDF.type, OWL.TransitiveProperty)
                               if isinstance(p, URIRef))
        for table, pred in ((self.domain, RDFS.domain), (self.range, RDFS.range)):
            for p, d in g.subject_objects(pred):
                if isinstance(p, URIRef):
                    table[p].update(self.supers_of_expr(g, d))
        for c, d in g.subject_objects(OWL.disjointWith):
            if isinstance(c, URIRef) and isinstance(d, URIRef):
                self.disjoint.add((c, d))
        for node in g.subjects(RDF.type, OWL.AllDisjointClasses):
            for lst in g.objects(node, OWL.members):
                dm = [m for m in _list(g, lst) if isinstance(m, URIRef)]
                _check_pairs(len(self.disjoint) + len(dm) * (len(dm) - 1))
                self.disjoint.update((a, b) for a in dm for b in dm if a != b)


def build_schema(graphs: Iterable[Graph]) -> Schema:
    """Read the axioms listed in the module docstring from ``graphs`` (TBox, optional ABox)."""
    r = _Reader()
    for g in graphs:
        r.read(g)

    props: set[URIRef] = set(r.sub_p) | {q for qs in r.sub_p.values() for q in qs}
    superprops = _closure(r.sub_p, props, "property-superproperty pairs")
    subprops = _invert(superprops)

    def sp(p: URIRef) -> frozenset[URIRef]:
        return superprops.get(p, frozenset((p,)))

    edges: dict[URIRef, set[URIRef]] = defaultdict(set, {k: set(v) for k, v in r.sub_c.items()})
    classes: set[URIRef] = set(edges) | {d for ds in edges.values() for d in ds}
    classes |= {c for pair in r.disjoint for c in pair}
    classes |= {c for c, _ in r.intersections}
    restrictions = [(k, p, d, "some") for k, p, d in r.some] + [
        (k, p, d, "all") for k, p, d in r.only]
    classes |= {k for k, *_ in restrictions} | {d for _, _, d, _ in restrictions}
    # the restrictions by kind and filler: restriction subsumption pairs k1 with the k2 whose
    # filler is among d1's superclasses (each restriction against every other was quadratic:
    # a scene of 4 000 restriction classes took 22 s, x4.2 per doubling)
    by_filler: dict[tuple[str, URIRef], list[tuple[URIRef, URIRef]]] = defaultdict(list)
    of_filler: dict[URIRef, list[tuple[URIRef, URIRef, str]]] = defaultdict(list)
    for k, p, d, kind in restrictions:
        by_filler[(kind, d)].append((k, p))
        of_filler[d].append((k, p, kind))
    # the definitions C = D1 and ... and Dn by one of their conjuncts: a class holding all
    # conjuncts holds that one, so only the definitions under its superclasses are tried
    by_conjunct: dict[URIRef, list[tuple[URIRef, frozenset[URIRef]]]] = defaultdict(list)
    for c, conj in r.intersections:
        by_conjunct[min(conj)].append((c, conj))
    below: dict[URIRef, set[URIRef]] = defaultdict(set)  # the edges reversed
    for x, ds in edges.items():
        for d in ds:
            below[d].add(x)
    # classify to a fixpoint: restriction subsumption (scm-svf1/2, scm-avf1/2) and
    # membership of every class whose supers contain all conjuncts of a definition. The
    # rules are monotone, so the fixpoint is reached semi-naively: after the first round
    # only the classes that reach a new edge are closed again and tried again (recomputing
    # every closure in every round was cubic: a chain of 800 nested definitions took 25 s)
    supers = _closure(edges, classes, "class-superclass pairs")
    total = sum(len(v) for v in supers.values())
    changed: Iterable[URIRef] = classes
    sources: set[URIRef] = set()  # the classes given a new edge this round

    def add(x: URIRef, c: URIRef) -> None:
        # an edge to a class x already reaches changes no closure: it is left out (the edges
        # serve only the closures), else nested definitions made them dense, n² edges that
        # every closure walked again (n³: 800 nested definitions took 25 s)
        if c not in supers[x] and c not in edges[x]:
            edges[x].add(c)
            below[c].add(x)
            sources.add(x)

    while True:
        sources.clear()
        for d1 in changed:
            for k1, p1, kind1 in of_filler.get(d1, ()):
                for d2 in supers[d1]:
                    for k2, p2 in by_filler.get((kind1, d2), ()):
                        if k1 == k2:
                            continue
                        if kind1 == "some" and p2 in sp(p1):
                            add(k1, k2)
                        if kind1 == "all" and p1 in sp(p2):
                            add(k1, k2)
            if by_conjunct:
                held = supers[d1]
                for d in held:
                    for c, conj in by_conjunct.get(d, ()):
                        if d1 != c and conj <= held:
                            add(d1, c)
        if not sources:
            break
        # the classes whose closure can change: those that reach a source of a new edge
        affected = set(sources)
        stack = list(sources)
        while stack:
            for x in below.get(stack.pop(), ()):
                if x not in affected:
                    affected.add(x)
                    stack.append(x)
        total = _reclose(edges, affected, supers, total)
        changed = affected
    subs = _invert(supers)
    disjoint: set[tuple[URIRef, URIRef]] = set()
    for c, d in r.disjoint:
        below_c, below_d = subs.get(c, frozenset((c,))), subs.get(d, frozenset((d,)))
        _check_pairs(len(disjoint) + 2 * len(below_c) * len(below_d))
        for c2 in below_c:
            for d2 in below_d:
                disjoint.add((c2, d2))
                disjoint.add((d2, c2))
    return Schema(
        superclasses=supers,
        subclasses=subs,
        superproperties=superprops,
        subproperties=subprops,
        inverses={k: frozenset(v) for k, v in r.inverse.items()},
        symmetric=frozenset(r.symmetric),
        transitive=frozenset(r.transitive),
        domains={k: frozenset(v) for k, v in r.domain.items() if v},
        ranges={k: frozenset(v) for k, v in r.range.items() if v},
        intersections=tuple(sorted(r.intersections, key=_intersection_key)),
        some=tuple(sorted(r.some)),
        only=tuple(sorted(r.only)),
        enumerations=tuple(sorted(r.enumerations, key=_intersection_key)),
        disjoint=frozenset(disjoint),
    )


def has_schema(graph: Graph) -> bool:
    """Whether ``graph`` states any axiom :func:`build_schema` reads (cheap index lookups)."""
    return any((None, p, None) in graph for p in SCHEMA_PREDICATES) or any(
        (None, RDF.type, t) in graph for t in SCHEMA_TYPES
    )


def _intersection_key(entry: tuple[URIRef, frozenset[URIRef]]) -> tuple[str, list[str]]:
    """A total order on (class, conjuncts or members): frozensets compare by inclusion, a
    partial order under which ``sorted`` gave an order that changed with the hash seed."""
    named, conjuncts = entry
    return str(named), sorted(map(str, conjuncts))
