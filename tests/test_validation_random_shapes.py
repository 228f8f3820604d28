"""The generic engine on random shapes graphs (not only random data), compared with pyshacl.

``random_shapes.py`` draws a shapes graph using every SHACL Core target, path and component
(and a few SPARQL-based constraints) and small data for it; both engines must give the same
report (conforms, every result's focus node, path, value, source shape, component, severity
and messages). Then one regression test per divergence the random graphs found, each on
the smallest shapes and data that showed it.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pyshacl.errors import ReportableRuntimeError
from rdflib import Graph, URIRef

from affordnav.errors import AffordnavError, ShapesError
from affordnav.validation import paths, shacl
from affordnav.validation.program import compile_shapes
from affordnav.validation.shacl import ValidationResult, validate
from random_shapes import ONTOLOGY, PREFIXES, data_graph, shapes_graph
from test_validation_engine import _results  # the one report comparison

EX = "http://example.org/ns#"


def _graph(text: str) -> Graph:
    return Graph().parse(data=PREFIXES + text, format="turtle")


def _pyshacl(shapes: Graph, data: Graph, ontology: Graph) -> ValidationResult:
    """Plain pyshacl, with no fallback: ``validate(engine="pyshacl")`` answers with the
    generic engine where rdflib breaks, which would hide a divergence."""
    program = compile_shapes(shapes, ontology, source="s.ttl")
    return shacl._validate_pyshacl(program, shapes, ontology, data, "d.ttl", Path("."), None,
                                   False)


def agree(shapes_text: str, data_text: str) -> ValidationResult:
    shapes, data, ontology = _graph(shapes_text), _graph(data_text), _graph(ONTOLOGY)
    native = validate(data, source="d.ttl", shapes=shapes, ontology=ontology)
    try:
        reference = _pyshacl(shapes, data, ontology)
    except (ReportableRuntimeError, TypeError) as exc:
        # pyshacl stops at sh:lessThan on a blank node or an ill-typed literal (perhaps in a
        # nested shape); SHACL calls it a violation, and so does the generic engine
        # (docs/shapes.md)
        assert "sh:lessThan" in shapes_text, exc
        assert "to compare a BlankNode" in str(exc) or "not supported between" in str(exc)
        return native
    except ArithmeticError:  # pyshacl: a NaN against a decimal (the engine: a violation)
        assert "NaN" in data_text
        return native
    assert native.conforms == reference.conforms
    assert _results(native) == _results(reference)
    assert native.messages == reference.messages
    return native


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_shapes_on_random_data_agree_with_pyshacl(seed: int) -> None:
    rnd = random.Random(seed)
    shapes = shapes_graph(rnd)
    try:
        compile_shapes(_graph(shapes), _graph(ONTOLOGY), source="s.ttl")
    except ShapesError as exc:  # a shapes graph pyshacl refuses too (two sh:minCount, ...)
        assert "\n" not in str(exc) and str(exc).startswith("s.ttl: ")
        return
    agree(shapes, data_graph(rnd))


def test_the_generator_reaches_every_component() -> None:
    """A fixed run of the generator uses every SHACL Core constraint and target it claims."""
    text = "\n".join(shapes_graph(random.Random(seed)) for seed in range(150))
    for word in ("targetClass", "targetNode", "targetSubjectsOf", "targetObjectsOf",
                 "rdfs:Class, sh:NodeShape",
                 "owl:Class, sh:NodeShape", "inversePath", "alternativePath", "zeroOrMorePath",
                 "oneOrMorePath", "zeroOrOnePath", "sh:path (", "sh:class", "sh:datatype",
                 "sh:nodeKind", "sh:minCount", "sh:maxCount", "sh:minInclusive",
                 "sh:maxExclusive", "sh:minLength", "sh:maxLength", "sh:pattern", "sh:flags",
                 "sh:languageIn", "sh:uniqueLang", "sh:equals", "sh:disjoint", "sh:lessThan ",
                 "sh:lessThanOrEquals", "sh:not", "sh:and", "sh:or", "sh:xone", "sh:node ",
                 "sh:property", "sh:qualifiedValueShape", "sh:qualifiedMinCount",
                 "sh:qualifiedMaxCount", "sh:qualifiedValueShapesDisjoint", "sh:closed",
                 "sh:ignoredProperties", "sh:hasValue", "sh:in", "sh:deactivated",
                 "sh:severity", "sh:message", "sh:sparql", "$PATH"):
        assert word in text, word


# -- the divergences the random shapes found -----------------------------------------------


def test_less_than_between_a_number_and_an_iri_is_a_violation() -> None:
    """sh:lessThan(OrEquals) of a number against an IRI: the values cannot be compared, a
    violation (SHACL 1.0 §4.5.3; pyshacl too). The engine took every rdflib term for text,
    since each is a ``str``, and compared the number with the IRI's characters: no result."""
    shapes = "ex:S a sh:PropertyShape ; sh:targetNode ex:n4 ; sh:path ex:q ; " \
             "sh:lessThanOrEquals ex:q ."
    result = agree(shapes, 'ex:n4 ex:q "7"^^xsd:decimal, ex:n4 .')
    values = sorted(f[4] for f in _results(result))
    assert values == ["7", EX + "n4"]
    result = agree(shapes.replace("OrEquals", ""), "ex:n4 ex:q 1 ; ex:r ex:n0 .")
    assert not result.conforms


def test_a_modifier_of_a_modifier_is_valid_sparql_for_path() -> None:
    """``$PATH`` of ``[ sh:zeroOrOnePath [ sh:oneOrMorePath ex:p ] ]`` was written ``<p>+?``,
    which is no SPARQL: the shape was refused ("sh:select cannot be read"); pyshacl's own
    rendering fails to parse too. It is ``(<p>+)?``, and gives the path's value nodes."""
    nested = {
        "[ sh:zeroOrOnePath [ sh:oneOrMorePath ex:p ] ]": "(<http://example.org/ns#p>+)?",
        "[ sh:zeroOrMorePath [ sh:inversePath ex:p ] ]": "(^<http://example.org/ns#p>)*",
        "[ sh:inversePath [ sh:inversePath ex:p ] ]": "^(^<http://example.org/ns#p>)",
        "[ sh:inversePath ( ex:p ex:q ) ]":
            "^(<http://example.org/ns#p> / <http://example.org/ns#q>)",
    }
    data = _graph("ex:a ex:p ex:b . ex:b ex:p ex:c . ex:c ex:q ex:d . ex:d ex:p ex:e .")
    a = URIRef(EX + "a")
    for text, sparql in nested.items():
        shapes = _graph(f"""
            ex:S a sh:PropertyShape ; sh:targetNode ex:a, ex:b, ex:d ; sh:path {text} ;
                sh:sparql [ sh:select "SELECT $this ?value WHERE {{ $this $PATH ?value }}" ] .
        """)
        program = compile_shapes(shapes, Graph(), source="s.ttl")
        shape = program.shapes[URIRef(EX + "S")]
        assert shape.path is not None and paths.sparql(shape.path) == sparql
        found = {(f.focus, f.value) for f in program.validate(data)}
        expected = {(f, v) for f in (a, URIRef(EX + "b"), URIRef(EX + "d"))
                    for v in paths.values(shape.path, f, lambda s, p: set(data.objects(s, p)),
                                          lambda o, p: set(data.subjects(p, o)))}
        assert found == expected and found


def test_a_zero_length_path_in_sparql_reaches_a_literal_focus_node() -> None:
    """``$this ex:p? ?value`` for a focus node that is a literal (the object of ex:r): the
    literal itself is a value (pre-bound, SHACL 1.0 §5.6). The engine loaded only the
    statements whose predicates the query names, so the literal was no node of the graph
    pyoxigraph walks zero steps from: no result, where pyshacl reports one."""
    shapes = """
        ex:S a sh:PropertyShape ; sh:targetObjectsOf ex:r ; sh:path [ sh:zeroOrOnePath ex:p ] ;
            sh:sparql [ sh:message "{?value}" ; sh:select '''SELECT $this ?value WHERE {
                $this $PATH ?value . FILTER NOT EXISTS { ?value a ?t } }''' ] .
    """
    result = agree(shapes, "ex:a ex:r 5, ex:b . ex:b a ex:C .")
    assert sorted(f[0] for f in _results(result)) == ["5"]
    # the free query too (a node shape, its own path; a full validation runs it once)
    node_shape = """
        ex:S a sh:NodeShape ; sh:targetObjectsOf ex:r ; sh:sparql [ sh:message "{?value}" ;
            sh:select '''SELECT $this ?value WHERE {
                $this <http://example.org/ns#p>* ?value . }''' ] .
    """
    result = agree(node_shape, 'ex:a ex:r "x" . ex:x ex:p ex:y .')
    assert [f[4] for f in _results(result)] == ["x"]




def test_a_nan_against_a_decimal_bound_is_a_violation_not_a_crash() -> None:
    """``"NaN"^^xsd:double`` under ``sh:minInclusive 2.5`` (or sh:lessThan a decimal): rdflib
    compares the float with a Decimal, which raises ``decimal.InvalidOperation``; the engine
    stopped with that traceback (pyshacl too). No order holds for NaN: a violation (SHACL
    1.0 §4.3: a value that cannot be compared fails), and ``engine="pyshacl"`` answers with
    the generic engine's report, as for rdflib's other breakdowns."""
    shapes, data, ontology = (_graph(
        "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; sh:minInclusive 2.5 ."),
        _graph('ex:a ex:p "NaN"^^xsd:double, 3 ; ex:q 2.5 .'), _graph(ONTOLOGY))
    for engine in ("native", "pyshacl"):
        result = validate(data, source="d.ttl", shapes=shapes, ontology=ontology,
                          engine=engine)  # type: ignore[arg-type]
        assert [f[4].lower() for f in _results(result)] == ["nan"], engine
    pair = _graph("ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; "
                  "sh:lessThan ex:q .")
    result = validate(data, source="d.ttl", shapes=pair, ontology=ontology)
    assert sorted(f[4].lower() for f in _results(result)) == ["3", "nan"]
def test_a_shape_that_is_an_owl_class_has_an_implicit_class_target() -> None:
    """``ex:B a owl:Class, sh:NodeShape`` targets the instances of ex:B in pyshacl, which adds
    ``owl:Class rdfs:subClassOf rdfs:Class`` to every shapes graph it reads; the engine took
    only rdfs:Class (and its direct subclasses) and checked nothing. (It agreed with pyshacl
    only after pyshacl had run on the same graph object, which the fixed-shapes tests do.)"""
    shapes = "ex:B a owl:Class, sh:NodeShape ; sh:nodeKind sh:BlankNode ."
    result = agree(shapes, "ex:x a ex:C . ex:y a ex:A .")  # ex:C is below ex:B
    assert [f[0] for f in _results(result)] == [EX + "x"]
    # a class of classes is one only by a direct rdfs:subClassOf rdfs:Class, as in pyshacl
    deeper = """ex:Kind rdfs:subClassOf rdfs:Class . ex:K2 rdfs:subClassOf ex:Kind .
                ex:B a ex:K2, sh:NodeShape ; sh:nodeKind sh:BlankNode ."""
    assert agree(deeper, "ex:x a ex:C .").conforms
    assert not agree(deeper.replace("ex:B a ex:K2", "ex:B a ex:Kind"), "ex:x a ex:C .").conforms


def test_a_literal_focus_node_converted_late_is_still_the_data_term() -> None:
    """A literal the SPARQL store first meets as a focus node (here a value node of an
    ``sh:not``, a literal of the ontology whose statement the query does not read): its row
    named pyoxigraph's ``"…"^^xsd:string``, not the plain literal it was, so the row was lost
    and the nested shape "conformed" (the canonical forms were learnt once, on the first
    lookup). pyshacl: the OPTIONAL row makes the nested shape fail, so sh:not passes."""
    shapes = """
        ex:onto a owl:Ontology ; sh:declare [ sh:prefix "ex" ;
            sh:namespace "http://example.org/ns#"^^xsd:anyURI ] .
        ex:S a sh:NodeShape ; sh:targetObjectsOf ex:q ; sh:not [ sh:sparql [
            sh:prefixes ex:onto ; sh:select '''SELECT $this WHERE {
                OPTIONAL { $this ex:r ?x } FILTER (!BOUND(?x)) }''' ] ] .
    """
    ontology = ONTOLOGY + 'ex:n1 a owl:NamedIndividual ; ex:q "from the ontology" .'
    og = _graph(ontology)
    for data in ('ex:a ex:q "lit" .', 'ex:a ex:q "lit" ; ex:r 1 . ex:b ex:q 2 .'):
        dg = _graph(data)
        native = validate(dg, source="d.ttl", shapes=_graph(shapes), ontology=og)
        reference = _pyshacl(_graph(shapes), dg, og)
        assert native.conforms and reference.conforms
        assert _results(native) == _results(reference)


# -- what the engine refuses, it refuses in one line ---------------------------------------

_REFUSED = {
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:rule [ a sh:TripleRule ] .": "SHACL rules",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:js [ sh:jsFunctionName 'f' ] .": "JavaScript",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:datatype xsd:integer, xsd:string .":
        "at most one sh:datatype",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; sh:maxCount 1.5 .":
        "non-negative",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; sh:minLength -2 .":
        "non-negative",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path 'p' .": "literal",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ( ex:p ) .": "at least two",
    # these named a list's blank node, or no shape ("shapes: ..."), until 2026-12-18
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:and ( ) .": "non-empty RDF list",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:or _:l . _:l rdf:first ex:T ; rdf:rest _:l .":
        "not a well-formed RDF list",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:path ex:p .": "cannot have a sh:path",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a .": "exactly one sh:path (has 0)",
    "ex:S sh:targetNode ex:a ; sh:path ex:p, ex:q .": "more than one sh:path",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:languageIn ( ex:en ) .": "string literals",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:ignoredProperties ( ex:p ) .":
        "sh:closed must be",
    "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; "
    "sh:qualifiedMinCount 1 .": "need a sh:qualifiedValueShape",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:uniqueLang true .": "property shape",
    # found by fuzzing the random shapes: a TypeError from compiling (pyshacl has one too)
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:pattern true .": "string literal",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:pattern 1.5, \"^a\" .": "string literal",
    'ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:pattern "([" .':
        "sh:pattern '([' is not a regular expression: unterminated character set",
    "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [ sh:select "
    "'SELECT $this WHERE { $this ex:p ?x }' ] .": "undeclared prefix",
}


@pytest.mark.parametrize("text", sorted(_REFUSED))
def test_a_shape_the_engine_cannot_run_is_refused_in_one_line(text: str) -> None:
    with pytest.raises(ShapesError) as caught:
        compile_shapes(_graph(text), Graph(), source="my.shapes.ttl")
    message = str(caught.value)
    assert isinstance(caught.value, AffordnavError)
    assert message.startswith("my.shapes.ttl: ") and "\n" not in message
    assert _REFUSED[text] in message
    assert message.startswith(f"my.shapes.ttl: {EX}S: ")  # the shape, then the reason
