"""Quality of the TBox and of every scene ABox: HermiT consistency, OWL 2 DL profile, the
``*-violation.rq`` checks, catalog and import IRIs, and loading without a network.

Besides ``examples/**/*.owl`` (which may not exist yet) every test also runs on a small scene
built here after docs/architecture.md, so none of them is vacuous.
"""

from __future__ import annotations

import socket
import subprocess
import urllib.request
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from pathlib import Path

import owlready2
import pytest
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD

from affordnav.errors import ReasonerError
from affordnav.knowledge import model, vocab
from affordnav.knowledge.base import bundled, load
from affordnav.reasoning.java import (
    configure_owlready,
    java_with_compiler,
    owlapi_jar,
)
from affordnav.resources import catalog_path, check_queries, ontology_dir, tbox_path
from written import KINDS, tracked_example_scenes

ROOT = Path(__file__).resolve().parent.parent
AN = vocab.AN
EXAMPLE_SCENES = tracked_example_scenes()
ALIGNMENT = ontology_dir() / "alignments" / "affordnav-soma.owl"
SCENE_IRI = vocab.SCENE_BASE + "quality/t000"
S = SCENE_IRI + "#"
CATALOG_NS = "{urn:oasis:names:tc:entity:xmlns:xml:catalog}"

# (id, type class, cells, {affordance class: fulfilled}) — every object type once
OBJECTS = [
    ("door1", "Door", [(2, 1)], {"Openable": False}),
    ("cabinet1", "Cabinet", [(3, 1), (3, 2)], {"Openable": False, "Movable": False}),
    ("person1", "Person", [(4, 1)], {"CanStepAside": True}),
    ("chair1", "Chair", [(5, 1)], {"Movable": False}),
    ("cart1", "Cart", [(6, 2)], {"Movable": False}),
]
ROWS = ["########", ".......#", ".......#", "########"]


def build_scene() -> Graph:
    """A valid one-timestep scene ABox laid out as docs/architecture.md prescribes."""
    g = Graph()
    g.bind("an", AN)
    g.bind("", S)
    onto = URIRef(SCENE_IRI)
    g.add((onto, RDF.type, OWL.Ontology))
    g.add((onto, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)))

    def node(local: str, cls: URIRef, label: str) -> URIRef:
        iri = URIRef(S + local)
        g.add((iri, RDF.type, OWL.NamedIndividual))
        g.add((iri, RDF.type, cls))
        g.add((iri, RDFS.label, Literal(label)))
        return iri

    def cell(x: int, y: int) -> URIRef:
        iri = node(f"cell_{x}_{y}", vocab.Cell, f"cell ({x}, {y})")
        g.set((iri, vocab.column, Literal(x, datatype=XSD.integer)))
        g.set((iri, vocab.row, Literal(y, datatype=XSD.integer)))
        return iri

    scene = node("scene", vocab.Scene, "scene quality t=0")
    g.add((scene, vocab.timestep, Literal(0, datatype=XSD.integer)))
    grid = node("map", vocab.GridMap, "map")
    g.add((grid, vocab.width, Literal(len(ROWS[0]), datatype=XSD.integer)))
    g.add((grid, vocab.height, Literal(len(ROWS), datatype=XSD.integer)))
    g.add((grid, vocab.occupancyRows, Literal("\n".join(ROWS))))
    robot = node("robot", vocab.Robot, "robot")
    g.add((robot, vocab.atCell, cell(0, 1)))
    g.add((robot, vocab.heading, Literal("east")))
    task = node("task", vocab.NavigationTask, "go to the bookshelf")
    goal = node("goal_landmark", AN.Bookshelf, "bookshelf")
    g.add((task, vocab.startCell, cell(0, 1)))
    g.add((task, vocab.goalCell, cell(6, 1)))
    g.add((task, vocab.goalLabel, Literal("bookshelf")))
    g.add((task, vocab.goalLandmark, goal))
    g.add((goal, vocab.occupiesCell, cell(6, 1)))
    for key, iri in ((vocab.hasMap, grid), (vocab.hasRobot, robot), (vocab.hasTask, task)):
        g.add((scene, key, iri))
    for index, (oid, cls, cells, states) in enumerate(OBJECTS):
        obj = node(oid, AN[cls], oid)
        g.add((scene, vocab.hasObject, obj))
        g.add((obj, vocab.objectId, Literal(oid)))
        for x, y in cells:
            g.add((obj, vocab.occupiesCell, cell(x, y)))
        g.add((obj, vocab.hasDirection, vocab.front))
        g.add((obj, vocab.hasDistance, vocab.near if index < 2 else vocab.far))
        g.add((obj, vocab.distanceToRobot, Literal(float(cells[0][0]), datatype=XSD.double)))
        for affordance, state in states.items():
            name = model.snake_case(affordance)
            a = node(f"{oid}__{name}", AN[affordance], f"{oid} {name}")
            g.add((obj, vocab.hasAffordance, a))
            g.add((a, vocab.affordanceOf, obj))
            g.add((a, vocab.fulfilled, Literal(state)))
            g.add((a, vocab.stateProbability, Literal(0.9, datatype=XSD.double)))
    return g


def write(graph: Graph, path: Path) -> Path:
    graph.serialize(destination=str(path), format="pretty-xml")
    return path


@pytest.fixture(scope="module")
def built_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write(build_scene(), tmp_path_factory.mktemp("scene") / "quality_t000.owl")


def scene_files(built: Path) -> list[Path]:
    return [built, *EXAMPLE_SCENES]


# -- catalog and IRIs ----------------------------------------------------------------------


def _catalog(path: Path) -> dict[str, Path]:
    root = ET.parse(path).getroot()
    return {
        e.get("name", ""): (path.parent / e.get("uri", "")).resolve()
        for e in root.iter(CATALOG_NS + "uri")
    }


def _ontology_ids(path: Path) -> set[str]:
    g = Graph().parse(str(path), format="xml")
    ids = {str(o) for o in g.subjects(RDF.type, OWL.Ontology)}
    ids |= {
        str(v) for o in g.subjects(RDF.type, OWL.Ontology) for v in g.objects(o, OWL.versionIRI)
    }
    return ids


@pytest.mark.parametrize(
    "catalog", [catalog_path(), ontology_dir() / "alignments" / "catalog-v001.xml"]
)
def test_catalog_entries_name_the_ontology_in_their_file(catalog: Path) -> None:
    entries = _catalog(catalog)
    assert entries[vocab.ONTOLOGY_IRI] == tbox_path().resolve()
    version_iri = bundled().tbox.value(URIRef(vocab.ONTOLOGY_IRI), OWL.versionIRI)
    assert entries[str(version_iri)] == tbox_path().resolve()
    for name, file in entries.items():
        assert file.is_file(), f"{catalog}: {name} → missing {file}"
        assert name in _ontology_ids(file), f"{file} is neither {name} nor its version"


def test_every_example_folder_ships_a_catalog_that_reaches_the_tbox() -> None:
    folders = sorted({p.parent for p in EXAMPLE_SCENES})
    assert len(folders) >= 5
    version_iri = str(bundled().tbox.value(URIRef(vocab.ONTOLOGY_IRI), OWL.versionIRI))
    for folder in folders:
        entries = _catalog(folder / "catalog-v001.xml")
        assert entries[vocab.ONTOLOGY_IRI] == tbox_path().resolve(), folder
        assert entries[version_iri] == tbox_path().resolve(), folder


def test_every_import_is_in_the_catalog(built_scene: Path) -> None:
    entries = _catalog(catalog_path())
    for path in [tbox_path(), ALIGNMENT, *scene_files(built_scene)]:
        g = Graph().parse(str(path), format="xml")
        for imported in g.objects(None, OWL.imports):
            assert str(imported) in entries, f"{path} imports {imported}, not in the catalog"


def test_scenes_import_the_tbox(built_scene: Path) -> None:
    for path in scene_files(built_scene):
        g = Graph().parse(str(path), format="xml")
        assert URIRef(vocab.ONTOLOGY_IRI) in set(g.objects(None, OWL.imports)), path


# -- the violation checks ------------------------------------------------------------------


def _with_tbox(graph: Graph) -> Graph:
    merged = Graph()
    for triple in bundled().tbox:
        merged.add(triple)
    for triple in graph:
        merged.add(triple)
    return merged


def _rows(query: Path, graph: Graph) -> list[tuple[object, ...]]:
    return [tuple(row) for row in graph.query(query.read_text(encoding="utf-8"))]  # type: ignore[arg-type]


def test_there_are_violation_checks() -> None:
    assert len(check_queries()) >= 10
    for query in check_queries():
        assert query.read_text(encoding="utf-8").startswith("# "), f"{query.name}: no question"


@pytest.mark.parametrize("query", check_queries(), ids=lambda p: p.stem)
def test_checks_pass_on_the_tbox_and_every_scene(query: Path, built_scene: Path) -> None:
    assert _rows(query, bundled().tbox) == [], "TBox"
    for path in scene_files(built_scene):
        rows = _rows(query, _with_tbox(Graph().parse(str(path), format="xml")))
        assert rows == [], f"{path}: {rows[:5]}"


def _drop(s: URIRef, p: URIRef) -> Callable[[Graph], None]:
    return lambda g: g.remove((s, p, None))


def _add(*triples: tuple[URIRef, URIRef, object]) -> Callable[[Graph], None]:
    def mutate(g: Graph) -> None:
        for t in triples:
            g.add(t)  # type: ignore[arg-type]

    return mutate


def _inadmissible(g: Graph) -> None:
    a = URIRef(S + "chair1__openable")
    g.add((a, RDF.type, vocab.AN.Openable))
    g.add((a, RDFS.label, Literal("chair1 openable")))
    g.add((URIRef(S + "chair1"), vocab.hasAffordance, a))
    g.add((a, vocab.affordanceOf, URIRef(S + "chair1")))
    g.add((a, vocab.fulfilled, Literal(False)))


def _second_default(g: Graph) -> None:
    g.set((AN.paper, vocab.isDefaultProfile, Literal(True)))


BREAKAGES: dict[str, Callable[[Graph], None]] = {
    "term-without-label": _drop(URIRef(S + "robot"), RDFS.label),
    "term-without-definition": _add(
        (AN.Sofa, RDF.type, OWL.Class), (AN.Sofa, RDFS.label, Literal("sofa"))
    ),
    "object-without-type": _drop(URIRef(S + "door1"), RDF.type),
    "object-with-two-types": _add((URIRef(S + "door1"), RDF.type, AN.Chair)),
    "object-without-affordance-state": _drop(URIRef(S + "door1__openable"), vocab.fulfilled),
    "affordance-with-two-states": _add(
        (URIRef(S + "door1__openable"), vocab.fulfilled, Literal(True))
    ),
    "inadmissible-affordance": _inadmissible,
    "affordance-without-owner": _drop(URIRef(S + "door1__openable"), vocab.affordanceOf),
    "type-without-cost-rule": _add(
        (AN.Sofa, RDFS.subClassOf, vocab.SemanticObject),
        (AN.Sofa, vocab.admitsAffordance, AN.Movable),
    ),
    "cost-rule-incomplete": _drop(AN.paper_door, vocab.clearedCost),
    "default-profile": _second_default,
    "affordance-class-without-data": _drop(AN.Openable, vocab.verb),
    "admitted-affordance-without-axiom": _add((AN.Door, vocab.admitsAffordance, AN.Movable)),
    "admitted-affordance-without-only-axiom": _drop(AN.Chair, vocab.admitsAffordance),
    "profile-without-passability": _drop(AN.allAffordancesFulfilled, vocab.passabilityQuery),
    "rule-for-no-object-type": _add((AN.paper_door, vocab.appliesToType, AN.Bookshelf)),
}


def test_every_check_has_a_breakage() -> None:
    assert {q.stem.removesuffix("-violation") for q in check_queries()} == set(BREAKAGES)


@pytest.mark.parametrize("name", sorted(BREAKAGES))
def test_each_check_detects_its_violation(name: str) -> None:
    query = next(q for q in check_queries() if q.stem == f"{name}-violation")
    graph = _with_tbox(build_scene())
    assert _rows(query, graph) == []
    BREAKAGES[name](graph)
    assert _rows(query, graph), f"{name} did not notice the breakage"


# -- HermiT consistency (owlready2, fresh World) -------------------------------------------


@pytest.fixture
def local_onto_path() -> Iterator[None]:
    saved = list(owlready2.onto_path)
    owlready2.onto_path[:] = [str(ontology_dir())]
    try:
        yield
    finally:
        owlready2.onto_path[:] = saved


def _hermit(*paths: Path) -> owlready2.World:
    """Load ``paths`` (and their imports, from the ontology dir) into one fresh World and run
    HermiT once; raises OwlReadyInconsistentOntologyError if their union is inconsistent."""
    configure_owlready()
    world = owlready2.World()
    for path in paths:
        world.get_ontology(path.resolve().as_uri()).load()
    owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    return world


@pytest.mark.java
@pytest.mark.usefixtures("local_onto_path")
def test_hermit_finds_tbox_alignment_and_scenes_consistent(built_scene: Path) -> None:
    files = [tbox_path(), ALIGNMENT, *scene_files(built_scene)]
    try:
        world = _hermit(*files)  # one JVM for all; the scenes' individuals do not overlap
    except owlready2.OwlReadyInconsistentOntologyError:
        culprits = []
        for path in files:
            try:
                _hermit(path).close()
            except owlready2.OwlReadyInconsistentOntologyError:
                culprits.append(str(path))
        pytest.fail(f"HermiT: inconsistent: {culprits or 'only the union of the files'}")
    assert list(world.inconsistent_classes()) == []
    door = world[S + "door1"]
    assert str(AN.AffordsOpening) in {getattr(c, "iri", "") for c in door.INDIRECT_is_a}
    world.close()


@pytest.mark.java
@pytest.mark.usefixtures("local_onto_path")
@pytest.mark.parametrize(
    "breakage",
    [_inadmissible, _add((URIRef(S + "door1__openable"), vocab.fulfilled, Literal(True)))],
    ids=["chair-openable", "two-states"],
)
def test_hermit_detects_an_inconsistent_abox(
    breakage: Callable[[Graph], None], tmp_path: Path
) -> None:
    graph = build_scene()
    breakage(graph)
    with pytest.raises(owlready2.OwlReadyInconsistentOntologyError):
        _hermit(write(graph, tmp_path / "broken.owl")).close()


# -- OWL 2 DL profile (OWL API 3.4.3, one JVM) ---------------------------------------------


@pytest.mark.java
def test_owl2_dl_profile_and_no_punning(built_scene: Path, tmp_path: Path) -> None:
    try:
        java = java_with_compiler()
    except ReasonerError as error:
        pytest.skip(str(error))
    punned = build_scene()
    punned.add((vocab.fulfilled, RDF.type, OWL.ObjectProperty))
    bad = write(punned, tmp_path / "punned.owl")
    good = [tbox_path(), ALIGNMENT, *scene_files(built_scene)]
    command = [
        java, "-cp", str(owlapi_jar()), str(ROOT / "tools" / "OwlProfileChecker.java"),
        "--catalog", str(catalog_path()), *map(str, good), str(bad),
    ]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    lines = result.stdout.splitlines()
    assert result.returncode == 1, result.stdout + result.stderr
    for path in good:
        mine = [line for line in lines if line.startswith(f"{path}: ")]
        assert len(mine) == 1 and ": OK (" in mine[0], "\n".join(mine) or result.stderr
    assert f"{tbox_path()}: OK (" in result.stdout and " 9 SWRL rules" in result.stdout
    problems = [line for line in lines if line.startswith(f"{bad}: ")]
    assert any("punning" in line and "fulfilled" in line for line in problems), result.stdout


def _protege_check(paths: list[Path]) -> tuple[int, list[str]]:
    java = java_with_compiler()
    command = [java, "-cp", str(owlapi_jar()), str(ROOT / "tools" / "OwlProfileChecker.java"),
               "--protege", *map(str, paths)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=600, check=False)
    return result.returncode, result.stdout.splitlines()


@pytest.mark.java
def test_every_scene_and_written_file_opens_offline_as_protege_opens_it(
    written: dict[str, list[Path]], tmp_path: Path
) -> None:
    """OWL API loads each file from its own folder with only what that folder holds (its
    catalog, its ontology files): the TBox is imported, no triple is unparsed, OWL 2 DL."""
    try:
        java_with_compiler()
    except ReasonerError as error:
        pytest.skip(str(error))
    assert set(written) == set(KINDS) and all(written.values())
    # the control: the same scene alone in a folder without a catalog misses its import
    alone = tmp_path / "alone" / "scene.owl"
    alone.parent.mkdir()
    alone.write_bytes(EXAMPLE_SCENES[0].read_bytes())
    files = [*EXAMPLE_SCENES, *(p for paths in written.values() for p in paths)]
    status, lines = _protege_check([*files, alone])
    assert status == 1, "\n".join(lines)
    for path in files:
        mine = [line for line in lines if line.startswith(f"{path}: ")]
        assert len(mine) == 1 and ": OK (" in mine[0], "\n".join(mine) or "\n".join(lines[-5:])
        assert f"imports {vocab.ONTOLOGY_IRI})" in mine[0], mine[0]
        assert " 9 SWRL rules" in mine[0], mine[0]  # the TBox really came in
    assert any(line.startswith(f"{alone}: missing import: {vocab.ONTOLOGY_IRI}")
               for line in lines), lines


def test_every_written_kind_has_its_catalog(written: dict[str, list[Path]]) -> None:
    for kind, paths in written.items():
        entries = _catalog(paths[0].parent / "catalog-v001.xml")
        assert entries[vocab.ONTOLOGY_IRI] == tbox_path().resolve(), kind


# -- loading without a network -------------------------------------------------------------


@pytest.fixture
def no_network(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError("network access attempted during an offline test")

    monkeypatch.setattr(urllib.request, "urlopen", refuse)
    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


@pytest.mark.usefixtures("no_network", "local_onto_path")
def test_owlready2_loads_a_scene_and_its_tbox_import_offline(built_scene: Path) -> None:
    world = owlready2.World()
    scene = world.get_ontology(built_scene.resolve().as_uri()).load()
    assert [o.base_iri for o in scene.imported_ontologies] == [vocab.ONTOLOGY_IRI + "#"]
    cabinet = world[S + "cabinet1"]
    assert {c.name for c in cabinet.is_a} >= {"Cabinet"}
    assert len(cabinet.hasAffordance) == 2
    assert len(list(world.rules())) == 9  # the TBox's rules came in through the import
    world.close()


@pytest.mark.usefixtures("no_network")
def test_rdflib_parses_a_scene_and_the_tbox_offline(built_scene: Path) -> None:
    scene = Graph().parse(str(built_scene), format="xml")
    assert (URIRef(S + "door1"), RDF.type, AN.Door) in scene
    assert load(tbox_path()).vocabulary.types.keys() == bundled().vocabulary.types.keys()
    for path in EXAMPLE_SCENES:
        Graph().parse(str(path), format="xml")


def test_network_guard_works(no_network: None) -> None:
    with pytest.raises(OSError, match="network access attempted"):
        urllib.request.urlopen("https://w3id.org/affordnav/affordnav.owl")
