"""Self-contained answers: every bundled query gives the same rows on a written file *alone*
— in rdflib, in pyoxigraph and in the Oxigraph server over HTTP — as ``affordnav query``
gives on that file together with the TBox.

Each engine parses the file itself (rdflib's and Oxigraph's own RDF/XML parsers) and gets the
query text as written plus a trailing ``VALUES`` block for a parameter
(``affordnav.outputs.store.endpoint_text``), the form any SPARQL engine accepts.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import Graph, Literal
from rdflib.term import Identifier, Node

from affordnav.knowledge import vocab
from affordnav.outputs import query
from affordnav.outputs.store import endpoint_text, from_oxigraph, oxigraph_binary
from sparql_http import free_port, running, select
from written import EXPLAINED_KINDS

QUERIES = query.bundled_queries(internal=True)
SERIES_STEPS = ("scene_t000", "scene_t003", "scene_t008")  # blocked, improvable, detour


@pytest.fixture(scope="module")
def files(written: dict[str, list[Path]]) -> dict[str, Path]:
    chosen: dict[str, Path] = {}
    for kind in EXPLAINED_KINDS:
        for path in written[kind]:
            if kind != "series" or path.name.split(".")[0] in SERIES_STEPS:
                chosen[f"{kind}/{path.name}"] = path
    return chosen


def _bindings(path: Path, name: str) -> list[dict[str, Identifier]]:
    if not query.query_info(name).parameters:
        return [{}]
    g = Graph().parse(path, format="xml")
    ids = sorted({str(g.value(o, vocab.objectId)) for o in g.objects(None, vocab.aboutObject)})
    return [{"objectId": Literal(i)} for i in [*ids, "nobody"]]


def _values(rows: list[tuple[Node | None, ...]] | tuple[tuple[Node | None, ...], ...]
            ) -> list[tuple[object, ...]]:
    return [tuple(query.python_value(t) for t in row) for row in rows]


@pytest.fixture(scope="module")
def server(files: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> str:
    """An Oxigraph server on a store holding each file in a graph of its own (loaded by
    pyoxigraph's RDF/XML parser); a query names its file's graph as the default graph."""
    import pyoxigraph

    location = tmp_path_factory.mktemp("oxigraph") / "store"
    store = pyoxigraph.Store(str(location))
    for key, path in files.items():
        store.load(path=str(path), format=pyoxigraph.RdfFormat.RDF_XML,
                   to_graph=pyoxigraph.NamedNode(f"urn:file:{key}"))
    store.flush()
    del store
    port = free_port()
    command = [oxigraph_binary(), "serve-read-only", "--location", str(location),
               "--bind", f"127.0.0.1:{port}"]
    with running(command, port):
        yield f"http://127.0.0.1:{port}/query"


def test_the_cases_are_not_empty(files: dict[str, Path]) -> None:
    """Each query (but the parameterised one on 'nobody') answers something somewhere."""
    for name in QUERIES:
        total = sum(len(query.run_query(p, name, b)) for p in files.values()
                    for b in _bindings(p, name))
        assert total > 0, name


@pytest.mark.parametrize("name", QUERIES)
def test_rdflib_and_pyoxigraph_on_the_file_alone(files: dict[str, Path], name: str) -> None:
    import pyoxigraph

    for key, path in files.items():
        alone = Graph().parse(path, format="xml")
        store = pyoxigraph.Store()
        store.load(path=str(path), format=pyoxigraph.RdfFormat.RDF_XML)
        for bindings in _bindings(path, name):
            expected = query.run_query(path, name, bindings)
            text = endpoint_text(name, bindings)
            by_rdflib = alone.query(text)
            assert tuple(str(v) for v in by_rdflib.vars or ()) == expected.columns, key
            assert _values(list(by_rdflib)) == expected.values(), (key, name, bindings)
            by_oxigraph = from_oxigraph(store.query(text))
            assert by_oxigraph.columns == expected.columns
            assert by_oxigraph.values() == expected.values(), (key, name, bindings)


@pytest.mark.parametrize("name", QUERIES)
def test_oxigraph_server_over_http(files: dict[str, Path], server: str, name: str) -> None:
    for key, path in files.items():
        for bindings in _bindings(path, name):
            expected = query.run_query(path, name, bindings)
            columns, rows = select(server, endpoint_text(name, bindings), f"urn:file:{key}")
            assert columns == expected.columns
            assert _values(rows) == expected.values(), (key, name, bindings)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(probe=st.one_of(
    st.sampled_from(["cabinet_1", 'cabinet_1" || "1" = "1', "cabinet_1> } #", "cabinet_1\n"]),
    st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=40),
))
def test_any_id_reaches_every_engine_as_a_term(files: dict[str, Path], probe: str) -> None:
    """A parameter value is data in every engine: any text parses, and matches only an object
    of exactly that id (here none, or the one whose id it is)."""
    import pyoxigraph

    path = files["explain/scene_t000.explained.owl"]
    store = pyoxigraph.Store()
    store.load(path=str(path), format=pyoxigraph.RdfFormat.RDF_XML)
    bindings = {"objectId": Literal(probe)}
    expected = query.run_query(path, "factors-about-object", bindings).values()
    got = from_oxigraph(store.query(endpoint_text("factors-about-object", bindings))).values()
    assert got == expected
    assert all(row[0] == probe for row in got)
    assert bool(got) == (probe == "cabinet_1")


def test_a_limit_pyoxigraph_cannot_read_is_one_line(tmp_path: Path) -> None:
    """pyoxigraph reads a LIMIT/OFFSET up to 2^64-1 and said "error at 1:61: expected one of
    The query limit should be a non negative integer, ['0'..='9']" beyond; store query
    names the clause instead (affordnav query takes such a LIMIT as no limit)."""
    import pyoxigraph

    from affordnav.errors import QueryError
    from affordnav.outputs import store as store_module

    rq = tmp_path / "q.rq"
    rq.write_text("SELECT ?s WHERE { ?s ?p ?o } LIMIT 99999999999999999999999999\n")
    with pytest.raises(QueryError, match=r"^q\.rq: LIMIT 99999999999999999999999999 is beyond "
                       r"18446744073709551615, the largest pyoxigraph reads; no answer has "
                       r"that many rows$"):
        store_module._check_slices(rq, "q.rq")
    rq.write_text("SELECT ?s WHERE { ?s ?p ?o } OFFSET 18446744073709551615\n")
    store_module._check_slices(rq, "q.rq")  # pyoxigraph reads it
    assert list(pyoxigraph.Store().query(rq.read_text())) == []
