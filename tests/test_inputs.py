"""Bounded reading (affordnav.inputs), the input ledger, typed errors of the Python API.

The catalogue (tests/test_bad_inputs.py) checks the command line's messages; these tests
check the reading module's contracts directly and with hypothesis.
"""

from __future__ import annotations

import os
import pickle
import re
import threading
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import Graph, URIRef
from rdflib.compare import isomorphic

import affordnav
from affordnav import errors
from affordnav.inputs import ledger
from affordnav.inputs.files import read_input, read_input_text
from affordnav.inputs.rdfxml import MAX_LITERAL_CHARS, parse_rdfxml
from affordnav.inputs.yaml_safe import MAX_DEPTH, load_yaml
from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import abox_statements, scene_to_graph
from affordnav.scene.ros_map import MAX_CELLS
from affordnav.writing import atomic
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = tracked(ROOT / "examples", "*.owl", recursive=True)
SETTINGS = dict(deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])


# -- files ---------------------------------------------------------------------------------


def test_a_regular_file_is_read_whole(tmp_path: Path) -> None:
    path = tmp_path / "a.json"
    path.write_bytes(b"x" * 1000)
    assert read_input(path, limit=1000, what="scene file") == b"x" * 1000
    with pytest.raises(errors.SceneError, match="file of 1000 bytes exceeds the limit of 999"):
        read_input(path, limit=999, what="scene file")


def test_a_fifo_is_refused_without_being_opened(tmp_path: Path) -> None:
    """Opening a FIFO for reading blocks until a writer comes; the check is on stat()."""
    fifo = tmp_path / "scene.json"
    os.mkfifo(fifo)
    done = threading.Event()

    def read() -> None:
        with pytest.raises(errors.SceneError, match="is a FIFO"):
            read_input(fifo, limit=100, what="scene file")
        done.set()

    worker = threading.Thread(target=read, daemon=True)
    worker.start()
    worker.join(10)
    assert done.is_set(), "reading a FIFO blocked"


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_devices_are_refused_directly_and_behind_links(tmp_path: Path, device: str) -> None:
    if not Path(device).exists():
        pytest.skip(f"no {device}")
    with pytest.raises(errors.SceneError, match="is a character device, not a regular file"):
        read_input(device, limit=100, what="ROS map YAML")
    link = tmp_path / "map.yaml"
    link.symlink_to(device)
    with pytest.raises(errors.SceneError, match=rf"is a symbolic link to a character device "
                                                rf"\({re.escape(device)}\)"):
        read_input(link, limit=100, what="ROS map YAML")


def test_a_file_that_grows_while_it_is_read_is_refused(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "a.owl"
    path.write_bytes(b"x" * 10)
    real_read = os.read

    def growing(fd: int, n: int) -> bytes:  # the file gains a byte per read
        data = real_read(fd, n)
        return data + b"y" if data else b"z" * 4

    monkeypatch.setattr(os, "read", growing)
    with pytest.raises(errors.SceneError, match="grew beyond the limit of 12 bytes"):
        read_input(path, limit=12, what="scene file")


def test_names_the_system_refuses(tmp_path: Path) -> None:
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    with pytest.raises(errors.SceneError, match="symbolic link loop"):
        read_input(loop / "x.json", limit=10, what="scene file")
    with pytest.raises(errors.SceneError, match="file name too long"):
        read_input(tmp_path / ("x" * 300), limit=10, what="scene file")
    with pytest.raises(errors.SceneError, match="NUL"):
        read_input(str(tmp_path / "a\0b"), limit=10, what="scene file")
    with pytest.raises(errors.SceneError, match="not UTF-8 text"):
        (tmp_path / "bin.rq").write_bytes(b"\xff\xfe")
        read_input_text(tmp_path / "bin.rq", limit=10, what="query file")


# -- the ledger: every read is an input the command's outputs may not replace ----------------


def test_every_file_read_is_in_the_ledger_and_protected(tmp_path: Path) -> None:
    source = tmp_path / "map.yaml"
    source.write_text("image: map.pgm\n")
    other = tmp_path / "hard-link.yaml"
    os.link(source, other)
    with ledger.command_ledger() as book:
        read_input(source, limit=100, what="ROS map YAML")
        assert book.holds(other) == ("ROS map YAML", str(source))
        for target in (source, other):
            with pytest.raises(errors.OutputError, match="output is the ROS map YAML"):
                atomic.atomic_write_text(target, "overwritten")
        atomic.atomic_write_text(tmp_path / "new.txt", "fine")
    assert source.read_text() == "image: map.pgm\n"
    atomic.atomic_write_text(source, "outside a command, the caller decides")  # no ledger


# -- YAML ------------------------------------------------------------------------------------


def test_yaml_refuses_aliases_depth_and_long_integers() -> None:
    assert load_yaml("a: &x 1\nb: 2\n", "m.yaml") == {"a": 1, "b": 2}  # an anchor alone is fine
    with pytest.raises(errors.SceneError, match=r"uses the alias \*x"):
        load_yaml("a: &x [1, 2]\nb: *x\n", "m.yaml")
    with pytest.raises(errors.SceneError, match=f"nests more than {MAX_DEPTH} levels deep"):
        load_yaml("a: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "m.yaml")
    assert load_yaml("a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1), "m.yaml")
    with pytest.raises(errors.SceneError, match="an integer of 40 characters"):
        load_yaml("a: " + "1" * 40, "m.yaml")
    with pytest.raises(errors.SceneError, match="not valid YAML"):
        load_yaml("a: !!python/object:os.system x", "m.yaml")


@settings(max_examples=300, **SETTINGS)
@given(st.text(alphabet="ab:-[]{}&*!|>\n #'\"0123456789.,?", max_size=80))
def test_any_yaml_text_is_data_or_one_line(text: str) -> None:
    try:
        load_yaml(text, "m.yaml")
    except errors.SceneError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("m.yaml: ")


# -- RDF/XML -------------------------------------------------------------------------------


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_the_buffered_parser_reads_what_rdflib_reads(path: Path) -> None:
    data = path.read_bytes()
    stock = Graph().parse(data=data, format="xml", publicID=path.as_uri())
    assert isomorphic(parse_rdfxml(data, path.name, base=path.as_uri()), stock)


def test_the_literal_limit_leaves_room_for_the_largest_map() -> None:
    """an:occupancyRows of the largest map: 4 000 000 cells and a newline per row."""
    assert MAX_LITERAL_CHARS >= 2 * MAX_CELLS


# -- the ABox statement limit, for every scene ------------------------------------------------


@settings(max_examples=60, **SETTINGS)
@given(st.lists(st.tuples(st.sampled_from(["chair", "door", "cart"]),
                          st.lists(st.tuples(st.integers(0, 5), st.integers(0, 3)),
                                   min_size=1, max_size=4),
                          st.booleans(), st.booleans()), max_size=6))
def test_abox_statements_counts_the_abox_exactly(objects: list[tuple]) -> None:
    from affordnav.knowledge.base import bundled

    vocab = bundled().vocabulary
    built = []
    for i, (kind, cells, state, uncertain) in enumerate(objects):
        names = vocab.types[kind].affordances
        built.append(SceneObject(f"{kind}_{i}", kind, tuple(cells), {a: state for a in names},
                                 {names[0]: 0.5} if uncertain else {}))
    scene = Scene(GridMap.empty(6, 4), Robot((0, 0)), Task((0, 0), (5, 3)), tuple(built))
    assert abox_statements(scene) == len(scene_to_graph(scene))


def test_a_scene_beyond_the_statement_limit_is_refused_in_memory() -> None:
    objects = tuple(SceneObject(f"c{i}", "chair", ((i % 300, i // 300),), {"movable": False})
                    for i in range(52_000))
    scene = Scene(GridMap.empty(300, 300), Robot((0, 0)), Task((0, 0), (1, 0)), objects)
    with pytest.raises(errors.InvalidScene, match="would hold .* RDF statements, more than the "
                                                  "750000"):
        scene_to_graph(scene)


# -- the Python API raises only the documented, typed errors --------------------------------


def _scene(obj: SceneObject) -> Scene:
    return Scene(GridMap.from_rows(["....", "...."]), Robot((0, 0)), Task((0, 0), (3, 1)), (obj,))


@pytest.mark.parametrize(("obj", "validated", "unvalidated"), [
    (SceneObject("x", "spaceship", ((1, 0),), {"movable": False}),
     errors.ValidationFailed, errors.SceneError),
    (SceneObject("", "chair", ((1, 0),), {"movable": False}), errors.SceneError,
     errors.SceneError),
    (SceneObject("c\x01", "chair", ((1, 0),), {"movable": False}), errors.SceneError,
     errors.SceneError),
    (SceneObject("c", "chair", ((1, 0),), {"teleportable": False}), errors.ValidationFailed,
     errors.SceneError),
], ids=["unknown-type", "empty-id", "control-character", "unknown-affordance"])
def test_in_memory_content_raises_what_a_file_raises(obj: SceneObject, validated: type,
                                                     unvalidated: type) -> None:
    """As from a file: unknown names fail validation (exit 1), text no file may hold is a
    SceneError (exit 2); never a bare ValueError (InvalidScene is both, for old callers)."""
    for validate, expected in ((True, validated), (False, unvalidated)):
        with pytest.raises(errors.AffordnavError) as caught:
            affordnav.explain(_scene(obj), validate=validate)
        assert isinstance(caught.value, expected), (validate, type(caught.value))
        assert "\n" not in str(caught.value)


@pytest.mark.parametrize("lam", [float("nan"), float("inf"), -float("inf"), 0.0, -1000.0])
def test_explain_refuses_a_lambda_that_would_give_wrong_answers(lam: float) -> None:
    scene = affordnav.load_scene(ROOT / "examples" / "library" / "scene_t000.json")
    with pytest.raises(ValueError, match=r"^lam: must be a finite number in \(0, inf\)"):
        affordnav.explain(scene, lam=lam)


def test_errors_pickle_back_intact() -> None:
    """Worker and query processes hand errors back by pickling."""
    for exc in (errors.SceneError("a.owl", "bad"), errors.InvalidScene("s", "x"),
                errors.ValidationFailed("a.owl", ["a.owl: one", "a.owl: two"]),
                errors.OutputError("o.txt", "full"), errors.UsageError("--top", "too big"),
                errors.ArgumentError("top_k", "too big"),
                errors.QueryTimeout("q.rq", "slow"), errors.QueryTooLarge("q.rq", "big")):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == str(exc)
        assert back.exit_code == exc.exit_code


def test_exit_codes_are_documented_everywhere() -> None:
    """README "Exit codes", docs/errors.md and the CLI module docstring list the same codes."""
    from affordnav import cli

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    table = readme.split("## Exit codes", 1)[1].split("\n\n", 2)[1]
    codes = {int(m) for m in re.findall(r"^\| (\d+) \|", table, re.M)}
    assert codes == {0, 1, 2, 3, 4, 5, 6, 70, 130, 143}
    docstring = cli.__doc__ or ""
    errors_md = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    for code in codes:
        assert re.search(rf"\b{code} ", docstring), code
        assert f"| {code} |" in errors_md, code
    assert errors.QueryTimeout.exit_code == 5 and errors.QueryTooLarge.exit_code == 6
    assert cli.TERMINATED == 143 and cli.INTERRUPTED == 130


# -- number literals as XSD writes them ----------------------------------------------------

_XSD = "http://www.w3.org/2001/XMLSchema#"


def _number_document(datatype: str, text: str) -> bytes:
    return (
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:ex="urn:x:">'
        f'<rdf:Description rdf:about="urn:x:s"><ex:p rdf:datatype="{_XSD}{datatype}">{text}'
        "</ex:p></rdf:Description></rdf:RDF>").encode()


@pytest.mark.parametrize("datatype,text", [
    ("integer", "1_000"), ("integer", "١٢"), ("nonNegativeInteger", "٣"), ("int", "+1_0"),
    ("decimal", "0.5_0"), ("decimal", "inf"), ("decimal", "NaN"), ("decimal", "1e3"),
    ("double", "inf"), ("double", "-Infinity"), ("double", "nan"), ("double", "1_0.5"),
    ("float", "١.٥"),
])
def test_a_number_python_reads_but_xsd_does_not_is_refused(datatype: str, text: str) -> None:
    """rdflib reads a number literal with Python's int/Decimal/float, which take forms XSD
    (and so OWL reasoners and pyoxigraph) does not: "0.5_0"^^xsd:double was 0.5 to both
    SHACL engines and the planner, and ill-typed to Protégé's reasoners."""
    from decimal import Decimal

    reads = {"decimal": Decimal, "double": float, "float": float}.get(datatype, int)
    reads(text)  # each case is one Python reads
    kind = "integer" if reads is int else datatype
    with pytest.raises(errors.SceneError, match=rf"refused: the xsd:{kind} literal "
                       rf"{re.escape(repr(text))} at line 1 is not written as XSD writes"):
        parse_rdfxml(_number_document(datatype, text), "n.owl")


@pytest.mark.parametrize("datatype,text", [
    ("integer", " 12 "), ("integer", "-0"), ("integer", "+7"), ("decimal", ".5"),
    ("decimal", "-1."), ("double", "1E-3"), ("double", "INF"), ("double", "-INF"),
    ("double", "NaN"), ("float", "+INF"), ("double", "\n 2.5e+2\t"),
    ("integer", "abc"), ("double", "0.5 0"),  # ill-typed to rdflib too: the shapes report it
])
def test_numbers_as_xsd_writes_them_are_read(datatype: str, text: str) -> None:
    graph = parse_rdfxml(_number_document(datatype, text), "n.owl")
    assert [o.datatype for o in graph.objects()] == [URIRef(_XSD + datatype)]
