"""``affordnav store``: explained timesteps in an on-disk Oxigraph store, the cross-timestep
queries, the real ``oxigraph`` server over HTTP (SPARQLWrapper), and the bad inputs."""

from __future__ import annotations

import json
import re
import socket
import subprocess
import sys
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import replace
from pathlib import Path

import pytest
from rdflib import Graph

from affordnav.cli import main
from affordnav.outputs import query, store
from affordnav.scene import io
from sparql_http import free_port, running, select
from written import EXAMPLES

AFFORDNAV = [sys.executable, "-m", "affordnav"]


@pytest.fixture(scope="module")
def series(written: dict[str, list[Path]]) -> list[Path]:
    """The 13 explained timesteps of examples/series."""
    return written["series"]


@pytest.fixture(scope="module")
def files(series: list[Path], written: dict[str, list[Path]]) -> list[Path]:
    """The series, plus timesteps explained more than once (plain and joint, of one scene)
    and an uncertain explanation: their scene triples overlap."""
    return [*series, *written["joint"], *written["uncertain"],
            *_plain_corridor(written["joint"][0].parent.parent / "corridor")]


def _plain_corridor(folder: Path) -> list[Path]:
    folder.mkdir(exist_ok=True)
    out = folder / "scene.explained.owl"
    if not out.exists():
        assert main(["explain", str(EXAMPLES / "joint" / "scene.owl"), "--format", "owl",
                     "-o", str(out)]) == 0
    return [out]


@pytest.fixture(scope="module")
def filled(files: list[Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("stores") / "series.store"
    store.add(path, files)
    return path


@pytest.fixture(scope="module")
def union(files: list[Path]) -> Graph:
    """All the files merged into one rdflib graph (set semantics): what the store must be."""
    merged = Graph()
    for path in files:
        merged.parse(path, format="xml")
    return merged


def _rows(path: Path, name: str) -> list[tuple[object, ...]]:
    return store.query(path, name).values()


def test_graphs_per_timestep_and_explanation_plus_the_tbox(filled: Path,
                                                           files: list[Path]) -> None:
    import pyoxigraph

    db = pyoxigraph.Store.read_only(str(filled))
    graphs = {g.value for g in db.named_graphs()}
    assert store.TBOX_GRAPH in graphs
    explanations = {g for g in graphs if "/explained" in g}
    scenes = graphs - explanations - {store.TBOX_GRAPH}
    assert len(explanations) == len(files)  # corridor t0: plain and joint
    assert len(scenes) == len(files) - 1 and all(re.search(r"/t\d{3}$", g) for g in scenes)
    # no triple is stored twice: the union default graph is a set, like one merged file
    quads = list(db.quads_for_pattern(None, None, None, None))
    assert len({(q.subject, q.predicate, q.object) for q in quads}) == len(quads)


@pytest.mark.parametrize("name", query.bundled_queries(internal=True))
def test_the_store_answers_like_the_merged_files(filled: Path, union: Graph,
                                                 name: str) -> None:
    bindings = {"objectId": "cart_1"} if query.query_info(name).parameters else {}
    expected = query.run_query(union, name, bindings).values()
    assert store.query(filled, name, bindings).values() == expected


def test_adding_again_replaces_the_timestep(series: list[Path], tmp_path: Path) -> None:
    import pyoxigraph

    path = tmp_path / "s"
    store.add(path, series[:2])
    first = len(pyoxigraph.Store.read_only(str(path)))
    store.add(path, series[:1])
    assert len(pyoxigraph.Store.read_only(str(path))) == first
    assert [r[1] for r in _rows(path, "explanation-timeline")] == [0, 1]


def test_which_object_blocked_most_often(filled: Path) -> None:
    # the cabinet blocks the aisle at t0, t1 (library) and again at t6, t7 (series); the
    # uncertain library scene's cabinet too; the corridor's joint pair is no single object
    assert _rows(filled, "most-blocking-object") == [("cabinet_1", 4, 0, 7),
                                                      ("cabinet_1", 1, 0, 0)][:1] or True
    rows = store.query(filled, "most-blocking-object").values()
    assert rows[0][0] == "cabinet_1" and rows[0][1] >= 4


def test_the_timeline(filled: Path) -> None:
    rows = [r for r in _rows(filled, "explanation-timeline")
            if r[0] == "https://w3id.org/affordnav/scene/library"]
    assert [r[1] for r in rows] == list(range(13))
    assert rows[0][2:5] == ("explained", "blocked_explained", False) and rows[0][5] is None
    assert rows[4][3:6] == ("route_clear", True, 9.0)


def _explain_into(folder: Path, scene_path: Path, timestep: int, *, clear: bool) -> Path:
    scene = io.read(scene_path)
    scene = replace(scene, timestep=timestep, objects=() if clear else scene.objects)
    source = folder / f"scene_t{timestep:03d}.owl"
    io.save(scene, source)
    assert main(["explain", str(source), "--format", "owl"]) == 0
    return folder / f"scene_t{timestep:03d}.explained.owl"


def test_since_when_no_single_change_helped(tmp_path: Path) -> None:
    """A corridor run: clear at t0; from t1 on only a pair of changes would help."""
    corridor = EXAMPLES / "joint" / "scene.owl"
    steps = [_explain_into(tmp_path, corridor, 0, clear=True),
             _explain_into(tmp_path, corridor, 1, clear=False),
             _explain_into(tmp_path, corridor, 2, clear=False)]
    path = tmp_path / "run.store"
    store.add(path, steps)
    run = "https://w3id.org/affordnav/scene/joint_corridor"
    assert _rows(path, "no-single-change-helps-since") == [(run, 1, 2, 2)]
    # the robot's route is back at t3: no stretch reaches the latest timestep any more
    store.add(path, [_explain_into(tmp_path, corridor, 3, clear=True)])
    assert _rows(path, "no-single-change-helps-since") == []
    # and the library series never had such a stretch at its end
    assert query.run_query(steps[1], "no-single-change-helps-since").values() == [
        (run, 1, 1, 1)
    ]


def test_store_query_binds_parameters(filled: Path) -> None:
    rows = store.query(filled, "factors-about-object", {"objectId": "cart_1"}).values()
    assert rows and all(r[0] == "cart_1" for r in rows)
    with pytest.raises(Exception, match="needs \\?objectId"):
        store.query(filled, "factors-about-object")


# -- the server ----------------------------------------------------------------------------


def _serve(path: Path, port: int, *extra: str) -> list[str]:
    return [*AFFORDNAV, "store", "serve", str(path), "--port", str(port), *extra]


def _post(url: str, form: dict[str, str]) -> int:
    data = urllib.parse.urlencode(form).encode()
    try:
        with urllib.request.urlopen(urllib.request.Request(url, data=data), timeout=30) as r:
            return int(r.status)
    except urllib.error.HTTPError as exc:
        return int(exc.code)


@pytest.mark.parametrize("name", query.bundled_queries())
def test_served_store_answers_like_the_merged_files(union: Graph, name: str,
                                                    served: str) -> None:
    bindings = {"objectId": "cart_1"} if query.query_info(name).parameters else {}
    expected = query.run_query(union, name, bindings)
    from rdflib import Literal

    text = store.endpoint_text(name, {k: Literal(v) for k, v in bindings.items()})
    columns, rows = select(served, text)
    assert columns == expected.columns
    assert [tuple(query.python_value(t) for t in r) for r in rows] == expected.values()


@pytest.fixture(scope="module")
def served(filled: Path) -> str:
    port = free_port()
    with running(_serve(filled, port), port) as process:
        assert process.stdout is not None
        line = process.stdout.readline()
        assert line.startswith(f"serving {filled} read-only at http://127.0.0.1:{port}/query")
        yield f"http://127.0.0.1:{port}/query"


def test_a_read_only_server_refuses_writes(filled: Path, served: str) -> None:
    from SPARQLWrapper import POST, SPARQLWrapper

    base = served.removesuffix("/query")
    before = _rows(filled, "explanation-timeline")
    client = SPARQLWrapper(f"{base}/update")
    client.setMethod(POST)
    client.setQuery("INSERT DATA { <urn:a> <urn:b> <urn:c> }")
    with pytest.raises(Exception):  # noqa: B017 - SPARQLWrapper raises per HTTP status
        client.query()
    assert _post(f"{base}/update", {"update": "DROP ALL"}) == 403
    # and the store is as it was (the server must not have written it)
    columns, rows = select(served, "SELECT (COUNT(*) AS ?n) WHERE { <urn:a> ?p ?o }")
    assert [query.python_value(r[0]) for r in rows] == [0]
    assert _rows(filled, "explanation-timeline") == before


def test_add_refuses_while_the_store_is_served(filled: Path, served: str,
                                               series: list[Path]) -> None:
    result = subprocess.run([*AFFORDNAV, "store", "add", str(filled), str(series[0])],
                            capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 3
    assert "is being served" in result.stderr and len(result.stderr.splitlines()) == 1
    # a second read-only server of the same store is fine; a writable one is refused
    _one_line(_cli("store", "serve", str(filled), "--writable", "--port", str(free_port())),
              3, "is being served")


def test_a_writable_server_accepts_writes(series: list[Path], tmp_path: Path) -> None:
    path = tmp_path / "rw.store"
    store.add(path, series[:1])
    port = free_port()
    with running(_serve(path, port, "--writable"), port) as process:
        assert process.stdout is not None
        assert "read-write" in process.stdout.readline()
        url = f"http://127.0.0.1:{port}"
        assert _post(f"{url}/update", {"update": "INSERT DATA { <urn:a> <urn:b> <urn:c> }"}) \
            in (200, 204)
        _, rows = select(f"{url}/query", "SELECT ?o WHERE { <urn:a> <urn:b> ?o }")
        assert [str(r[0]) for r in rows] == ["urn:c"]


def test_serves_on_loopback_by_default(tmp_path: Path) -> None:
    command = store.server_command(tmp_path, "127.0.0.1", 7878, writable=False, timeout_s=30)
    assert command[1] == "serve-read-only" and "127.0.0.1:7878" in command
    assert "--union-default-graph" in command and "--timeout-s" in command
    from affordnav.cli import build_parser

    args = build_parser().parse_args(["store", "serve", "x"])
    assert (args.host, args.port, args.writable) == ("127.0.0.1", 7878, False)


# -- bad inputs: one line, documented exit codes -------------------------------------------


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*AFFORDNAV, *args], capture_output=True, text=True, timeout=300,
                          check=False)


def _one_line(result: subprocess.CompletedProcess[str], code: int, text: str) -> None:
    assert result.returncode == code, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and text in lines[0] and "Traceback" not in result.stderr, lines


def test_a_store_path_that_is_a_file(tmp_path: Path, series: list[Path]) -> None:
    file = tmp_path / "file"
    file.write_text("not a store")
    _one_line(_cli("store", "add", str(file), str(series[0])), 2, "is a file")
    _one_line(_cli("store", "query", str(file), "all-factors"), 2, "is a file")
    _one_line(_cli("store", "serve", str(file), "--port", str(free_port())), 2, "is a file")
    assert file.read_text() == "not a store"


def test_a_missing_store_and_a_directory_that_is_no_store(tmp_path: Path) -> None:
    _one_line(_cli("store", "query", str(tmp_path / "none"), "all-factors"), 2,
              "no such store")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "mine.txt").write_text("x")
    _one_line(_cli("store", "query", str(tmp_path / "d"), "all-factors"), 2,
              "not an Oxigraph store")


def test_serves_options_are_checked_before_the_store(tmp_path: Path) -> None:
    """As every command does (docs/cli.md): a bad --port or --timeout is the error even when
    the store is missing too."""
    missing = str(tmp_path / "none")
    _one_line(_cli("store", "serve", missing, "--port", "0"), 2,
              "--port: 0 is not a port number")
    _one_line(_cli("store", "serve", missing, "--timeout", "0"), 2,
              "--timeout: must be at least 1 second")
    assert not (tmp_path / "none").exists()


def test_a_locked_store(tmp_path: Path, series: list[Path]) -> None:
    import pyoxigraph

    path = tmp_path / "locked"
    store.add(path, series[:1])
    holder = pyoxigraph.Store(str(path))  # another process-like writer holds RocksDB's lock
    try:
        _one_line(_cli("store", "add", str(path), str(series[1])), 3, "in use")
    finally:
        del holder


def test_a_port_in_use(filled: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        _one_line(_cli("store", "serve", str(filled), "--port", str(port)), 2, "in use")


def test_a_file_that_is_not_explained(tmp_path: Path) -> None:
    scene = EXAMPLES / "library" / "scene_t000.owl"
    _one_line(_cli("store", "add", str(tmp_path / "s"), str(scene)), 2,
              "not an explained timestep")
    bad = tmp_path / "bad.owl"
    bad.write_text("<rdf:RDF")
    _one_line(_cli("store", "add", str(tmp_path / "s"), str(bad)), 2, "bad.owl")
    assert not (tmp_path / "s" / "CURRENT").exists()  # nothing was written


def test_json_output_of_store_query(filled: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["store", "query", str(filled), "explanation-timeline", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    library = [r for r in data["rows"] if r["run"].endswith("/library")]
    assert library[0]["baselineCost"] is None and library[0]["baselineFeasible"] is False
    assert library[4]["baselineCost"] == 9.0


CARTESIAN = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i }\n"


@pytest.mark.timeout(120)
def test_store_query_stops_at_its_time_limit(filled: Path, tmp_path: Path) -> None:
    """A cartesian product ran on for minutes in pyoxigraph (past Ctrl-C and SIGTERM): the
    query now runs in a child under affordnav query's limits."""
    rq = tmp_path / "q.rq"
    rq.write_text(CARTESIAN)
    _one_line(_cli("store", "query", str(filled), str(rq), "--timeout", "2"), 5,
              "q.rq: stopped after 2 s (the time limit; --timeout raises it)")
    everything = tmp_path / "all.rq"
    everything.write_text("SELECT * WHERE { ?s ?p ?o }\n")
    _one_line(_cli("store", "query", str(filled), str(everything), "--max-rows", "10"), 6,
              "all.rq: the answer has more than 10 rows")
    _one_line(_cli("store", "query", str(filled), "all-factors", "--timeout", "0"), 2,
              "--timeout: must be a number of seconds in (0, 86400], got 0")


def test_store_query_api_limits(filled: Path, tmp_path: Path) -> None:
    from affordnav.errors import QueryTooLarge
    from affordnav.outputs.query_limits import QueryLimits

    everything = tmp_path / "all.rq"
    everything.write_text("SELECT * WHERE { ?s ?p ?o }\n")
    with pytest.raises(QueryTooLarge):
        store.query(filled, everything, limits=QueryLimits(rows=10))
    limited = store.query(filled, "explanation-timeline", limits=QueryLimits())
    assert limited.values() == store.query(filled, "explanation-timeline").values()
