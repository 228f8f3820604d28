"""Fuzzing the readers: every outcome is a value or a documented one-line affordnav error.

hypothesis mutates valid JSON and RDF/XML scenes (byte flips, truncation, insertion, key
deletion and duplication, type swaps, line deletion/duplication/swaps in the XML, random
attribute and text values, random XML documents) and feeds them to
``json_io.scene_from_json_text`` / ``json_io.load_json_scene`` and
``owl_io.scene_from_owl_bytes`` (without and with SHACL validation, and JSON through
``validation.load.load``, which validates). It also mutates ROS map_server YAML files (keys, values,
aliases and anchors, tags, nesting, long integers) and PGM images (P5 and P2) for
``ros_map.load_ros_map``, and user SPARQL ``.rq`` files (token edits of the bundled queries
and of hostile ones) for ``outputs.query.run_query`` under limits. Any other exception —
a ``KeyError``, a ``RecursionError``, an rdflib error, ``re.error`` — fails the test. The
numbers of inputs tried are printed at the end of the module's run (``inputs tried``);
docs/errors.md records them with the command. Budget: about a minute on 2 cores.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.errors import AffordnavError, SceneError, UsageError, ValidationFailed
from affordnav.scene import json_io, owl_io
from affordnav.scene.model import Scene
from affordnav.validation import load

# one process for the whole module: test_the_fuzzer_reaches_every_outcome reads the outcome
# counts the other tests collected (pytest-xdist keeps a group on one worker, in order)
pytestmark = pytest.mark.xdist_group("fuzz")

ROOT = Path(__file__).resolve().parent.parent
JSON_TEXT = (ROOT / "tests" / "data" / "json" / "library.json").read_text(encoding="utf-8")
JSON_DOC = json.loads(JSON_TEXT)
OWL_BYTES = (ROOT / "examples" / "library" / "scene_t001.owl").read_bytes()
OWL_LINES = OWL_BYTES.split(b"\n")

TRIED: Counter[str] = Counter()
OUTCOMES: Counter[str] = Counter()

SETTINGS = dict(deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module", autouse=True)
def report_counts(request: pytest.FixtureRequest) -> Iterator[None]:
    """Print how many inputs each loader was given, once the module has run."""
    yield
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    total = sum(TRIED.values())
    line = f"fuzz: {total} inputs tried (" + ", ".join(
        f"{k} {v}" for k, v in sorted(TRIED.items())
    ) + "); outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(OUTCOMES.items()))
    capture = request.config.pluginmanager.get_plugin("capturemanager")
    if reporter is not None and capture is not None:
        with capture.global_and_fixture_disabled():
            reporter.write_line("")
            reporter.write_line(line)


def check_outcome(target: str, load: Callable[[], object], expect: type = Scene) -> None:
    """Run ``load``: an ``expect`` (a Scene), a one-line SceneError (QueryError, ...) or a
    one-line-per-violation ValidationFailed; a user query may also give a one-line UsageError
    (a declared parameter left unbound)."""
    TRIED[target] += 1
    try:
        scene = load()
    except SceneError as exc:
        OUTCOMES["SceneError"] += 1
        text = str(exc)
        assert "\n" not in text and "\r" not in text, repr(text)
        assert text.startswith(f"{exc.source}: ") and exc.reason.strip()
        assert "Traceback" not in text
    except UsageError as exc:  # a query's declared parameter left unbound, a VALUES clause
        OUTCOMES["UsageError"] += 1
        text = str(exc)
        assert "\n" not in text and text.startswith(f"{exc.option}: ") and exc.reason.strip()
    except ValidationFailed as exc:
        OUTCOMES["ValidationFailed"] += 1
        assert exc.messages
        for line in exc.messages:
            assert "\n" not in line and line.startswith(f"{exc.source}: ")
    except AffordnavError as exc:  # pragma: no cover - would be a new, undocumented kind
        pytest.fail(f"undocumented affordnav error {type(exc).__name__}: {exc}")
    else:
        OUTCOMES[expect.__name__] += 1
        assert isinstance(scene, expect)


# -- mutations -----------------------------------------------------------------------------


@st.composite
def byte_mutations(draw: st.DrawFn, data: bytes) -> bytes:
    """A few byte-level edits: flips, truncation, insertion, deletion, a repeated block."""
    out = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "truncate", "insert", "delete", "repeat", "set"]))
        if not out:
            out.extend(draw(st.binary(max_size=8)))
            continue
        i = draw(st.integers(0, len(out) - 1))
        if kind == "flip":
            out[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "set":
            out[i] = draw(st.sampled_from(b"<>&\"'{}[],:#\x00\xff\xc3 \n0-9e.%;"))
        elif kind == "truncate":
            del out[i:]
        elif kind == "insert":
            out[i:i] = draw(st.binary(min_size=1, max_size=16))
        elif kind == "delete":
            del out[i : i + draw(st.integers(1, 64))]
        else:
            j = min(len(out), i + draw(st.integers(1, 200)))
            out[i:i] = out[i:j] * draw(st.integers(1, 5))
    return bytes(out)


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner,
                                                                 max_size=4),
    max_leaves=12,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, (*prefix, i))


def _get(doc: Any, path: tuple[Any, ...]) -> Any:
    for key in path:
        doc = doc[key]
    return doc


@st.composite
def json_mutations(draw: st.DrawFn) -> str:
    """Structural edits of the library JSON scene, serialised (sometimes with a key twice)."""
    doc = json.loads(JSON_TEXT)
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _get(doc, path[:-1]), path[-1]
        kind = draw(st.sampled_from(["delete", "swap", "duplicate", "number", "string"]))
        if kind == "delete":
            del parent[key]
        elif kind == "swap":
            parent[key] = draw(JSON_VALUES)
        elif kind == "number":
            parent[key] = draw(st.sampled_from([-1, 0, 1.0, 1.5, 10**6, 2**63, -(2**31),
                                                float("nan"), float("inf"), True]))
        elif kind == "string":
            parent[key] = draw(st.sampled_from(["", "\u0000", "\ud800", "door", "a" * 300,
                                                "openable", "[1, 2]", "NaN"]))
        elif isinstance(parent, list):
            parent.insert(key, parent[key])
        else:
            parent[f"{key}"] = parent[key]
    text = json.dumps(doc, allow_nan=True)
    if draw(st.booleans()):  # a key twice in one object, which json.dumps cannot write
        keys = re.findall(r'"(\w+)": ', text)
        if keys:
            k = draw(st.sampled_from(keys))
            text = text.replace(f'"{k}": ', f'"{k}": 0, "{k}": ', 1)
    return text


@st.composite
def owl_mutations(draw: st.DrawFn) -> bytes:
    """Line-level edits of an RDF/XML scene: delete, duplicate, swap, rewrite values."""
    lines = list(OWL_LINES)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "text", "attribute",
                                     "datatype"]))
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif kind == "text":
            value = draw(st.sampled_from([b"", b"-1", b"1.5", b"INF", b"NaN", b"true", b"2",
                                          b"99999999999999999999", b"north", b"up", b"&amp;",
                                          b"#\n.", b"x" * 100]))
            lines[i] = re.sub(rb">[^<>]*</", b">" + value + b"</", lines[i], count=1)
        elif kind == "attribute":
            value = draw(st.sampled_from([b"", b"#", b"#robot", b"#cell_0_0", b"#door_3",
                                          b"urn:x", b"http://example.org/x.owl",
                                          b"https://w3id.org/affordnav/affordnav.owl#Door"]))
            lines[i] = re.sub(rb'"[^"]*"', b'"' + value + b'"', lines[i], count=1)
        else:
            value = draw(st.sampled_from([b"integer", b"double", b"boolean", b"string",
                                          b"dateTime", b"nonsense"]))
            lines[i] = re.sub(rb"XMLSchema#\w+", b"XMLSchema#" + value, lines[i], count=1)
    return b"\n".join(lines)


XML_NAMES = st.sampled_from(["rdf:RDF", "rdf:Description", "owl:NamedIndividual",
                             "owl:Ontology", "an:Scene", "an:hasMap", "an:width", "rdf:type",
                             "rdfs:label", "an:occupancyRows", "x", "rdf:li"])
XML_ATTRS = st.sampled_from(["rdf:about", "rdf:resource", "rdf:datatype", "rdf:parseType",
                             "rdf:nodeID", "xml:lang", "xml:base", "rdf:ID"])
NS = (b' xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"'
      b' xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"'
      b' xmlns:owl="http://www.w3.org/2002/07/owl#"'
      b' xmlns:an="https://w3id.org/affordnav/affordnav.owl#"')


@st.composite
def random_xml(draw: st.DrawFn, depth: int = 0) -> bytes:
    """A random (mostly RDF-looking) XML element tree."""
    name = draw(XML_NAMES).encode()
    attrs = b"".join(
        b" " + a.encode() + b'="' + draw(st.sampled_from(["#scene", "Literal", "Resource",
                                                           "en", "urn:x", "", "1"])).encode()
        + b'"'
        for a in draw(st.lists(XML_ATTRS, max_size=2, unique=True))
    )
    if depth == 0:
        attrs += NS
    if depth >= 3 or draw(st.booleans()):
        text = draw(st.text(alphabet="ab1 .#&;<", max_size=6)).encode()
        return b"<" + name + attrs + b">" + text + b"</" + name + b">"
    children = b"".join(draw(st.lists(random_xml(depth + 1), max_size=3)))
    return b"<" + name + attrs + b">" + children + b"</" + name + b">"


# -- the harness ---------------------------------------------------------------------------


@settings(max_examples=1500, **SETTINGS)
@given(json_mutations())
def test_json_structure_mutations(text: str) -> None:
    check_outcome("json-structure", lambda: json_io.scene_from_json_text(text, "fuzz.json"))


@settings(max_examples=1500, **SETTINGS)
@given(byte_mutations(JSON_TEXT.encode("utf-8")))
def test_json_byte_mutations(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    path = tmp_path_factory.getbasetemp() / "fuzz.json"
    path.write_bytes(data)
    check_outcome("json-bytes", lambda: json_io.load_json_scene(path))


@settings(max_examples=600, **SETTINGS)
@given(byte_mutations(OWL_BYTES))
def test_owl_byte_mutations(data: bytes) -> None:
    check_outcome("owl-bytes", lambda: owl_io.scene_from_owl_bytes(data, "fuzz.owl"))


@settings(max_examples=600, **SETTINGS)
@given(owl_mutations())
def test_owl_line_mutations(data: bytes) -> None:
    check_outcome("owl-lines", lambda: owl_io.scene_from_owl_bytes(data, "fuzz.owl"))


@settings(max_examples=400, **SETTINGS)
@given(random_xml())
def test_random_xml(data: bytes) -> None:
    check_outcome("owl-random-xml", lambda: owl_io.scene_from_owl_bytes(data, "fuzz.owl"))


@settings(max_examples=40, **SETTINGS)
@given(owl_mutations())
def test_owl_line_mutations_validated(data: bytes) -> None:
    """With SHACL: a mutated scene is a Scene, a SceneError or a list of violations."""
    check_outcome("owl-lines-validated", lambda: load.scene_from_owl_bytes(data, "fuzz.owl"))


@settings(max_examples=30, **SETTINGS)
@given(json_mutations())
def test_json_structure_mutations_validated(
    tmp_path_factory: pytest.TempPathFactory, text: str
) -> None:
    """Through ``io.load`` with SHACL, as ``affordnav validate scene.json`` reads it."""

    path = tmp_path_factory.getbasetemp() / "fuzz_validated.json"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    check_outcome("json-structure-validated", lambda: load.load(path, validate=True))


# -- ROS map_server YAML and PGM ---------------------------------------------------------

ROS_DIR = ROOT / "tests" / "data" / "ros"
ROS_YAML = (ROS_DIR / "map.yaml").read_text(encoding="utf-8")
ROS_PGM = (ROS_DIR / "map.pgm").read_bytes()
YAML_VALUES = st.sampled_from([
    "", "0", "1", "-1", "0.5", "1.5", ".nan", ".inf", "true", "null", "~", "[]", "{}",
    "trinary", "scale", "raw", "map.pgm", "missing.pgm", "/dev/zero", "'map.pgm'",
    "[0.0, 0.0, 0.0]", "*a", "&a 0.3", "&a [1, 2]", "!!python/object:os.system x",
    "!!binary aGVsbG8=", "!!float 1e400", "9" * 5000, "0x" + "f" * 40, "1:2:3:4:5:6",
    "[" * 40 + "]" * 40, "{a: {b: {c: {d: 1}}}}", "|\n  text", ">-\n  folded",
    "\"\\x00\"", "2001-01-01", "<<: *a",
])


@st.composite
def ros_yaml_mutations(draw: st.DrawFn) -> str:
    """Line edits of a map_server YAML: delete, duplicate, new value, new key, a document
    break, an anchor with aliases (a small billion-laughs), a deep flow collection."""
    lines = ROS_YAML.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, max(0, len(lines) - 1)))
        kind = draw(st.sampled_from(["delete", "duplicate", "value", "key", "document",
                                     "bomb", "indent"]))
        if not lines:
            lines.append("image: map.pgm")
        elif kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "value":
            key = lines[i].split(":", 1)[0]
            lines[i] = f"{key}: {draw(YAML_VALUES)}"
        elif kind == "key":
            lines.insert(i, f"{draw(st.sampled_from(['mode', 'negate', 'x', '? [a]']))}: "
                            f"{draw(YAML_VALUES)}")
        elif kind == "document":
            lines.insert(i, draw(st.sampled_from(["---", "...", "%YAML 1.1", "%TAG ! !x"])))
        elif kind == "bomb":
            key = draw(st.sampled_from(["mode", "negate", "occupied_thresh", "free_thresh"]))
            lines[:0] = ["a: &a [x, x, x]", "b: &b [*a, *a, *a]"]
            lines.append(f"{key}: *b")
        else:
            lines[i] = " " * draw(st.integers(1, 4)) + lines[i]
    return "\n".join(lines) + "\n"


@settings(max_examples=500, **SETTINGS)
@given(ros_yaml_mutations())
def test_ros_yaml_mutations(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    from affordnav.scene.model import GridMap
    from affordnav.scene.ros_map import load_ros_map

    directory = tmp_path_factory.getbasetemp() / "ros_yaml"
    directory.mkdir(exist_ok=True)
    (directory / "map.pgm").write_bytes(ROS_PGM)
    path = directory / "map.yaml"
    path.write_text(text, encoding="utf-8")
    check_outcome("ros-yaml", lambda: load_ros_map(path), GridMap)


def _plain_pgm() -> bytes:
    from affordnav.scene.ros_map import read_pgm

    pixels = read_pgm(ROS_DIR / "map.pgm").astype(int)
    body = "\n".join(" ".join(str(v) for v in row) for row in pixels)
    return f"P2\n# plain\n{pixels.shape[1]} {pixels.shape[0]}\n255\n{body}\n".encode()


@settings(max_examples=500, **SETTINGS)
@given(st.sampled_from([ROS_PGM, _plain_pgm()]).flatmap(byte_mutations))
def test_pgm_byte_mutations(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    import numpy as np

    from affordnav.scene.ros_map import read_pgm

    path = tmp_path_factory.getbasetemp() / "fuzz.pgm"
    path.write_bytes(data)
    check_outcome("pgm-bytes", lambda: read_pgm(path), np.ndarray)


# -- user SPARQL (.rq) under limits --------------------------------------------------------

BUNDLED_RQ = sorted((ROOT / "ontology" / "queries").glob("*.rq"))
HOSTILE_RQ = [
    "SELECT * WHERE { ?a ?b ?c . ?d ?e ?f }",
    'SELECT ?s WHERE { ?s ?p ?o FILTER(REGEX(STR(?o), "^(a|aa)+$")) }',
    "SELECT (GROUP_CONCAT(STR(?o)) AS ?g) WHERE { ?s ?p ?o }",
    "SELECT ?s WHERE { GRAPH ?g { ?s ?p ?o } }",
    "SELECT (SUM(?b) AS ?x) WHERE { ?s ?p ?b FILTER(isBlank(?b)) }",
    "CONSTRUCT { ?s ?p ?o } WHERE { ?s ?p ?o }",
    "ASK { ?s a ?t }",
    "DESCRIBE ?s WHERE { ?s ?p ?o } LIMIT 2",
]
RQ_TOKENS = st.sampled_from([
    "SELECT", "*", "?s", "?p", "?o", "WHERE", "{", "}", ".", ";", ",", "(", ")", "FILTER",
    "REGEX", "REPLACE", '"("', '"["', '"x"', "GRAPH", "?g", "SERVICE", "<http://example.org/>",
    "FROM", "OPTIONAL", "UNION", "MINUS", "BIND", "AS", "GROUP BY", "ORDER BY", "LIMIT", "1",
    "OFFSET", "COUNT", "SUM", "GROUP_CONCAT", "DISTINCT", "VALUES", "UNDEF", "a", "an:Door",
    "PREFIX", "an:", "<https://w3id.org/affordnav/affordnav.owl#>", "INSERT", "DELETE",
    "DATA", "LOAD", "CLEAR", "#", "\n", "xsd:integer", "STRLEN", "9" * 400, "?s+", "/", "|",
    "^", "!", "SUBSTR", "IRI", "STR", "isBlank", "BNODE()", "NOW()", "RAND()",
])


@st.composite
def rq_mutations(draw: st.DrawFn) -> str:
    """Token edits (delete, insert, replace, repeat) of a bundled or a hostile query."""
    base = draw(st.sampled_from([*(p.read_text(encoding="utf-8") for p in BUNDLED_RQ),
                                 *HOSTILE_RQ]))
    tokens = re.findall(r"\S+|\n", base)
    for _ in range(draw(st.integers(0, 4))):
        if not tokens:
            tokens.append(draw(RQ_TOKENS))
            continue
        i = draw(st.integers(0, len(tokens) - 1))
        kind = draw(st.sampled_from(["delete", "insert", "replace", "repeat"]))
        if kind == "delete":
            del tokens[i]
        elif kind == "insert":
            tokens.insert(i, draw(RQ_TOKENS))
        elif kind == "replace":
            tokens[i] = draw(RQ_TOKENS)
        else:
            tokens[i:i] = tokens[i : i + draw(st.integers(1, 6))] * draw(st.integers(1, 4))
    return " ".join(tokens)


@pytest.fixture(scope="module")
def query_graph() -> Any:
    from affordnav.outputs.query import scene_graph

    return scene_graph(ROOT / "examples" / "library" / "scene_t000.owl")


@settings(max_examples=250, **SETTINGS)
@given(rq_mutations())
def test_user_query_mutations(tmp_path_factory: pytest.TempPathFactory, query_graph: Any,
                              text: str) -> None:
    """A user .rq file: an answer, or one line (QueryError, QueryTimeout, QueryTooLarge)."""
    from affordnav.outputs.query import QueryResult, run_query
    from affordnav.outputs.query_limits import QueryLimits

    path = tmp_path_factory.getbasetemp() / "fuzz.rq"
    path.write_text(text, encoding="utf-8")
    limits = QueryLimits(seconds=3, rows=2000, characters=200_000)
    check_outcome("rq-text", lambda: run_query(query_graph, path, limits=limits), QueryResult)


def test_the_fuzzer_reaches_every_outcome() -> None:
    """The mutations are neither all fatal nor all harmless (runs after the fuzz tests)."""
    if sum(TRIED.values()) < 4000:
        pytest.skip("run with the whole module")
    assert OUTCOMES["Scene"] > 0 and OUTCOMES["SceneError"] > 0
    assert OUTCOMES["ValidationFailed"] > 0
    assert OUTCOMES["GridMap"] > 0 and OUTCOMES["ndarray"] > 0 and OUTCOMES["QueryResult"] > 0
