"""SPARQL on scenes: data-driven bundled-query cases, bindings, refusals, errors, CLI output."""

from __future__ import annotations

import csv
import json
import math
import re
import socket
from pathlib import Path

import pytest
from rdflib import Literal, URIRef

from affordnav.cli import main
from affordnav.cli.query import to_csv, to_json, to_table
from affordnav.errors import SceneError, UsageError
from affordnav.knowledge import vocab
from affordnav.outputs import query
from affordnav.outputs.query_limits import QueryLimits

DATA = Path(__file__).parent / "data" / "queries"
BLOCKED = DATA / "blocked" / "scene.owl"
PLAIN = DATA / "plain" / "scene.owl"
NASTY_ID = 'd"<x> SELECT'

CASES = sorted(DATA.glob("*/*.csv"))


def _expected(cell: str) -> object:
    """An expected CSV cell as a value (see tests/data/queries/README.md)."""
    if cell == "":
        return None
    if cell in ("true", "false"):
        return cell == "true"
    if cell in ("INF", "-INF"):
        return math.inf if cell == "INF" else -math.inf
    if re.fullmatch(r"-?\d+(\.\d+)?([eE][-+]?\d+)?", cell):
        return float(cell)
    if cell.startswith("an:"):
        return str(vocab.AN) + cell[3:]
    if cell.startswith("<") and cell.endswith(">"):
        return cell[1:-1]
    return cell


def _same(actual: object, expected: object) -> bool:
    if isinstance(expected, bool) or isinstance(actual, bool):
        return type(actual) is type(expected) and actual == expected
    if isinstance(expected, float):
        return isinstance(actual, (int, float)) and (
            actual == expected or math.isclose(actual, expected, rel_tol=1e-12)
        )
    return actual == expected


@pytest.mark.parametrize("case", CASES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_bundled_query_case(case: Path) -> None:
    own = case.with_suffix(".rq")
    q: str | Path = own if own.is_file() else case.stem
    result = query.run_query(case.parent / "scene.owl", q)
    with case.open(newline="", encoding="utf-8") as handle:
        header, *rows = list(csv.reader(handle))
    missing = set(header) - set(result.columns)
    assert not missing, f"columns {missing} not in {result.columns}"
    index = [result.columns.index(c) for c in header]
    actual = [[v[i] for i in index] for v in result.values()]
    expected = [[_expected(c) for c in row] for row in rows]
    if "ORDER BY" not in query.query_file(q).read_text(encoding="utf-8").upper():
        actual.sort(key=repr)
        expected.sort(key=repr)
    assert len(actual) == len(expected), actual
    for got, want in zip(actual, expected, strict=True):
        assert all(_same(g, w) for g, w in zip(got, want, strict=True)), (got, want)


def test_every_bundled_user_query_has_a_question_and_a_case() -> None:
    names = set(query.bundled_queries())
    # internal, the pipeline's own: the candidate query and the paper profile's passability
    for internal in ("admissible-candidates", "passable-all-fulfilled"):
        assert internal not in names
        assert internal in query.bundled_queries(internal=True)
    assert {"top-restoring-factor", "factors-in-front", "factors-per-type"} <= names
    # factors-about-object: test_binding_*; no-single-change-helps-since: tests/test_store.py
    cased = {p.stem for p in CASES} | {"factors-about-object", "no-single-change-helps-since"}
    assert names <= cased
    for name in names:
        text = query.query_file(name).read_text(encoding="utf-8")
        assert text.startswith("# Question: "), name


def test_binding_reaches_the_query_as_a_term() -> None:
    result = query.run_query(BLOCKED, "factors-about-object", {"objectId": NASTY_ID})
    assert [v[:2] for v in result.values()] == [(NASTY_ID, 2)]
    assert result.values()[0][7] == (
        "Please open the door on my left so I can continue to the bookshelf."
    )
    # the same characters inside an id never change the query: nothing else matches
    for probe in ('cabinet_1" || "1" = "1', "cabinet_1> } #", "} UNION { ?s ?p ?o }"):
        assert len(query.run_query(BLOCKED, "factors-about-object", {"objectId": probe})) == 0
    ok = query.run_query(BLOCKED, "factors-about-object", {"?objectId": Literal("cabinet_1")})
    assert [v[1] for v in ok.values()] == [1]


def test_binding_an_iri(tmp_path: Path) -> None:
    rq = tmp_path / "about.rq"
    rq.write_text(
        "PREFIX an: <https://w3id.org/affordnav/affordnav.owl#>\n"
        "SELECT ?rank WHERE { ?f an:aboutObject ?object ; an:rank ?rank }\n",
        encoding="utf-8",
    )
    obj = URIRef("https://w3id.org/affordnav/scene/fixture/t005#person_4")
    assert query.run_query(BLOCKED, rq, {"object": obj}).values() == [(3,)]


def test_unknown_binding_is_named(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"\?objectid") as info:
        query.run_query(BLOCKED, "factors-about-object", {"objectid": "x", "objectId": "y"})
    assert info.value.exit_code == 2


def test_a_missing_parameter_is_named() -> None:
    with pytest.raises(UsageError,
                       match=r"needs \?objectId .*: pass bindings=\{'objectId': VALUE\}$"):
        query.run_query(BLOCKED, "factors-about-object")


def test_header_parameters_and_internal_flag() -> None:
    info = query.query_info("factors-about-object")
    assert [p.name for p in info.parameters] == ["objectId"]
    assert info.question == "which explanation factors are about the object with a given id?"
    assert query.query_info("admissible-candidates").internal
    assert not query.query_info("all-factors").internal


def test_a_declared_parameter_the_query_lacks_is_refused(tmp_path: Path) -> None:
    rq = _rq(tmp_path, "# Question: x?\n#\n# Parameter: ?nope  a thing\n"
             "SELECT ?s WHERE { ?s ?p ?o }\n", "declares.rq")
    with pytest.raises(SceneError, match=r"declares the parameter \?nope"):
        query.run_query(BLOCKED, rq)


def _rq(tmp_path: Path, text: str, name: str = "q.rq") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_syntax_error_names_file_and_line(tmp_path: Path) -> None:
    bad = _rq(tmp_path, "# header\nPREFIX an: <urn:x#>\nSELECT ?x WHERE {\n  ?x an:p \n}\n",
              "broken.rq")
    with pytest.raises(SceneError) as info:
        query.run_query(BLOCKED, bad)
    message = str(info.value)
    assert message.startswith("broken.rq: line 4, column 3") and "\n" not in message
    assert "?x an:p" in message


def test_unknown_prefix_names_its_line(tmp_path: Path) -> None:
    bad = _rq(tmp_path, "PREFIX an: <urn:x#>\n# an:p\nSELECT ?x WHERE {\n  ?x foo:p ?y\n}\n")
    with pytest.raises(SceneError, match=r"^q\.rq: line 4: .*foo"):
        query.run_query(BLOCKED, bad)


@pytest.mark.parametrize(
    "text",
    [
        "INSERT DATA { <urn:a> <urn:b> <urn:c> }",
        "DELETE WHERE { ?s ?p ?o }",
        "LOAD <http://example.org/data.ttl>",
        "DROP ALL",
    ],
)
def test_updates_are_refused(tmp_path: Path, text: str) -> None:
    with pytest.raises(SceneError, match="UPDATE"):
        query.run_query(BLOCKED, _rq(tmp_path, text))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("SELECT * FROM <http://example.org/g> WHERE { ?s ?p ?o }", "remote graph"),
        ("SELECT * FROM NAMED <https://example.org/g> WHERE { GRAPH ?g { ?s ?p ?o } }",
         "remote graph"),
        ("SELECT * FROM <file:///etc/passwd> WHERE { ?s ?p ?o }", "FROM"),
        ("SELECT * WHERE { SERVICE <http://example.org/sparql> { ?s ?p ?o } }", "SERVICE"),
    ],
)
def test_fetching_queries_are_refused_before_running(
    tmp_path: Path, text: str, match: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_network(*args: object, **kwargs: object) -> None:
        raise AssertionError("the query tried to open a connection")

    monkeypatch.setattr(socket, "create_connection", no_network)
    with pytest.raises(SceneError, match=match):
        query.run_query(BLOCKED, _rq(tmp_path, text))


def test_rdflib_graph_loading_is_off() -> None:
    import rdflib.plugins.sparql

    assert rdflib.plugins.sparql.SPARQL_LOAD_GRAPHS is False


def test_graph_input_and_ask(tmp_path: Path) -> None:
    from rdflib import Graph

    g = Graph().parse(PLAIN, format="xml")
    ask = _rq(tmp_path, "PREFIX an: <https://w3id.org/affordnav/affordnav.owl#>\n"
              "ASK { ?t a an:NavigationTask ; an:goalLabel ?g FILTER(STR(?g) = \"bookshelf\") }")
    assert query.run_query(g, ask).values() == [(True,)]
    # the TBox comes along with a graph that imports it: labels of the types are there
    labels = _rq(tmp_path, "PREFIX an: <https://w3id.org/affordnav/affordnav.owl#>\n"
                 "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>\n"
                 "SELECT ?l WHERE { an:Cabinet rdfs:label ?l }", "labels.rq")
    assert query.run_query(g, labels).values() == [("cabinet",)]


def test_unknown_query_name_lists_the_bundled_ones() -> None:
    with pytest.raises(SceneError, match="top-restoring-factor"):
        query.run_query(BLOCKED, "no-such-query")


def test_query_is_prepared_once() -> None:
    first = query.prepare("all-factors")
    assert query.prepare("all-factors") is first


def test_output_formats() -> None:
    result = query.run_query(BLOCKED, "all-factors")
    table = to_table(result)
    assert "an:Openable" in table and "(3 rows)" in table and "INF" not in table
    rows = list(csv.DictReader(to_csv(result).splitlines()))
    assert rows[1]["objectId"] == NASTY_ID
    assert rows[0]["affordanceClass"] == str(vocab.AN) + "Openable"
    assert all(row["baselineCost"] == "" and row["baselineFeasible"] == "false" for row in rows)
    data = json.loads(to_json(result))
    assert data["rows"][0]["baselineCost"] is None  # no route: unbound, null in JSON
    assert data["rows"][2]["hypotheticalCost"] == 11.0
    assert data["rows"][0]["restoresFeasibility"] is True
    assert data["rows"][0]["rank"] == 1


def test_cli_query(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["query", str(BLOCKED), "top-restoring-factor", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [r["objectId"] for r in data["rows"]] == ["cabinet_1"]
    assert main(["query", str(BLOCKED), "factors-about-object", "--format", "csv",
                 "--bind", f"objectId={NASTY_ID}"]) == 0
    assert "door on my left" in capsys.readouterr().out
    assert main(["query", "--list"]) == 0
    listing = capsys.readouterr().out
    assert "factors-per-type" in listing and "admissible-candidates" not in listing
    assert "needs --bind objectId=VALUE" in listing
    # whole questions: every line of a question appears, none cut mid-sentence
    for name in query.bundled_queries():
        words = query.query_info(name).question.split()
        assert " ".join(words[-4:]) in " ".join(listing.split()), name
    assert main(["query", str(BLOCKED), "factors-about-object", "--bind", "nope=1"]) == 2
    assert "no variable ?nope" in capsys.readouterr().err
    assert main(["query", str(BLOCKED), "factors-about-object", "--bind", "object id=1"]) == 2
    assert capsys.readouterr().err == (
        "affordnav: --bind: 'object id' is not a SPARQL variable name (letters, digits, _)\n")
    assert main(["query", str(BLOCKED), "factors-about-object"]) == 2
    assert "needs ?objectId" in capsys.readouterr().err
    bad = _rq(tmp_path, "SELECT ?x WHERE {", "bad.rq")
    assert main(["query", str(BLOCKED), str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("affordnav: bad.rq: line 1")


@pytest.mark.timeout(120)
def test_a_slow_parse_is_under_the_time_limit(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """pyparsing took ≈ 45 s for this 270 KB query (a FILTER of 20 000 alternatives): the
    parse ran before the limited child, so --timeout 2 answered only after it."""
    import time

    rq = tmp_path / "wide.rq"
    alternatives = " || ".join(f"?o = {i}" for i in range(20_000))
    rq.write_text(f"SELECT * WHERE {{ ?s ?p ?o FILTER({alternatives}) }}\n")
    started = time.monotonic()
    assert main(["query", str(PLAIN), str(rq), "--timeout", "2"]) == 5
    assert time.monotonic() - started < 15
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["affordnav: wide.rq: stopped after 2 s (the time limit; --timeout raises it)"]


def test_a_group_of_256_triples_runs_and_257_are_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """rdflib's parser recurses about ten frames per triple of a group: at Python's default
    recursion limit a group of 100 could not be parsed; a query runs under
    query_limits.RECURSION_LIMIT. rdflib's algebra then orders a group's patterns in time
    that grows with their square (1 000 took 5 to 12 s), so a query may hold at most
    MAX_QUERY_TRIPLES; more are refused, in one line, before they are ordered."""
    import sys
    import time

    rq = tmp_path / "long.rq"
    triples = " .\n".join(f"  ?s <urn:x:p{i}> ?o{i}" for i in range(query.MAX_QUERY_TRIPLES))
    rq.write_text(f"SELECT ?s WHERE {{\n{triples}\n}}\n")
    limit = sys.getrecursionlimit()
    assert main(["query", str(PLAIN), str(rq), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"columns": ["s"], "rows": []}
    rq.write_text(f"SELECT ?s WHERE {{\n{triples} ; <urn:x:q> ?last\n}}\n")
    started = time.process_time()
    assert main(["query", str(PLAIN), str(rq)]) == 2
    assert capsys.readouterr().err == (
        "affordnav: long.rq: refused: more than 256 triple patterns in one group; rdflib "
        "orders them in time that grows with their square (1 000 took seconds)\n")
    assert time.process_time() - started < 5  # refused before the ordering
    assert sys.getrecursionlimit() == limit  # the command's own limit is left as it was


# -- what rdflib cannot evaluate or parse (msgs-18) ----------------------------------------

XSD_INT = "<http://www.w3.org/2001/XMLSchema#integer>"


def test_arithmetic_on_an_ill_typed_literal_is_a_type_error(tmp_path: Path) -> None:
    """``"abc"^^xsd:integer + 1`` recursed without end in rdflib's ``Literal.__add__`` ("the
    query nests too deeply to evaluate"); as SPARQL says, it is a type error: the BIND
    leaves ?x unbound, and the other BINDs of the row are kept."""
    rq = _rq(tmp_path, "PREFIX xsd: <http://www.w3.org/2001/XMLSchema#>\n"
             "SELECT ?x ?kept ?sum ?neg ?abs ?year WHERE {"
             f' BIND(STRDT("abc", {XSD_INT}) + 1 AS ?x)'
             f' BIND(STRDT("abc", {XSD_INT}) AS ?kept) BIND(1 + 2 AS ?sum)'
             ' BIND(-STRDT("1.x", xsd:decimal) AS ?neg)'
             ' BIND(ABS(STRDT("x", xsd:double)) AS ?abs)'
             ' BIND(YEAR(STRDT("x", xsd:dateTime)) AS ?year) }\n')
    for limits in (None, QueryLimits(seconds=20)):
        result = query.run_query(PLAIN, rq, limits=limits)
        assert result.columns == ("x", "kept", "sum", "neg", "abs", "year")
        assert [[query.lexical(v) if v is not None else None for v in row]
                for row in result.rows] == [[None, "abc", "3", None, None, None]]
    rq = _rq(tmp_path, f'SELECT ?x WHERE {{ FILTER(STRDT("abc", {XSD_INT}) * 2 > 0) }}\n')
    assert len(query.run_query(PLAIN, rq)) == 0  # a FILTER error is false



def test_an_ill_typed_literal_written_in_the_query_is_a_type_error_too(tmp_path: Path
                                                                       ) -> None:
    """``VALUES ?v { "abc"^^xsd:integer } BIND(?v + 1 AS ?x)``: rdflib's parser makes that
    literal from another literal, so its ``ill_typed`` is None (not True) and the guard above
    missed it; ``Literal.__add__`` then recursed into a segmentation fault of the query's
    child (exit 6, "ran out of the 1024 MiB a query may use")."""
    rq = _rq(tmp_path, "PREFIX xsd: <http://www.w3.org/2001/XMLSchema#>\n"
             'SELECT ?v ?x ?y WHERE { VALUES ?v { "abc"^^xsd:integer }'
             " BIND(?v + 1 AS ?x) BIND(ABS(?v) AS ?y) }\n")
    for limits in (None, QueryLimits(seconds=20)):
        result = query.run_query(PLAIN, rq, limits=limits)
        assert [[query.lexical(v) if v is not None else None for v in row]
                for row in result.rows] == [["abc", None, None]]


def _oxigraph_values(text: str) -> list[tuple[object, ...]]:
    """The answer pyoxigraph (the engine of ``store query``) gives on an empty store."""
    import pyoxigraph as ox

    from affordnav.outputs.store import from_oxigraph

    return from_oxigraph(ox.Store().query(text)).values()


@pytest.mark.parametrize("values", [
    '1 2 2 2.5', '"abc"^^xsd:integer 1', '"abc" 1', '<urn:x:a> 1', "1e0 2", "1",
    '"1"^^xsd:decimal "x"^^xsd:double', '"abc"^^xsd:integer "abc"^^xsd:integer',
])
def test_sum_and_avg_answer_as_pyoxigraph_does(tmp_path: Path, values: str) -> None:
    """SUM and AVG over a value that is no well-typed number are unbound (SPARQL 1.1
    §18.5.1, pyoxigraph, ``store query``): rdflib failed the query with "unsupported operand
    type(s) for +: 'int' and 'Literal'" or "... does not have a numeric datatype!", or,
    for AVG, skipped the value; a DISTINCT one over an unbound value failed with "Variable v
    is not bound"."""
    text = ("PREFIX xsd: <http://www.w3.org/2001/XMLSchema#>\n"
            "SELECT (SUM(?v) AS ?s) (AVG(?v) AS ?a) (SUM(DISTINCT ?v) AS ?d) "
            "(AVG(DISTINCT ?v) AS ?e) (COUNT(?v) AS ?n) (COUNT(DISTINCT ?v) AS ?m) "
            f"WHERE {{ VALUES ?v {{ {values} }} }}\n")
    assert query.run_query(PLAIN, _rq(tmp_path, text)).values() == _oxigraph_values(text)


def test_numeric_aggregates_skip_an_unbound_value(tmp_path: Path) -> None:
    """An unbound value is skipped by every aggregate, as rdflib's COUNT always did (where
    pyoxigraph makes SUM and AVG unbound); DISTINCT ones failed with "Variable v is not
    bound" in rdflib."""
    text = ("SELECT (SUM(?v) AS ?s) (AVG(?v) AS ?a) (SUM(DISTINCT ?v) AS ?d) "
            "(MIN(DISTINCT ?v) AS ?lo) (GROUP_CONCAT(DISTINCT ?v) AS ?all) (COUNT(?v) AS ?n) "
            "WHERE { VALUES ?v { UNDEF 3 3 } }\n")
    assert query.run_query(PLAIN, _rq(tmp_path, text)).values() == [(6, 3, 3, 3, "3", 2)]


@pytest.mark.parametrize("text", [
    "SELECT ?x WHERE { VALUES ?v { 1 2 } }",  # two rows that bind nothing selected
    "SELECT ?x WHERE { VALUES ?v { 1 } OPTIONAL { ?v <urn:x:p> ?x } }",
    "SELECT ?t (COUNT(*) AS ?n) WHERE { ?s <urn:x:none> ?t } GROUP BY ?t",  # no groups
    "SELECT (COUNT(*) AS ?n) (SUM(?t) AS ?s) WHERE { ?s <urn:x:none> ?t }",  # one, of zero
    "SELECT ?s WHERE { VALUES ?s { 1 2 } "
    "{ SELECT ?t (COUNT(*) AS ?n) WHERE { ?u <urn:x:none> ?t } GROUP BY ?t } }",
    "SELECT ?t (COUNT(*) AS ?n) WHERE { VALUES ?t { 1 1 2 } } GROUP BY ?t ORDER BY ?t",
])
def test_rows_that_bind_nothing_and_groups_of_nothing(tmp_path: Path, text: str) -> None:
    """A solution that binds none of the selected variables is still a row (rdflib's
    ``Result`` dropped it: the first two queries gave no rows); a GROUP BY over no solutions
    has no groups, so no rows (rdflib yields one empty row, which a join above it took for
    a match: the fifth query gave two rows)."""
    assert query.run_query(PLAIN, _rq(tmp_path, text)).values() == _oxigraph_values(text)


def test_a_query_runs_on_a_stack_that_holds_its_recursion_limit() -> None:
    """A recursion through a C slot (``+`` calling ``__add__``) takes C stack for every
    frame: on the main thread's 8 MiB it crashed with a segmentation fault before
    reaching 20 000 frames. A query's thread has room for them: a RecursionError."""
    import subprocess
    import sys

    code = ("from affordnav.outputs.query_limits import on_deep_stack\n"
            "class A:\n    def __add__(self, other): return self + other\n"
            "try:\n    on_deep_stack(lambda: A() + 1)\n"
            "except RecursionError:\n    print('RecursionError')\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert (done.returncode, done.stdout.strip()) == (0, "RecursionError")

def test_rdflib_itself_is_not_patched(tmp_path: Path) -> None:
    """Only affordnav's own parsed queries are guarded: a plain rdflib query keeps rdflib's
    behaviour for other callers (here still its RecursionError)."""
    from rdflib import Graph

    text = f'SELECT ?x WHERE {{ BIND(STRDT("abc", {XSD_INT}) + 1 AS ?x) }}'
    rq = _rq(tmp_path, text)
    query.run_query(PLAIN, rq)
    with pytest.raises(RecursionError):
        list(Graph().query(text))


@pytest.mark.parametrize("clause,rows", [
    ("LIMIT 99999999999999999999999999", None),  # no limit: every row
    ("OFFSET 2 LIMIT 99999999999999999999999999", -2),
    ("OFFSET 99999999999999999999999999", 0),
    ("OFFSET 99999999999999999999999999 LIMIT 99999999999999999999999999", 0),
    ("LIMIT 9223372036854775807", None),
])
def test_a_limit_or_offset_beyond_any_answer(tmp_path: Path, clause: str, rows: int | None
                                             ) -> None:
    """``LIMIT 999…`` (26 digits) was "query failed: Stop argument for islice() must be
    None or an integer: 0 <= x <= sys.maxsize."; a LIMIT larger than any answer is no
    limit, an OFFSET larger than any answer leaves no row."""
    everything = len(query.run_query(PLAIN, _rq(tmp_path, "SELECT ?s WHERE { ?s ?p ?o }")))
    text = f"SELECT ?s WHERE {{ ?s ?p ?o }} {clause}"
    result = query.run_query(PLAIN, _rq(tmp_path, text), limits=QueryLimits(seconds=20))
    expected = everything if rows is None else (rows if rows >= 0 else everything + rows)
    assert len(result) == expected
    inner = f"SELECT ?s WHERE {{ {{ SELECT ?s WHERE {{ ?s ?p ?o }} {clause} }} }}"
    assert len(query.run_query(PLAIN, _rq(tmp_path, inner))) == expected


def test_a_huge_limit_still_stops_at_max_rows(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    rq = _rq(tmp_path, "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f } LIMIT 99999999999999999999999999")
    assert main(["query", str(PLAIN), str(rq), "--max-rows", "1000"]) == 6
    assert capsys.readouterr().err.strip().splitlines() == [
        "affordnav: q.rq: the answer has more than 1000 rows (the limit; --max-rows raises it)"]


@pytest.mark.parametrize("text,message", [
    ("SELECT ?s WHERE " + "{ " * 40 + "?s ?p ?o" + " }" * 40,
     r"^q\.rq: refused: the query nests brackets more than 16 deep \(line 1, column 49\)"),
    ("SELECT ?s WHERE { FILTER(" + "(" * 3000 + "1" + ")" * 3000 + ") }",
     r"^q\.rq: refused: the query nests brackets more than 16 deep \(line 1, column 40\)"),
    # brackets in strings, IRIs and comments do not count
    ('SELECT ?s WHERE { ?s ?p "' + "{(" * 40 + '" . ?s <urn:' + "(" * 40 + "> ?o }\n# "
     + "{" * 40 + "\n", None),
    ("SELECT ?s WHERE { " + " UNION ".join(f"{{ ?s ?p {i} }}" for i in range(20_000)) + " }",
     r"^q\.rq: refused: more than 256 group patterns, UNION, OPTIONAL, MINUS and BIND \(the "
     r"next at line 1, column \d+\)"),
    ("SELECT ?s WHERE { " + " ".join(f"{{ ?s ?p {i} }}" for i in range(300)) + " }",
     r"^q\.rq: refused: more than 256 group patterns"),
    ("SELECT ?s WHERE { " + " UNION ".join(f"{{ ?s ?p {i} }}" for i in range(257)) + " }",
     None),
    # rdflib binds each PREFIX in time growing with those before it (4 000 took 2 s)
    ("".join(f"PREFIX p{i}: <urn:x:{i}#>\n" for i in range(1025)) + "SELECT ?s WHERE {}",
     r"^q\.rq: refused: more than 1024 PREFIX declarations \(the next at line 1025, column "
     r"1\); rdflib binds each one in time that grows with the number bound before it$"),
    ("".join(f"PREFIX p{i}: <urn:x:{i}#>\n" for i in range(1024))
     + "# PREFIX a: <urn:a#>\nSELECT ?s WHERE { ?s ?p 'PREFIX b: <urn:b#>' }", None),
    # past the screen, rdflib's parser still recurses once per '.'-joined triple: 256
    # parse under query_limits.RECURSION_LIMIT (test_a_group_of_256_triples_runs_...), more
    # are refused once parsed, and 2 500 exhaust even that limit while parsing
    ("SELECT * WHERE { " + " . ".join(f"?s ?p{i} ?o" for i in range(2500)) + " }",
     r"^q\.rq: the query nests too deeply for rdflib's SPARQL parser \(Python's recursion "
     r"limit; nested brackets and the triples joined by '\.' in one group each count a "
     r"level\)$"),
])
def test_what_rdflib_could_only_fail_on_deep_inside_is_refused_first(
        tmp_path: Path, text: str, message: str | None,
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Deep nesting was "line ?: maximum recursion depth exceeded", and a UNION of 20 000
    branches took ≈ 20 s of parsing to fail so; the screen refuses both without parsing
    (rdflib's parser is not called: the forked child inherits the patch)."""
    rq = _rq(tmp_path, text)
    if message is None:
        query.run_query(PLAIN, rq, limits=QueryLimits(seconds=60))
        return
    if message.startswith(r"^q\.rq: refused:"):
        def not_called(*_args: object, **_kwargs: object) -> None:
            raise AssertionError("the screen let rdflib's parser see the query")

        monkeypatch.setattr(query, "parseQuery", not_called)
    with pytest.raises(SceneError, match=message) as info:
        query.run_query(PLAIN, rq, limits=QueryLimits(seconds=60))
    assert "line ?" not in str(info.value) and "\n" not in str(info.value)
