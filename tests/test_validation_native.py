"""The generic engine agrees with pyshacl: same conforms, same results, same messages.

Reference: ``validate(..., engine="pyshacl")`` (pyshacl for the core shapes, the free SPARQL
shapes once per scene through rdflib; ``tests/test_validation.py`` ties that to plain
per-node pyshacl, and the fixtures are also compared with plain pyshacl here). Inputs: every
bad-scene fixture, every example scene, and hypothesis-generated graphs — a random valid
scene through ``scene_to_graph`` and then random mutations of its triples.
"""

from __future__ import annotations

import pickle
import random
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pyoxigraph as ox
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, XSD
from rdflib.term import Node

from affordnav.graph_index import subject_index
from affordnav.knowledge import vocab
from affordnav.knowledge.base import bundled
from affordnav.knowledge.shapes import shapes_graph
from affordnav.scene import owl_io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.validation.data import Converter, OxigraphSource, RdflibSource
from affordnav.validation.program import ShapesError, compile_shapes
from affordnav.validation.shacl import ValidationResult, bundled_program, validate
from tracked import tracked

ROOT = Path(__file__).resolve().parent.parent
BAD = ROOT / "tests" / "data" / "bad_scenes"
EXAMPLES = (tracked(ROOT / "examples", "*.owl", recursive=True)
            + tracked(ROOT / "examples", "*.json", recursive=True))
AN = vocab.AN


def _results(result: ValidationResult) -> Counter[tuple[str, ...]]:
    """Every top-level result as (focus, shape, component, severity, value, message, path)."""
    g = result.report_graph
    out: Counter[tuple[str, ...]] = Counter()
    for r in g.objects(None, SH.result):
        messages = sorted(str(m) for m in g.objects(r, SH.resultMessage))
        path = g.value(r, SH.resultPath)
        out[tuple(
            str(g.value(r, p))
            for p in (SH.focusNode, SH.sourceShape, SH.sourceConstraintComponent,
                      SH.resultSeverity, SH.value)
        ) + ("|".join(messages), str(path) if isinstance(path, URIRef) else str(path is None))] += 1
    return out


def assert_agree(data: Graph | Path, source: str = "s.owl", *, bulk: bool = True,
                 **kwargs: object) -> ValidationResult:
    reference = validate(data, source=source, engine="pyshacl", bulk_sparql=bulk,  # type: ignore[arg-type]
                         **kwargs)
    native = validate(data, source=source, engine="native", **kwargs)  # type: ignore[arg-type]
    assert native.messages == reference.messages
    assert native.conforms == reference.conforms
    assert _results(native) == _results(reference)
    return reference


# -- fixed inputs --------------------------------------------------------------------------


@pytest.mark.parametrize("path", sorted(BAD.glob("*.owl")), ids=lambda p: p.stem)
def test_every_bad_scene_fixture(path: Path) -> None:
    result = assert_agree(path, path.name)
    if path.stem.startswith("valid"):
        assert result.conforms or "rosmap" in path.stem
    else:
        assert not result.conforms


@pytest.mark.parametrize("path", sorted(BAD.glob("*.owl")), ids=lambda p: p.stem)
def test_every_bad_scene_fixture_against_plain_pyshacl(path: Path) -> None:
    """pyshacl unaided (every SPARQL shape per focus node, in pyshacl itself)."""
    assert_agree(path, path.name, bulk=False)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_example_scene(path: Path) -> None:
    assert assert_agree(path, path.name).conforms


def test_focus_nodes_restrict_both_engines_alike() -> None:
    ns = "https://w3id.org/affordnav/scene/bad/t000#"
    for focus in (["chair_1"], ["robot"], ["door_1", "map"], ["scene", "cell_1_1"]):
        nodes = [URIRef(ns + f) for f in focus]
        assert_agree(BAD / "several_violations.owl", focus_nodes=nodes)
        assert_agree(BAD / "ObjectIdUniqueShape.owl", focus_nodes=nodes)
        assert_agree(BAD / "MapGridShape.owl", focus_nodes=nodes)


def test_the_bundled_shapes_compile_to_one_program_shape_each() -> None:
    program = bundled_program()
    iris = {s for s in shapes_graph().subjects(SH.name, None)}
    assert set(program.top) == iris and len(iris) == 30
    sparql = {n for n in program.top if any(
        type(c).__name__ == "SparqlComponent" for c in program.shapes[n].components)}
    assert len(sparql) == 11


def test_the_program_is_picklable_and_gives_the_same_findings() -> None:
    program = compile_shapes(shapes_graph(), bundled().tbox)
    again = pickle.loads(pickle.dumps(program))
    graph = Graph().parse(BAD / "several_violations.owl", format="xml")
    first = program.validate(graph)
    assert len(first) == 4
    assert sorted(map(repr, again.validate(graph))) == sorted(map(repr, first))
    assert sorted(map(repr, compile_shapes(shapes_graph(), bundled().tbox).validate(graph))) == \
        sorted(map(repr, first))


def test_a_pyoxigraph_store_validates_like_the_rdflib_graph() -> None:
    program = bundled_program()
    for name in ("several_violations.owl", "ObjectIdUniqueShape.owl", "valid.owl",
                 "AdmittedAffordanceShape.owl", "MapGridShape.owl"):
        graph = Graph().parse(BAD / name, format="xml")
        store = ox.Store()
        store.load((BAD / name).read_bytes(), format=ox.RdfFormat.RDF_XML)
        before = len(store)
        from_graph = program.validate(graph)
        from_store = program.validate(store)
        key = lambda f: (str(f.focus), str(f.shape), str(f.component), str(f.value),  # noqa: E731
                         sorted(map(str, f.messages)))
        assert sorted(map(key, from_store)) == sorted(map(key, from_graph)), name
        # the store keeps the scene in its default graph; the ontology went to a named graph
        assert len(list(store.quads_for_pattern(None, None, None, ox.DefaultGraph()))) == before
        assert not list(store.quads_for_pattern(
            None, None, None, ox.NamedNode("urn:x-affordnav:focus")))


def test_store_index_and_triples_api_agree() -> None:
    graph = owl_io.scene_to_graph(owl_io.load_scene(BAD / "valid.owl"))
    assert subject_index(graph) is not None  # the fast path is taken for a plain Graph
    predicates = [RDF.type, AN.occupiesCell, AN.fulfilled, AN.width]
    fast = RdflibSource(graph).index(predicates)
    slow: dict[Node, dict[Node, set[Node]]] = {p: {} for p in predicates}
    for p in predicates:
        for s, _p, o in graph.triples((None, p, None)):
            slow[p].setdefault(s, set()).add(o)
    assert {p: {s: set(v) for s, v in t.items()} for p, t in fast.items()} == slow


def test_an_ill_typed_literal_equal_to_a_well_typed_one_is_still_ill_typed() -> None:
    """``"yes"^^xsd:boolean`` reads as ``"false"``; pyshacl sees the object as stored."""
    graph = owl_io.scene_to_graph(owl_io.load_scene(BAD / "valid.owl"))
    ns = "https://w3id.org/affordnav/scene/bad/t000#"
    graph.set((URIRef(ns + "chair_1__movable"), AN.fulfilled, Literal(False)))
    graph.set((URIRef(ns + "door_1__openable"), AN.fulfilled, Literal("yes", datatype=XSD.boolean)))
    result = assert_agree(graph)
    assert len(result.messages) == 1 and "door_1 openable" in result.messages[0]


def test_a_graph_sharing_its_store_is_read_through_the_api() -> None:
    from rdflib import Dataset

    ds = Dataset()
    g = ds.graph(URIRef("urn:g1"))
    ds.graph(URIRef("urn:g2")).add((URIRef("urn:x"), RDF.type, AN.Robot))
    g.add((URIRef("urn:y"), RDF.type, AN.Door))
    assert subject_index(g) is None
    assert RdflibSource(g).index([RDF.type]) == {RDF.type: {URIRef("urn:y"): [AN.Door]}}


def test_an_aggregate_of_graphs_is_read_through_the_api() -> None:
    """A ``ReadOnlyGraphAggregate`` has an empty store of its own (the stream explainer's
    views are such aggregates): its statements come from its parts."""
    from rdflib.graph import ReadOnlyGraphAggregate

    a, b = Graph(store="SimpleMemory"), Graph()
    a.add((URIRef("urn:y"), RDF.type, AN.Door))
    b.add((URIRef("urn:x"), RDF.type, AN.Robot))
    view = ReadOnlyGraphAggregate([a, b])
    assert subject_index(view) is None
    assert RdflibSource(view).index([RDF.type]) == {
        RDF.type: {URIRef("urn:y"): [AN.Door], URIRef("urn:x"): [AN.Robot]}}
    store = ox.Store()
    RdflibSource(view).load_into(store, Converter(), None)
    assert len(store) == 2


_LOAD_TERMS = st.sampled_from(
    [URIRef(f"urn:t:{i}") for i in range(5)] + [BNode("b1"), BNode("b2")]
    + [Literal(1), Literal("a"), Literal("a", datatype=XSD.string), Literal("a", lang="en")])


@given(st.lists(st.tuples(_LOAD_TERMS, _LOAD_TERMS, _LOAD_TERMS), max_size=30),
       st.sets(st.sampled_from([URIRef(f"urn:t:{i}") for i in range(5)])),
       st.sampled_from(["SimpleMemory", "Memory"]))
@settings(max_examples=150, deadline=None)
def test_loading_a_few_predicates_reads_the_same_statements_every_way(
    triples: list[tuple[Node, Node, Node]], predicates: set[URIRef], kind: str
) -> None:
    """``load_into`` with predicates walks the predicate index; without, the subject index;
    through an aggregate, rdflib's triples. The store gets the same statements each way."""
    from rdflib.graph import ReadOnlyGraphAggregate

    graph = Graph(store=kind)
    for s, p, o in triples:
        if isinstance(p, URIRef) and not isinstance(s, Literal):
            graph.add((s, p, o))

    def loaded(source: Graph, wanted: set[URIRef] | None) -> set[ox.Quad]:
        store = ox.Store()
        RdflibSource(source).load_into(store, Converter(keep_blank_ids=True), wanted)
        return set(store)

    everything = loaded(graph, None)
    few = loaded(graph, predicates)
    assert few == {q for q in everything if URIRef(q.predicate.value) in predicates}
    assert few == loaded(ReadOnlyGraphAggregate([graph]), predicates)


def test_a_store_source_reads_the_default_graph_only() -> None:
    store = ox.Store()
    a = ox.NamedNode(str(RDF.type))
    store.add(ox.Quad(ox.NamedNode("urn:y"), a, ox.NamedNode(str(AN.Door))))
    robot = ox.NamedNode(str(AN.Robot))
    store.add(ox.Quad(ox.NamedNode("urn:x"), a, robot, ox.NamedNode("urn:g2")))
    assert OxigraphSource(store).index([RDF.type]) == {RDF.type: {URIRef("urn:y"): [AN.Door]}}


# -- random scenes and mutations -----------------------------------------------------------

TYPES = sorted(bundled().vocabulary.types)


def random_scene(rnd: random.Random) -> Scene:
    """A valid scene: free robot, start and goal cells; objects of random types and states."""
    width, height = rnd.randint(2, 7), rnd.randint(1, 5)
    rows = [
        "".join("#" if rnd.random() < 0.25 else "." for _ in range(width)) for _ in range(height)
    ]
    free = [(x, y) for y in range(height) for x in range(width) if rows[y][x] == "."]
    if not free:
        rows[0] = "." + rows[0][1:]
        free = [(0, 0)]
    voc = bundled().vocabulary
    objects = []
    for i in range(rnd.randint(0, 4)):
        kind = rnd.choice(TYPES)
        cells = tuple(
            {(rnd.randrange(width), rnd.randrange(height)) for _ in range(rnd.randint(1, 2))}
        )
        states = {a: rnd.random() < 0.5 for a in voc.types[kind].affordances}
        probabilities = {a: round(rnd.random(), 2) for a in states if rnd.random() < 0.3}
        objects.append(SceneObject(f"{kind}_{i}", kind, cells, states, probabilities))
    return Scene(
        map=GridMap.from_rows(rows),
        robot=Robot(rnd.choice(free), rnd.choice(list(Heading))),
        task=Task(rnd.choice(free), rnd.choice(free), rnd.choice(["bookshelf", "kitchen"])),
        objects=tuple(objects),
        timestep=rnd.randint(0, 20),
        name="rand",
    )


Mutation = Callable[[Graph, random.Random], None]


def _of_type(g: Graph, cls: URIRef) -> list[Node]:
    return sorted(set(g.subjects(RDF.type, cls)), key=str)


def _objects(g: Graph) -> list[Node]:
    """The scene's objects that can be a subject (``m_retarget`` may point an:hasObject at a
    literal; a statement about it would not be RDF)."""
    return sorted({o for o in g.objects(None, AN.hasObject) if not isinstance(o, Literal)},
                  key=str)


def _affordances(g: Graph) -> list[Node]:
    return sorted({o for o in g.objects(None, AN.hasAffordance) if not isinstance(o, Literal)},
                  key=str)


def _scene_node(g: Graph) -> URIRef:
    """``#scene`` of the graph (found through owl:imports, which no mutation removes)."""
    onto = next(iter(g.subjects(OWL.imports, None)))
    return URIRef(f"{onto}#scene")


def _pick(rnd: random.Random, items: list[Node]) -> Node | None:
    return rnd.choice(items) if items else None


def _cell(g: Graph, rnd: random.Random, x: object, y: object) -> URIRef:
    node = URIRef(f"https://w3id.org/affordnav/scene/rand/extra#cell_{rnd.randrange(10**6)}")
    g.add((node, RDF.type, OWL.NamedIndividual))
    g.add((node, RDF.type, vocab.Cell))
    g.add((node, RDFS.label, Literal(f"cell {x} {y}")))
    for p, v in ((AN.column, x), (AN.row, y)):
        g.add((node, p, v if isinstance(v, Literal) else Literal(v, datatype=XSD.integer)))
    return node


def _map_size(g: Graph) -> tuple[int, int]:
    """The map's width and height as written, or (5, 5) once a mutation broke them."""
    size = []
    for maps in (_of_type(g, vocab.GridMap),):
        for p in (AN.width, AN.height):
            value = g.value(maps[0], p) if maps else None
            ok = isinstance(value, Literal) and isinstance(value.value, int)
            size.append(int(value.value) if ok else 5)  # type: ignore[union-attr]
    return size[0], size[1]


ODD_INTEGERS = [
    Literal("2.5", datatype=XSD.decimal),
    Literal("2", datatype=XSD.string),
    Literal("2"),
    Literal(2.0),
    Literal(True),
    Literal(-1),
    Literal(0),
    Literal(10**12),
]
#: map sizes: no huge number (a width of 10**12 makes Python's re refuse the MapGridShape
#: regex with OverflowError inside rdflib; see test_a_huge_width_does_not_crash_native)
ODD_SIZES = ODD_INTEGERS[:-1]
ODD_STATES = [
    Literal("yes", datatype=XSD.boolean),
    Literal(1),
    Literal("true"),
    Literal(0.5),
    URIRef("urn:x#true"),
    Literal("false", datatype=XSD.string),
]
ODD_PROBABILITIES = [
    Literal(1.5),
    Literal(-0.1),
    Literal(float("nan")),
    Literal(float("inf")),
    Literal("0.5", datatype=XSD.decimal),
    Literal("high", datatype=XSD.double),
    Literal("0.5"),
    Literal(1),
    Literal(True),
    Literal(0.0),
    Literal(1.0),
]
ODD_NAMES = [Literal(""), Literal(7), Literal("x", lang="en"), URIRef("urn:x#id"), Literal("dup")]


def m_remove_type(g: Graph, rnd: random.Random) -> None:
    triples = [t for t in g.triples((None, RDF.type, None)) if t[2] != OWL.NamedIndividual]
    if triples:
        g.remove(rnd.choice(triples))


def m_second_type(g: Graph, rnd: random.Random) -> None:
    node = _pick(rnd, _objects(g) + _affordances(g) + _of_type(g, vocab.Cell))
    cls = rnd.choice(
        [
            AN.Door,
            AN.Chair,
            AN.Cart,
            AN.Person,
            AN.Cabinet,
            AN.SemanticObject,
            AN.Landmark,
            AN.PassableObject,
            AN.Openable,
            AN.Movable,
            AN.CanStepAside,
            AN.Affordance,
            AN.Robot,
            AN.GridMap,
            AN.Cell,
            AN.NavigationTask,
        ]
    )
    if node is not None:
        g.add((node, RDF.type, cls))


def m_undeclared_class(g: Graph, rnd: random.Random) -> None:
    """An object typed with a class in the TBox's namespace that nothing declares (renamed
    in the TBox, or misspelt), beside or instead of its type."""
    obj = _pick(rnd, _objects(g))
    if obj is None:
        return
    if rnd.random() < 0.5:
        g.remove((obj, RDF.type, None))
        g.add((obj, RDF.type, OWL.NamedIndividual))
    g.add((obj, RDF.type, rnd.choice([AN.Chiar, AN.OfficeChair, AN.door])))


def m_inadmissible_affordance(g: Graph, rnd: random.Random) -> None:
    obj = _pick(rnd, _objects(g))
    if obj is None:
        return
    cls = rnd.choice([AN.Openable, AN.Movable, AN.CanStepAside])
    a = URIRef(f"{obj}__extra{rnd.randrange(1000)}")
    g.add((obj, AN.hasAffordance, a))
    if rnd.random() < 0.8:
        g.add((a, RDF.type, cls))
    if rnd.random() < 0.8:
        g.add((a, AN.affordanceOf, obj))
    if rnd.random() < 0.8:
        g.add((a, AN.fulfilled, Literal(rnd.random() < 0.5)))


def m_state(g: Graph, rnd: random.Random) -> None:
    a = _pick(rnd, _affordances(g))
    if a is None:
        return
    choice = rnd.randrange(3)
    if choice == 0:
        g.remove((a, AN.fulfilled, None))
    elif choice == 1:
        g.add((a, AN.fulfilled, Literal(rnd.random() < 0.5)))
        g.add((a, AN.fulfilled, Literal(rnd.random() < 0.5)))
    else:
        g.set((a, AN.fulfilled, rnd.choice(ODD_STATES)))


def m_probability(g: Graph, rnd: random.Random) -> None:
    a = _pick(rnd, _affordances(g))
    if a is None:
        return
    if rnd.random() < 0.3:
        g.add((a, AN.stateProbability, rnd.choice(ODD_PROBABILITIES)))
    else:
        g.set((a, AN.stateProbability, rnd.choice(ODD_PROBABILITIES)))


def m_cell_outside(g: Graph, rnd: random.Random) -> None:
    obj = _pick(rnd, _objects(g) + _of_type(g, vocab.Landmark))
    if obj is None:
        return
    w, h = _map_size(g)
    x, y = rnd.choice([(-1, 0), (w, 0), (0, h), (w + 3, -2), (0, -1)])
    g.add((obj, AN.occupiesCell, _cell(g, rnd, x, y)))


def m_coordinate(g: Graph, rnd: random.Random) -> None:
    cell = _pick(rnd, _of_type(g, vocab.Cell))
    if cell is None:
        return
    prop = rnd.choice([AN.column, AN.row])
    choice = rnd.randrange(3)
    if choice == 0:
        g.remove((cell, prop, None))
    elif choice == 1:
        g.add((cell, prop, rnd.choice(ODD_INTEGERS)))
    else:
        g.set((cell, prop, rnd.choice(ODD_INTEGERS)))


def m_placement(g: Graph, rnd: random.Random) -> None:
    prop = rnd.choice([AN.atCell, AN.startCell, AN.goalCell])
    node = _pick(rnd, _of_type(g, vocab.Robot if prop == AN.atCell else vocab.NavigationTask))
    if node is None:
        return
    w, h = _map_size(g)
    maps = _of_type(g, vocab.GridMap)
    rows = str(g.value(maps[0], AN.occupancyRows) or "") if maps else ""
    walls = [(x, y) for y, r in enumerate(rows.split("\n")) for x, c in enumerate(r) if c == "#"]
    options = [(-1, 0), (w, h - 1), (0, h)] + walls
    x, y = rnd.choice(options)
    if rnd.random() < 0.7:
        g.remove((node, prop, None))
    g.add((node, prop, _cell(g, rnd, x, y)))


def m_robots(g: Graph, rnd: random.Random) -> None:
    scene = _scene_node(g)
    if rnd.random() < 0.4:
        g.remove((scene, AN.hasRobot, None))
        return
    robot = URIRef(f"{scene}_robot{rnd.randrange(100)}")
    g.add((robot, RDF.type, rnd.choice([vocab.Robot, OWL.NamedIndividual])))
    g.add((robot, RDFS.label, Literal("robot 2")))
    cell = _pick(rnd, _of_type(g, vocab.Cell))
    if rnd.random() < 0.6 and cell is not None:
        g.add((robot, AN.atCell, cell))
        g.add((robot, AN.heading, Literal("east", datatype=XSD.string)))
    if rnd.random() < 0.6:
        g.add((scene, AN.hasRobot, robot))


def m_task(g: Graph, rnd: random.Random) -> None:
    scene = _scene_node(g)
    task = _pick(rnd, _of_type(g, vocab.NavigationTask))
    choice = rnd.randrange(4)
    if choice == 0:
        g.remove((scene, AN.hasTask, None))
    elif choice == 1 and task is not None:
        g.remove((task, rnd.choice([AN.goalLabel, AN.startCell, AN.goalCell]), None))
    elif choice == 2 and task is not None:
        g.set((task, AN.goalLabel, rnd.choice([Literal(3), Literal("shelf"), URIRef("urn:x#l")])))
    else:
        other = URIRef(f"{scene}_task2")
        g.add((other, RDF.type, vocab.NavigationTask))
        g.add((scene, AN.hasTask, other))


def m_timestep(g: Graph, rnd: random.Random) -> None:
    scene = _scene_node(g)
    value = rnd.choice(
        [
            Literal(-1),
            Literal("1.5", datatype=XSD.decimal),
            Literal("3"),
            Literal("x", datatype=XSD.integer),
            Literal(2),
            None,
        ]
    )
    if value is None:
        g.remove((scene, AN.timestep, None))
    elif rnd.random() < 0.3:
        g.add((scene, AN.timestep, value))
    else:
        g.set((scene, AN.timestep, value))


def m_map(g: Graph, rnd: random.Random) -> None:
    maps = _of_type(g, vocab.GridMap)
    if not maps:
        return
    m = maps[0]
    w, h = _map_size(g)
    choice = rnd.randrange(8)
    if choice == 0:
        g.set((m, AN.width, Literal(w + rnd.choice([-1, 1]))))
    elif choice == 1:
        g.set((m, AN.height, Literal(h + rnd.choice([-1, 1]))))
    elif choice == 2:
        g.set((m, rnd.choice([AN.width, AN.height]), rnd.choice(ODD_SIZES)))
    elif choice == 3:
        g.add((m, rnd.choice([AN.width, AN.height]), Literal(rnd.randint(1, 9))))
    elif choice == 4:
        g.remove((m, AN.occupancyRows, None))
    elif choice == 5:
        g.add((m, AN.rosMap, Literal("missing.yaml", datatype=XSD.string)))
    elif choice == 6:
        rows = str(g.value(m, AN.occupancyRows) or ".")
        i = rnd.randrange(len(rows))
        g.set((m, AN.occupancyRows, Literal(rows[:i] + rnd.choice("#.x\n") + rows[i + 1 :])))
    else:
        rows = str(g.value(m, AN.occupancyRows) or "")
        g.set((m, AN.occupancyRows, Literal(rows + rnd.choice(["\n", "", "#", "\n" + "." * w]))))


def m_object_id(g: Graph, rnd: random.Random) -> None:
    objs = _objects(g)
    obj = _pick(rnd, objs)
    if obj is None:
        return
    choice = rnd.randrange(3)
    if choice == 0:
        g.remove((obj, AN.objectId, None))
    elif choice == 1 and len(objs) > 1:
        other = rnd.choice([o for o in objs if o != obj])
        value = g.value(other, AN.objectId)
        if value is not None:
            g.set((obj, AN.objectId, value))
    else:
        value = rnd.choice(ODD_NAMES)
        if rnd.random() < 0.5:
            g.add((obj, AN.objectId, value))
        else:
            g.set((obj, AN.objectId, value))


def m_heading(g: Graph, rnd: random.Random) -> None:
    robot = _pick(rnd, _of_type(g, vocab.Robot))
    if robot is not None:
        g.set(
            (
                robot,
                AN.heading,
                rnd.choice(
                    [
                        Literal("up", datatype=XSD.string),
                        Literal("north"),
                        Literal("North"),
                        Literal(1),
                        Literal("west\n"),
                    ]
                ),
            )
        )


def m_drop(g: Graph, rnd: random.Random) -> None:
    triples = sorted(t for t in g if t[1] not in (RDFS.label, OWL.imports))
    if triples:
        g.remove(rnd.choice(triples))


def m_retarget(g: Graph, rnd: random.Random) -> None:
    """Point one statement of a shape-relevant property somewhere else (or duplicate it)."""
    props = [
        AN.hasMap,
        AN.hasRobot,
        AN.hasTask,
        AN.hasObject,
        AN.atCell,
        AN.startCell,
        AN.goalCell,
        AN.occupiesCell,
        AN.hasAffordance,
        AN.affordanceOf,
    ]
    triples = sorted(t for p in props for t in g.triples((None, p, None)))
    if not triples:
        return
    s, p, o = rnd.choice(triples)
    nodes = sorted({n for n in g.subjects() if isinstance(n, URIRef)})
    target: Node = rnd.choice(nodes + [Literal("x"), Literal(3), BNode()])
    if rnd.random() < 0.6:
        g.remove((s, p, o))
    g.add((s, p, target))


def m_schema(g: Graph, rnd: random.Random) -> None:
    """Say something about the classes in the scene itself (the schema is then recomputed)."""
    choice = rnd.randrange(4)
    if choice == 0:
        g.add((AN.Chair, RDFS.subClassOf, rnd.choice([AN.Door, AN.Person, AN.Landmark])))
    elif choice == 1:
        new = URIRef("urn:x#Stool")
        g.add((new, RDFS.subClassOf, AN.Chair))
        obj = _pick(rnd, _objects(g))
        if obj is not None:
            g.add((obj, RDF.type, new))
    elif choice == 2:
        g.add((AN.Chair, AN.admitsAffordance, rnd.choice([AN.Openable, AN.CanStepAside])))
    else:
        g.add((AN.Cell, AN.verb, Literal("occupy")))


MUTATIONS: tuple[Mutation, ...] = (
    m_remove_type,
    m_second_type,
    m_inadmissible_affordance,
    m_state,
    m_probability,
    m_cell_outside,
    m_coordinate,
    m_placement,
    m_undeclared_class,
    m_robots,
    m_task,
    m_timestep,
    m_map,
    m_object_id,
    m_heading,
    m_drop,
    m_retarget,
    m_schema,
)


def mutated_graph(seed: int, kinds: list[int]) -> Graph:
    rnd = random.Random(seed)
    graph = owl_io.scene_to_graph(random_scene(rnd))
    for k in kinds:
        MUTATIONS[k % len(MUTATIONS)](graph, rnd)
    return graph


_cases = st.tuples(
    st.integers(0, 2**32 - 1), st.lists(st.integers(0, len(MUTATIONS) - 1), max_size=4)
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases)
def test_random_mutated_graphs_agree(case: tuple[int, list[int]]) -> None:
    assert_agree(mutated_graph(*case))


@pytest.mark.slow
@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases)
def test_random_mutated_graphs_agree_many(case: tuple[int, list[int]]) -> None:
    assert_agree(mutated_graph(case[0], case[1] * 2))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases, st.data())
def test_random_focus_nodes_agree(case: tuple[int, list[int]], data: st.DataObject) -> None:
    """With focus nodes the engine injects them into the SPARQL queries (docs/shapes.md)."""
    graph = mutated_graph(*case)
    nodes = sorted({n for n in graph.subjects() if isinstance(n, URIRef)}, key=str)
    assume(nodes)
    focus = data.draw(st.lists(st.sampled_from(nodes), min_size=1, max_size=4, unique=True))
    assert_agree(graph, focus_nodes=focus)


def test_the_mutations_reach_every_shape() -> None:
    """The generator is not degenerate: seeded mutations fire every shape, and all agree."""
    fired: set[str] = set()
    for seed in range(120):
        kinds = [seed % len(MUTATIONS), (seed * 7 + 3) % len(MUTATIONS)]
        result = assert_agree(mutated_graph(seed, kinds))
        fired |= {str(s) for s in result.report_graph.objects(None, SH.sourceShape)}
    assert fired == {str(s) for s in bundled_program().top}, sorted(fired)


_EVERY_STATEMENT_SHAPE = """
@prefix sh: <http://www.w3.org/ns/shacl#> .
@prefix an: <https://w3id.org/affordnav/affordnav.owl#> .
<urn:x:EveryStatementShape> a sh:NodeShape ; sh:targetClass an:Door ;
    sh:sparql [ sh:select "SELECT $this WHERE { $this ?p ?o . FILTER (false) }" ] .
"""


@pytest.mark.parametrize("statement", ["literal subject", "literal predicate",
                                       "blank predicate"])
def test_a_statement_rdf_cannot_hold_is_the_datas_defect(statement: str) -> None:
    """rdflib keeps generalised statements (a literal subject, a literal or blank predicate)
    that no SPARQL store can load: the generic engine and the candidate queries name the
    statement's term in an InvalidScene (exit 2), not a pyoxigraph SyntaxError. (A statement
    whose predicate no SPARQL constraint names is not loaded; a shape reading every
    predicate loads it.)"""
    from affordnav.errors import InvalidScene
    from affordnav.knowledge.base import bundled
    from affordnav.reasoning.sparql import select_all

    graph = Graph().parse(BAD / "valid.owl", format="xml")
    door = URIRef("https://w3id.org/affordnav/scene/bad/t000#door_1")
    term: Node = {"literal subject": Literal("x"), "literal predicate": Literal("p"),
                  "blank predicate": BNode("p")}[statement]
    if statement == "literal subject":
        graph.add((term, AN.objectId, Literal("door_1")))  # type: ignore[arg-type]
    else:
        graph.add((door, term, Literal("y")))  # type: ignore[arg-type]
    position = "subject" if statement == "literal subject" else "predicate"
    said = f"a statement has {term.n3()} as its {position}, which in RDF is an IRI"
    shapes = [None, Graph().parse(data=_EVERY_STATEMENT_SHAPE, format="turtle")]
    for custom in shapes if statement == "literal subject" else shapes[1:]:
        with pytest.raises(InvalidScene) as raised:
            validate(graph, source="s.owl", shapes=custom)
        assert str(raised.value).startswith(f"s.owl: {said}")
    with pytest.raises(InvalidScene) as raised:  # the candidate store loads it likewise
        select_all(["SELECT ?s WHERE { ?s ?p ?o }"], graph, Graph(), bundled().tbox)
    assert str(raised.value).startswith(f"<graph>: {said}")


def test_two_results_that_read_the_same_are_one_line() -> None:
    """An ill-typed width fails two constraints of one shape (sh:datatype, sh:minInclusive)
    with one sh:message: each engine says it once, and its report keeps both results."""
    graph = Graph().parse(BAD / "valid.owl", format="xml")
    grid = next(graph.subjects(RDF.type, AN.GridMap))
    graph.set((grid, AN.width, Literal("abc", datatype=XSD.integer)))
    for engine in ("native", "pyshacl"):
        result = validate(graph, source="s.owl", engine=engine)
        assert len(result.messages) == 1, (engine, result.messages)
        assert "an:width must be exactly one positive xsd:integer" in result.messages[0]
        results = set(result.report_graph.subjects(RDF.type, SH.ValidationResult))
        assert len(results) >= 2, engine


def test_an_object_with_no_object_type_gets_the_same_report_from_both_engines() -> None:
    """An object typed only an:SemanticObject: rdflib's MIN used to raise TypeError inside
    pyshacl; with COALESCE in the shape both engines say ?types is "none"."""
    graph = Graph().parse(BAD / "valid.owl", format="xml")
    door = URIRef("https://w3id.org/affordnav/scene/bad/t000#door_1")
    graph.remove((door, RDF.type, AN.Door))
    graph.add((door, RDF.type, AN.SemanticObject))
    expected = [
        f"s.owl: door_1 <{door}> has 0 object types (none); an object needs exactly one most "
        "specific object type below an:SemanticObject"
    ]
    assert validate(graph, source="s.owl", engine="pyshacl").messages == expected
    assert validate(graph, source="s.owl").messages == expected


def test_a_huge_width_is_reported_by_both_engines() -> None:
    """``an:width 10**12``: the rows cannot be that wide; the grid shape compares the length
    first, so no regular expression with a count of 10**12 is ever built (that one made
    rdflib raise OverflowError inside pyshacl)."""
    graph = Graph().parse(BAD / "valid.owl", format="xml")
    m = URIRef("https://w3id.org/affordnav/scene/bad/t000#map")
    graph.set((m, AN.width, Literal(10**12)))
    result = assert_agree(graph)
    assert len(result.messages) == 1 and "rows of 1000000000000 characters" in result.messages[0]


def test_a_width_of_5000_digits_gets_one_answer() -> None:
    """More digits than Python converts: rdflib keeps the literal ill-typed, so the width
    shape reports it, in both engines (pyshacl used to fail with exit 70)."""
    graph = Graph().parse(BAD / "valid.owl", format="xml")
    m = URIRef("https://w3id.org/affordnav/scene/bad/t000#map")
    graph.set((m, AN.width, Literal("9" * 5000, datatype=XSD.integer)))
    native = validate(graph, source="s.owl")
    reference = validate(graph, source="s.owl", engine="pyshacl")
    assert native.messages == reference.messages
    assert not native.conforms
    assert any("an:width must be exactly one positive xsd:integer" in m for m in native.messages)


def test_a_tall_inline_map_is_checked() -> None:
    """20 000 rows: the old grid regex repeated a group ``height - 1`` times, which
    pyoxigraph's regular expressions refuse above ~10 000 (the check then said nothing)."""
    graph = Graph().parse(BAD / "valid.owl", format="xml")
    m = URIRef("https://w3id.org/affordnav/scene/bad/t000#map")
    rows = ["." * 6] * 20_000
    graph.set((m, AN.height, Literal(len(rows))))
    graph.set((m, AN.occupancyRows, Literal("\n".join(rows), datatype=XSD.string)))
    assert validate(graph).conforms
    rows[12_345] = "..x..."
    graph.set((m, AN.occupancyRows, Literal("\n".join(rows), datatype=XSD.string)))
    result = assert_agree(graph)
    assert len(result.messages) == 1 and "an:occupancyRows must be 20000 rows" in result.messages[0]


def test_a_shape_the_engine_cannot_run_is_refused_with_a_reason() -> None:
    base = "@prefix sh: <http://www.w3.org/ns/shacl#> . @prefix ex: <urn:ex#> .\n"
    cases = {
        "ex:S sh:target [ a ex:T ] .": "custom targets",
        "ex:C a sh:ConstraintComponent ; sh:parameter [ sh:path ex:p ] .": "custom constraint",
        'ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [ sh:select "ASK {}" ] .':
            "must be a SELECT query",
        'ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [ sh:select '
        '"SELECT $this WHERE { $this <urn:ex#p> ?x MINUS { ?x <urn:ex#q> 1 } }" ] .': "MINUS",
        'ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [ sh:select '
        '"SELECT $this WHERE { $this foo:p ?x }" ] .': "undeclared prefix",
        "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path [ sh:zeroOrMorePath ex:p ; "
        "sh:inversePath ex:q ] .": "exactly one path property",
        "ex:S a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; sh:minCount -1 .":
            "non-negative",
        "ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:property ex:N . ex:N a sh:NodeShape .":
            "not a property shape",
        'ex:S a sh:NodeShape ; sh:targetNode ex:a ; sh:pattern "(" .': "missing",
    }
    for text, reason in cases.items():
        with pytest.raises(ShapesError, match=reason) as caught:
            compile_shapes(Graph().parse(data=base + text, format="turtle"), Graph(),
                           source="my.shapes.ttl")
        assert str(caught.value).startswith("my.shapes.ttl: ")
        assert "\n" not in str(caught.value)


# -- scene_to_graph: the bulk builder gives the graph the statement-by-statement one gave ---


def _previous_scene_to_graph(scene: Scene) -> Graph:
    """scene_to_graph as it was before the bulk ``addN`` builder (commit 68e433e): one
    ``Graph.add`` per statement, fresh terms each time. The oracle for the faster one."""
    from affordnav.scene.relations import relation_of

    voc = bundled().vocabulary
    onto = URIRef(owl_io.scene_iri(scene))
    ns = str(onto) + "#"
    g = Graph()
    cells: dict[tuple[int, int], URIRef] = {}

    def individual(local: str, cls: URIRef | str, label: str) -> URIRef:
        node = URIRef(ns + local)
        g.add((node, RDF.type, OWL.NamedIndividual))
        g.add((node, RDF.type, URIRef(cls)))
        g.add((node, RDFS.label, Literal(label)))
        return node

    def cell(c: tuple[int, int]) -> URIRef:
        return cells.setdefault(c, URIRef(ns + f"cell_{c[0]}_{c[1]}"))

    g.add((onto, RDF.type, OWL.Ontology))
    g.add((onto, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)))
    g.add((onto, RDFS.label, Literal(f"{scene.name} at t={scene.timestep}")))
    s = individual("scene", vocab.Scene, f"scene {scene.name} t={scene.timestep}")
    g.add((s, AN.timestep, Literal(scene.timestep, datatype=XSD.integer)))
    m = individual("map", vocab.GridMap, "map")
    r = individual("robot", vocab.Robot, "robot")
    k = individual("task", vocab.NavigationTask, "task")
    g.add((s, AN.hasMap, m))
    g.add((s, AN.hasRobot, r))
    g.add((s, AN.hasTask, k))
    g.add((m, AN.width, Literal(scene.map.width, datatype=XSD.integer)))
    g.add((m, AN.height, Literal(scene.map.height, datatype=XSD.integer)))
    if scene.map.ros_map is not None:
        g.add((m, AN.rosMap, Literal(scene.map.ros_map, datatype=XSD.string)))
    else:
        g.add((m, AN.occupancyRows, Literal("\n".join(scene.map.rows()), datatype=XSD.string)))
    g.add((r, AN.atCell, cell(scene.robot.cell)))
    g.add((r, AN.heading, Literal(scene.robot.heading.value, datatype=XSD.string)))
    g.add((k, AN.startCell, cell(scene.task.start)))
    g.add((k, AN.goalCell, cell(scene.task.goal)))
    g.add((k, AN.goalLabel, Literal(scene.task.goal_label, datatype=XSD.string)))
    lm = individual(
        "goal_landmark",
        voc.landmarks.get(scene.task.goal_label, str(vocab.Landmark)),
        scene.task.goal_label,
    )
    g.add((k, AN.goalLandmark, lm))
    g.add((lm, AN.occupiesCell, cell(scene.task.goal)))
    for obj in scene.objects:
        local = owl_io.object_local_name(obj.id)
        o = individual(local, voc.type_iri(obj.type), obj.id)
        g.add((s, AN.hasObject, o))
        g.add((o, AN.objectId, Literal(obj.id, datatype=XSD.string)))
        for c in obj.cells:
            g.add((o, AN.occupiesCell, cell(c)))
        for name, state in obj.affordances.items():
            a = individual(f"{local}__{name}", voc.affordance_iri(name), f"{obj.id} {name}")
            g.add((o, AN.hasAffordance, a))
            g.add((a, AN.affordanceOf, o))
            g.add((a, AN.fulfilled, Literal(bool(state))))
            if name in obj.probabilities:
                g.add((a, AN.stateProbability, owl_io._double(obj.probabilities[name])))
        rel = relation_of(obj, scene.robot, voc.relations)
        g.add((o, AN.hasDirection, AN[rel.direction]))
        g.add((o, AN.hasDistance, AN[rel.distance]))
        g.add((o, AN.distanceToRobot, owl_io._double(rel.distance_cells)))
    for c, node in sorted(cells.items(), key=lambda item: (item[0][1], item[0][0])):
        g.add((node, RDF.type, OWL.NamedIndividual))
        g.add((node, RDF.type, vocab.Cell))
        g.add((node, RDFS.label, Literal(f"cell ({c[0]}, {c[1]})")))
        g.add((node, AN.column, Literal(c[0], datatype=XSD.integer)))
        g.add((node, AN.row, Literal(c[1], datatype=XSD.integer)))
    return g


@settings(max_examples=150, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from([None, "maps/floor.yaml"]),
    st.lists(st.text(min_size=1, max_size=6).filter(lambda t: "\x00" not in t), max_size=3),
)
def test_scene_to_graph_is_the_previous_graph(seed: int, ros: str | None, ids: list[str]) -> None:
    from dataclasses import replace

    from affordnav.scene.owl_io import _NOT_XML_CHAR

    scene = random_scene(random.Random(seed))
    if ros is not None:
        scene = replace(scene, map=GridMap(scene.map.walls, ros_map=ros))
    extra = [
        SceneObject(i, "door", ((0, 0),), {"openable": True}, {"openable": 0.25})
        for i in dict.fromkeys(ids)
        if not _NOT_XML_CHAR.search(i) and i not in {o.id for o in scene.objects}
    ]
    scene = replace(scene, objects=scene.objects + tuple(extra))
    new, order = owl_io._build(scene)
    old = _previous_scene_to_graph(scene)
    assert set(new) == set(old)  # the same statements (the stores iterate differently)
    assert [o for o in new.objects(None, vocab.hasObject)] == [
        o for o in old.objects(None, vocab.hasObject)]  # objects in scene order
    base = owl_io.scene_iri(scene)
    assert owl_io.graph_to_rdfxml(new, base=base, order=order) == owl_io.graph_to_rdfxml(
        old, base=base, order=order
    )


@pytest.mark.parametrize("name", ["several_violations.owl", "TaskGoalPlacementShape-rosmap.owl",
                                  "valid.owl", "MapGridShape.owl"])
def test_validate_takes_a_pyoxigraph_store(name: str) -> None:
    """The ABox as a pyoxigraph Store (scene in the default graph): the same lines, from
    both engines, as for the rdflib graph of the same file."""
    store = ox.Store()
    store.load((BAD / name).read_bytes(), format=ox.RdfFormat.RDF_XML)
    graph = Graph().parse(BAD / name, format="xml")
    expected = validate(graph, source=name, base_dir=BAD).messages
    assert validate(store, source=name, base_dir=BAD).messages == expected
    assert validate(store, source=name, base_dir=BAD, engine="pyshacl").messages == expected


# -- changed_predicates: the shapes whose verdict cannot change are skipped ---------------


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases, st.booleans(), st.data())
@example((16, [3, 3]), False, None)  # an ill-typed state rdflib finds equal to the old one
def test_changed_predicates_skip_only_shapes_whose_verdict_cannot_change(
    case: tuple[int, list[int]], focused: bool, data: st.DataObject
) -> None:
    """From a scene that conforms, any mutation: told the predicates of the statements that
    differ, the engine reports exactly what a validation of every shape reports."""
    seed, kinds = case
    before = owl_io.scene_to_graph(random_scene(random.Random(seed)))
    assert validate(before, source="t.owl").conforms
    after = mutated_graph(seed, kinds)

    def statements(g: Graph) -> set[tuple[Node, Node, Node, object]]:
        """As the engine reads them: ``"yes"^^xsd:boolean`` equals ``false`` for rdflib, but
        the subject index keeps the ill-typed term (``View``)."""
        index = subject_index(g)
        assert index is not None
        return {(s, p, o, getattr(o, "ill_typed", None))
                for s, by in index.items() for p, objects in by.items() for o in objects}

    changed = {str(t[1]) for t in statements(before) ^ statements(after)}
    focus = None
    if focused:
        nodes = sorted({n for n in after.subjects() if isinstance(n, URIRef)}, key=str)
        assume(nodes)
        focus = data.draw(st.lists(st.sampled_from(nodes), min_size=1, max_size=4, unique=True))
    every = validate(after, source="t.owl", focus_nodes=focus)
    skipping = validate(after, source="t.owl", focus_nodes=focus, changed_predicates=changed)
    assert skipping.messages == every.messages
    assert skipping.conforms == every.conforms


def test_changed_predicates_do_skip_and_reads_are_bounded_only_when_they_can_be() -> None:
    program = bundled_program()
    state = str(vocab.fulfilled)
    # of the bundled shapes, only the state shape reads an:fulfilled (and none is unbounded)
    reading = [str(n).rsplit("#", 1)[-1] for n in program.top
               if state in (program.reads[n] or {state})]
    assert reading == ["AffordanceStateShape"]
    # the caller's promise is taken at its word: a violation in a predicate it did not name
    # is not looked for (this one, a missing an:objectId, a full validation reports)
    graph = owl_io.scene_to_graph(random_scene(random.Random(3)))
    obj = next(graph.subjects(vocab.objectId, None))
    graph.remove((obj, vocab.objectId, None))
    assert not validate(graph).conforms
    assert validate(graph, changed_predicates={state}).conforms
    assert not validate(graph, changed_predicates={state, str(vocab.objectId)}).conforms
    # what cannot be bounded is never skipped: sh:closed, a query with a variable predicate
    base = "@prefix sh: <http://www.w3.org/ns/shacl#> . @prefix ex: <urn:ex#> .\n"
    shapes = Graph().parse(data=base + (
        "ex:C a sh:NodeShape ; sh:targetNode ex:a ; sh:closed true .\n"
        "ex:Q a sh:NodeShape ; sh:targetNode ex:a ; sh:sparql [ sh:select "
        '"SELECT $this WHERE { $this ?p ?o }" ] .\n'
        "ex:N a sh:NodeShape ; sh:targetNode ex:a ; sh:node ex:C .\n"
        "ex:P a sh:PropertyShape ; sh:targetNode ex:a ; sh:path ex:p ; sh:minCount 1 .\n"
    ), format="turtle")
    reads = compile_shapes(shapes, Graph()).reads
    ex = "urn:ex#"
    assert reads[URIRef(ex + "C")] is None and reads[URIRef(ex + "Q")] is None
    assert reads[URIRef(ex + "N")] is None  # it refers to a closed shape
    assert reads[URIRef(ex + "P")] == {ex + "p", str(RDF.type), str(RDFS.subClassOf)}
