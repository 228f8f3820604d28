"""How a SPARQL-based constraint runs: the query analysis and the three ways to bind ``$this``.

SHACL pre-binds ``$this`` to each focus node (SHACL 1.0 §5.6, the SEP-0007 substitution that
pyoxigraph's ``substitutions=`` implements). The engine instead runs a *free* query once and
keeps each focus node's rows, or *injects* all focus nodes at once, or runs per focus node
(``sparql_syntax``); the property test here checks every way it picks against pre-binding,
on random graphs and focus sets, for a corpus of query forms.
"""

from __future__ import annotations

import random
from collections import Counter

import pyoxigraph as ox
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, RDFS, SH
from rdflib.term import Node

from affordnav.validation import sparql_syntax as syntax
from affordnav.validation.data import Converter, RdflibSource
from affordnav.validation.program import Evaluation, compile_shapes
from affordnav.validation.sparql import SparqlComponent, SparqlConstraint

EX = "http://example.org/ns#"
PREFIXES = {"ex": EX, "rdf": str(RDF), "rdfs": str(RDFS)}

#: query → (free, injectable)
QUERIES: dict[str, tuple[bool, bool]] = {
    "SELECT $this ?o WHERE { $this ex:p ?o }": (True, True),
    "SELECT $this ?o WHERE { ?o ex:p $this }": (True, True),
    "SELECT $this ?n WHERE { { SELECT $this (COUNT(?o) AS ?n) WHERE { $this a ex:C "
    "OPTIONAL { $this ex:p ?o } } GROUP BY $this } }": (True, True),
    "SELECT $this WHERE { OPTIONAL { $this ex:p ?o } FILTER (!BOUND(?o)) }": (False, True),
    "SELECT $this ?o WHERE { $this ex:p ?o } ORDER BY ?o LIMIT 1": (False, False),
    "SELECT $this ?o WHERE { ?o ex:q ?x . FILTER (?x != $this) }": (False, True),
    "SELECT $this WHERE { FILTER NOT EXISTS { $this ex:p ?o } }": (False, True),
    "SELECT $this ?x WHERE { { $this ex:p ?x } UNION { ?x ex:q ?y } }": (False, True),
    "SELECT $this ?x WHERE { { $this ex:p ?x } UNION { ?x ex:q $this } }": (True, True),
    "SELECT $this ?y WHERE { $this ex:p ?x . BIND (?x AS ?y) }": (True, True),
    "SELECT $this ?o WHERE { BIND ($this AS ?z) ?z ex:p ?o }": (False, True),
    "SELECT ?o WHERE { $this ex:p ?o }": (False, True),
    "SELECT $this (COUNT(?o) AS ?n) WHERE { $this ex:p ?o } GROUP BY $this "
    "HAVING (COUNT(?o) > 1)": (True, True),
    "SELECT ?o WHERE { ?o a ex:C }": (False, True),
    "SELECT $this ?x WHERE { $this ex:p ?x FILTER EXISTS { ?x ex:q $this } }": (True, True),
    "SELECT DISTINCT $this ?c WHERE { $this a/rdfs:subClassOf* ?c }": (True, True),
    "SELECT $this ?o WHERE { { $this ex:p ?o } FILTER (?o != $this) }": (True, True),
    "SELECT $this ?o WHERE { { ?o ex:p ?x FILTER (?x = $this) } }": (False, True),
    "SELECT $this ?o WHERE { $this ex:p ?o OPTIONAL { ?o ex:q ?z FILTER (?z = $this) } }":
        (True, True),
    "SELECT ?n WHERE { $this ex:p ?o } ORDER BY ?o OFFSET 1": (False, False),
    "SELECT * WHERE { $this ex:p ?o . ?o ex:q ?z }": (True, True),
    "SELECT $this ?o WHERE { $this ex:p ?o . { SELECT $this WHERE { $this a ex:D } } }":
        (True, True),
}


@pytest.mark.parametrize("query", sorted(QUERIES))
def test_the_analysis_classifies_each_query(query: str) -> None:
    analysis = syntax.analyse(syntax.parse(query, PREFIXES))
    assert (analysis.free, analysis.injectable) == QUERIES[query]
    assert analysis.forbidden is None


def test_a_query_pyoxigraph_cannot_run_is_refused_when_compiling() -> None:
    from affordnav.validation.program import ShapesError

    with pytest.raises(ShapesError, match="not valid SPARQL"):
        _constraint("SELECT $this (COUNT(?o) AS ?n) WHERE { $this ex:p ?o }")


@pytest.mark.parametrize(("query", "reason"), [
    ("SELECT $this WHERE { $this ex:p ?o MINUS { ?o ex:q 1 } }", "MINUS"),
    ("SELECT $this WHERE { VALUES ?o { 1 } $this ex:p ?o }", "VALUES"),
    ("SELECT $this WHERE { $this ex:p ?o } VALUES ?o { 1 }", "VALUES"),
    ("SELECT $this WHERE { SERVICE <urn:s> { $this ex:p ?o } }", "SERVICE"),
    ("SELECT $this WHERE { ?s ex:p ?o BIND (?s AS ?this) }", "AS \\$this"),
    ("SELECT ?n WHERE { { SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o } } }", "project \\$this"),
    ("SELECT $this WHERE { { SELECT * WHERE { $this ?p ?o } } }", "SELECT \\*"),
])
def test_what_shacl_forbids_is_named(query: str, reason: str) -> None:
    forbidden = syntax.analyse(syntax.parse(query, PREFIXES)).forbidden
    assert forbidden is not None and __import__("re").search(reason, forbidden)


def test_the_predicates_a_query_reads() -> None:
    a = syntax.analyse(syntax.parse(
        "SELECT $this WHERE { $this ex:p/^ex:q ?x ; a ?t . ?x (ex:r|ex:s)* [ ex:u ( 1 2 ) ] }",
        PREFIXES))
    assert a.predicates == {EX + n for n in "pqrsu"} | {str(RDF.type), str(RDF.first),
                                                         str(RDF.rest)}
    assert syntax.analyse(syntax.parse("SELECT $this WHERE { $this ?p ?o }", PREFIXES)).predicates \
        is None
    assert syntax.analyse(syntax.parse("SELECT $this WHERE { $this !ex:p ?o }", PREFIXES)) \
        .predicates is None


def test_a_path_of_zero_steps_from_this_or_a_constant_reads_every_predicate() -> None:
    """pyoxigraph walks zero steps only from nodes of the graph it reads: a focus node (or a
    constant) that occurs only in statements of other predicates must still be there."""
    def reads(where: str) -> frozenset[str] | None:
        return syntax.analyse(syntax.parse(f"SELECT $this WHERE {{ {where} }}", PREFIXES)) \
            .predicates

    for where in ("$this ex:p? ?x", "$this ex:p* ?x", "?x ex:p* $this", "?x (ex:p|ex:q?) ex:c",
                  "$this ex:q/(ex:p*) ?x . ex:a ex:p* ?x", "$this (ex:p/ex:q?)? ?x",
                  "$this ^(ex:p*) ?x", '"a" ex:p* ?x . $this ex:q ?x'):
        assert reads(where) is None, where
    for where in ("$this ex:p+ ?x", "$this ex:p/ex:q* ?x", "?t ex:p* ?x . $this a ?t",
                  "$this a ?t . ?t ex:p* [ ex:q ?x ]", "$this (ex:p|ex:q)/ex:p? ex:c",
                  "?x (ex:p|ex:q+) ex:c"):
        assert reads(where) is not None, where


def test_injection_never_touches_strings_comments_or_iris() -> None:
    text = 'SELECT $this WHERE { $this ex:p "{ $this }" . # { $this }\n ?x <urn:x?this> $this }'
    injected = syntax.inject_focus(syntax.parse(text, PREFIXES))
    assert injected.count(syntax.FOCUS_GRAPH) == 3  # one pattern, in the one group
    assert '"{ $this }"' in injected and "# { $this }" in injected and "<urn:x?this>" in injected


# -- every way of running agrees with pre-binding ------------------------------------------

_NODES = [URIRef(f"{EX}n{i}") for i in range(5)]
_CLASSES = [URIRef(EX + c) for c in "CDE"]


def _random_graph(rnd: random.Random) -> Graph:
    g = Graph()
    values: list[Node] = [*_NODES, Literal(1), Literal(2), Literal("a")]
    for _ in range(rnd.randint(0, 14)):
        p = URIRef(EX + rnd.choice("pq"))
        g.add((rnd.choice(_NODES), p, rnd.choice(values)))
    for node in _NODES:
        if rnd.random() < 0.5:
            g.add((node, RDF.type, rnd.choice(_CLASSES)))
    if rnd.random() < 0.5:
        g.add((_CLASSES[0], RDFS.subClassOf, _CLASSES[1]))
    if rnd.random() < 0.3:
        b = BNode()
        g.add((b, URIRef(EX + "p"), rnd.choice(_NODES)))
        g.add((rnd.choice(_NODES), URIRef(EX + "q"), b))
    return g


def _constraint(query: str) -> tuple[SparqlConstraint, object]:
    shapes = Graph()
    shape, c = URIRef(EX + "S"), BNode()
    shapes.add((shape, RDF.type, SH.NodeShape))
    shapes.add((shape, SH.targetNode, _NODES[0]))
    shapes.add((shape, SH.sparql, c))
    text = f"PREFIX ex: <{EX}>\nPREFIX rdfs: <{RDFS}>\n{query}"
    shapes.add((c, SH.select, Literal(text)))
    program = compile_shapes(shapes, Graph())
    (component,) = program.shapes[shape].components
    assert isinstance(component, SparqlComponent)
    return component.constraints[0], program


def _substituted(query: str, focus: URIRef) -> str:
    """``query`` with ``$this`` replaced by ``focus`` everywhere: SHACL's definition of
    pre-binding (projected by the query as ``(<focus> AS ?this_)``, by a subquery not at all,
    grouped as ``(<focus>)``). pyoxigraph's ``substitutions=`` is not this: it leaves ``$this``
    unbound inside ``BIND`` and joins the value at the top."""
    out, pos, context, selects = [], 0, "pattern", 0
    for tok in syntax.tokenize(query):
        word = tok.word
        if word == "SELECT":
            context = "projection" if selects == 0 else "subprojection"
            selects += 1
        elif word in ("WHERE", "FROM") or tok.text == "{":
            context = "pattern"
        elif word == "BY" and "GROUP" in query[max(0, tok.start - 12):tok.start].upper():
            context = "group"
        elif word in ("HAVING", "ORDER", "LIMIT", "OFFSET") or tok.text == "}":
            context = "pattern"
        if tok.kind == "var" and tok.var == "this":
            out.append(query[pos:tok.start])
            out.append({
                "projection": f"(<{focus}> AS ?this_)",
                "subprojection": f"(1 AS ?k{tok.start})",
                "group": f"(<{focus}>)",
            }.get(context, f"<{focus}>"))
            pos = tok.end
    out.append(query[pos:])
    return "".join(out)


def _pre_bound(constraint: SparqlConstraint, graph: Graph, focus: URIRef) -> Counter[frozenset]:
    """The rows with ``$this`` pre-bound to ``focus`` (the definition)."""
    store = ox.Store()
    conv = Converter()
    store.extend(ox.Quad(conv(s), conv(p), conv(o)) for s, p, o in graph)  # type: ignore[arg-type]
    result = store.query(_substituted(constraint.free, focus))
    names = ["this" if v.value == "this_" else v.value
             for v in result.variables]  # type: ignore[union-attr]
    keep = {n for n in names if not n.startswith("k")}
    star = "SELECT *" in constraint.free
    return Counter(
        frozenset([*((n, conv.rdflib(t)) for n, t in zip(names, row, strict=True)
                     if t is not None and n in keep), *((("this", focus),) if star else ())])
        for row in result  # type: ignore[union-attr]
    )


def _got(rows: list[dict[str, Node]], projects_this: bool) -> Counter[frozenset]:
    return Counter(
        frozenset((k, v) for k, v in r.items() if projects_this or k != "this") for r in rows
    )


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.sampled_from(sorted(QUERIES)))
def test_each_way_gives_the_pre_bound_rows(seed: int, query: str) -> None:
    rnd = random.Random(seed)
    graph = _random_graph(rnd)
    constraint, program = _constraint(query)
    focus = rnd.sample(_NODES, rnd.randint(1, len(_NODES)))
    expected = {f: _pre_bound(constraint, graph, f) for f in focus}
    full = Evaluation(program, RdflibSource(graph), None)  # type: ignore[arg-type]
    few = Evaluation(program, RdflibSource(graph), focus)  # type: ignore[arg-type]
    for evaluation in (full, few):
        rows = evaluation.sparql_rows(constraint, focus)
        for f in focus:
            got = _got(rows.get(f, []), constraint.analysis.projects_this)
            assert got == expected[f], (query, f)
    one = Evaluation(program, RdflibSource(graph), focus)  # type: ignore[arg-type]
    for f in focus:  # the per-focus way, whatever the analysis says
        rows = one._injected(constraint, [f])
        assert _got(rows.get(f, []), constraint.analysis.projects_this) == expected[f]



@given(st.text(), st.sampled_from([None, "en", "EN-gb"]),
       st.sampled_from([None, "http://www.w3.org/2001/XMLSchema#string",
                        "http://example.org/dt"]))
def test_a_literals_n_triples_text_is_what_pyoxigraph_reads_back(
        lexical: str, lang: str | None, datatype: str | None) -> None:
    """``Converter.text`` quotes text with nothing to escape as it is and escapes the rest as
    ``json.dumps`` does; either way pyoxigraph reads the very literal back."""
    import json

    literal = Literal(lexical, lang=lang) if lang else Literal(lexical, datatype=datatype)
    text = Converter().text(literal)
    quoted = json.dumps(lexical, ensure_ascii=False)
    assert text.startswith(quoted) and text[len(quoted):] in ("", f"@{str(lang).lower()}",
                                                             f"^^<{datatype}>")
    try:
        store = ox.Store()
        store.load(f"<urn:s> <urn:p> {text} .\n", format=ox.RdfFormat.N_TRIPLES)
    except (SyntaxError, ValueError):  # a lone surrogate: no UTF-8 text holds it
        assert any(0xD800 <= ord(c) <= 0xDFFF for c in lexical)
        return
    (quad,) = list(store)
    assert quad.object.value == lexical
