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
    with pytest.raises(UsageError, match=r"needs \?objectId .*--bind objectId=VALUE"):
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
