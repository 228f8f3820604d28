"""OWL scene files: the ABox layout, round trips, refusing bad files, atomic saving."""

from __future__ import annotations

import hashlib
import os
import shutil
import urllib.request
from pathlib import Path

import owlready2
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD

from affordnav.errors import OutputError, SceneError, ValidationFailed
from affordnav.knowledge import vocab
from affordnav.knowledge.base import bundled
from affordnav.scene import owl_io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.relations import relation_of
from affordnav.validation import load
from affordnav.writing.atomic import atomic_write_bytes

BAD = Path(__file__).resolve().parent / "data" / "bad_scenes"
VOCAB = bundled().vocabulary


def _scene(**changes: object) -> Scene:
    base = Scene(
        map=GridMap.from_rows(["######", "#....#", "#....#", "######"]),
        robot=Robot((1, 1), Heading.EAST),
        task=Task((1, 1), (4, 2), "bookshelf"),
        objects=(
            SceneObject("door_1", "door", ((3, 1),), {"openable": False}),
            SceneObject("chair_1", "chair", ((2, 2), (3, 2)), {"movable": True}, {"movable": 0.8}),
        ),
        timestep=3,
        name="demo",
    )
    return Scene(**{**base.__dict__, **changes})  # type: ignore[arg-type]


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# -- the ABox layout -----------------------------------------------------------------------


def test_graph_follows_the_abox_table() -> None:
    scene = _scene()
    g = owl_io.scene_to_graph(scene)
    onto = URIRef("https://w3id.org/affordnav/scene/demo/t003")
    ns = str(onto) + "#"
    assert (onto, RDF.type, OWL.Ontology) in g
    assert (onto, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)) in g
    s = URIRef(ns + "scene")
    assert g.value(s, vocab.timestep) == Literal(3, datatype=XSD.integer)
    assert g.value(URIRef(ns + "map"), vocab.occupancyRows) == Literal(
        "######\n#....#\n#....#\n######", datatype=XSD.string
    )
    door = URIRef(ns + "door_1")
    assert (door, RDF.type, URIRef(VOCAB.type_iri("door"))) in g
    assert g.value(door, vocab.objectId) == Literal("door_1", datatype=XSD.string)
    state = URIRef(ns + "door_1__openable")
    assert (state, RDF.type, URIRef(VOCAB.affordance_iri("openable"))) in g
    assert g.value(state, vocab.fulfilled) == Literal(False)
    assert g.value(state, vocab.affordanceOf) == door
    assert g.value(URIRef(ns + "chair_1__movable"), vocab.stateProbability).toPython() == 0.8
    landmark = g.value(URIRef(ns + "task"), vocab.goalLandmark)
    assert (landmark, RDF.type, URIRef(VOCAB.landmarks["bookshelf"])) in g
    cells = set(g.subjects(RDF.type, vocab.Cell))
    # robot/start (1,1), goal (4,2), door (3,1), chair (2,2) (3,2): one individual each
    assert {str(c)[len(ns) :] for c in cells} == {
        "cell_1_1",
        "cell_4_2",
        "cell_3_1",
        "cell_2_2",
        "cell_3_2",
    }
    individuals = {x for x in g.subjects(RDF.type, None) if x != onto}
    for x in individuals:
        assert (x, RDF.type, OWL.NamedIndividual) in g, x
        assert g.value(x, RDFS.label) is not None, x


def test_relations_are_computed_at_write_time_and_ignored_on_load() -> None:
    scene = _scene()
    g = owl_io.scene_to_graph(scene)
    ns = owl_io.scene_iri(scene) + "#"
    for obj in scene.objects:
        node = URIRef(ns + obj.id)
        rel = relation_of(obj, scene.robot, bundled().vocabulary.relations)
        assert g.value(node, vocab.hasDirection) == vocab.AN[rel.direction]
        assert g.value(node, vocab.hasDistance) == vocab.AN[rel.distance]
        assert g.value(node, vocab.distanceToRobot).toPython() == rel.distance_cells
    g.set((URIRef(ns + "door_1"), vocab.hasDirection, vocab.behind))  # a stale hand edit
    back = owl_io.graph_to_scene(g, "x.owl")
    assert back == scene
    assert (
        owl_io.scene_to_graph(back).value(URIRef(ns + "door_1"), vocab.hasDirection)
        == (vocab.AN[relation_of(scene.object("door_1"), scene.robot,
                                bundled().vocabulary.relations).direction])
    )


def test_a_parsed_abox_states_the_relations_as_computed(tmp_path: Path) -> None:
    """The rules and queries read an .owl input's graph as parsed; its objects' relations are
    restated as the model computes them (a stale hand edit, a missing statement), and a file
    affordnav wrote is left as it is."""
    scene = _scene()
    path = tmp_path / "s.owl"
    owl_io.save_scene(scene, path)
    assert load.load_input(path).abox.isomorphic(owl_io.scene_to_graph(scene))  # untouched
    g = owl_io.scene_to_graph(scene)
    ns = owl_io.scene_iri(scene) + "#"
    door, chair = URIRef(ns + "door_1"), URIRef(ns + "chair_1")
    fresh = {(s, p, o) for s, p, o in g if p in (vocab.hasDirection, vocab.hasDistance,
                                                   vocab.distanceToRobot)}
    g.set((door, vocab.hasDirection, vocab.behind))
    g.set((door, vocab.distanceToRobot, Literal(99.0)))
    g.remove((chair, vocab.hasDistance, None))
    assert owl_io.restate_relations(g, scene) == 2
    assert {(s, p, o) for s, p, o in g if p in (vocab.hasDirection, vocab.hasDistance,
                                                  vocab.distanceToRobot)} == fresh
    assert owl_io.restate_relations(g, scene) == 0


@pytest.mark.parametrize(
    "object_id",
    ['a "quoted" id', "with space", "<angle>", "robot", "cell_1_2", "a__b", "%41", "é/#?&"],
)
def test_odd_ids_are_percent_encoded_and_kept_exactly(object_id: str) -> None:
    scene = _scene(objects=(SceneObject(object_id, "chair", ((2, 2),), {"movable": False}),))
    g = owl_io.scene_to_graph(scene)
    (node,) = g.subjects(vocab.objectId, None)
    local = str(node).split("#", 1)[1]
    assert not set(local) & set(' "<>#?/&') and "__" not in local
    assert local not in {"robot", "scene", "map", "task", "goal_landmark", "cell_1_2"}
    assert str(g.value(node, vocab.objectId)) == object_id
    assert load.scene_from_owl_bytes(owl_io.scene_to_owl_bytes(scene)) == scene


def test_ids_xml_cannot_carry_are_refused() -> None:
    with pytest.raises(ValueError, match="XML cannot carry"):
        owl_io.scene_to_graph(_scene(objects=(SceneObject("bell\x07", "chair", ((2, 2),)),)))


def test_written_file_is_deterministic_and_readable(tmp_path: Path) -> None:
    a, b = tmp_path / "a.owl", tmp_path / "b.owl"
    owl_io.save_scene(_scene(), a)
    owl_io.save_scene(_scene(), b)
    assert a.read_bytes() == b.read_bytes()
    text = a.read_text(encoding="utf-8")
    assert '<owl:NamedIndividual rdf:about="#door_1">' in text
    assert text.index("#door_1") < text.index("#chair_1")


# -- round trips ---------------------------------------------------------------------------

TYPES = sorted(VOCAB.types)
ODD_TEXT = st.text(
    alphabet=st.characters(blacklist_categories=("Cs", "Cc")) | st.sampled_from('"<> _#%&'),
    min_size=1,
    max_size=12,
)


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    width = draw(st.integers(2, 9))
    height = draw(st.integers(2, 9))
    walls = draw(
        st.lists(
            st.lists(st.booleans(), min_size=width, max_size=width),
            min_size=height,
            max_size=height,
        )
    )
    grid = GridMap(walls)
    all_cells = [(x, y) for y in range(height) for x in range(width)]
    free = [c for c in all_cells if not grid.is_wall(c)] or [(0, 0)]
    if not free or grid.is_wall(free[0]):
        grid = GridMap.empty(width, height)
        free = all_cells
    robot = Robot(draw(st.sampled_from(free)), draw(st.sampled_from(list(Heading))))
    task = Task(
        draw(st.sampled_from(free)),
        draw(st.sampled_from(free)),
        draw(st.sampled_from(["bookshelf", "goal", "the <red> door"])),
    )
    ids = draw(st.lists(ODD_TEXT, max_size=5, unique=True))
    objects = []
    for object_id in ids:
        kind = draw(st.sampled_from(TYPES))
        cells = draw(st.lists(st.sampled_from(all_cells), min_size=1, max_size=4, unique=True))
        names = draw(st.lists(st.sampled_from(VOCAB.types[kind].affordances), unique=True))
        states = {a: draw(st.booleans()) for a in names}
        probs = {a: draw(st.floats(0, 1)) for a in names if draw(st.booleans())}
        objects.append(SceneObject(object_id, kind, tuple(cells), states, probs))
    return Scene(
        grid,
        robot,
        task,
        tuple(objects),
        draw(st.integers(0, 5000)),
        draw(st.sampled_from(["library", "a b", "x/y"])),
    )


@given(scenes())
@settings(max_examples=60, deadline=None)
def test_graph_round_trip(scene: Scene) -> None:
    data = owl_io.scene_to_owl_bytes(scene)
    assert owl_io.scene_from_owl_bytes(data) == scene


@given(scenes(), st.sampled_from(["SimpleMemory", "Memory"]))
@settings(max_examples=40, deadline=None)
def test_reading_through_the_subject_index_equals_reading_through_rdflib(
    scene: Scene, store: str
) -> None:
    """The scene reader's dictionary reads (graph_index.py) give what rdflib's own
    ``Graph.objects`` gives, objects in the same order, for either in-memory store."""
    from rdflib import Graph

    built = owl_io.scene_to_graph(scene)
    graph = Graph(store=store)
    for triple in built:
        graph.add(triple)
    fast = owl_io._Reader(graph, "scene.owl")
    slow = owl_io._Reader(graph, "scene.owl")
    assert fast._spo is not None
    slow._spo = None
    for s in set(graph.subjects()):
        for p in set(graph.predicates(s)):
            assert fast.objects(s, p) == slow.objects(s, p)
    assert fast.objects(URIRef("urn:absent"), RDF.type) == []
    assert owl_io.graph_to_scene(graph, "scene.owl") == scene


@given(scenes())
@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
def test_file_round_trip_with_validation(tmp_path: Path, scene: Scene) -> None:
    path = tmp_path / "scene.owl"
    owl_io.save_scene(scene, path)
    back = load.load(path)
    assert back == scene
    assert [o.id for o in back.objects] == [o.id for o in scene.objects]


def test_ros_map_is_resolved_relative_to_the_scene_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "scenes"
    folder.mkdir()
    for name in ("valid-rosmap.owl", "bad_scenes_map.yaml", "bad_scenes_map.pgm"):
        shutil.copy(BAD / name, folder / name)
    monkeypatch.chdir(tmp_path)  # elsewhere than the scene
    scene = owl_io.load_scene(folder / "valid-rosmap.owl")
    assert scene.map.ros_map == "bad_scenes_map.yaml"
    assert scene.map.rows() == ["######", "#....#", "#....#", "######"]


# -- bad files -----------------------------------------------------------------------------

SCENE_XML = (BAD / "valid.owl").read_bytes()
LOL = (
    b'<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
    + b"".join(
        b' <!ENTITY lol%d "%s">\n' % (i, (b"&lol%d;" % (i - 1) if i > 1 else b"&lol;") * 10)
        for i in range(1, 10)
    )
    + b']>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">&lol9;</rdf:RDF>\n'
)
XXE = (
    b'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n'
    + SCENE_XML.split(b"\n", 1)[1].replace(b"<rdfs:label>map", b"<rdfs:label>&xxe;map", 1)
)
BAD_FILES = {
    "empty": (b"", "the file is empty"),
    "whitespace": (b"  \n\t\n", "the file is empty"),
    "binary": (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not XML, so not an RDF/XML scene"),
    "turtle": (
        b"@prefix an: <https://w3id.org/affordnav/affordnav.owl#> .\n<urn:x> a an:Scene .\n",
        "holds Turtle, not RDF/XML",
    ),
    "turtle with an IRI first": (
        b"<urn:x> <urn:p> <urn:o> .\n",
        "holds Turtle, not RDF/XML",
    ),
    "json": (b'{"format": "affordnav-scene/1"}', "holds JSON, not RDF/XML"),
    "truncated": (SCENE_XML[: len(SCENE_XML) // 2], "the XML is truncated"),
    "malformed": (b"<rdf:RDF><a></b></rdf:RDF>", "malformed XML"),
    "not a scene": (
        b'<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
        b'<rdf:Description rdf:about="urn:x"/></rdf:RDF>',
        "not an affordnav scene: no individual of class an:Scene",
    ),
    "no tbox import": (
        SCENE_XML.replace(b"<owl:imports", b"<owl:priorVersion"),
        "does not import the affordnav TBox",
    ),
    "billion laughs": (LOL, "refers to other entities"),
    "xxe": (XXE, "external entity &xxe;"),
    "external dtd": (
        b'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF SYSTEM "http://example.org/evil.dtd">\n'
        + SCENE_XML.split(b"\n", 1)[1],
        "loads an external DTD",
    ),
    "parameter entity": (
        b'<?xml version="1.0"?>\n<!DOCTYPE rdf:RDF [<!ENTITY % p "x">]>\n'
        + SCENE_XML.split(b"\n", 1)[1],
        "parameter entity %p",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_file_gives_one_line_scene_error(tmp_path: Path, case: str) -> None:
    data, reason = BAD_FILES[case]
    path = tmp_path / "scene_t003.owl"
    path.write_bytes(data)
    before = _digest(path)
    with pytest.raises(SceneError) as info:
        owl_io.load_scene(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    assert reason in message
    assert _digest(path) == before


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="no such file"):
        owl_io.load_scene(tmp_path / "nope.owl")
    with pytest.raises(SceneError, match="is a directory"):
        owl_io.load_scene(tmp_path)


def test_protege_style_namespace_entities_are_accepted() -> None:
    data = SCENE_XML.replace(
        b'<?xml version="1.0" encoding="utf-8"?>\n',
        b'<?xml version="1.0" encoding="utf-8"?>\n<!DOCTYPE rdf:RDF [\n'
        b'    <!ENTITY xsd "http://www.w3.org/2001/XMLSchema#" >\n]>\n',
    ).replace(b'rdf:datatype="http://www.w3.org/2001/XMLSchema#', b'rdf:datatype="&xsd;')
    assert b"&xsd;integer" in data
    assert owl_io.scene_from_owl_bytes(data) == owl_io.scene_from_owl_bytes(SCENE_XML)


def test_nothing_is_fetched(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("tried to open a URL")

    monkeypatch.setattr(urllib.request, "urlopen", refuse)
    monkeypatch.setattr(urllib.request.OpenerDirector, "open", refuse)
    assert owl_io.load_scene(BAD / "valid.owl").name == "bad"


def test_loading_leaves_input_files_and_owlready_untouched() -> None:
    world = owlready2.default_world
    ontologies = set(world.ontologies)
    individuals = len(list(world.individuals()))
    for path in sorted(BAD.glob("*.owl")):
        before = _digest(path)
        try:
            load.load(path)
        except ValidationFailed:
            pass
        assert _digest(path) == before, path.name
    assert set(world.ontologies) == ontologies
    assert len(list(world.individuals())) == individuals


def test_validation_failure_lists_every_violation() -> None:
    with pytest.raises(ValidationFailed) as info:
        load.load(BAD / "several_violations.owl")
    assert len(info.value.messages) == 4


def test_validate_false_skips_the_shapes() -> None:
    scene = owl_io.load_scene(BAD / "AdmittedAffordanceShape.owl")
    assert scene.object("chair_1").affordances == {"movable": True, "openable": False}


def test_unvalidated_broken_scene_still_gives_a_scene_error() -> None:
    with pytest.raises(SceneError, match="needs exactly one an:atCell"):
        owl_io.load_scene(BAD / "RobotCellShape.owl")


# -- atomic saving -------------------------------------------------------------------------


def test_save_failure_leaves_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "scene.owl"
    owl_io.save_scene(_scene(), path)
    before = _digest(path)

    def broken(*args: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OutputError, match="No space left"):
        owl_io.save_scene(_scene(timestep=4), path)
    assert _digest(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["catalog-v001.xml", "scene.owl"]


def test_failed_write_of_a_new_file_leaves_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(fd: int) -> None:
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "fsync", broken)
    with pytest.raises(OutputError):
        owl_io.save_scene(_scene(), tmp_path / "new.owl")
    assert list(tmp_path.iterdir()) == []


def test_output_may_not_be_an_input(tmp_path: Path) -> None:
    path = tmp_path / "scene.owl"
    path.write_bytes(SCENE_XML)
    with pytest.raises(OutputError, match="output is the input"):
        atomic_write_bytes(tmp_path / "." / "scene.owl", b"x", inputs=[path])
    assert path.read_bytes() == SCENE_XML


def test_save_into_a_missing_directory_is_an_output_error(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="does not exist"):
        owl_io.save_scene(_scene(), tmp_path / "missing" / "scene.owl")


def test_not_xml_char_is_the_complement_of_the_xml_char_production() -> None:
    """Every code point: the regex flags exactly what XML 1.0's Char production excludes
    (#x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-#x10FFFF])."""

    def is_xml_char(cp: int) -> bool:
        return (cp in (0x9, 0xA, 0xD) or 0x20 <= cp <= 0xD7FF or 0xE000 <= cp <= 0xFFFD
                or 0x10000 <= cp <= 0x10FFFF)

    every = "".join(map(chr, range(0x110000)))
    flagged = {m.start() for m in owl_io._NOT_XML_CHAR.finditer(every)}
    assert flagged == {cp for cp in range(0x110000) if not is_xml_char(cp)}


_TERMS = st.sampled_from([URIRef(f"urn:t:{i}") for i in range(6)]
                         + [Literal(1), Literal("a"), Literal("a", lang="en")])


@given(st.lists(st.tuples(_TERMS, _TERMS, _TERMS), max_size=40),
       st.sampled_from(["SimpleMemory", "Memory"]))
@settings(max_examples=100, deadline=None)
def test_filling_a_graph_directly_equals_adding_through_rdflib(
    triples: list[tuple[URIRef, URIRef, URIRef]], store: str
) -> None:
    """graph_index.fill leaves a graph exactly as rdflib's own add does: the same statements
    and, for SimpleMemory, the same three indexes in the same order."""
    from rdflib import Graph

    from affordnav.graph_index import fill

    triples = [(s, p, o) for s, p, o in triples if isinstance(p, URIRef) and not
               isinstance(s, Literal)]
    ours, theirs = Graph(store=store), Graph(store=store)
    fill(ours, triples)
    for t in triples:
        theirs.add(t)
    assert list(ours) == list(theirs)
    if store == "SimpleMemory":
        for name in ("spo", "pos", "osp"):
            a = getattr(ours.store, f"_SimpleMemory__{name}")
            b = getattr(theirs.store, f"_SimpleMemory__{name}")
            assert [(k, [(k2, list(v2)) for k2, v2 in v.items()]) for k, v in a.items()] == \
                [(k, [(k2, list(v2)) for k2, v2 in v.items()]) for k, v in b.items()]


_PATTERN_TERMS = st.one_of(st.none(), _TERMS)


@given(st.lists(st.tuples(st.sampled_from(["add", "remove", "ask"]), _PATTERN_TERMS,
                          _PATTERN_TERMS, _PATTERN_TERMS), max_size=40))
@settings(max_examples=200, deadline=None)
def test_a_lazily_indexed_graph_answers_as_simple_memory(
    steps: list[tuple[str, URIRef | None, URIRef | None, URIRef | None]],
) -> None:
    """graph_index.LazyIndexMemory (the ABox writer's and graph_of's store) gives every
    triple pattern the statements rdflib's SimpleMemory gives, through any mix of adds,
    removes and lookups, before and after its predicate and object indexes are built;
    subjects_with gives what Graph.subjects gives, and statements_by_predicate every
    statement once, also after a change."""
    from rdflib import Graph

    from affordnav.graph_index import (
        LazyIndexMemory,
        fill,
        predicate_index,
        statements_by_predicate,
        subjects_with,
    )

    lazy, plain = Graph(store=LazyIndexMemory()), Graph(store="SimpleMemory")
    for action, s, p, o in steps:
        if action == "add":
            if s is None or p is None or o is None or isinstance(s, Literal) \
                    or not isinstance(p, URIRef):
                continue
            fill(lazy, [(s, p, o)])
            plain.add((s, p, o))
        elif action == "remove":
            lazy.remove((s, p, o))
            plain.remove((s, p, o))
        else:
            assert set(lazy.triples((s, p, o))) == set(plain.triples((s, p, o)))
            if p is not None and o is not None:
                assert set(subjects_with(lazy, p, o)) == set(plain.subjects(p, o))
        assert set(lazy) == set(plain)
        store = lazy.store
        assert isinstance(store, LazyIndexMemory)
        assert (predicate_index(lazy) is None) == (not store.indexed)
        groups = statements_by_predicate(lazy)
        if groups is not None:
            listed = [(s.n3(), p, o.n3()) for p, pairs in groups.items()
                      for s, objects in pairs for o in objects]
            assert sorted(listed) == sorted((s.n3(), str(p), o.n3()) for s, p, o in plain)
    for _s, p, o in set(plain):
        assert set(lazy.triples((None, p, o))) == set(plain.triples((None, p, o)))
        assert set(lazy.triples((None, None, o))) == set(plain.triples((None, None, o)))


def test_an_explain_reads_its_abox_without_building_the_other_indexes() -> None:
    """The ABox an explain builds is read by subject only: its predicate and object indexes
    (two thirds of filling it) are never built."""
    from affordnav.explanation.explainer import reason, resolve_profile
    from affordnav.graph_index import LazyIndexMemory
    from affordnav.scene.io import read

    scene = read(Path(__file__).parents[1] / "examples" / "library" / "scene_t000.json")
    reasoned = reason(scene, resolve_profile(None))
    store = reasoned.abox.store
    assert isinstance(store, LazyIndexMemory) and not store.indexed
