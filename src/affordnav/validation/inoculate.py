"""The part of the TBox that SHACL validation sees, exactly as pyshacl mixes it in.

pyshacl's ``ont_graph`` does not add the whole ontology to the data graph: it "inoculates"
it (``pyshacl.rdfutil.inoculate``, pyshacl 0.26–0.40): every RDFS/OWL class, property type
and ``owl:NamedIndividual`` declared in the ontology (a named individual with all its
statements, deep), every statement whose predicate is an RDFS/OWL axiom property
(``rdfs:subClassOf``, ``rdfs:label``, ``owl:equivalentClass``, ...), blank-node structures
they reach (copied afresh each time they are reached, up to depth 10), and the statements
pointing at the named individuals. So ``sh:targetClass`` reaches subclass instances, and
SPARQL constraints can read the classes' annotations when classes are punned individuals.

This module computes that set once, from the ontology alone (it does not depend on the data),
so both engines validate the same graph: the data graph plus ``inoculated(ontology)``.
"""

from __future__ import annotations

from itertools import chain

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS
from rdflib.term import Node

from affordnav.rdf_terms import ENGINE_BLANK_PREFIX

Triple = tuple[Node, Node, Node]

_RDFS_CLASSES = (RDFS.Class, RDFS.Container, RDFS.ContainerMembershipProperty, RDFS.Datatype,
                 RDFS.Literal, RDFS.Resource)
_OWL_CLASSES = tuple(OWL[n] for n in (
    "AllDifferent", "AllDisjointClasses", "AllDisjointProperties", "Annotation",
    "AnnotationProperty", "AsymmetricProperty", "Axiom", "Class", "DataRange", "DatatypeProperty",
    "DeprecatedClass", "DeprecatedProperty", "FunctionalProperty", "InverseFunctionalProperty",
    "IrreflexiveProperty", "NamedIndividual", "NegativePropertyAssertion", "ObjectProperty",
    "Ontology", "OntologyProperty", "ReflexiveProperty", "Restriction", "SymmetricProperty",
    "TransitiveProperty"))
_RDFS_PROPERTIES = (RDFS.comment, RDFS.domain, RDFS.isDefinedBy, RDFS.label, RDFS.member,
                    RDFS.range, RDFS.seeAlso, RDFS.subClassOf, RDFS.subPropertyOf)
_OWL_PROPERTIES = tuple(OWL[n] for n in (
    "allValuesFrom", "annotatedProperty", "annotatedSource", "annotatedTarget",
    "assertionProperty", "cardinality", "complementOf", "datatypeComplementOf", "differentFrom",
    "disjointUnionOf", "disjointWith", "distinctMembers", "equivalentClass", "equivalentProperty",
    "hasKey", "hasSelf", "hasValue", "intersectionOf", "inverseOf", "maxCardinality",
    "maxQualifiedCardinality", "members", "minCardinality", "minQualifiedCardinality", "onClass",
    "onDataRange", "onDatatype", "onProperties", "onProperty", "oneOf", "propertyChainAxiom",
    "propertyDisjointWith", "qualifiedCardinality", "sameAs", "someValuesFrom",
    "sourceIndividual", "targetIndividual", "targetValue", "unionOf", "withRestrictions",
    "backwardCompatibleWith", "deprecated", "incompatibleWith", "priorVersion", "versionInfo",
    "bottomDataProperty", "topDataProperty", "bottomObjectProperty", "topObjectProperty",
    "imports", "versionIRI"))
_MAX_DEPTH = 10


class _Cloner:
    """pyshacl's ``clone_node``/``clone_blank_node``/``clone_list``, writing into ``out``."""

    def __init__(self, source: Graph) -> None:
        self.g = source
        self.out: set[Triple] = set()
        self._fresh = 0

    def bnode(self) -> BNode:
        self._fresh += 1
        return BNode(f"{ENGINE_BLANK_PREFIX}inoc{self._fresh}")  # not a data label

    def node(self, node: Node, recursion: int = 0, deep: bool = False) -> Node:
        if isinstance(node, Literal):
            return Literal(str(node), lang=node.language, datatype=node.datatype)
        if isinstance(node, BNode):
            return self.blank(node, recursion + 1)
        if not isinstance(node, URIRef):
            raise ValueError(f"cannot clone {node!r}")
        new = URIRef(str(node))
        if deep:
            if recursion >= _MAX_DEPTH:
                return new
            predicates = set(self.g.predicates(node))
            if not predicates:
                return new
            if RDF.first in predicates:
                return self.list(node, recursion)
            for p in predicates:
                cp = self.node(p, recursion + 1)
                for o in list(self.g.objects(node, p)):
                    if p == OWL.sameAs and o == node:
                        co = self.node(o, recursion + 1)
                    else:
                        co = self.node(o, recursion + 1, deep=True)
                    self.out.add((new, cp, co))
        return new

    def blank(self, node: BNode, recursion: int = 0) -> BNode:
        cloned = self.bnode()
        if recursion >= _MAX_DEPTH:
            return cloned
        predicates = set(self.g.predicates(node))
        if not predicates:
            return cloned
        if RDF.first in predicates:
            return self.list(node, recursion)  # type: ignore[return-value]
        for p in predicates:
            cp = self.node(p, recursion + 1)
            for o in list(self.g.objects(node, p)):
                if p == OWL.sameAs and o == node:
                    co = self.node(o, recursion + 1)
                else:
                    co = self.node(o, recursion + 1)
                self.out.add((cloned, cp, co))
        return cloned

    def list(self, head: Node, recursion: int) -> Node:
        """pyshacl's ``clone_list`` (``keepid=False``): the items cloned shallowly into fresh
        cells; a named list head keeps its IRI."""
        first_cell: Node = self.bnode() if isinstance(head, BNode) else URIRef(str(head))
        cell: Node | None = None
        node: Node | None = head
        seen: set[Node] = set()
        while node is not None and node != RDF.nil and node not in seen:
            seen.add(node)
            item = self.g.value(node, RDF.first)
            if item is None:
                break
            if cell is None:
                cell = first_cell
            else:
                nxt = self.bnode()
                self.out.discard((cell, RDF.rest, RDF.nil))
                self.out.add((cell, RDF.rest, nxt))
                cell = nxt
            self.out.add((cell, RDF.first, self.node(item, recursion + 1)))
            self.out.add((cell, RDF.rest, RDF.nil))
            node = self.g.value(node, RDF.rest)
        return first_cell


def inoculated(ontology: Graph) -> frozenset[Triple]:
    """The statements pyshacl adds to a data graph for ``ont_graph=ontology``."""
    c = _Cloner(ontology)
    blanks: dict[Node, Node] = {}
    named: dict[Node, Node] = {}

    def blank(s: BNode) -> Node:
        if s not in blanks:
            blanks[s] = c.blank(s)
        return blanks[s]

    for cls in chain(_RDFS_CLASSES, _OWL_CLASSES):
        for s in list(ontology.subjects(RDF.type, cls)):
            if isinstance(s, BNode):
                new_s = blank(s)
            elif cls == OWL.NamedIndividual:
                if s not in named:
                    named[s] = c.node(s, deep=True)
                new_s = named[s]
            else:
                new_s = c.node(s)
            c.out.add((new_s, RDF.type, cls))
    for prop in chain(_RDFS_PROPERTIES, _OWL_PROPERTIES):
        for s2, o2 in list(ontology.subject_objects(prop)):
            new_s = blank(s2) if isinstance(s2, BNode) else s2
            c.out.add((new_s, prop, blank(o2) if isinstance(o2, BNode) else o2))
    for individual in named:
        for s3, p3 in list(ontology.subject_predicates(object=individual)):
            if isinstance(p3, (Literal, BNode)):
                continue
            c.out.add((blank(s3) if isinstance(s3, BNode) else s3, p3, individual))
    return frozenset(c.out)
