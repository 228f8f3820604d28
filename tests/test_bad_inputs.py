"""The catalogue of bad inputs: each gives one documented line (file, thing, reason) and exit code.

Every case runs through the CLI (``affordnav.cli.main``); a few run as a subprocess to prove
that no traceback reaches stderr. Sockets are disabled for every case, in process and in the
subprocesses, so a case that tried to fetch anything would fail loudly rather than reach the
network. ``docs/errors.md`` holds the table of this catalogue; ``python tests/test_bad_inputs.py``
prints it from the actual messages (and a test checks that every case is listed there).
"""

from __future__ import annotations

import errno
import hashlib
import io
import json
import os
import random
import re
import socket
import subprocess
import sys
import textwrap
from collections.abc import Callable, Iterator
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from rdflib import Graph
from rdflib.namespace import SH

from affordnav.cli import main
from affordnav.errors import OutputError
from affordnav.knowledge.shapes import shapes_graph
from affordnav.scene.json_io import MAX_BYTES
from affordnav.scene.ros_map import MAX_CELLS
from affordnav.validation.shacl import ANS
from affordnav.writing import atomic

ROOT = Path(__file__).resolve().parent.parent
LIBRARY = ROOT / "examples" / "library"
OWL = LIBRARY / "scene_t000.owl"
JSON = LIBRARY / "scene_t000.json"
BAD_SCENES = ROOT / "tests" / "data" / "bad_scenes"
ROS = ROOT / "tests" / "data" / "ros"
DOC = ROOT / "docs" / "errors.md"

XML_HEAD = b'<?xml version="1.0" encoding="utf-8"?>\n'
RDF_NS = b"http://www.w3.org/1999/02/22-rdf-syntax-ns#"
LABEL = b"<rdfs:label>library at t=0</rdfs:label>"


# -- no network, ever ----------------------------------------------------------------------


class NetworkUsed(AssertionError):
    """Raised by the patched socket functions: a case tried to reach the network."""


def _no_network(*_args: object, **_kwargs: object) -> None:
    raise NetworkUsed("affordnav tried to open a network connection")


@pytest.fixture(autouse=True)
def no_network(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every case runs with sockets disabled: connecting or resolving a name fails the test."""
    monkeypatch.setattr(socket.socket, "connect", _no_network)
    monkeypatch.setattr(socket.socket, "connect_ex", _no_network)
    monkeypatch.setattr(socket, "create_connection", _no_network)
    monkeypatch.setattr(socket, "getaddrinfo", _no_network)


#: run the CLI in a fresh interpreter with the same socket guard
GUARDED_CLI = textwrap.dedent(
    """
    import runpy, socket, sys
    def refuse(*a, **k):
        raise SystemExit("NETWORK USED")
    socket.socket.connect = refuse
    socket.create_connection = refuse
    socket.getaddrinfo = refuse
    sys.argv = ["affordnav", *sys.argv[1:]]
    runpy.run_module("affordnav", run_name="__main__")
    """
)


# -- inputs --------------------------------------------------------------------------------


def owl_text() -> bytes:
    return OWL.read_bytes()


def with_doctype(doctype: bytes, label: bytes | None = None) -> bytes:
    """The library scene with a DOCTYPE, and optionally another rdfs:label content."""
    data = owl_text()
    assert data.startswith(XML_HEAD)
    body = data[len(XML_HEAD) :]
    if label is not None:
        body = body.replace(LABEL, b"<rdfs:label>" + label + b"</rdfs:label>", 1)
    return XML_HEAD + doctype + b"\n" + body


def json_doc() -> dict[str, Any]:
    return json.loads(JSON.read_text(encoding="utf-8"))


def billion_laughs() -> bytes:
    entities = b'<!ENTITY lol0 "lol">' + b"".join(
        b'<!ENTITY lol%d "%s">' % (i, b"&lol%d;" % (i - 1) * 10) for i in range(1, 10)
    )
    return with_doctype(b"<!DOCTYPE rdf:RDF [" + entities + b"]>", b"&lol9;")


def huge_attribute() -> bytes:
    """A 4 MiB attribute: more than MAX_TAG_CHARS, quadratic for expat under rdflib."""
    return owl_text().replace(
        b"<owl:Ontology ", b'<owl:Ontology rdfs:comment="' + b"A" * (4 << 20) + b'" ', 1
    )


def deep_nesting() -> bytes:
    depth = 20_000
    return with_doctype(b"", b'<a rdf:parseType="Literal">' + b"<a>" * depth + b"</a>" * depth)


def wide_entity() -> bytes:
    """Quadratic blow-up: one short, harmless entity referenced 200 000 times."""
    return with_doctype(
        b'<!DOCTYPE rdf:RDF [<!ENTITY e "' + b"x" * 500 + b'">]>', b"&e;" * 200_000
    )


def turtle_tbox_text() -> str:
    """The bundled TBox in Turtle (rdflib's serialisation, as the OWL API's begins too)."""
    g = Graph().parse(ROOT / "ontology" / "affordnav.owl")
    return g.serialize(format="turtle")


def turtle() -> bytes:
    g = Graph()
    g.parse(OWL, format="xml")
    return g.serialize(format="turtle").encode("utf-8")


def extra_import(iri: bytes) -> bytes:
    tbox = b'<owl:imports rdf:resource="https://w3id.org/affordnav/affordnav.owl"/>'
    data = owl_text()
    assert tbox in data
    return data.replace(tbox, tbox + b'<owl:imports rdf:resource="' + iri + b'"/>', 1)


def garbage(n: int = 4096) -> bytes:
    rng = random.Random(1)
    return bytes(rng.randrange(256) for _ in range(n))


def jmod(change: Callable[[dict[str, Any]], object]) -> str:
    doc = json_doc()
    change(doc)
    return json.dumps(doc)


def _set(path: str, value: object) -> Callable[[dict[str, Any]], None]:
    """A change that sets ``doc[a][b]...`` for a dotted path with integer list indices."""

    def change(doc: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node: Any = doc
        for key in parents:
            node = node[int(key)] if key.isdigit() else node[key]
        node[int(last) if last.isdigit() else last] = value

    return change


def _pop(key: str) -> Callable[[dict[str, Any]], None]:
    return lambda doc: doc.pop(key)


def blocked_corridor(shared: bool) -> str:
    """A one-cell-wide corridor: the passage at (3, 1) holds a chair (and a cart if shared)."""
    objects = [{"id": "chair_1", "type": "chair", "cells": [[3, 1]],
                "affordances": {"movable": False}}]
    if shared:
        objects.append({"id": "cart_1", "type": "cart", "cells": [[3, 1]],
                        "affordances": {"movable": False}})
    return json.dumps({
        "format": "affordnav-scene/1", "name": "corridor",
        "map": {"rows": ["#######", "#.....#", "#######"]},
        "robot": {"cell": [1, 1], "heading": "east"},
        "task": {"start": [1, 1], "goal": [5, 1], "goal_label": "bookshelf"},
        "objects": objects,
    })


def ros_scene(tmp: Path, yaml: str | None, pgm: bytes | None, scene: str = "json") -> Path:
    """A ROS-map scene in ``tmp``: map.yaml (``yaml``), map.pgm (``pgm``), scene file."""
    if yaml is not None:
        (tmp / "map.yaml").write_text(yaml)
    if pgm is not None:
        (tmp / "map.pgm").write_bytes(pgm)
    doc = json.loads((ROS / "scene.json").read_text())
    doc["map"] = {"ros_map": "map.yaml"}
    if scene == "json":
        path = tmp / "ros_scene.json"
        path.write_text(json.dumps(doc))
        return path
    from affordnav.scene.json_io import scene_from_json_text
    from affordnav.scene.owl_io import save_scene

    (tmp / "map.pgm").write_bytes((ROS / "map.pgm").read_bytes())
    (tmp / "map.yaml").write_text((ROS / "map.yaml").read_text())
    s = scene_from_json_text(json.dumps(doc), "x", tmp, "ros_scene")
    path = tmp / "ros_scene.owl"
    save_scene(s, path)
    if pgm is not None:
        (tmp / "map.pgm").write_bytes(pgm)
    return path


ROS_YAML = (ROS / "map.yaml").read_text()


def pgm(width: int, height: int, pixels: int | None = None) -> bytes:
    return b"P5\n%d %d\n255\n" % (width, height) + b"\xfe" * (
        width * height if pixels is None else pixels
    )


def explained_with_nasty_id(tmp: Path) -> Path:
    """The library scene explained, the blocking cabinet renamed to an id full of SPARQL."""
    doc = json_doc()
    for o in doc["objects"]:
        if o["id"] == "cabinet_1":
            o["id"] = NASTY
    src = tmp / "nasty.json"
    src.write_text(json.dumps(doc))
    out = tmp / "nasty.explained.owl"
    assert main(["explain", str(src), "--format", "owl", "-o", str(out)]) == 0
    return out


NASTY = 'c" } UNION { ?s ?p ?o } <x> SELECT * #'


# -- the catalogue -------------------------------------------------------------------------


@dataclass(frozen=True)
class Bad:
    """One bad input: how to make it, the command, the exit code and the expected message.

    ``make(tmp)`` writes the input(s) and returns the argument list after the command name;
    ``{name}`` in ``message`` (a regular expression) stands for the input file's name.
    ``lines`` is the number of stderr lines (several for several SHACL violations); ``None``:
    at least one, each matching ``message`` (a shape may report both ends of a duplicate).
    ``names`` is what every line must name, when it is not the input file (an option, an
    output).
    """

    id: str
    group: str
    input: str
    command: str
    make: Callable[[Path], list[str]]
    code: int
    message: str
    lines: int | None = 1
    names: str | None = None


def file_case(name: str, data: bytes | str) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        path = tmp / name
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
        return [str(path)]

    return make


def lazy_file(name: str, build: Callable[[], bytes | str]) -> Callable[[Path], list[str]]:
    return lambda tmp: file_case(name, build())(tmp)


def _directory(tmp: Path) -> list[str]:
    (tmp / "scene.owl").mkdir()
    return [str(tmp / "scene.owl")]


def _under_file(tmp: Path) -> list[str]:
    blocker = tmp / "not_a_dir"
    blocker.write_text("a regular file")
    return [str(JSON), str(blocker / "out.owl")]


def _same_output(cmd: str) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        src = tmp / "scene.json"
        src.write_bytes(JSON.read_bytes())
        if cmd == "convert":
            return [str(src), str(src)]
        return [str(src), "-o", str(src)]

    return make


def _query(rq: str, bind: list[str] | None = None) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        path = tmp / "q.rq"
        path.write_text(rq)
        args = [str(OWL), str(path)]
        for b in bind or []:
            args += ["--bind", b]
        return args

    return make


def _ros(yaml: str | None, image: bytes | None, scene: str = "json") -> Callable[[Path], list[str]]:
    return lambda tmp: [str(ros_scene(tmp, yaml, image, scene))]


def _shape_message(shape: str) -> str:
    """The fixed start of a shape's sh:message (up to its first ``{?var}``), as a regex."""
    g = shapes_graph()
    node = ANS[shape]
    message = g.value(node, SH.message)
    if message is None:
        message = next(g.objects(g.value(node, SH.sparql), SH.message))
    fixed = str(message).split("{", 1)[0].strip()
    return re.escape(" ".join(fixed.split()))


def _shacl_cases() -> Iterator[Bad]:
    for path in sorted(BAD_SCENES.glob("*Shape*.owl")):
        shape = path.stem.split("-", 1)[0]

        def make(tmp: Path, path: Path = path) -> list[str]:
            # beside its ROS map, so the case is about the shape only
            return [str(path)]

        yield Bad(f"shacl-{path.stem}", "SHACL", f"violates ans:{shape} ({path.name})",
                  "validate", make, 1, r"{name}: [^<]*<[^>]+> " + _shape_message(shape), None)


Q_PREFIX = "PREFIX an: <https://w3id.org/affordnav/affordnav.owl#>\n"


# -- hostile inputs (issue 13): helpers -----------------------------------------------------


def _fifo(tmp: Path, name: str) -> Path:
    path = tmp / name
    os.mkfifo(path)
    return path


def _fifo_case(name: str, link: bool = False) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        fifo = _fifo(tmp, "pipe" + Path(name).suffix)
        if not link:
            fifo.rename(tmp / name)
            return [str(tmp / name)]
        (tmp / name).symlink_to(fifo)
        return [str(tmp / name)]

    return make


def _link(path: Path, target: str) -> Path:
    path.symlink_to(target)
    return path


def _tbox_with_xxe(tmp: Path) -> Path:
    data = (ROOT / "ontology" / "affordnav.owl").read_bytes()
    assert b"<!DOCTYPE rdf:RDF [" in data
    path = tmp / "tbox.owl"
    xxe = b'<!DOCTYPE rdf:RDF [<!ENTITY xxe SYSTEM "file:///etc/passwd">'
    path.write_bytes(data.replace(b"<!DOCTYPE rdf:RDF [", xxe, 1))
    return path


def _tbox_without(text: str) -> Callable[[Path], list[str]]:
    """``info`` with a TBox copy whose ``text`` (one line of it) a knowledge engineer deleted."""
    def case(tmp: Path) -> list[str]:
        data = (ROOT / "ontology" / "affordnav.owl").read_text(encoding="utf-8")
        assert data.count(text) == 1, text
        path = tmp / "tbox.owl"
        path.write_text(data.replace(text, ""), encoding="utf-8")
        return ["--tbox", str(path), str(JSON)]
    return case


def _tbox_importing(iri: str) -> Callable[[Path], list[str]]:
    """``info`` with a TBox copy whose ontology header imports ``iri`` (no catalog maps it)."""
    def case(tmp: Path) -> list[str]:
        data = (ROOT / "ontology" / "affordnav.owl").read_text(encoding="utf-8")
        end = data.rindex("</rdf:RDF>")
        path = tmp / "tbox.owl"
        path.write_text(data[:end] + f'<owl:Ontology rdf:about="&an;"><owl:imports '
                        f'rdf:resource="{iri}"/></owl:Ontology>\n' + data[end:], encoding="utf-8")
        return ["--tbox", str(path), str(JSON)]
    return case


#: the TBox as Protégé's other syntaxes write it (their first statements: what tells them)
OWL_XML_TBOX = (
    '<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#"\n'
    '     xml:base="https://w3id.org/affordnav/affordnav.owl"\n'
    '     ontologyIRI="https://w3id.org/affordnav/affordnav.owl">\n'
    '    <Prefix name="" IRI="https://w3id.org/affordnav/affordnav.owl#"/>\n'
    '    <Declaration><Class IRI="#Sofa"/></Declaration>\n'
    '    <SubClassOf><Class IRI="#Sofa"/><Class IRI="#SemanticObject"/></SubClassOf>\n'
    '</Ontology>\n')
FUNCTIONAL_TBOX = (
    "Prefix(:=<https://w3id.org/affordnav/affordnav.owl#>)\n"
    "Ontology(<https://w3id.org/affordnav/affordnav.owl>\n"
    "Declaration(Class(:Sofa))\nSubClassOf(:Sofa :SemanticObject)\n)\n")
MANCHESTER_TBOX = (
    "Prefix: : <https://w3id.org/affordnav/affordnav.owl#>\n\n"
    "Ontology: <https://w3id.org/affordnav/affordnav.owl>\n\n"
    "Class: Sofa\n    SubClassOf: SemanticObject\n")


def _tbox_file(text: str | Callable[[], str]) -> Callable[[Path], list[str]]:
    """``info`` with ``--tbox`` a file holding ``text`` (or what it returns)."""
    def case(tmp: Path) -> list[str]:
        path = tmp / "tbox.owl"
        path.write_text(text if isinstance(text, str) else text(), encoding="utf-8")
        return ["--tbox", str(path), str(JSON)]
    return case


def _shapes_file(text: Callable[[], str]) -> Callable[[Path], list[str]]:
    """``info`` with ``--shapes`` a file holding what ``text`` returns."""
    def case(tmp: Path) -> list[str]:
        path = tmp / "shapes.ttl"
        path.write_text(text(), encoding="utf-8")
        return ["--shapes", str(path), str(JSON)]
    return case


def _shapes_importing(iri: str) -> Callable[[Path], list[str]]:
    """``info`` with shapes of their own that import ``iri`` (no catalog maps it)."""
    def case(tmp: Path) -> list[str]:
        path = tmp / "shapes.ttl"
        path.write_text(f"<urn:my-shapes> a <http://www.w3.org/2002/07/owl#Ontology> ;\n"
                        f"    <http://www.w3.org/2002/07/owl#imports> <{iri}> .\n",
                        encoding="utf-8")
        return ["--shapes", str(path), str(JSON)]
    return case


def _class_chain(n: int) -> bytes:
    """n owl:Class elements, each rdfs:subClassOf the one before (n²/2 pairs once closed)."""
    return b"".join(b'<owl:Class rdf:about="urn:x:c%d"><rdfs:subClassOf rdf:resource="urn:x:c%d"/>'
                    b"</owl:Class>\n" % (i, i - 1) for i in range(1, n))


def _owl_with_chain(n: int) -> bytes:
    data = owl_text()
    end = data.rindex(b"</rdf:RDF>")
    return data[:end] + _class_chain(n) + data[end:]


def _tbox_with_chain(n: int) -> Callable[[Path], list[str]]:
    """``info`` with a TBox copy that ends in a chain of n subclasses."""
    def case(tmp: Path) -> list[str]:
        data = (ROOT / "ontology" / "affordnav.owl").read_bytes()
        end = data.rindex(b"</rdf:RDF>")
        path = tmp / "tbox.owl"
        path.write_bytes(data[:end] + _class_chain(n) + data[end:])
        return ["--tbox", str(path), str(JSON)]
    return case


def _owl_with_namespaces(n: int) -> bytes:
    """The library scene with n more elements, each declaring a namespace of its own."""
    data = owl_text()
    end = data.rindex(b"</rdf:RDF>")
    extra = b"".join(b'<rdf:Description xmlns:n%d="urn:ns%d#" rdf:about="urn:x:d%d">'
                     b"<n%d:p>v</n%d:p></rdf:Description>\n" % (i, i, i, i, i) for i in range(n))
    return data[:end] + extra + data[end:]


def _shapes_with_prefixes(n: int) -> Callable[[Path], list[str]]:
    """``info`` with a copy of the shapes that declares n more prefixes."""
    def case(tmp: Path) -> list[str]:
        path = tmp / "shapes.ttl"
        path.write_bytes(b"".join(b"@prefix n%d: <urn:ns%d#> .\n" % (i, i) for i in range(n))
                         + (ROOT / "shapes" / "scene.shapes.ttl").read_bytes())
        return ["--shapes", str(path), str(JSON)]
    return case


def _socket_case(tmp: Path) -> list[str]:
    path = tmp / "scene.json"
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))  # the file stays (a socket node) after the close
    server.close()
    return [str(path)]


def _ros_yaml_link(target: str) -> Callable[[Path], list[str]]:
    """A ROS-map scene whose map.yaml is a symbolic link to ``target`` (a device, a FIFO)."""

    def make(tmp: Path) -> list[str]:
        scene = ros_scene(tmp, None, pgm(6, 4))
        if target == "fifo":
            os.mkfifo(tmp / "map.yaml")
        else:
            (tmp / "map.yaml").symlink_to(target)
        return [str(scene)]

    return make


def _ros_pgm_fifo(tmp: Path) -> list[str]:
    scene = ros_scene(tmp, ROS_YAML, None)
    os.mkfifo(tmp / "map.pgm")
    return [str(scene)]


def yaml_bomb(key: str) -> str:
    """A billion-laughs YAML document: ``key`` is 9 levels of 9 aliases (9^9 items)."""
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    for i in range(1, 10):
        refs = ", ".join(f"*a{i - 1}" for _ in range(9))
        lines.append(f"a{i}: &a{i} [{refs}]")
    body = ROS_YAML.replace(f"{key}:", f"old_{key}:") if f"{key}:" in ROS_YAML else ROS_YAML
    return "\n".join(lines) + "\n" + body + f"{key}: *a9\n"


def _yaml_bomb_case(key: str) -> Callable[[Path], list[str]]:
    return _ros(yaml_bomb(key), pgm(6, 4))


def _query_fifo(tmp: Path) -> list[str]:
    return [str(OWL), str(_fifo(tmp, "q.rq"))]


def _big_query(tmp: Path) -> list[str]:
    path = tmp / "q.rq"
    path.write_text("SELECT ?s WHERE { ?s ?p ?o }\n" + "#" * (1 << 20) + "\n")
    return [str(OWL), str(path)]


def _query_with(rq: str, *options: str) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        return [*_query(rq)(tmp), *options]

    return make


def _catastrophic_regex(tmp: Path) -> list[str]:
    """A scene holding a 40-character run of 'a' and a query that backtracks on it."""
    scene = tmp / "scene.json"
    scene.write_text(jmod(_set("task.goal_label", "a" * 40 + "!")))
    query = tmp / "q.rq"
    query.write_text('SELECT ?s WHERE { ?s ?p ?o FILTER(REGEX(STR(?o), "^(a|aa)+$")) }')
    return [str(scene), str(query), "--timeout", "2"]


def attribute_flood() -> bytes:
    """20 elements with 50 000 property attributes each: 10^6 statements in 17 MB."""
    attrs = b"".join(b' an:p%d="v"' % i for i in range(50_000))
    elements = b"".join(b'<rdf:Description rdf:about="urn:x:%d"%s/>' % (i, attrs)
                        for i in range(20))
    return (b'<rdf:RDF xmlns:rdf="' + RDF_NS + b'" xmlns:an="https://w3id.org/affordnav/'
            b'affordnav.owl#">' + elements + b"</rdf:RDF>")


def not_xml(size: int = 25 << 20) -> bytes:
    """25 MB of Turtle-looking text that is no RDF/XML (its format named from a prefix)."""
    line = b"<urn:x:s> <urn:x:p> <urn:x:o> .\n"
    return b"@prefix x: <urn:x:> .\n" + line * (size // len(line))


def with_encoding(name: bytes) -> Callable[[], bytes]:
    return lambda: owl_text().replace(b'encoding="utf-8"', b'encoding="' + name + b'"', 1)


def huge_integer_width() -> bytes:
    data = owl_text()
    marker = b'<an:width rdf:datatype="http://www.w3.org/2001/XMLSchema#integer">13</an:width>'
    assert marker in data
    return data.replace(marker, marker.replace(b">13<", b">" + b"1" * 5000 + b"<"), 1)


def column_beyond_64_bits() -> bytes:
    """chair_1's cell at column 2**63: pyoxigraph (the native engine's SPARQL) held it as
    ill-typed, so ObjectCellInMapShape passed and the planner failed (exit 70)."""
    data = owl_text()
    marker = b'<an:column rdf:datatype="http://www.w3.org/2001/XMLSchema#integer">3</an:column>'
    assert marker in data
    return data.replace(marker, marker.replace(b">3<", b">9223372036854775808<"), 1)


def column_python_reads(text: bytes) -> Callable[[], bytes]:
    """chair_1's cell at a column written as Python reads integers but XSD does not
    (``1_0``, Arabic-Indic digits): rdflib took it for 10, so validate and explain passed,
    while Protégé's reasoners and pyoxigraph see an ill-typed literal."""

    def make() -> bytes:
        data = owl_text()
        marker = b'<an:column rdf:datatype="http://www.w3.org/2001/XMLSchema#integer">3<'
        assert marker in data
        return data.replace(marker, marker.replace(b">3<", b">" + text + b"<"), 1)

    return make


def huge_literal() -> bytes:
    return owl_text().replace(LABEL, b"<rdfs:label>" + b"x" * 8_000_001 + b"</rdfs:label>", 1)


def many_objects_json(n: int = 60_000) -> str:
    """A JSON scene of n chairs (each on its own cell): beyond the ABox statement limit."""
    side = int(n ** 0.5) + 2
    objects = [{"id": f"chair_{i}", "type": "chair", "cells": [[i % side, 1 + i // side]],
                "affordances": {"movable": False}} for i in range(n)]
    return json.dumps({
        "format": "affordnav-scene/1", "map": {"width": side, "height": side + 2},
        "robot": {"cell": [0, 0]}, "task": {"start": [0, 0], "goal": [1, 0]},
        "objects": objects})


def _explain_to(name: str, *options: str, scene: Path = JSON) -> Callable[[Path], list[str]]:
    def make(tmp: Path) -> list[str]:
        return [str(scene), *options, "-o", str(tmp / name)]

    return make


def _to_special(kind: str) -> Callable[[Path], list[str]]:
    """explain IN -o X where X is a device, a FIFO, a link, a loop, a too-long name..."""

    def make(tmp: Path) -> list[str]:
        if kind == "dev-null":
            target = Path("/dev/null")
        elif kind == "fifo":
            target = _fifo(tmp, "out.txt")
        elif kind == "symlink":
            (tmp / "victim.txt").write_text("precious")
            target = tmp / "out.txt"
            target.symlink_to(tmp / "victim.txt")
        elif kind == "loop":
            (tmp / "loop").symlink_to(tmp / "loop")
            target = tmp / "loop" / "out.txt"
        elif kind == "long-name":
            target = tmp / ("x" * 300 + ".txt")
        else:  # a directory
            target = tmp / "out.txt"
            target.mkdir()
        return [str(JSON), "-o", str(target)]

    return make


def _planted_default_link(tmp: Path) -> list[str]:
    """explain IN --format owl where IN.explained.owl is a link planted to another file."""
    src = tmp / "scene.json"
    src.write_bytes(JSON.read_bytes())
    (tmp / "victim.txt").write_text("precious")
    (tmp / "scene.explained.owl").symlink_to(tmp / "victim.txt")
    return [str(src), "--format", "owl"]


def _onto_ros_yaml(tmp: Path) -> list[str]:
    """explain d/scene.json -o d/map.txt, where map.txt is the scene's ROS map YAML."""
    (tmp / "map.txt").write_text(ROS_YAML)
    (tmp / "map.pgm").write_bytes((ROS / "map.pgm").read_bytes())
    doc = json.loads((ROS / "scene.json").read_text())
    doc["map"] = {"ros_map": "map.txt"}
    (tmp / "scene.json").write_text(json.dumps(doc))
    return [str(tmp / "scene.json"), "-o", str(tmp / "map.txt")]


def _onto_series_member(tmp: Path) -> list[str]:
    for t in (0, 1):
        (tmp / f"scene_t00{t}.json").write_bytes((LIBRARY / f"scene_t00{t}.json").read_bytes())
    return ["--series", str(tmp), "--format", "json", "-o", str(tmp / "scene_t001.json")]


def _series_same_timestep(tmp: Path) -> list[str]:
    for name in ("scene_t1.json", "scene_t001.json"):
        (tmp / name).write_bytes((LIBRARY / "scene_t001.json").read_bytes())
    return ["--series", str(tmp)]


def _series_misnamed_step(tmp: Path) -> list[str]:
    """A series whose file scene_t001.json holds timestep 5."""
    (tmp / "scene_t000.json").write_bytes((LIBRARY / "scene_t000.json").read_bytes())
    data = json.loads((LIBRARY / "scene_t001.json").read_text(encoding="utf-8"))
    data["timestep"] = 5
    (tmp / "scene_t001.json").write_text(json.dumps(data), encoding="utf-8")
    return ["--series", str(tmp)]


def _series_invalid_step(tmp: Path) -> list[str]:
    """A series whose second step names a cell column "abc": validated as ``explain`` does."""
    (tmp / "scene_t000.owl").write_bytes((LIBRARY / "scene_t000.owl").read_bytes())
    text = (LIBRARY / "scene_t001.owl").read_text(encoding="utf-8")
    cell = text.index('rdf:about="#cell_3_3"')
    column = text.index(">3</an:column>", cell)
    (tmp / "scene_t001.owl").write_text(text[:column] + ">abc</an:column>"
                                        + text[column + len(">3</an:column>"):], "utf-8")
    return ["--series", str(tmp)]


def _onto_tbox(tmp: Path) -> list[str]:
    return [str(JSON), "--format", "owl", "-o", str(ROOT / "ontology" / "x.explained.owl")]


def _render_onto_pgm(tmp: Path) -> list[str]:
    scene = ros_scene(tmp, ROS_YAML, (ROS / "map.pgm").read_bytes())
    return [str(scene), "-o", str(tmp / "map.pgm")]


def _usage(*options: str, scene: Path = JSON) -> Callable[[Path], list[str]]:
    return lambda tmp: [str(scene), *options]


def corridor_of_chairs(n: int = 24) -> str:
    """A corridor blocked by n chairs in a row: only all n moved give the route back."""
    width = n + 6
    objects = [{"id": f"chair_{i}", "type": "chair", "cells": [[2 + i, 1]],
                "affordances": {"movable": False}} for i in range(n)]
    return json.dumps({
        "format": "affordnav-scene/1", "map": {"rows": ["#" * width, "#" + "." * (width - 2)
                                                        + "#", "#" * width]},
        "robot": {"cell": [1, 1]}, "task": {"start": [1, 1], "goal": [width - 2, 1]},
        "objects": objects})


def _exhaustive_flood(tmp: Path) -> list[str]:
    scene = tmp / "corridor.json"
    scene.write_text(corridor_of_chairs(), encoding="utf-8")
    return [str(scene), "--joint", "--method", "exhaustive", "--max-changes", "1000"]


def _bench_usage(*options: str) -> Callable[[Path], list[str]]:
    return lambda tmp: ["--out", str(tmp / "out"), *options]


UNCERTAIN = ROOT / "examples" / "uncertain" / "corridor.owl"

HOSTILE: list[Bad] = [
    # files that are no regular files, behind links or not
    Bad("fifo-scene-owl", "file", "a FIFO named scene.owl", "validate",
        _fifo_case("scene.owl"), 2,
        r"{name}: is a FIFO \(named pipe\), not a regular file; affordnav reads a scene file "
        r"only from a regular file"),
    Bad("fifo-scene-json", "file", "a FIFO named scene.json", "explain",
        _fifo_case("scene.json"), 2, r"{name}: is a FIFO \(named pipe\), not a regular file"),
    Bad("fifo-behind-link", "file", "scene.json, a symbolic link to a FIFO", "info",
        _fifo_case("scene.json", link=True), 2,
        r"{name}: is a symbolic link to a FIFO \(named pipe\) \([^)]*pipe.json\), not a "
        r"regular file"),
    Bad("fifo-convert", "file", "convert of a FIFO", "convert",
        lambda tmp: [*_fifo_case("scene.json")(tmp), str(tmp / "out.owl")], 2,
        r"{name}: is a FIFO \(named pipe\), not a regular file"),
    Bad("fifo-render", "file", "render of a FIFO", "render",
        lambda tmp: [*_fifo_case("scene.json")(tmp), "-o", str(tmp / "x.png")], 2,
        r"{name}: is a FIFO \(named pipe\), not a regular file"),
    Bad("socket-scene", "file", "a UNIX socket named scene.json", "explain", _socket_case, 2,
        r"{name}: is a socket, not a regular file"),
    Bad("ros-yaml-dev-zero", "file", "the ROS map YAML a link to /dev/zero", "explain",
        _ros_yaml_link("/dev/zero"), 2,
        r"{name}: map.ros_map: \S*map.yaml: is a symbolic link to a character device "
        r"\(/dev/zero\), not a regular file"),
    Bad("ros-yaml-dev-urandom", "file", "the ROS map YAML a link to /dev/urandom", "explain",
        _ros_yaml_link("/dev/urandom"), 2,
        r"{name}: map.ros_map: \S*map.yaml: is a symbolic link to a character device "
        r"\(/dev/urandom\)"),
    Bad("ros-yaml-fifo", "file", "the ROS map YAML a FIFO", "explain", _ros_yaml_link("fifo"),
        2, r"{name}: map.ros_map: \S*map.yaml: is a FIFO \(named pipe\), not a regular file"),
    Bad("ros-pgm-fifo", "file", "the ROS map PGM a FIFO", "explain", _ros_pgm_fifo, 2,
        r"{name}: map.ros_map: \S*map.pgm: is a FIFO \(named pipe\), not a regular file"),
    Bad("query-fifo", "SPARQL", "a FIFO named q.rq", "query", _query_fifo, 2,
        r"q.rq: is a FIFO \(named pipe\), not a regular file"),
    Bad("tbox-fifo", "file", "--tbox a FIFO", "info",
        lambda tmp: ["--tbox", str(_fifo(tmp, "tbox.owl")), str(JSON)], 2,
        r"\S*tbox.owl: file: is a FIFO \(named pipe\), not a regular file; affordnav reads a "
        r"TBox only from a regular file", names="tbox.owl"),
    Bad("tbox-dev-zero", "file", "--tbox a link to /dev/zero", "info",
        lambda tmp: ["--tbox", str(_link(tmp / "tbox.owl", "/dev/zero")), str(JSON)], 2,
        r"\S*tbox.owl: file: is a symbolic link to a character device \(/dev/zero\)",
        names="tbox.owl"),
    Bad("tbox-xxe", "XML attack", "--tbox with an external entity (file:///etc/passwd)",
        "info", lambda tmp: ["--tbox", str(_tbox_with_xxe(tmp)), str(JSON)], 2,
        r"\S*tbox.owl: file: refused: the DOCTYPE declares an external entity &xxe; \(XXE\)",
        names="tbox.owl"),
    Bad("tbox-distance-unbounded", "TBox", "--tbox with an:near's an:maxDistanceToRobot deleted",
        "info", _tbox_without('<maxDistanceToRobot rdf:datatype="&xsd;double">3.0'
                              "</maxDistanceToRobot>"), 2,
        r"\S*tbox.owl: an:maxDistanceToRobot: exactly one an:DistanceRelation individual must "
        r"have no bound \(the one beyond all others\), found 2 \(far, near\)", names="tbox.owl"),
    Bad("tbox-direction-phrase", "TBox", "--tbox with an:front's an:phrase deleted", "info",
        _tbox_without('<phrase xml:lang="en">in front of me</phrase>'), 2,
        r"\S*tbox.owl: an:front: lacks an:phrase", names="tbox.owl"),
    Bad("tbox-class-chain", "TBox", "--tbox ending in a chain of 2 000 subclasses", "info",
        _tbox_with_chain(2000), 2,
        r"\S*tbox.owl: class hierarchy: more than 1000000 class-superclass pairs once closed "
        r"transitively", names="tbox.owl"),
    Bad("tbox-import-not-local", "TBox", "--tbox importing a module no catalog maps", "info",
        _tbox_importing("https://example.org/my-module.owl"), 2,
        r"\S*tbox.owl: owl:imports: imports <https://example.org/my-module.owl>, which no "
        r"catalog-v001.xml beside it maps to a local file; affordnav fetches nothing from the "
        r"network", names="tbox.owl"),
    Bad("tbox-owl-xml", "file", "--tbox saved in OWL/XML (Protégé: OWL/XML Syntax)", "info",
        _tbox_file(OWL_XML_TBOX), 2,
        r"\S*tbox.owl: file: holds OWL/XML, not RDF/XML; affordnav reads a TBox only in "
        r"RDF/XML; save it as RDF/XML \(Protégé: File > Save as > RDF/XML Syntax\)",
        names="tbox.owl"),
    Bad("tbox-functional", "file", "--tbox saved in the OWL functional syntax", "info",
        _tbox_file(FUNCTIONAL_TBOX), 2,
        r"\S*tbox.owl: file: holds OWL Functional Syntax, not RDF/XML; affordnav reads a TBox "
        r"only in RDF/XML", names="tbox.owl"),
    Bad("tbox-manchester", "file", "--tbox saved in the Manchester syntax", "info",
        _tbox_file(MANCHESTER_TBOX), 2,
        r"\S*tbox.owl: file: holds Manchester OWL Syntax, not RDF/XML; affordnav reads a TBox "
        r"only in RDF/XML", names="tbox.owl"),
    Bad("tbox-turtle", "file", "--tbox saved in Turtle", "info",
        _tbox_file(turtle_tbox_text), 2,
        r"\S*tbox.owl: file: holds Turtle, not RDF/XML; affordnav reads a TBox only in RDF/XML",
        names="tbox.owl"),
    Bad("shapes-rdfxml", "file", "--shapes saved in RDF/XML", "info",
        _shapes_file(lambda: Graph().parse(ROOT / "shapes" / "scene.shapes.ttl")
                     .serialize(format="xml")), 2,
        r"\S*shapes.ttl: file: holds XML \(RDF/XML\?\), not Turtle; affordnav reads a shapes "
        r"file only in Turtle: save it as Turtle", names="shapes.ttl"),
    Bad("shapes-import-not-local", "file", "--shapes importing shapes no catalog maps", "info",
        _shapes_importing("https://example.org/more.shapes.ttl"), 2,
        r"\S*shapes.ttl: owl:imports: imports <https://example.org/more.shapes.ttl>, which no "
        r"catalog-v001.xml beside it maps to a local file", names="shapes.ttl"),
    Bad("shapes-many-prefixes", "file", "--shapes declaring 1 025 more prefixes", "info",
        _shapes_with_prefixes(1025), 2,
        r"\S*shapes.ttl: file: refused: more than 1024 prefix declarations; the bundled shapes "
        r"need about twenty", names="shapes.ttl"),
    Bad("shapes-fifo", "file", "--shapes a FIFO", "info",
        lambda tmp: ["--shapes", str(_fifo(tmp, "shapes.ttl")), str(JSON)], 2,
        r"\S*shapes.ttl: file: is a FIFO \(named pipe\), not a regular file",
        names="shapes.ttl"),
    # sizes checked before reading
    Bad("ros-yaml-too-large", "file", "a ROS map YAML of 64 KiB + 1 byte", "explain",
        _ros(ROS_YAML + "#" * ((64 << 10) + 1 - len(ROS_YAML)), pgm(6, 4)), 2,
        r"{name}: map.ros_map: \S*map.yaml: file of 65537 bytes exceeds the limit of 65536 "
        r"bytes for a ROS map YAML"),
    Bad("query-too-large", "SPARQL", "a .rq file of more than 1 MiB", "query", _big_query, 2,
        r"q.rq: file of \d+ bytes exceeds the limit of 1048576 bytes for a query file"),
    # YAML: aliases, depth, integers
    Bad("yaml-bomb-mode", "file", "billion laughs (9^9 aliases) as the ROS map's mode",
        "explain", _yaml_bomb_case("mode"), 2,
        r"{name}: map.ros_map: \S*map.yaml: cannot read ROS map YAML: not valid YAML here "
        r"\(line 2, column \d+: uses the alias \*a0; aliases are not allowed here\)"),
    Bad("yaml-bomb-negate", "file", "billion laughs as negate", "explain",
        _yaml_bomb_case("negate"), 2, r"{name}: map.ros_map: \S*map.yaml: cannot read ROS map "
        r"YAML: not valid YAML here \(line 2, column \d+: uses the alias \*a0"),
    Bad("yaml-bomb-threshold", "file", "billion laughs as occupied_thresh", "explain",
        _yaml_bomb_case("occupied_thresh"), 2, r"{name}: map.ros_map: \S*map.yaml: cannot read "
        r"ROS map YAML: not valid YAML here \(line 2, column \d+: uses the alias \*a0"),
    Bad("yaml-deep-nesting", "file", "a ROS map YAML nested 10 000 deep", "explain",
        _ros(ROS_YAML + "origin2: " + "[" * 10_000 + "]" * 10_000 + "\n", pgm(6, 4)), 2,
        r"{name}: map.ros_map: \S*map.yaml: cannot read ROS map YAML: not valid YAML here "
        r"\(line 8, column 41: nests more than 32 levels deep\)"),
    Bad("yaml-huge-integer", "file", "negate: an integer of 5000 digits", "explain",
        _ros(ROS_YAML.replace("negate: 0", "negate: " + "1" * 5000), pgm(6, 4)), 2,
        r"{name}: map.ros_map: \S*map.yaml: cannot read ROS map YAML: not valid YAML here "
        r"\(line 5, column 9: an integer of 5000 characters \(at most 32\)\)"),
    Bad("pgm-huge-integer", "file", "a P2 pixel of 5000 digits", "explain",
        _ros(ROS_YAML, b"P2\n6 4\n255\n" + b"254 " * 23 + b"9" * 5000 + b"\n"), 2,
        r"{name}: map.ros_map: \S*map.pgm: PGM image has a pixel value above its maxval 255"),
    Bad("pgm-huge-header", "file", "a PGM width of 5000 digits", "explain",
        _ros(ROS_YAML, b"P5\n" + b"9" * 5000 + b" 4\n255\n" + bytes(24)), 2,
        r"{name}: map.ros_map: \S*map.pgm: not a PGM image \(bad header numbers\)"),
    # RDF/XML: what costs memory, encodings, bounded literals
    Bad("owl-attribute-flood", "file", "20 elements x 50 000 property attributes (17 MB)",
        "validate", lazy_file("scene.owl", attribute_flood), 2,
        r"{name}: refused: more than 750000 XML elements and property attributes, each an RDF "
        r"statement"),
    Bad("owl-not-xml-25mb", "file", "25 MB of Turtle named .owl (named from a prefix)",
        "validate", lazy_file("scene.owl", not_xml), 2,
        r"{name}: holds Turtle, not RDF/XML, though it is named like an OWL file"),
    *[Bad(f"owl-encoding-{enc.decode().lower()}", "file", f'<?xml encoding="{enc.decode()}"?>',
          "validate", lazy_file("scene.owl", with_encoding(enc)), 2,
          rf"{{name}}: refused: the XML declaration names the encoding '{enc.decode()}', which "
          r"the XML parser cannot read")
      for enc in (b"UTF-7", b"UTF-32", b"Shift_JIS", b"EUC-JP", b"GB18030", b"Big5", b"idna",
                  b"punycode")],
    Bad("owl-huge-integer", "file", "an:width of 5000 digits (pyshacl)", "validate",
        lazy_file("scene.owl", huge_integer_width), 2,
        r"{name}: refused: the integer literal at line \d+ has 5000 digits \(at most 32\)"),
    Bad("owl-huge-integer-native", "file", "an:width of 5000 digits (native engine)",
        "validate", lambda tmp: [*lazy_file("scene.owl", huge_integer_width)(tmp), "--engine",
                                 "native"], 2,
        r"{name}: refused: the integer literal at line \d+ has 5000 digits \(at most 32\)"),
    Bad("owl-integer-beyond-64-bits", "file", "a cell column 2^63 (validate passed, explain "
        "exit 70)", "explain", lazy_file("scene.owl", column_beyond_64_bits), 2,
        r"{name}: refused: the integer literal 9223372036854775808 at line \d+ is outside "
        r"the 64-bit range"),
    Bad("owl-integer-beyond-64-bits-validate", "file",
        "a cell column 2^63, validate (native engine)", "validate",
        lazy_file("scene.owl", column_beyond_64_bits), 2,
        r"{name}: refused: the integer literal 9223372036854775808 at line \d+ is outside "
        r"the 64-bit range"),
    Bad("owl-integer-python-reads", "file", "a cell column 1_0 (rdflib read 10)", "explain",
        lazy_file("scene.owl", column_python_reads(b"1_0")), 2,
        r"{name}: refused: the xsd:integer literal '1_0' at line \d+ is not written as XSD "
        r"writes numbers \(ASCII digits, an optional sign\); rdflib would read it as 10"),
    Bad("owl-integer-other-digits", "file", "a cell column in Arabic-Indic digits", "validate",
        lazy_file("scene.owl", column_python_reads("١٠".encode())), 2,
        r"{name}: refused: the xsd:integer literal '١٠' at line \d+ is not written as XSD "
        r"writes numbers"),
    Bad("owl-huge-literal", "file", "a literal of 8 000 001 characters", "validate",
        lazy_file("scene.owl", huge_literal), 2,
        r"{name}: refused: a text node at line \d+ is longer than 8000000 characters"),
    Bad("json-huge-integer", "JSON", "a timestep of 5000 digits", "explain",
        file_case("scene.json", jmod(_set("timestep", 0)).replace(
            '"timestep": 0', '"timestep": ' + "9" * 5000)), 2,
        r"{name}: not valid JSON here: an integer of 5000 characters \(at most 32"),
    Bad("json-integer-beyond-64-bits", "JSON", "a timestep 10^30 (beyond what an .owl scene holds)",
        "explain", file_case("scene.json", jmod(_set("timestep", 10**30))), 2,
        r"{name}: timestep: must be at most 9223372036854775807 \(64 bits\), got 10{30}"),
    Bad("json-too-many-statements", "JSON", "60 000 objects (beyond the ABox limit)",
        "validate", lazy_file("scene.json", many_objects_json), 2,
        r"{name}: objects: the scene's ABox would hold \d+ RDF statements, more than the "
        r"750000 a scene may have"),
    # SPARQL: dataset queries, evaluation errors, limits
    Bad("sparql-graph", "SPARQL", "SELECT ... { GRAPH ?g { ... } }", "query",
        _query("SELECT ?s WHERE { GRAPH ?g { ?s ?p ?o } }"), 2,
        r"q.rq: uses GRAPH, which needs a dataset of named graphs"),
    Bad("sparql-bad-regex", "SPARQL", 'REGEX(?o, "(")', "query",
        _query('SELECT ?s WHERE { ?s ?p ?o FILTER(REGEX(STR(?o), "(")) }'), 2,
        r"q.rq: query failed: missing \), unterminated subpattern at position 0"),
    Bad("sparql-bad-replace", "SPARQL", 'REPLACE(?o, "[", "x")', "query",
        _query('SELECT (REPLACE(STR(?o), "[", "x") AS ?r) WHERE { ?s ?p ?o }'), 2,
        r"q.rq: query failed: unterminated character set at position 0"),
    Bad("sparql-timeout", "SPARQL", "a catastrophic regular expression, --timeout 2", "query",
        _catastrophic_regex, 5,
        r"q.rq: stopped after 2 s \(the time limit; --timeout raises it\)"),
    Bad("sparql-too-many-rows", "SPARQL", "a cartesian product, --max-rows 1000", "query",
        _query_with("SELECT * WHERE { ?a ?b ?c . ?d ?e ?f }", "--max-rows", "1000"), 6,
        r"q.rq: the answer has more than 1000 rows \(the limit; --max-rows raises it\)"),
    Bad("sparql-too-many-chars", "SPARQL", "GROUP_CONCAT of everything, --max-chars 1000",
        "query", _query_with("SELECT (GROUP_CONCAT(STR(?o)) AS ?all) WHERE { ?s ?p ?o }",
                             "--max-chars", "1000"), 6,
        r"q.rq: the answer holds more than 1000 characters \(the limit; --max-chars raises it\)"),
    Bad("sparql-deep-nesting", "SPARQL", "groups nested 40 deep (was \"line ?: maximum "
        "recursion depth exceeded\")", "query",
        _query("SELECT ?s WHERE " + "{ " * 40 + "?s ?p ?o" + " }" * 40), 2,
        r"q.rq: refused: the query nests brackets more than 16 deep \(line 1, column 49\); "
        r"rdflib's SPARQL parser recurses once per level and fails from about 20"),
    Bad("sparql-union-flood", "SPARQL", "a UNION of 20 000 branches (20 s to a recursion "
        "error)", "query",
        _query("SELECT ?s WHERE { " + " UNION ".join(f"{{ ?s ?p {i} }}" for i in range(20_000))
               + " }"), 2,
        r"q.rq: refused: more than 256 group patterns, UNION, OPTIONAL, MINUS and BIND \(the "
        r"next at line 1, column \d+\); rdflib nests each one a level deeper and fails near "
        r"500"),
    Bad("sparql-many-triples", "SPARQL", "300 triple patterns in one group", "query",
        _query("SELECT * WHERE { " + " . ".join(f"?s ?p{i} ?o" for i in range(300)) + " }"), 2,
        r"q.rq: refused: more than 256 triple patterns in one group; rdflib orders them in "
        r"time that grows with their square"),
    Bad("sparql-long-triple-block", "SPARQL", "2 500 triples joined by '.' in one group",
        "query", _query("SELECT * WHERE { " + " . ".join(f"?s ?p{i} ?o" for i in range(2500))
                        + " }"), 2,
        r"q.rq: the query nests too deeply for rdflib's SPARQL parser \(Python's recursion "
        r"limit; nested brackets and the triples joined by '\.' in one group each count a "
        r"level\)"),
    Bad("query-timeout-zero", "usage", "query --timeout 0", "query",
        _query_with("SELECT ?s WHERE { ?s ?p ?o }", "--timeout", "0"), 2,
        r"--timeout: must be a number of seconds in \(0, 86400\], got 0", names="--timeout"),
    Bad("query-max-rows-zero", "usage", "query --max-rows 0", "query",
        _query_with("SELECT ?s WHERE { ?s ?p ?o }", "--max-rows", "0"), 2,
        r"--max-rows: must lie in 1..1000000, got 0", names="--max-rows"),
    # options: range-checked, one line, exit 2
    Bad("seed-negative", "usage", "explain --uncertain --seed -1", "explain",
        _usage("--uncertain", "--seed", "-1", scene=UNCERTAIN), 2,
        r"--seed: must lie in 0..9223372036854775807, got -1", names="--seed"),
    Bad("samples-huge", "usage", "explain --uncertain --samples 1000000000000", "explain",
        _usage("--uncertain", "--samples", "1000000000000", scene=UNCERTAIN), 2,
        r"--samples: must lie in 1..100000, got 1000000000000", names="--samples"),
    Bad("samples-zero", "usage", "explain --uncertain --samples 0", "explain",
        _usage("--uncertain", "--samples", "0", scene=UNCERTAIN), 2,
        r"--samples: must lie in 1..100000, got 0", names="--samples"),
    Bad("exact-limit-huge", "usage", "explain --uncertain --exact-limit 40", "explain",
        _usage("--uncertain", "--exact-limit", "40", scene=UNCERTAIN), 2,
        r"--exact-limit: must lie in 0..16, got 40", names="--exact-limit"),
    Bad("top-huge", "usage", "explain --top 100000", "explain", _usage("--top", "100000"), 2,
        r"--top: must lie in 1..100, got 100000"),
    *[Bad(f"lambda-{label}", "usage", f"explain --lambda={value}", "explain",
          _usage(f"--lambda={value}"), 2,
          rf"--lambda: must be a finite number in \(0, inf\), got {re.escape(shown)}",
          names="--lambda")
      for label, value, shown in (("nan", "nan", "nan"), ("inf", "inf", "inf"),
                                  ("minus-inf", "-inf", "-inf"), ("zero", "0", "0.0"),
                                  ("negative", "-1000", "-1000.0"))],
    Bad("beta-nan", "usage", "explain --ranking effort --beta nan", "explain",
        _usage("--ranking", "effort", "--beta", "nan"), 2,
        r"--beta: must be a finite number in \[0, inf\), got nan", names="--beta"),
    Bad("max-changes-zero", "usage", "explain --joint --max-changes 0", "explain",
        _usage("--joint", "--max-changes", "0"), 2, r"--max-changes: must be at least 1, got 0",
        names="--max-changes"),
    Bad("max-changes-without-joint", "usage", "explain --max-changes 2 (no --joint)", "explain",
        _usage("--max-changes", "2"), 2,
        r"--max-changes: applies to a joint explanation only; add --joint",
        names="--max-changes"),
    Bad("render-method-without-joint", "usage", "render --method exhaustive (no --joint)",
        "render", lambda tmp: [str(JSON), "--method", "exhaustive", "-o", str(tmp / "x.png")],
        2, r"--method: applies to a joint explanation only; add --joint", names="--method"),
    Bad("joint-exhaustive-flood", "usage", "explain --joint --method exhaustive --max-changes "
        "1000, 24 chairs in a row (2^24 replans: still running after 120 s)", "explain",
        _exhaustive_flood, 2,
        r"--max-changes: the exhaustive search would replan more than 100000 sets: after "
        r"55454 smaller ones, the 24 changes give 134596 sets of 6; lower --max-changes or "
        r"use --method layered", names="--max-changes"),
    Bad("jobs-huge", "usage", "bench --jobs 100000", "bench", _bench_usage("--jobs", "100000"),
        2, r"--jobs: must lie in 1..\d+, got 100000", names="--jobs"),
    Bad("seeds-huge", "usage", "bench --seeds 1000000000", "bench",
        _bench_usage("--seeds", "1000000000"), 2, r"--seeds: must lie in 1..100000, got "
        r"1000000000", names="--seeds"),
    Bad("dask-not-an-address", "usage", "bench --dask nonsense", "bench",
        _bench_usage("--dask", "nonsense"), 2,
        r"--dask: expected a scheduler address such as tcp://127.0.0.1:8786, got 'nonsense'",
        names="--dask"),
    Bad("render-suffix-gif", "usage", "render -o x.gif", "render",
        lambda tmp: [str(JSON), "-o", str(tmp / "x.gif")], 2,
        r"-o: a picture is written as .png, .svg, .pdf, .jpg, .jpeg; '.gif' is none of them",
        names="-o"),
    Bad("format-owl-into-json", "usage", "explain --format owl -o x.json", "explain",
        _explain_to("x.json", "--format", "owl"), 2,
        r"--format: owl does not match -o '[^']*x.json', which names json", names="--format"),
    Bad("format-into-png", "usage", "explain -o x.png", "explain", _explain_to("x.png"), 2,
        r"-o: '[^']*x.png' names a PNG image; this command writes text", names="-o"),
    Bad("render-onto-ros-pgm", "usage", "render d/scene.json -o d/map.pgm (its ROS map)",
        "render", _render_onto_pgm, 2, r"-o: a picture is written as .png", names="-o"),
    # outputs: nothing read is replaced, only regular files are written
    Bad("output-is-ros-yaml", "output", "explain d/scene.json -o d/map.txt (its ROS map YAML)",
        "explain", _onto_ros_yaml, 3,
        r"\S*map.txt: output is the ROS map YAML '[^']*map.txt' that this command read; "
        r"refusing to overwrite an input", names="map.txt"),
    Bad("series-step-violates", "file", "explain --series DIR, a step's cell column \"abc\"",
        "explain", _series_invalid_step, 1,
        r"\S*scene_t001.owl: cell \(3, 3\) <[^>]*#cell_3_3> an:column \(x\) must be exactly one "
        r"xsd:integer \(found \"abc\" \(xsd:integer\)\)", names="scene_t001.owl"),
    Bad("series-same-timestep", "file", "explain --series DIR with scene_t1.json and "
        "scene_t001.json", "explain", _series_same_timestep, 2,
        r"\S+: scene_t001.json and scene_t1.json are both timestep 1; keep one of them",
        names="scene_t1.json"),
    Bad("series-step-misnamed", "file", "explain --series DIR whose scene_t001.json holds "
        "timestep 5", "explain", _series_misnamed_step, 2,
        r"\S*scene_t001.json: holds timestep 5, but its name says 1; a series file is named "
        r"after its timestep", names="scene_t001.json"),
    Bad("output-is-series-step", "output", "explain --series DIR -o DIR/scene_t001.json",
        "explain", _onto_series_member, 3,
        r"\S*scene_t001.json: output is the scene file '[^']*scene_t001.json' that this "
        r"command read", names="scene_t001.json"),
    Bad("output-in-tbox-dir", "output", "explain --format owl -o ontology/x.explained.owl",
        "explain", _onto_tbox, 3,
        r"\S*x.explained.owl: is inside affordnav's data files", names="x.explained.owl"),
    Bad("output-dev-null", "output", "explain -o /dev/null", "explain", _to_special("dev-null"),
        3, r"/dev/null: is a character device, not a regular file; affordnav writes only "
        r"regular files \(-o - writes to standard output\)", names="/dev/null"),
    Bad("output-fifo", "output", "explain -o out.txt, a FIFO", "explain", _to_special("fifo"),
        3, r"\S*out.txt: is a FIFO \(named pipe\), not a regular file", names="out.txt"),
    Bad("output-symlink", "output", "explain -o out.txt, a link to another file", "explain",
        _to_special("symlink"), 3,
        r"\S*out.txt: is a symbolic link \(to '[^']*victim.txt'\); affordnav does not write "
        r"through links", names="out.txt"),
    Bad("output-default-symlink", "output", "explain --format owl with a planted "
        "scene.explained.owl link", "explain", _planted_default_link, 3,
        r"\S*scene.explained.owl: is a symbolic link", names="scene.explained.owl"),
    Bad("output-symlink-loop", "output", "explain -o loop/out.txt, loop a link to itself",
        "explain", _to_special("loop"), 3,
        r"\S*out.txt: cannot write here \(too many levels of symbolic links", names="out.txt"),
    Bad("output-name-too-long", "output", "explain -o a file name of 304 characters",
        "explain", _to_special("long-name"), 3, r"\S*\.txt: cannot write here \(File name too "
        r"long\)", names=".txt"),
    Bad("output-is-directory", "output", "explain -o out.txt, a directory", "explain",
        _to_special("directory"), 3, r"\S*out.txt: is a directory", names="out.txt"),
]


CATALOGUE: list[Bad] = [
    # files
    Bad("missing", "file", "a path that does not exist", "validate",
        lambda tmp: [str(tmp / "nope.owl")], 2, r"{name}: no such file"),
    Bad("directory", "file", "a directory named scene.owl", "validate", _directory, 2,
        r"{name}: is a directory, not a scene file"),
    Bad("empty-owl", "file", "an empty .owl file", "validate", file_case("scene.owl", b""), 2,
        r"{name}: the file is empty; an RDF/XML scene was expected"),
    Bad("empty-json", "file", "a blank .json file", "validate",
        file_case("scene.json", b"  \n"), 2, r"{name}: file is empty"),
    Bad("binary-owl", "file", "4 KiB of random bytes named .owl", "validate",
        file_case("scene.owl", garbage()), 2, r"{name}: not XML, so not an RDF/XML scene"),
    Bad("binary-json", "file", "4 KiB of random bytes named .json", "validate",
        file_case("scene.json", garbage()), 2, r"{name}: not UTF-8 text \(binary file\?\)"),
    Bad("truncated-owl", "file", "the library scene cut in half", "validate",
        lazy_file("scene.owl", lambda: owl_text()[: len(owl_text()) // 2]), 2,
        r"{name}: the XML is truncated \(unclosed token at line \d+"),
    Bad("turtle-owl", "file", "Turtle saved under a .owl name", "validate",
        lazy_file("scene.owl", turtle), 2,
        r"{name}: holds Turtle, not RDF/XML, though it is named like an OWL file"),
    Bad("owl-xml-owl", "file", "a scene saved in OWL/XML under a .owl name", "validate",
        file_case("scene.owl", OWL_XML_TBOX), 2,
        r"{name}: holds OWL/XML, not RDF/XML; save it as RDF/XML \(Protégé: File > Save as > "
        r"RDF/XML Syntax\)"),
    Bad("functional-owl", "file", "a scene saved in the OWL functional syntax", "validate",
        file_case("scene.owl", FUNCTIONAL_TBOX), 2,
        r"{name}: holds OWL Functional Syntax, not RDF/XML, though it is named like an OWL "
        r"file"),
    Bad("json-owl", "file", "a JSON scene saved under a .owl name", "validate",
        lazy_file("scene.owl", JSON.read_bytes), 2,
        r"{name}: holds JSON, not RDF/XML; name it .json"),
    Bad("not-a-scene", "file", "valid RDF/XML without an an:Scene", "validate",
        file_case("scene.owl", b'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-'
                  b'ns#"><rdf:Description rdf:about="urn:x"/></rdf:RDF>'), 2,
        r"{name}: RDF, but not an affordnav scene: no individual of class an:Scene"),
    Bad("no-tbox-import", "file", "a scene without owl:imports of the TBox", "validate",
        lazy_file("scene.owl", lambda: owl_text().replace(b"<owl:imports", b"<owl:priorVersion")),
        2, r"{name}: the scene ontology does not import the affordnav TBox"),
    Bad("remote-import", "file", "a scene that also imports http://example.org/other.owl",
        "explain", lazy_file("scene.owl", lambda: extra_import(b"http://example.org/other.owl")),
        2, r"{name}: imports <http://example.org/other.owl>, which is not in affordnav's "
        r"ontology catalog; imports are resolved only through the catalog and never fetched"),
    Bad("unknown-import", "file", "a scene that imports urn:x-local:unknown", "validate",
        lazy_file("scene.owl", lambda: extra_import(b"urn:x-local:unknown")), 2,
        r"{name}: imports <urn:x-local:unknown>, which is not in affordnav's ontology catalog"),
    Bad("ill-typed-boolean", "file", 'an:fulfilled "1.0"^^xsd:boolean (rdflib warns)',
        "validate", lazy_file("scene.owl", lambda: owl_text().replace(
            b'#boolean">false<', b'#boolean">1.0<', 1)), 1,
        r"{name}: chair_1 movable <[^>]+> needs exactly one state an:fulfilled, an "
        r"xsd:boolean"),
    Bad("unknown-encoding", "file", '<?xml encoding="ttf-8"?> (found by the fuzzer)',
        "validate", lazy_file("scene.owl", lambda: owl_text().replace(
            b'encoding="utf-8"', b'encoding="ttf-8"', 1)), 2,
        r"{name}: refused: the XML declaration names an unknown encoding \(unknown encoding: "
        r"ttf-8\)"),
    Bad("owl-too-large", "file", "an .owl file of 256 MiB + 1 byte", "validate",
        lambda tmp: _sparse(tmp / "scene.owl", (256 << 20) + 1), 2,
        r"{name}: file of 268435457 bytes exceeds the limit of 268435456 bytes for a scene "
        r"file"),
    Bad("owl-too-many-elements", "file", "750 001 empty XML elements (3 MiB)", "validate",
        lazy_file("scene.owl", lambda: b'<rdf:RDF xmlns:rdf="' + RDF_NS + b'">' + b"<a/>" * 750_001
                  + b"</rdf:RDF>"), 2,
        r"{name}: refused: more than 750000 XML elements and property attributes, each an "
        r"RDF statement \(the limit of a scene file\)"),
    Bad("class-chain", "file", "a scene with 2 000 classes each a subclass of the one before",
        "explain", lazy_file("scene.owl", lambda: _owl_with_chain(2000)), 2,
        r"{name}: class hierarchy: more than 1000000 class-superclass pairs once closed "
        r"transitively \(a chain of n subclasses has n²/2\); affordnav refuses such a hierarchy"),
    Bad("many-namespaces", "file", "a scene declaring 1 025 XML namespaces", "validate",
        lazy_file("scene.owl", lambda: _owl_with_namespaces(1025)), 2,
        r"{name}: refused: more than 1024 distinct XML namespace declarations \(line \d+\); a "
        r"scene needs about ten"),
    Bad("unknown-suffix", "file", "a scene named scene.ttl", "validate",
        file_case("scene.ttl", b"x"), 2, r"scene.ttl: unknown scene format '.ttl'"),
    # XML attacks
    Bad("xxe-file", "XML attack", "external entity SYSTEM file:///etc/passwd", "validate",
        lazy_file("scene.owl", lambda: with_doctype(
            b'<!DOCTYPE rdf:RDF [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>', b"&xxe;")), 2,
        r"{name}: refused: the DOCTYPE declares an external entity &xxe; \(XXE\)"),
    Bad("xxe-url", "XML attack", "external entity SYSTEM http://example.org/x", "explain",
        lazy_file("scene.owl", lambda: with_doctype(
            b'<!DOCTYPE rdf:RDF [<!ENTITY xxe SYSTEM "http://example.org/x">]>', b"&xxe;")), 2,
        r"{name}: refused: the DOCTYPE declares an external entity &xxe; \(XXE\)"),
    Bad("external-dtd", "XML attack", "DOCTYPE SYSTEM http://example.org/evil.dtd", "validate",
        lazy_file("scene.owl", lambda: with_doctype(
            b'<!DOCTYPE rdf:RDF SYSTEM "http://example.org/evil.dtd">')), 2,
        r"{name}: refused: the DOCTYPE loads an external DTD \(http://example.org/evil.dtd\)"),
    Bad("parameter-entity", "XML attack", "a parameter entity %p; loading a remote DTD",
        "validate", lazy_file("scene.owl", lambda: with_doctype(
            b'<!DOCTYPE rdf:RDF [<!ENTITY % p SYSTEM "http://example.org/p.dtd"> %p;]>')), 2,
        r"{name}: refused: the DOCTYPE declares a parameter entity %p"),
    Bad("billion-laughs", "XML attack", "nested entities lol9 = 10^9 x 'lol'", "validate",
        lazy_file("scene.owl", billion_laughs), 2,
        r"{name}: refused: the entity &lol1; refers to other entities \(entity expansion"),
    Bad("wide-entity", "XML attack", "a 500-character entity referenced 200 000 times",
        "validate", lazy_file("scene.owl", wide_entity), 2,
        r"{name}: refused: entity expansion attack \(limit on input amplification factor"),
    Bad("huge-attribute", "XML attack", "a 4 MiB attribute value", "validate",
        lazy_file("scene.owl", huge_attribute), 2,
        r"{name}: refused: the start tag <owl:Ontology> at line \d+ is \d+ characters long "
        r"\(at most 1048576\)"),
    Bad("deep-nesting", "XML attack", "elements nested 20 000 deep", "validate",
        lazy_file("scene.owl", deep_nesting), 2,
        r"{name}: refused: elements are nested more than 256 deep"),
    # geometry
    Bad("robot-on-wall", "geometry", "robot.cell on a wall", "explain",
        file_case("scene.json", jmod(_set("robot.cell", [0, 0]))), 1,
        r"{name}: robot <[^>]+#robot> stands at an:atCell \(0, 0\), which is a wall"),
    Bad("start-on-wall", "geometry", "task.start on a wall", "explain",
        file_case("scene.json", jmod(_set("task.start", [0, 0]))), 1,
        r"{name}: task <[^>]+#task> starts at an:startCell \(0, 0\), which is a wall"),
    Bad("goal-on-wall", "geometry", "task.goal on a wall", "explain",
        file_case("scene.json", jmod(_set("task.goal", [12, 5]))), 1,
        r"{name}: task <[^>]+#task> leads to an:goalCell \(12, 5\), which is a wall"),
    Bad("goal-outside", "geometry", "task.goal outside the map", "explain",
        file_case("scene.json", jmod(_set("task.goal", [99, 3]))), 2,
        r"{name}: task.goal: cell \[99, 3\] is outside the 13x6 map"),
    Bad("robot-outside", "geometry", "robot.cell outside the map", "explain",
        file_case("scene.json", jmod(_set("robot.cell", [1, 6]))), 2,
        r"{name}: robot.cell: cell \[1, 6\] is outside the 13x6 map"),
    Bad("object-outside", "geometry", "an object cell outside the map", "explain",
        file_case("scene.json", jmod(_set("objects.0.cells", [[13, 0]]))), 2,
        r"{name}: objects\[0\].cells\[0\]: cell \[13, 0\] is outside the 13x6 map"),
    Bad("map-0x0", "geometry", "a map of width 0 and height 0", "explain",
        file_case("scene.json", jmod(_set("map", {"width": 0, "height": 0}))), 2,
        r"{name}: map.width: must be at least 1, got 0"),
    Bad("map-too-large", "geometry", "a 2001 x 2000 map (limit 4 000 000 cells)", "explain",
        file_case("scene.json", jmod(_set("map", {"width": 2001, "height": 2000}))), 2,
        r"{name}: map: 2001x2000 exceeds the limit of 4000000 cells"),
    Bad("pgm-too-large", "geometry", "a ROS map PGM of 2001 x 2000 pixels", "explain",
        _ros(ROS_YAML, pgm(2001, 2000)), 2,
        r"{name}: map.ros_map: \S*map.pgm: map 2001x2000 exceeds the limit of 4000000 cells"),
    Bad("pgm-truncated", "geometry", "a PGM whose header says 5x4 but holds 19 pixels",
        "explain", _ros(ROS_YAML, pgm(5, 4, 19)), 2,
        r"{name}: map.ros_map: \S*map.pgm: PGM image is truncated \(expected 5x4 pixels\)"),
    Bad("pgm-0x0", "geometry", "a PGM of 0 x 0 pixels", "explain", _ros(ROS_YAML, pgm(0, 0)), 2,
        r"{name}: map.ros_map: \S*map.pgm: PGM image has an empty size 0x0"),
    Bad("pgm-missing", "geometry", "a ROS map YAML whose image does not exist", "explain",
        _ros(ROS_YAML, None), 2,
        r"{name}: map.ros_map: \S*map.pgm: PGM image of the ROS map not found"),
    Bad("yaml-missing", "geometry", "a ros_map reference to a missing YAML", "explain",
        _ros(None, None), 2, r"{name}: map.ros_map: \S*map.yaml: ROS map YAML not found"),
    Bad("pgm-size-mismatch", "geometry", "an .owl scene of 6x4 cells on a 6x6 PGM", "validate",
        _ros(None, pgm(6, 6), scene="owl"), 1,
        r"{name}: map <[^>]+#map> the ROS map 'map.yaml' is 6x6 cells, but an:width 6 and "
        r"an:height 4 say 6x4"),
    Bad("ros-mode-raw", "geometry", "a ROS map YAML with mode: raw", "explain",
        _ros(ROS_YAML.replace("mode: trinary", "mode: raw"), pgm(6, 4)), 2,
        r"{name}: map.ros_map: \S*map.yaml: ROS map mode 'raw' is not supported"),
    # JSON
    Bad("json-format-tag", "JSON", '"format": "affordnav-scene/2"', "explain",
        file_case("scene.json", jmod(_set("format", "affordnav-scene/2"))), 2,
        r"{name}: format: expected 'affordnav-scene/1', got \"affordnav-scene/2\""),
    Bad("json-not-json", "JSON", "a .json file holding RDF/XML", "explain",
        lazy_file("scene.json", owl_text), 2,
        r"{name}: not valid JSON \(line 1, column 1: Expecting value\)"),
    Bad("json-missing-key", "JSON", "no robot", "explain",
        file_case("scene.json", jmod(_pop("robot"))), 2,
        r"{name}: \(top level\): missing key 'robot'"),
    Bad("json-unknown-key", "JSON", 'a misspelt "afordances"', "explain",
        file_case("scene.json", jmod(lambda d: d["objects"][0].update(
            afordances=d["objects"][0].pop("affordances")))), 2,
        r"{name}: objects\[0\]: missing key 'affordances'"),
    Bad("json-wrong-type", "JSON", '"objects": {}', "explain",
        file_case("scene.json", jmod(_set("objects", {}))), 2,
        r"{name}: objects: expected a list, got an object"),
    Bad("json-nan", "JSON", '"timestep": NaN', "explain",
        file_case("scene.json", jmod(_set("timestep", 0)).replace('"timestep": 0',
                                                                     '"timestep": NaN')), 2,
        r"{name}: timestep: NaN is not a valid JSON number"),
    Bad("json-negative", "JSON", "a negative coordinate", "explain",
        file_case("scene.json", jmod(_set("robot.cell", [-1, 3]))), 2,
        r"{name}: robot.cell\[0\]: must be at least 0, got -1"),
    Bad("json-float", "JSON", "a coordinate 1.5", "explain",
        file_case("scene.json", jmod(_set("task.goal", [11, 1.5]))), 2,
        r"{name}: task.goal\[1\]: expected an integer, got a number 1.5"),
    Bad("json-float-integral", "JSON", "a coordinate 3.0", "explain",
        file_case("scene.json", jmod(_set("robot.cell", [1, 3.0]))), 2,
        r"{name}: robot.cell\[1\]: expected an integer, got a number 3.0"),
    Bad("json-unknown-type", "JSON", 'an object of type "spaceship"', "explain",
        file_case("scene.json", jmod(_set("objects.0.type", "spaceship"))), 1,
        r"{name}: chair_1: unknown object type 'spaceship' \(known: cabinet, cart, chair, "
        r"door, person\)"),
    Bad("json-unknown-affordance", "JSON", 'an affordance "teleportable"', "explain",
        file_case("scene.json", jmod(_set("objects.0.affordances", {"teleportable": False}))), 1,
        r"{name}: chair_1: unknown affordance 'teleportable' \(known: can_step_aside, "
        r"movable, openable\)"),
    Bad("json-inadmissible", "JSON", "a chair that is openable", "explain",
        file_case("scene.json", jmod(_set("objects.0.affordances", {"openable": False}))), 1,
        r"{name}: chair_1 <[^>]+> affords 'openable', which a Chair does not afford"),
    Bad("json-duplicate-id", "JSON", "two objects with id chair_1", "explain",
        file_case("scene.json", jmod(_set("objects.1.id", "chair_1"))), 2,
        r"{name}: objects\[1\].id: duplicate object id 'chair_1'"),
    Bad("json-duplicate-key", "JSON", 'a "cell" key twice in the robot', "explain",
        file_case("scene.json", jmod(lambda d: None).replace(
            '"heading": "east"', '"heading": "east", "cell": [1, 3]')), 2,
        r"{name}: robot: duplicate key 'cell'"),
    Bad("json-control-char-id", "JSON", "an id holding U+0001", "explain",
        file_case("scene.json", jmod(_set("objects.0.id", "chair\u0001"))), 2,
        r"{name}: 'chair\\x01' holds the character U\+0001, which XML cannot carry"),
    Bad("json-too-large", "JSON", f"a file of more than {MAX_BYTES} bytes", "explain",
        lambda tmp: _sparse(tmp / "scene.json", MAX_BYTES + 1), 2,
        rf"{{name}}: file of {MAX_BYTES + 1} bytes exceeds the limit of {MAX_BYTES} bytes for a "
        r"scene file"),
    # SPARQL
    Bad("sparql-from", "SPARQL", "SELECT ... FROM <http://example.org/g>", "query",
        _query("SELECT ?s FROM <http://example.org/g> WHERE { ?s ?p ?o }"), 2,
        r"q.rq: FROM/FROM NAMED <http://example.org/g> would load a remote graph"),
    Bad("sparql-service", "SPARQL", "SERVICE <http://example.org/sparql>", "query",
        _query("SELECT ?s WHERE { SERVICE <http://example.org/sparql> { ?s ?p ?o } }"), 2,
        r"q.rq: SERVICE calls a remote endpoint; affordnav runs no such query"),
    Bad("sparql-syntax", "SPARQL", "a .rq with a syntax error", "query",
        _query("SELECT ?s WHERE { ?s ?p }"), 2,
        r"q.rq: line 1, column \d+: syntax error near 'SELECT \?s WHERE \{ \?s \?p \}'"),
    Bad("sparql-update", "SPARQL", "DELETE WHERE { ?s ?p ?o }", "query",
        _query(Q_PREFIX + "DELETE WHERE { ?s ?p ?o }"), 2,
        r"q.rq: is a SPARQL UPDATE; affordnav only runs read-only queries"),
    Bad("sparql-insert", "SPARQL", "INSERT DATA { ... }", "query",
        _query(Q_PREFIX + "INSERT DATA { an:x an:y an:z }"), 2,
        r"q.rq: is a SPARQL UPDATE; affordnav only runs read-only queries"),
    Bad("sparql-empty", "SPARQL", "an empty .rq (was called an UPDATE)", "query", _query(""), 2,
        r"q.rq: holds no query \(only whitespace, comments or a prologue\); write a SELECT, "
        r"ASK, CONSTRUCT or DESCRIBE"),
    Bad("sparql-only-prologue", "SPARQL", "PREFIX lines and a comment, no query", "query",
        _query(Q_PREFIX + "# to do\n"), 2, r"q.rq: holds no query"),
    Bad("sparql-unknown-binding", "SPARQL", "--bind of a variable the query lacks", "query",
        _query("SELECT ?s WHERE { ?s ?p ?o }", ["nope=1"]), 2,
        r"q.rq: no variable \?nope to bind \(variables: \?o, \?p, \?s\)"),
    Bad("sparql-binding-not-a-name", "SPARQL", "--bind of a name no variable can have",
        "query", _query("SELECT ?s WHERE { ?s ?p ?o }", ["a b=1"]), 2,
        r"--bind: 'a b' is not a SPARQL variable name \(letters, digits, _\)", names="--bind"),
    # output
    Bad("convert-onto-input", "output", "convert IN IN", "convert", _same_output("convert"), 3,
        r"{name}: output is the input file; refusing to overwrite it"),
    Bad("explain-onto-input", "output", "explain IN -o IN", "explain", _same_output("explain"),
        3, r"{name}: output is the input file; refusing to overwrite it"),
    Bad("render-onto-input", "output", "render IN -o IN", "render", _same_output("render"), 3,
        r"{name}: output is the input file; refusing to overwrite it"),
    Bad("explain-owl-onto-catalog", "output", "explain --format owl -o DIR/catalog-v001.xml",
        "explain", lambda tmp: [str(JSON), "--format", "owl", "-o",
                                str(tmp / "catalog-v001.xml")], 3,
        r"[^ ]*catalog-v001.xml: is the catalog affordnav writes beside every .owl it writes "
        r"there; name the .owl file otherwise", names="catalog-v001.xml"),
    Bad("output-under-file", "output", "convert IN not_a_dir/out.owl (a regular file)",
        "convert", _under_file, 3, r"{name}: '[^']*not_a_dir' is not a directory"),
    Bad("output-empty", "usage", "explain -o ''", "explain", _usage("-o", ""), 2,
        r"-o: is an empty path; name a file", names="-o"),
    Bad("bench-out-empty", "usage", "bench --out ''", "bench",
        lambda tmp: ["--out", "", "--seeds", "1"], 2,
        r"--out: is an empty path; name a directory", names="--out"),
    Bad("profile-empty", "usage", "explain --profile ''", "explain", _usage("--profile", ""), 2,
        r"--profile: unknown cost profile '' \(known: affordnav, paper\)", names="--profile"),
    Bad("render-top-0", "usage", "render --top 0", "render",
        lambda tmp: [str(JSON), "--top", "0", "-o", str(tmp / "x.png")], 2,
        r"--top: must lie in 1..100, got 0"),
    Bad("render-top-huge", "usage", "render --top 100000", "render",
        lambda tmp: [str(JSON), "--top", "100000", "-o", str(tmp / "x.png")], 2,
        r"--top: must lie in 1..100, got 100000"),
    *HOSTILE,
    *_shacl_cases(),
    Bad("shacl-several", "SHACL", "several violations in one file", "validate",
        lambda tmp: [str(BAD_SCENES / "several_violations.owl")], 1,
        r"{name}: .*", lines=4),
]


def _sparse(path: Path, size: int) -> list[str]:
    """A file of ``size`` bytes that costs no disk (a hole)."""
    with path.open("wb") as fh:
        fh.truncate(size)
    return [str(path)]


def _words(case: Bad, args: list[str]) -> list[str]:
    """The command line: global options (``--tbox F``, ``--shapes F``) go before the command."""
    if args[:1] and args[0] in ("--tbox", "--shapes"):
        return [*args[:2], case.command, *args[2:]]
    return [case.command, *args]


def _run(case: Bad, tmp: Path) -> tuple[int, str, str, list[str]]:
    args = case.make(tmp)
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(_words(case, args))
        except SystemExit as exc:  # argparse
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue(), args


def _name_of(case: Bad, args: list[str]) -> str:
    """The file a message must name: the scene argument (the output for output cases)."""
    if case.group == "output" and case.command == "convert":
        return args[1]
    return args[0]


def _digests(paths: list[str]) -> dict[str, str]:
    return {
        p: hashlib.sha256(Path(p).read_bytes()).hexdigest()
        for p in paths
        if Path(p).is_file() and Path(p).stat().st_size < (64 << 20)
    }


@pytest.mark.timeout(180)  # a hang fails the case (pytest-timeout)
@pytest.mark.parametrize("case", CATALOGUE, ids=[c.id for c in CATALOGUE])
def test_bad_input(case: Bad, tmp_path: Path) -> None:
    code, out, err, args = _run(case, tmp_path)
    lines = err.strip().splitlines()
    assert code == case.code, err
    assert "Traceback" not in err
    assert len(lines) == case.lines if case.lines is not None else lines, err
    name = _name_of(case, args)
    shown = [name, Path(name).name, "q.rq", "--top"]
    pattern = case.message.replace("{name}", "(?:" + "|".join(map(re.escape, shown)) + ")")
    for line in lines:
        body = line.removeprefix("affordnav: ")
        assert re.match(pattern, body), f"{body!r} !~ {pattern!r}"
        if case.names is not None:
            assert case.names in body
        else:
            assert Path(name).name in body or "q.rq" in body or "--top" in body
    assert not (ROOT / "ontology" / "x.explained.owl").exists()


def test_catalogue_is_large_and_unique() -> None:
    ids = [c.id for c in CATALOGUE]
    assert len(ids) == len(set(ids))
    assert len(CATALOGUE) >= 30
    shapes = {c.id for c in CATALOGUE if c.group == "SHACL"}
    fixtures = {p.stem.split("-")[0] for p in BAD_SCENES.glob("*Shape*.owl")}
    shape_iris = {
        str(s).rsplit("#", 1)[1] for s in shapes_graph().subjects(SH.message, None)
        if str(s).startswith(str(ANS))
    }
    assert shape_iris <= fixtures, "a shape has no bad fixture in the catalogue"
    assert len(shapes) > len(shape_iris)


def test_every_case_is_documented() -> None:
    text = DOC.read_text(encoding="utf-8")
    missing = [c.id for c in CATALOGUE if f"`{c.id}`" not in text]
    assert not missing, f"docs/errors.md lacks {missing}"


def test_several_violations_are_all_reported(capsys: pytest.CaptureFixture[str]) -> None:
    path = BAD_SCENES / "several_violations.owl"
    assert main(["validate", str(path)]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 4 and len(set(lines)) == 4
    assert all(line.startswith(f"{path}: ") for line in lines)
    assert lines == sorted(lines)


def test_an_invalid_file_among_valid_ones_gives_the_worst_code(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.owl"
    bad.write_bytes(b"")
    invalid = BAD_SCENES / "RobotHeadingShape.owl"
    assert main(["validate", str(OWL), str(invalid), str(bad)]) == 2
    captured = capsys.readouterr()
    assert f"{OWL}: valid" in captured.out
    assert len(captured.err.strip().splitlines()) == 2


# -- geometry decisions --------------------------------------------------------------------


def test_robot_at_goal_is_already_there(capsys: pytest.CaptureFixture[str],
                                        tmp_path: Path) -> None:
    """Robot on its goal: exit 0, cost 0, no factor, status route_clear (documented)."""
    path = tmp_path / "there.json"
    path.write_text(jmod(_set("task.goal", [1, 3])))
    assert main(["explain", str(path), "--format", "json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["baseline_cost"] == 0
    assert result["status"] == "route_clear"
    assert result["factors"] == []
    assert result["baseline_path"] == [[1, 3]]
    assert result["sentence"] == "I am already at the bookshelf."


def test_start_equal_goal_with_robot_elsewhere_plans_from_the_robot(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """task.start == task.goal only records the errand; routes start at robot.cell."""
    loop, plain = tmp_path / "loop.json", tmp_path / "plain.json"
    loop.write_text(jmod(lambda d: d["task"].update(start=[11, 3], goal=[11, 3])))
    plain.write_text(jmod(lambda d: None))
    results = []
    for path in (loop, plain):
        assert main(["explain", str(path), "--format", "json"]) == 0
        result = json.loads(capsys.readouterr().out)
        results.append({k: result[k] for k in ("baseline_cost", "factors", "status")})
    assert results[0] == results[1]
    assert results[0]["status"] == "blocked_explained"


@pytest.mark.parametrize("shared", [False, True])
def test_two_hard_objects_in_one_cell(
    shared: bool, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A shared cell costs its worst occupant: moving one of two blockers does not clear it."""
    path = tmp_path / "corridor.json"
    path.write_text(blocked_corridor(shared))
    assert main(["explain", str(path), "--format", "json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["baseline_cost"] is None
    if shared:
        assert result["status"] == "blocked_unexplained"
        assert all(not f["restores_feasibility"] for f in result["factors"])
    else:
        assert result["status"] == "blocked_explained"
        assert result["factors"][0]["object"] == "chair_1"


# -- SPARQL: ids never reach the query text ------------------------------------------------


def test_ids_with_quotes_brackets_and_keywords_are_bound_terms(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    explained = explained_with_nasty_id(tmp_path)
    capsys.readouterr()
    args = ["query", str(explained), "factors-about-object", "--format", "json"]
    assert main([*args, "--bind", f"objectId={NASTY}"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["rank"] for r in rows] == [1, 2]
    for probe in ('x" || "1" = "1', "cabinet_1> } #", "} UNION { ?s ?p ?o }", NASTY[:-1]):
        assert main([*args, "--bind", f"objectId={probe}"]) == 0
        assert json.loads(capsys.readouterr().out)["rows"] == []


# -- output: nothing lost, nothing partial -------------------------------------------------


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".tmp"))


class _FullDisk:
    """A file object whose writes fail as on a full disk."""

    def __init__(self, handle: Any) -> None:
        self._handle = handle

    def __enter__(self) -> _FullDisk:
        return self

    def __exit__(self, *exc: object) -> None:
        self._handle.close()

    def write(self, _data: bytes) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)


def _enospc(*_args: object, **_kwargs: object) -> None:
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


COMMANDS: dict[str, Callable[[Path, Path], list[str]]] = {
    "convert-owl": lambda src, d: ["convert", str(src), str(d / "out.owl")],
    "convert-json": lambda src, d: ["convert", str(src), str(d / "out.json")],
    "explain-json": lambda src, d: ["explain", str(src), "--format", "json", "-o",
                                    str(d / "out.json")],
    "explain-owl": lambda src, d: ["explain", str(src), "--format", "owl", "-o",
                                   str(d / "out.owl")],
    "render": lambda src, d: ["render", str(src), "-o", str(d / "out.png")],
}


def _erofs(*_args: object, **_kwargs: object) -> None:
    raise OSError(errno.EROFS, os.strerror(errno.EROFS))


#: (how the write fails, the reason the one line must give)
FAILURES: dict[str, tuple[Callable[[pytest.MonkeyPatch], None], str]] = {
    "write": (lambda mp: mp.setattr(
        atomic.os, "fdopen", lambda fd, *a, _f=os.fdopen, **k: _FullDisk(_f(fd, *a, **k))),
        "No space left on device"),
    "fsync": (lambda mp: mp.setattr(atomic.os, "fsync", _enospc), "No space left on device"),
    "replace": (lambda mp: mp.setattr(atomic.os, "replace", _enospc), "No space left on device"),
    "read-only": (lambda mp: mp.setattr(atomic.tempfile, "mkstemp", _erofs),
                  "Read-only file system"),
}


@pytest.mark.parametrize("failure", sorted(FAILURES))
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_disk_full_keeps_input_and_leaves_nothing(
    command: str, failure: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """ENOSPC (write, fsync, rename) and EROFS: exit 3, one line, old output, no temp file."""
    src = tmp_path / "scene.json"
    src.write_bytes(JSON.read_bytes())
    out = tmp_path / "out"
    out.mkdir()
    previous = {name: b"old " + name.encode() for name in ("out.owl", "out.json", "out.png")}
    for name, data in previous.items():
        (out / name).write_bytes(data)
    before = _digests([str(src)])
    args = COMMANDS[command](src, out)
    fail, reason = FAILURES[failure]
    fail(monkeypatch)
    code = main(args)
    monkeypatch.undo()
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 3
    assert len(err) == 1 and reason in err[0] and "out." in err[0]
    assert _digests([str(src)]) == before
    assert {p.name: p.read_bytes() for p in out.iterdir()} == previous
    assert _leftovers(out) == [] and _leftovers(tmp_path) == []


def test_interrupted_write_leaves_old_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ctrl-C during the write: exit 130, the old output kept, no temporary file."""
    target = tmp_path / "out.owl"
    target.write_bytes(b"old")

    def interrupt(*_a: object, **_k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fsync", interrupt)
    code = main(["convert", str(JSON), str(target)])
    monkeypatch.undo()
    assert code == 130
    assert capsys.readouterr().err.strip() == "affordnav: interrupted"
    assert target.read_bytes() == b"old"
    assert _leftovers(tmp_path) == []


# -- no traceback, no network: a few cases in a fresh interpreter --------------------------

SUBPROCESS_CASES = ["binary-owl", "ill-typed-boolean", "truncated-owl", "deep-nesting",
                    "remote-import", "xxe-url", "json-unknown-type", "sparql-from", "shacl-several",
                    "json-control-char-id", "output-under-file", "fifo-behind-link",
                    "ros-yaml-dev-zero", "yaml-bomb-mode", "owl-encoding-utf-7",
                    "sparql-bad-regex", "sparql-timeout", "seed-negative", "output-symlink"]


@pytest.mark.parametrize("case_id", SUBPROCESS_CASES)
def test_subprocess_stderr_is_the_message_only(case_id: str, tmp_path: Path) -> None:
    case = next(c for c in CATALOGUE if c.id == case_id)
    args = case.make(tmp_path)
    digests = _digests(args)
    # the timeout only keeps a regression from hanging the suite; it is not a speed test
    proc = subprocess.run(
        [sys.executable, "-c", GUARDED_CLI, *_words(case, args)],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )
    assert proc.returncode == case.code, proc.stderr
    assert "Traceback" not in proc.stderr and "NETWORK USED" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == case.lines, proc.stderr
    assert _digests(args) == digests


# -- the table for docs/errors.md ----------------------------------------------------------


def markdown_table(tmp_root: Path) -> str:
    """The catalogue as docs/errors.md shows it, with the messages the CLI actually prints."""
    rows = ["| case | input | command | message (stderr) | exit |",
            "| --- | --- | --- | --- | ---: |"]
    for i, case in enumerate(CATALOGUE):
        tmp = tmp_root / str(i)
        tmp.mkdir()
        code, _out, err, args = _run(case, tmp)
        lines = err.strip().splitlines()
        shown = " / ".join(lines[:1]) + (f" (+{len(lines) - 1} more)" if len(lines) > 1 else "")
        for a in args:
            if str(Path(a).parent).startswith(str(tmp_root)):  # keep /dev/null as it is
                shown = shown.replace(str(Path(a).parent) + os.sep, "")
        shown = shown.replace(str(ROOT) + os.sep, "")
        shown = shown.replace(str(tmp_root) + os.sep, "")  # a path inside a message
        # the case's own directory, as a series names it ("152/scene_t001.owl"): DIR, as in
        # the input column, so that the table does not change when a case is added
        shown = re.sub(rf"(?<![\w/.]){tmp.name}(?=[/:' ]|$)", "DIR", shown)
        shown = shown.replace("|", "\\|")
        if len(shown) > 220:
            shown = shown[:217] + "..."
        rows.append(f"| `{case.id}` | {case.input.replace('|', '/')} | {case.command} | "
                    f"{shown} | {code} |")
    return "\n".join(rows)


if __name__ == "__main__":  # pragma: no cover - prints the docs table
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        print(markdown_table(Path(d)))


def test_json_scene_on_a_ros_map_validates_from_any_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Regression: the ROS map of a JSON scene was resolved against the cwd when validating."""
    monkeypatch.chdir(tmp_path)
    assert main(["validate", str(ROS / "scene.json")]) == 0
    assert capsys.readouterr().err == ""


def test_limits_are_the_documented_ones() -> None:
    from affordnav.scene import owl_io

    text = DOC.read_text(encoding="utf-8")
    assert MAX_CELLS == 4_000_000 and "4 000 000 cells" in text
    assert MAX_BYTES == 64 << 20 and "64 MiB" in text
    assert owl_io.MAX_SCENE_BYTES == 256 << 20 and "256 MiB" in text
    assert f"{owl_io.MAX_STATEMENTS:_}".replace("_", " ") in text
    assert str(owl_io.MAX_DEPTH) in text and owl_io.MAX_TAG_CHARS == 1 << 20


# -- outputs: modes, formats by suffix, the -o - stream ----------------------------------


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_every_output_honours_the_umask(umask: int, tmp_path: Path) -> None:
    """One writer for the package: scene, explanation and bench files get 0o666 & ~umask."""
    from affordnav.bench.outputs import write_all
    from affordnav.bench.runner import run

    old = os.umask(umask)
    try:
        assert main(["convert", str(JSON), str(tmp_path / "s.owl")]) == 0
        assert main(["explain", str(JSON), "-o", str(tmp_path / "e.json")]) == 0
        written = write_all(run(range(2), ("main",), "paper", jobs=1), tmp_path / "bench")
    finally:
        os.umask(old)
    expected = 0o666 & ~umask
    for path in [tmp_path / "s.owl", tmp_path / "e.json", *written]:
        assert path.stat().st_mode & 0o777 == expected, (path.name, oct(path.stat().st_mode))
    existing = tmp_path / "e.json"
    existing.chmod(0o640)  # a file replaced keeps its own mode
    assert main(["explain", str(JSON), "-o", str(existing)]) == 0
    assert existing.stat().st_mode & 0o777 == 0o640


def test_a_set_of_files_is_committed_together(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """write_files: a failure before the renames leaves every old file and no temporary."""
    for name in ("a.csv", "b.csv"):
        (tmp_path / name).write_text("old")
    calls = []

    def flaky(tmp: str, target: object) -> None:
        calls.append(target)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(atomic.os, "replace", flaky)
    with pytest.raises(OutputError, match="No space left on device"):
        atomic.write_files([(tmp_path / "a.csv", b"new"), (tmp_path / "b.csv", b"new")])
    assert [(tmp_path / n).read_text() for n in ("a.csv", "b.csv")] == ["old", "old"]
    assert _leftovers(tmp_path) == [] and len(calls) == 1


def test_explain_format_follows_the_suffix(tmp_path: Path) -> None:
    """No --format: -o x.json writes JSON, -o x.owl RDF/XML, -o x.txt text."""
    for name, start in (("x.json", b"{"), ("x.owl", b"<?xml"), ("x.txt", b"Please")):
        assert main(["explain", str(JSON), "-o", str(tmp_path / name)]) == 0
        assert (tmp_path / name).read_bytes().startswith(start), name


def test_dash_is_standard_output(capsysbinary: pytest.CaptureFixture[bytes]) -> None:
    assert main(["explain", str(JSON), "--format", "owl", "-o", "-"]) == 0
    assert capsysbinary.readouterr().out.startswith(b"<?xml")
    assert main(["render", str(JSON), "-o", "-"]) == 0
    captured = capsysbinary.readouterr()
    assert captured.out.startswith(b"\x89PNG") and b"Please" in captured.err


def test_the_protected_input_survives_byte_for_byte(tmp_path: Path) -> None:
    """explain d/scene.json -o d/map.txt (its ROS map YAML): refused, the map unchanged."""
    args = _onto_ros_yaml(tmp_path)
    before = (tmp_path / "map.txt").read_bytes()
    assert main(["explain", *args]) == 3
    assert (tmp_path / "map.txt").read_bytes() == before
    assert main(["explain", str(tmp_path / "scene.json"), "-o", str(tmp_path / "ok.txt")]) == 0


def test_a_link_planted_at_the_default_output_is_left_alone(tmp_path: Path) -> None:
    args = _planted_default_link(tmp_path)
    assert main(["explain", *args]) == 3
    assert (tmp_path / "victim.txt").read_text() == "precious"
    assert (tmp_path / "scene.explained.owl").is_symlink()


# -- a silent port is no Dask scheduler (needs a loopback socket: outside the catalogue) ----


@pytest.mark.timeout(120)
def test_dask_at_a_port_that_is_no_scheduler(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """A listener that never answers (as a web server waiting for a request): exit 2, fast."""
    monkeypatch.undo()  # this case needs loopback TCP (nothing leaves the machine)
    from affordnav.bench import dask_runner

    monkeypatch.setattr(dask_runner, "CONNECT_SECONDS", 1.0)
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]
    try:
        code = main(["bench", "--out", str(tmp_path / "out"), "--seeds", "2", "--dask",
                     f"tcp://127.0.0.1:{port}"])
    finally:
        server.close()
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0] == (f"affordnav: --dask: tcp://127.0.0.1:{port} accepts connections but sent "
                      "no Dask handshake within 1 s: not a Dask scheduler")
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


# -- signals: Ctrl-C and SIGTERM stop at once, leave nothing behind -------------------------


def _children(pid: int) -> list[int]:
    try:
        with open(f"/proc/{pid}/task/{pid}/children", encoding="ascii") as fh:
            return [int(p) for p in fh.read().split()]
    except OSError:
        return []


def _signal_when_busy(args: list[str], sig: int, ready: Callable[[int], bool],
                      cwd: Path) -> tuple[int, float, list[int], str]:
    """Start the CLI, send ``sig`` once ``ready(pid)``; (exit code, seconds to exit after the
    signal, children alive 2 s later, stderr)."""
    import signal as signal_module
    import time

    proc = subprocess.Popen([sys.executable, "-c", GUARDED_CLI, *args], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal_module.signal(signal_module.SIGINT,
                                                                    signal_module.SIG_DFL))
    deadline = time.monotonic() + 240
    kids: list[int] = []
    while time.monotonic() < deadline and proc.poll() is None:
        kids = _children(proc.pid) or kids
        if ready(proc.pid):
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()[1]
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    took = time.monotonic() - sent
    time.sleep(2)
    alive = [k for k in kids if Path(f"/proc/{k}").exists() and
             "zombie" not in Path(f"/proc/{k}/status").read_text().lower()]
    return proc.returncode, took, alive, err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.timeout(300)
@pytest.mark.parametrize(("signame", "code", "said"), [("SIGINT", 130, "interrupted"),
                                                       ("SIGTERM", 143, "terminated")])
def test_bench_stops_at_once_and_leaves_nothing(signame: str, code: int, said: str,
                                                tmp_path: Path) -> None:
    """Ctrl-C / SIGTERM while two workers run: exit within seconds, no worker, no file."""
    import signal as signal_module

    out = tmp_path / "out"
    args = ["bench", "--experiment", "all", "--seeds", "2000", "--jobs", "2", "--out", str(out)]

    def busy(pid: int) -> bool:  # both workers started and the run under way
        return len(_children(pid)) >= 2 and out.exists()

    rc, took, alive, err = _signal_when_busy(args, getattr(signal_module, signame), busy,
                                             tmp_path)
    assert rc == code, err
    assert err.strip() == f"affordnav: {said}"
    assert took < 10, f"took {took:.1f} s after the signal"  # 72-77 s before (load allowance)
    assert alive == []
    assert list(out.iterdir()) == []


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.timeout(300)
def test_a_running_query_stops_on_ctrl_c(tmp_path: Path) -> None:
    import signal as signal_module

    query = tmp_path / "q.rq"
    query.write_text("SELECT (GROUP_CONCAT(STR(?o)) AS ?all) WHERE { ?a ?b ?c . ?d ?e ?o }")
    args = ["query", str(OWL), str(query), "--timeout", "600"]
    rc, took, alive, err = _signal_when_busy(args, signal_module.SIGINT,
                                             lambda pid: len(_children(pid)) >= 1, tmp_path)
    assert rc == 130 and err.strip() == "affordnav: interrupted", err
    assert took < 10 and alive == []
