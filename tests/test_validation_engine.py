"""The generic engine on small synthetic shapes graphs, compared with plain pyshacl.

One case per SHACL Core component, target kind and path kind the engine supports (and the
SPARQL-based constraints in their three ways of running), each with violations. Every case is
checked twice: as written (no ``sh:message``, so pyshacl's default message texts must come out
the same) and with an ``sh:message`` on every shape. Plus a hypothesis test: random data under
one shapes graph that uses most components at once.
"""

from __future__ import annotations

import random
from collections import Counter

import pyoxigraph as ox
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, SH

from affordnav.validation.data import RdflibSource
from affordnav.validation.program import compile_shapes
from affordnav.validation.shacl import ValidationResult, validate
from random_shapes import PREFIXES

EX = "http://example.org/ns#"
ONTOLOGY = """
ex:Animal a owl:Class .
ex:Dog a owl:Class ; rdfs:subClassOf ex:Animal .
ex:Puppy a owl:Class ; rdfs:subClassOf ex:Dog .
ex:Cat a owl:Class ; rdfs:subClassOf ex:Animal .
ex:Rock a owl:Class .
"""


def _graph(text: str) -> Graph:
    return Graph().parse(data=PREFIXES + text, format="turtle")


def _results(result: ValidationResult) -> Counter[tuple[str, ...]]:
    g = result.report_graph
    out: Counter[tuple[str, ...]] = Counter()
    for r in g.objects(None, SH.result):
        path = g.value(r, SH.resultPath)
        out[(
            _key(g.value(r, SH.focusNode)),
            _key(g.value(r, SH.sourceShape)),
            str(g.value(r, SH.sourceConstraintComponent)),
            str(g.value(r, SH.resultSeverity)),
            _key(g.value(r, SH.value)),
            "|".join(sorted(str(m) for m in g.objects(r, SH.resultMessage))),
            _key(path),
        )] += 1
    return out


def _key(node: object) -> str:
    """Blank nodes compare by kind only (pyshacl clones them into its report)."""
    return "_:b" if isinstance(node, BNode) else str(node)


def with_messages(shapes: Graph) -> Graph:
    g = Graph()
    for t in shapes:
        g.add(t)
    for kind in (SH.NodeShape, SH.PropertyShape):
        for s in set(shapes.subjects(RDF.type, kind)):
            local = str(s).rsplit("#", 1)[-1] if isinstance(s, URIRef) else "blank"
            g.add((s, SH.message, Literal(f"violates {local}")))
    return g


def agree(shapes: str | Graph, data: str | Graph, *, ontology: str = ONTOLOGY,
          focus: list[URIRef] | None = None, messages: bool = False) -> ValidationResult:
    sg = shapes if isinstance(shapes, Graph) else _graph(shapes)
    if messages:
        sg = with_messages(sg)
    dg = data if isinstance(data, Graph) else _graph(data)
    og = _graph(ontology)
    reference = validate(dg, source="d.ttl", engine="pyshacl", bulk_sparql=False, shapes=sg,
                         ontology=og, focus_nodes=focus)
    native = validate(dg, source="d.ttl", shapes=sg, ontology=og, focus_nodes=focus)
    assert native.messages == reference.messages
    assert native.conforms == reference.conforms
    assert _results(native) == _results(reference)
    return reference


DATA = """
ex:rex a ex:Dog ; ex:p 1, 2, 3 ; ex:q 2 ; ex:name "Rex"@en, "Rex"@EN-gb, "Rex"@fr ;
    ex:friend ex:tom, ex:stone ; ex:age 7 ; ex:born "2019-05-01"^^xsd:date .
ex:tom a ex:Cat ; ex:p 5 ; ex:q 5 ; ex:name "Tom" ; ex:friend ex:rex ; ex:age "old" ;
    ex:born "2020-13-45"^^xsd:date .
ex:bud a ex:Puppy ; ex:p "x"^^xsd:integer, 2.5, "7"^^xsd:decimal ; ex:q 1 ;
    ex:friend [ ex:p 1 ] ; ex:age 1 .
ex:stone a ex:Rock ; ex:p ex:rex ; ex:q "a", "b" ; ex:name "pebble"@en .
ex:lonely a ex:Animal .
"""

CASES: dict[str, str] = {
    "class": """
    ex:ClassS a sh:NodeShape ; sh:targetSubjectsOf ex:p ; sh:class ex:Animal .
    ex:ClassT a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:class ex:Dog, ex:Animal .
    """,
    "implicit class target": """
    ex:Dog a rdfs:Class, sh:NodeShape ; sh:property [ sh:path ex:q ; sh:minCount 2 ] .
    """,
    "datatype": """
    ex:DtI a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:datatype xsd:integer .
    ex:DtD a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:born ; sh:datatype xsd:date .
    ex:DtS a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ;
        sh:datatype xsd:string .
    ex:DtL a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ;
        sh:datatype rdf:langString .
    ex:DtA a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:datatype rdfs:Literal .
    """,
    "node kind": """
    ex:K1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ; sh:nodeKind sh:IRI .
    ex:K2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:nodeKind sh:BlankNode .
    ex:K3 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:nodeKind sh:Literal .
    ex:K4 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ;
        sh:nodeKind sh:BlankNodeOrIRI .
    ex:K5 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:nodeKind sh:BlankNodeOrLiteral .
    ex:K6 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:nodeKind sh:IRIOrLiteral .
    """,
    "counts": """
    ex:Min a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:minCount 2 .
    ex:Max a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:maxCount 1 .
    ex:Zero a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:minCount 0 .
    ex:Inv a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path [ sh:inversePath ex:friend ] ;
        sh:minCount 1 ; sh:maxCount 1 .
    """,
    "value ranges": """
    ex:R1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:minInclusive 2 ;
        sh:maxExclusive 5 .
    ex:R2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:q ; sh:minExclusive "a" .
    ex:R3 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:born ;
        sh:maxInclusive "2020-01-01"^^xsd:date .
    ex:R4 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:age ; sh:minInclusive 1, 2.5 .
    """,
    "lengths": """
    ex:L1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:minLength 4 .
    ex:L2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ; sh:maxLength 24 .
    ex:L3 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:maxLength 1 .
    ex:L4 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ; sh:minLength 0 .
    """,
    "patterns": """
    ex:P1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:pattern "^r" ;
        sh:flags "i" .
    ex:P2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:pattern "^R", "x$" .
    ex:P3 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ; sh:pattern "tom" .
    """,
    "languages": """
    ex:G1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ;
        sh:languageIn ( "en" "fr-CA" ) .
    ex:G2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:uniqueLang true .
    ex:G3 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:uniqueLang false .
    ex:G4 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:name ; sh:languageIn ( "*" ) .
    """,
    "in and hasValue": """
    ex:N1 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:in ( 1 2 ex:rex ) .
    ex:N2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:q ; sh:hasValue 2, 5 .
    ex:N3 a sh:NodeShape ; sh:targetClass ex:Animal ; sh:hasValue ex:rex .
    ex:N4 a sh:NodeShape ; sh:targetNode ex:rex, ex:tom ; sh:in ( ex:rex ) .
    """,
    "property pairs": """
    ex:E a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:equals ex:q .
    ex:J a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:disjoint ex:q .
    ex:LT a sh:PropertyShape ; sh:targetClass ex:Dog ; sh:path ex:q ; sh:lessThan ex:age .
    ex:LE a sh:PropertyShape ; sh:targetClass ex:Cat ; sh:path ex:p ; sh:lessThanOrEquals ex:q .
    ex:JN a sh:NodeShape ; sh:targetClass ex:Animal ; sh:disjoint ex:friend .
    """,
    "logic": """
    ex:Not a sh:NodeShape ; sh:targetClass ex:Animal ; sh:not [ sh:class ex:Dog ] .
    ex:And a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:and ( [ sh:class ex:Dog ] ex:HasP ) .
    ex:HasP a sh:NodeShape ; sh:property [ sh:path ex:p ; sh:minCount 1 ] .
    ex:Or a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:or ( [ sh:class ex:Cat ] [ sh:class ex:Puppy ] ) .
    ex:Xone a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:xone ( [ sh:class ex:Dog ] ex:HasP ) .
    ex:Xone2 a sh:NodeShape ; sh:targetNode ex:rex ; sh:xone ( ex:HasP ex:HasP ) .
    ex:Nots a sh:NodeShape ; sh:targetNode ex:tom ; sh:not ex:HasP, [ sh:class ex:Cat ] .
    """,
    "node and property": """
    ex:Nd a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ; sh:node ex:Pet .
    ex:Pet a sh:NodeShape ; sh:class ex:Animal ;
        sh:property [ sh:path ex:p ; sh:maxCount 1 ] .
    ex:Pr a sh:NodeShape ; sh:targetClass ex:Dog ;
        sh:property ex:Inner, [ sh:path ex:age ; sh:datatype xsd:integer ] .
    ex:Inner a sh:PropertyShape ; sh:path ex:q ; sh:minCount 2 ; sh:targetNode ex:stone .
    ex:Two a sh:NodeShape ; sh:targetNode ex:bud ; sh:node ex:Pet, ex:HasQ .
    ex:HasQ a sh:NodeShape ; sh:property [ sh:path ex:q ; sh:minCount 2 ] .
    """,
    "qualified": """
    ex:Qual1 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:property [ sh:path ex:friend ; sh:qualifiedValueShape [ sh:class ex:Cat ] ;
                      sh:qualifiedMinCount 1 ; sh:qualifiedValueShapesDisjoint true ] ,
                    [ sh:path ex:friend ; sh:qualifiedValueShape [ sh:class ex:Animal ] ;
                      sh:qualifiedMaxCount 1 ; sh:qualifiedValueShapesDisjoint true ] .
    ex:Qual2 a sh:PropertyShape ; sh:targetClass ex:Dog ; sh:path ex:p ;
        sh:qualifiedValueShape [ sh:datatype xsd:integer ] ; sh:qualifiedMinCount 2 ;
        sh:qualifiedMaxCount 2 .
    """,
    "closed": """
    ex:C a sh:NodeShape ; sh:targetClass ex:Cat ; sh:closed true ;
        sh:ignoredProperties ( ex:name ) ;
        sh:property [ sh:path ex:p ] , [ sh:path ex:q ] .
    ex:C2 a sh:NodeShape ; sh:targetNode ex:lonely ; sh:closed true .
    ex:C3 a sh:NodeShape ; sh:targetNode ex:stone ; sh:closed false .
    """,
    "targets": """
    ex:TN a sh:NodeShape ; sh:targetNode ex:rex, ex:ghost, "a literal" ; sh:nodeKind sh:IRI .
    ex:TS a sh:NodeShape ; sh:targetSubjectsOf ex:age ; sh:class ex:Dog .
    ex:TO a sh:NodeShape ; sh:targetObjectsOf ex:friend ; sh:class ex:Cat .
    ex:TC a sh:NodeShape ; sh:targetClass ex:Dog ; sh:class ex:Puppy .
    """,
    "paths": """
    ex:Seq a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ( ex:friend ex:friend ex:p ) ;
        sh:maxCount 0 .
    ex:Alt a sh:PropertyShape ; sh:targetClass ex:Animal ;
        sh:path [ sh:alternativePath ( ex:p ex:q ) ] ; sh:maxCount 2 .
    ex:Star a sh:PropertyShape ; sh:targetClass ex:Animal ;
        sh:path [ sh:zeroOrMorePath ex:friend ] ; sh:maxCount 2 .
    ex:Plus a sh:PropertyShape ; sh:targetClass ex:Animal ;
        sh:path [ sh:oneOrMorePath ex:friend ] ; sh:class ex:Dog .
    ex:Opt a sh:PropertyShape ; sh:targetClass ex:Animal ;
        sh:path [ sh:zeroOrOnePath ex:friend ] ; sh:maxCount 1 .
    ex:Mix a sh:PropertyShape ; sh:targetClass ex:Animal ;
        sh:path ( [ sh:inversePath ex:friend ]
                  [ sh:alternativePath ( ex:p [ sh:zeroOrMorePath ex:q ] ) ] ) ;
        sh:datatype xsd:integer .
    """,
    "severities and deactivation": """
    ex:W a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:maxCount 1 ;
        sh:severity sh:Warning .
    ex:I a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:q ; sh:minCount 2 ;
        sh:severity sh:Info .
    ex:Off a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:p ; sh:minCount 9 ;
        sh:deactivated true .
    ex:UsesOff a sh:NodeShape ; sh:targetNode ex:rex ; sh:not ex:Off2 .
    ex:Off2 a sh:NodeShape ; sh:class ex:Dog ; sh:deactivated true .
    """,
    "sparql": """
    ex:onto a owl:Ontology ; sh:declare [ sh:prefix "ex" ;
        sh:namespace "http://example.org/ns#"^^xsd:anyURI ] , [ sh:prefix "xsd" ;
        sh:namespace "http://www.w3.org/2001/XMLSchema#"^^xsd:anyURI ] .
    ex:Q1 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:sparql [ sh:prefixes ex:onto ; sh:message "{$this} has p {?v} > q {?w}" ;
            sh:select '''SELECT $this ?v ?w WHERE { $this ex:p ?v ; ex:q ?w .
                FILTER (!isBlank(?v) && !isBlank(?w) && STR(?v) > STR(?w)) }''' ] .
    ex:Q2 a sh:PropertyShape ; sh:targetClass ex:Animal ; sh:path ex:friend ;
        sh:sparql [ sh:prefixes ex:onto ; sh:message "friend {?value} of {$this} has no ex:age" ;
            sh:select '''SELECT $this ?value WHERE { $this $PATH ?value .
                FILTER NOT EXISTS { ?value ex:age ?a } }''' ] .
    ex:Q3 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:sparql [ sh:prefixes ex:onto ;
            sh:select '''SELECT $this ?path ?value WHERE { $this ?path ?value .
                FILTER (?path = ex:q && isLiteral(?value) && datatype(?value) = xsd:string) }''' ] .
    ex:Q4 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:sparql [ sh:prefixes ex:onto ; sh:message "first p of {$this}: {?v}" ;
            sh:select '''SELECT $this ?v WHERE { $this ex:p ?v FILTER (isLiteral(?v)) }
                ORDER BY STR(?v) LIMIT 1''' ] .
    ex:Q5 a sh:NodeShape ; sh:targetNode ex:rex, ex:tom ;
        sh:sparql [ sh:prefixes ex:onto ; sh:message "there is a rock {?value}" ;
            sh:select "SELECT ?value WHERE { ?value a ex:Rock }" ] .
    ex:Q6 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:sparql [ sh:prefixes ex:onto ; sh:deactivated true ;
            sh:select "SELECT $this WHERE { $this a ?t }" ] .
    ex:Q7 a sh:NodeShape ; sh:targetClass ex:Animal ;
        sh:sparql [ sh:prefixes ex:onto ; sh:message "{$this} has {?n} p values" ;
            sh:select '''SELECT $this ?n WHERE {
                { SELECT $this (COUNT(?v) AS ?n) WHERE { $this a ?c OPTIONAL { $this ex:p ?v } }
                  GROUP BY $this }
                FILTER (?n != 1) }''' ] .
    ex:Q8 a sh:NodeShape ; sh:targetClass ex:Animal ; sh:message "nested {$this}" ;
        sh:sparql [ sh:prefixes ex:onto ; sh:select '''SELECT $this WHERE {
            OPTIONAL { $this ex:age ?a } FILTER (!BOUND(?a)) }''' ] .
    ex:Q9 a sh:NodeShape ; sh:targetClass ex:Dog ; sh:node ex:Q1 .
    """,
}


@pytest.mark.parametrize("messages", [False, True], ids=["default messages", "sh:message"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_each_component_agrees_with_pyshacl(case: str, messages: bool) -> None:
    result = agree(CASES[case], DATA, messages=messages)
    assert not result.conforms, case  # every case has violations


def test_focus_nodes_inject_into_sparql_like_pyshacl() -> None:
    shapes = CASES["sparql"].replace("ex:Q9 a sh:NodeShape ; sh:targetClass ex:Dog ;", "ex:Q9")
    for focus in ([URIRef(EX + "rex")], [URIRef(EX + "tom"), URIRef(EX + "bud")]):
        agree(shapes, DATA, focus=focus)
        agree(CASES["counts"], DATA, focus=focus)


def _counting_shape(name: str, predicate: str, message: str) -> str:
    """A shape reporting, for each animal, how many ``predicate`` statements its classes
    have (a count sees a statement the data restates from the ontology twice if it is
    stored twice)."""
    return f"""
ex:{name} a sh:NodeShape ; sh:targetClass ex:Animal ; sh:sparql [
    sh:message "{{?n}} {message}" ;
    sh:select '''SELECT $this ?n WHERE {{
        {{ SELECT $this (COUNT(*) AS ?n) WHERE {{ $this a ?t . ?t <{predicate}> ?c }}
          GROUP BY $this }} }}''' ] .
"""


RESTATING_SHAPES = """
ex:Pairs a sh:NodeShape ; sh:targetClass ex:Animal ; sh:sparql [
    sh:message "{?t} under {?c}" ;
    sh:select '''SELECT $this ?t ?c WHERE {
        $this a ?t . ?t <http://www.w3.org/2000/01/rdf-schema#subClassOf> ?c }''' ] .
""" + _counting_shape("Counted", "http://www.w3.org/2000/01/rdf-schema#subClassOf",
                      "superclass statements")


def test_data_that_restates_the_ontology_counts_each_statement_once() -> None:
    """pyshacl validates the data graph merged with the ontology: a statement in both is one
    statement. The engine keeps the ontology in a graph of its own for a focused validation
    and for a pyoxigraph store, where a default graph of two graphs would match it twice."""
    data = "ex:rex a ex:Puppy . ex:Puppy rdfs:subClassOf ex:Dog . ex:tom a ex:Cat ."
    whole = agree(RESTATING_SHAPES, data)
    rex = "d.ttl: rex <http://example.org/ns#rex>"
    tom = "d.ttl: tom <http://example.org/ns#tom>"
    assert sorted(whole.messages) == [
        f"{rex} 1 superclass statements",
        f"{rex} http://example.org/ns#Puppy under http://example.org/ns#Dog",
        f"{tom} 1 superclass statements",
        f"{tom} http://example.org/ns#Cat under http://example.org/ns#Animal",
    ]
    agree(RESTATING_SHAPES, data, focus=[URIRef(EX + "rex")])

    store = ox.Store()
    store.load((PREFIXES + data).encode(), format=ox.RdfFormat.TURTLE)
    before = set(store)
    on_store = validate(store, source="d.ttl", shapes=_graph(RESTATING_SHAPES),
                        ontology=_graph(ONTOLOGY))
    assert _results(on_store) == _results(whole)
    # the data as it was, beside the ontology's own graph (docs/shapes.md); no scratch left
    assert {q for q in store if q.graph_name == ox.DefaultGraph()} == before
    assert all(str(g.value).startswith("urn:x-affordnav:shacl-ontology:")
               for g in store.named_graphs())

    class Wrapped:  # a data source of one's own (the DataSource protocol), not an rdflib one
        def __init__(self, graph: Graph) -> None:
            self.inner = RdflibSource(graph)
            self.index, self.label = self.inner.index, self.inner.label
            self.predicate_objects, self.triples = self.inner.predicate_objects, self.inner.triples

    program = compile_shapes(_graph(RESTATING_SHAPES), _graph(ONTOLOGY))
    graph = _graph(data)

    def found(source: object) -> list[tuple[str, str, str]]:
        return sorted((str(f.focus), str(f.shape), str(f.messages))
                      for f in program.validate(source))  # type: ignore[arg-type]

    assert found(Wrapped(graph)) == found(graph) and len(found(graph)) == 4


CORE_PATH_SHAPE = """
ex:Untyped a sh:NodeShape ; sh:targetClass ex:Animal ;
    sh:property [ sh:path ( ex:q rdf:type ) ; sh:maxCount 0 ] .
"""


def test_a_callers_blank_node_is_not_one_of_the_ontologys() -> None:
    """The ontology goes into a caller's store beside the data, asked as one graph: its blank
    nodes must not take labels a caller may have given its own (they were numbered b1, b2, …
    once, so a hand-made ``BlankNode("b1")`` was the ontology's first restriction)."""
    shapes = """
ex:Linked a sh:NodeShape ; sh:targetClass ex:Animal ; sh:sparql [
    sh:message "{?n} typed links" ;
    sh:select '''SELECT $this ?n WHERE {
        { SELECT $this (COUNT(?t) AS ?n) WHERE { $this <http://example.org/ns#q> ?b . ?b a ?t }
          GROUP BY $this }
        FILTER (?n > 0) }''' ] .
"""
    ontology = ONTOLOGY + "ex:Dog rdfs:subClassOf [ a owl:Restriction ; owl:onProperty ex:q ] ."
    data = "ex:rex a ex:Dog ; ex:q _:b1 ."
    assert agree(shapes, data, ontology=ontology).conforms  # pyshacl: the link has no type
    store = ox.Store()
    rex, dog = ox.NamedNode(EX + "rex"), ox.NamedNode(EX + "Dog")
    store.add(ox.Quad(rex, ox.NamedNode(str(RDF.type)), dog))
    store.add(ox.Quad(rex, ox.NamedNode(EX + "q"), ox.BlankNode("b1")))
    for _ in range(2):  # the ontology's graph is added once and then reused
        on_store = validate(store, source="d.ttl", shapes=_graph(shapes),
                            ontology=_graph(ontology))
        assert on_store.conforms, on_store.messages
    # an rdflib graph: the inoculated ontology's cloned blank nodes are not the data's either
    for label in ("b1", "inoc1"):
        graph = _graph("ex:rex a ex:Dog .")
        graph.add((URIRef(EX + "rex"), URIRef(EX + "q"), BNode(label)))
        assert agree(shapes + CORE_PATH_SHAPE, graph, ontology=ontology).conforms


def test_a_restated_label_counts_once_whatever_the_case_of_its_language_tag() -> None:
    """rdflib holds "Dog"@EN and "Dog"@en as one term, so the merged data graph has one
    label statement; the data's copy is left out of the engine's store as well."""
    shapes = _counting_shape("Labels", "http://www.w3.org/2000/01/rdf-schema#label",
                             "labels of its class")
    ontology = ONTOLOGY + 'ex:Dog rdfs:label "Dog"@en .'
    data = 'ex:rex a ex:Dog . ex:Dog rdfs:label "Dog"@EN .'
    for focus in (None, [URIRef(EX + "rex")]):
        result = agree(shapes, data, ontology=ontology, focus=focus)
        assert result.messages == ["d.ttl: rex <http://example.org/ns#rex> 1 labels of its class"]


def test_a_sparql_result_names_the_data_term_as_written() -> None:
    """pyoxigraph canonicalises literals ("1.50" → "1.5", "EN" → "en"); messages keep the
    data's own terms."""
    shapes = """
        ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [
            sh:message "{?v} / {?l}" ;
            sh:select '''SELECT $this ?v ?l WHERE {
                $this <http://example.org/ns#d> ?v ; <http://example.org/ns#l> ?l }''' ] .
    """
    data = 'ex:a ex:d "1.50"^^xsd:decimal ; ex:l "x"@EN .'
    result = agree(shapes, data)
    assert result.messages == ["d.ttl: a <http://example.org/ns#a> 1.50 / x"]


def test_sh_less_than_on_blank_nodes_is_a_violation() -> None:
    """pyshacl stops with an error here; the specification calls it a violation."""
    shapes = _graph("""ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ;
                       sh:lessThan ex:q .""")
    data = _graph("ex:a ex:p [ ] ; ex:q 1 .")
    program = compile_shapes(shapes, Graph())
    (finding,) = program.validate(data)
    assert finding.component == SH.LessThanConstraintComponent


def test_the_inverse_of_a_sequence_walks_it_backwards() -> None:
    """^(ex:a/ex:b) is ^ex:b/^ex:a (SPARQL); pyshacl 0.40 walks ^ex:a/^ex:b."""
    shapes = _graph("""ex:S a sh:PropertyShape ; sh:targetNode ex:z ;
        sh:path [ sh:inversePath ( ex:a ex:b ) ] ; sh:maxCount 0 .""")
    data = _graph("ex:x ex:a ex:y . ex:y ex:b ex:z .")
    (finding,) = compile_shapes(shapes, Graph()).validate(data)
    assert finding.focus == URIRef(EX + "z")
    oracle = list(data.query(f"SELECT ?v WHERE {{ ?v <{EX}a>/<{EX}b> <{EX}z> }}"))
    assert [r[0] for r in oracle] == [URIRef(EX + "x")]  # type: ignore[index]


# -- random data under one shapes graph using most components --------------------------------

KITCHEN_SINK = "\n".join(CASES[c] for c in (
    "class", "datatype", "counts", "value ranges", "lengths", "patterns", "languages",
    "in and hasValue", "logic", "node and property", "qualified", "closed", "paths",
    "severities and deactivation", "sparql"))

_NODES = [f"ex:n{i}" for i in range(5)]
_CLASSES = ["ex:Animal", "ex:Dog", "ex:Puppy", "ex:Cat", "ex:Rock"]
_VALUES = [*_NODES, "1", "2", "5", '"x"^^xsd:integer', "2.5", '"a"', '"b"', '"Rex"@en', '"Rex"@fr',
           '"tom"@EN-gb', '"2019-05-01"^^xsd:date', "true", "[ ex:p 1 ]"]


def _random_data(rnd: random.Random) -> str:
    lines = []
    for node in _NODES:
        for _ in range(rnd.randint(0, 2)):
            lines.append(f"{node} a {rnd.choice(_CLASSES)} .")
        for p in ("ex:p", "ex:q", "ex:name", "ex:friend", "ex:age", "ex:born"):
            for _ in range(rnd.choice([0, 0, 1, 1, 2, 3])):
                value = rnd.choice(_NODES if p == "ex:friend" and rnd.random() < 0.7 else _VALUES)
                lines.append(f"{node} {p} {value} .")
    return "\n".join(lines)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_data_under_many_components_agrees(seed: int) -> None:
    agree(KITCHEN_SINK, _random_data(random.Random(seed)))



@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_data_that_restates_the_ontology_agrees(seed: int) -> None:
    """Random data restating some of the ontology's statements (the engine keeps the ontology
    in a graph of its own: each statement must still count once). Validated whole it is
    pyshacl's report; for a few focus nodes it is exactly that report's results about those
    nodes. (pyshacl's own focused mode is not the reference there: on this data it skips some
    results of nested shapes, such as an ``sh:node`` on a value outside the list, that its
    whole validation reports for the same focus node.)"""
    rnd = random.Random(seed)
    restated = [line for line in ONTOLOGY.strip().splitlines() if rnd.random() < 0.5]
    data = _random_data(rnd) + "\n" + "\n".join(restated)
    names = [f"n{i}" for i in range(5) if rnd.random() < 0.5]
    shapes = KITCHEN_SINK + RESTATING_SHAPES
    graph = _graph(data)  # one parse: its blank nodes named alike in both reports
    whole = agree(shapes, graph)
    focused = validate(graph, source="d.ttl", shapes=_graph(shapes),
                       ontology=_graph(ONTOLOGY), focus_nodes=[URIRef(EX + n) for n in names])
    assert sorted(focused.messages) == sorted(
        m for m in whole.messages if m.split()[1] in names)
