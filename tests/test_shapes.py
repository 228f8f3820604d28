"""The SHACL shapes: well-formed, documented, and each rejecting exactly what it should."""

from __future__ import annotations

import importlib.util
import sys
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pyshacl
import pytest
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, SH, SKOS, XSD

from affordnav.knowledge import vocab
from affordnav.knowledge.base import bundled
from affordnav.knowledge.shapes import shapes_graph
from affordnav.scene import owl_io
from affordnav.validation.shacl import ANS, validate

BAD = Path(__file__).resolve().parent / "data" / "bad_scenes"
_spec = importlib.util.spec_from_file_location("build_bad_scenes", BAD / "build_bad_scenes.py")
assert _spec and _spec.loader
builder = importlib.util.module_from_spec(_spec)
sys.modules["build_bad_scenes"] = builder
_spec.loader.exec_module(builder)

NS = builder.NS

#: fixture → (label, local name, reason) of each expected message line
EXPECTED: dict[str, list[tuple[str, str, str]]] = {
    "SceneTimestepShape": [
        (
            "scene bad t=0",
            "scene",
            'an:timestep must be exactly one non-negative xsd:integer (found "-1" (xsd:integer))',
        )
    ],
    "SceneMapShape": [
        ("scene bad t=0", "scene", "a scene needs exactly one an:hasMap, an an:GridMap")
    ],
    "SceneRobotShape": [
        (
            "scene bad t=0",
            "scene",
            "a scene needs exactly one robot: one an:hasRobot to an an:Robot",
        )
    ],
    "RobotLinkedShape": [
        (
            "robot_2",
            "robot_2",
            "is an an:Robot that no scene links by an:hasRobot; a scene has exactly one robot",
        )
    ],
    "SceneTaskShape": [
        ("scene bad t=0", "scene", "a scene needs exactly one an:hasTask, an an:NavigationTask")
    ],
    "MapWidthShape": [
        (
            "map",
            "map",
            'an:width must be exactly one positive xsd:integer (cells) (found "0" (xsd:integer))',
        )
    ],
    "MapHeightShape": [
        (
            "map",
            "map",
            "an:height must be exactly one positive xsd:integer (cells) "
            '(found "4.0" (xsd:decimal))',
        )
    ],
    "MapSourceShape": [
        (
            "map",
            "map",
            "needs exactly one of an:occupancyRows (an inline grid) and an:rosMap "
            "(a ROS map YAML); it has 2",
        )
    ],
    "MapGridShape": [
        (
            "map",
            "map",
            "an:occupancyRows must be 4 rows of 6 characters, '#' (wall) or '.' (free), joined by "
            "newlines, to match an:width 6 and an:height 4",
        )
    ],
    "CellColumnShape": [
        (
            "cell (2, 2)",
            "cell_2_2",
            'an:column (x) must be exactly one xsd:integer (found "2.5" (xsd:decimal))',
        )
    ],
    "CellRowShape": [("cell (3, 1)", "cell_3_1", "an:row (y) must be exactly one xsd:integer")],
    "RobotCellShape": [("robot", "robot", "needs exactly one an:atCell, an an:Cell")],
    "RobotHeadingShape": [
        (
            "robot",
            "robot",
            'an:heading must be exactly one of "north", "east", "south", "west" '
            '(found "up" (xsd:string))',
        )
    ],
    "RobotPlacementShape": [("robot", "robot", "stands at an:atCell (0, 0), which is a wall")],
    "TaskStartCellShape": [("task", "task", "needs exactly one an:startCell, an an:Cell")],
    "TaskGoalCellShape": [("task", "task", "needs exactly one an:goalCell, an an:Cell")],
    "TaskGoalLabelShape": [
        ("task", "task", "needs exactly one an:goalLabel, an xsd:string naming the goal")
    ],
    "TaskStartPlacementShape": [
        ("task", "task", "starts at an:startCell (-1, 2), which is outside the 6x4 map")
    ],
    "TaskGoalPlacementShape": [("task", "task", "leads to an:goalCell (5, 2), which is a wall")],
    "ObjectTypeShape": [
        (
            "chair_1",
            "chair_1",
            "has 2 object types (Cart, Chair); an object needs exactly one most specific "
            "object type below an:SemanticObject",
        )
    ],
    "ObjectClassShape": [
        (
            "chair_1",
            "chair_1",
            "is typed <https://w3id.org/affordnav/affordnav.owl#Chiar>, a class the TBox does "
            "not declare (renamed or misspelt?); an object is typed with a subclass of "
            "an:SemanticObject",
        )
    ],
    "ObjectIdShape": [
        ("door_1", "door_1", "needs exactly one an:objectId, a non-empty xsd:string")
    ],
    "ObjectIdUniqueShape": [
        (
            "chair_1",
            "chair_1",
            'has an:objectId "door_1", which another object has too; ids must be unique',
        ),
        (
            "door_1",
            "door_1",
            'has an:objectId "door_1", which another object has too; ids must be unique',
        ),
    ],
    "ObjectCellsShape": [
        ("chair_1", "chair_1", "must occupy at least one an:Cell (an:occupiesCell)")
    ],
    "ObjectCellInMapShape": [
        ("chair_1", "chair_1", "occupies an:occupiesCell (9, 2), outside the 6x4 map")
    ],
    "AdmittedAffordanceShape": [
        (
            "chair_1",
            "chair_1",
            "affords 'openable', which a Chair does not afford (an:hasAffordance)",
        )
    ],
    "AffordanceClassShape": [
        (
            "door_1 openable",
            "door_1__openable",
            "has 0 affordance classes (none); an affordance individual needs exactly one "
            "(an:Openable, ...)",
        )
    ],
    "AffordanceOwnerShape": [
        (
            "door_1 openable",
            "door_1__openable",
            "needs exactly one an:affordanceOf, the an:SemanticObject it belongs to",
        )
    ],
    "AffordanceStateShape": [
        (
            "door_1 openable",
            "door_1__openable",
            "needs exactly one state an:fulfilled, an xsd:boolean (true or false)",
        )
    ],
    "StateProbabilityShape": [
        (
            "chair_1 movable",
            "chair_1__movable",
            "an:stateProbability must be at most one xsd:double in [0, 1] "
            '(found "1.5" (xsd:double))',
        )
    ],
}


def _shapes() -> list[URIRef]:
    g = shapes_graph()
    found = set(g.subjects(RDF.type, SH.NodeShape)) | set(g.subjects(RDF.type, SH.PropertyShape))
    return sorted(found)  # type: ignore[arg-type]


def _source_shapes(report: Graph) -> Counter[str]:
    return Counter(str(s) for s in report.objects(None, SH.sourceShape))


def test_shapes_pass_the_meta_shacl_check() -> None:
    conforms, _report, text = pyshacl.validate(Graph(), shacl_graph=shapes_graph(), meta_shacl=True)
    assert conforms, text


@pytest.mark.parametrize("shape", _shapes(), ids=lambda s: str(s).rsplit("#", 1)[-1])
def test_every_shape_is_named_documented_and_has_a_severity(shape: URIRef) -> None:
    g = shapes_graph()
    assert isinstance(shape, URIRef) and str(shape).startswith(str(ANS))
    assert len(list(g.objects(shape, SH.name))) == 1
    assert len(list(g.objects(shape, SH.message))) == 1
    assert list(g.objects(shape, SH.severity)) == [SH.Violation]
    # the ODK-style term checks the TBox passes: an English rdfs:label (its sh:name, which is
    # what SHACL tools show; Protégé shows the label) and a skos:definition
    (name,) = g.objects(shape, SH.name)
    assert list(g.objects(shape, RDFS.label)) == [Literal(str(name), lang="en")]
    definitions = list(g.objects(shape, SKOS.definition))
    assert len(definitions) == 1 and definitions[0].language == "en", definitions


def test_the_terms_a_shapes_report_names_have_a_label_and_a_definition() -> None:
    """The shapes ontology and the geometry check's constraint component (ans:GeometryCheck,
    what a report gives as sh:sourceConstraintComponent) are labelled and defined too."""
    from affordnav.validation.shacl import GEOMETRY_CHECK

    g = shapes_graph()
    (ontology,) = g.subjects(RDF.type, OWL.Ontology)
    for term in (ontology, GEOMETRY_CHECK):
        assert list(g.objects(term, RDFS.label)), term
        assert [d.language for d in g.objects(term, SKOS.definition)] == ["en"], term


def test_every_shape_has_a_fixture_and_an_expected_message() -> None:
    names = {str(s).rsplit("#", 1)[-1] for s in _shapes()}
    assert names == set(EXPECTED)
    assert names <= {p.stem for p in BAD.glob("*.owl")}


@pytest.mark.parametrize("shape", sorted(EXPECTED))
def test_fixture_violates_only_its_shape(shape: str) -> None:
    name = f"{shape}.owl"
    result = validate(BAD / name, source=name)
    assert not result.conforms
    expected = EXPECTED[shape]
    assert _source_shapes(result.report_graph) == Counter({str(ANS[shape]): len(expected)})
    assert result.messages == sorted(
        f"{name}: {label} <{NS}{local}> {reason}" for label, local, reason in expected
    )


def test_geometry_check_finds_a_goal_on_a_wall_of_a_ros_map() -> None:
    name = "TaskGoalPlacementShape-rosmap.owl"
    result = validate(BAD / name, source=name)
    assert _source_shapes(result.report_graph) == Counter({str(ANS.TaskGoalPlacementShape): 1})
    assert result.messages == [
        f"{name}: task <{NS}task> leads to an:goalCell (5, 2), which is a wall"
    ]
    components = set(result.report_graph.objects(None, SH.sourceConstraintComponent))
    assert components == {ANS.GeometryCheck}


@pytest.mark.parametrize("name", ["valid.owl", "valid-rosmap.owl"])
def test_the_unedited_fixture_scenes_conform(name: str) -> None:
    result = validate(BAD / name)
    assert result.conforms and result.messages == []


def test_several_violations_are_all_reported() -> None:
    result = validate(BAD / "several_violations.owl", source="s.owl")
    assert _source_shapes(result.report_graph) == Counter({str(ANS[s]): 1 for s in builder.SEVERAL})
    assert len(result.messages) == len(builder.SEVERAL)


def test_committed_fixtures_are_what_the_builder_produces() -> None:
    for name, data in builder.fixtures().items():
        assert (BAD / name).read_bytes() == data, f"{name} is stale; run build_bad_scenes.py"


# -- further cases of the same shapes, as edits of the valid graph --------------------------


def _edit_typed(p: URIRef, value: Literal, subject: str) -> Callable[[Graph], None]:
    return lambda g: g.set((builder.n(subject), p, value))


VARIANTS: list[tuple[str, Callable[[Graph], None], str]] = [
    (
        "two states",
        lambda g: g.add((builder.n("door_1__openable"), vocab.fulfilled, Literal(True))),
        "AffordanceStateShape",
    ),
    (
        "non-boolean state",
        _edit_typed(vocab.fulfilled, Literal("closed", datatype=XSD.string), "door_1__openable"),
        "AffordanceStateShape",
    ),
    (
        "probability not a double",
        _edit_typed(
            vocab.stateProbability, Literal("0.5", datatype=XSD.decimal), "chair_1__movable"
        ),
        "StateProbabilityShape",
    ),
    (
        "negative probability",
        _edit_typed(
            vocab.stateProbability, Literal("-0.1", datatype=XSD.double), "chair_1__movable"
        ),
        "StateProbabilityShape",
    ),
    # an untyped object is no an:SemanticObject, so its affordance has no valid owner either
    (
        "no object type",
        lambda g: g.remove((builder.n("chair_1"), RDF.type, vocab.AN.Chair)),
        "ObjectTypeShape AffordanceOwnerShape",
    ),
    (
        "no robot",
        lambda g: g.remove((builder.n("scene"), vocab.hasRobot, None)),
        "SceneRobotShape RobotLinkedShape",
    ),
    (
        "timestep not an integer",
        _edit_typed(vocab.timestep, Literal("3.5", datatype=XSD.decimal), "scene"),
        "SceneTimestepShape",
    ),
    (
        "no timestep",
        lambda g: g.remove((builder.n("scene"), vocab.timestep, None)),
        "SceneTimestepShape",
    ),
    (
        "negative height",
        _edit_typed(vocab.height, Literal(-4, datatype=XSD.integer), "map"),
        "MapHeightShape",
    ),
    (
        "robot outside the map",
        lambda g: g.set((builder.n("robot"), vocab.atCell, builder.new_cell(g, 6, 1))),
        "RobotPlacementShape",
    ),
    (
        "start on a wall",
        lambda g: g.set((builder.n("task"), vocab.startCell, builder.new_cell(g, 0, 3))),
        "TaskStartPlacementShape",
    ),
    (
        "goal outside the map",
        lambda g: g.set((builder.n("task"), vocab.goalCell, builder.new_cell(g, 2, 4))),
        "TaskGoalPlacementShape",
    ),
    (
        "object cell with a negative row",
        lambda g: g.add((builder.n("door_1"), vocab.occupiesCell, builder.new_cell(g, 3, -1))),
        "ObjectCellInMapShape",
    ),
    (
        "rows with a foreign character",
        _edit_typed(vocab.occupancyRows, Literal("######\n#..x.#\n#....#\n######"), "map"),
        "MapGridShape",
    ),
    # a chair does not afford stepping aside either
    (
        "two affordance classes",
        lambda g: g.add((builder.n("chair_1__movable"), RDF.type, vocab.AN.CanStepAside)),
        "AffordanceClassShape AdmittedAffordanceShape",
    ),
]


@pytest.mark.parametrize(("case", "edit", "shapes"), VARIANTS, ids=[v[0] for v in VARIANTS])
def test_variant_violates_only_its_shapes(
    case: str, edit: Callable[[Graph], None], shapes: str
) -> None:
    graph = owl_io.scene_to_graph(builder.base_scene())
    edit(graph)
    result = validate(graph, source="v.owl")
    expected = {str(ANS[s]) for s in shapes.split()}
    assert set(_source_shapes(result.report_graph)) == expected, result.messages
    assert all(m.startswith("v.owl: ") for m in result.messages)


# -- why the TBox goes in as ont_graph --------------------------------------------------------


def test_without_the_tbox_no_object_or_affordance_is_recognised() -> None:
    """pyshacl on the bare ABox cannot tell an an:Chair is an object type."""
    data = Graph().parse(BAD / "valid.owl", format="xml")
    conforms, report, _t = pyshacl.validate(data, shacl_graph=shapes_graph())
    assert not conforms
    assert str(ANS.ObjectTypeShape) in _source_shapes(report)
    assert validate(data).conforms


def test_pyshacl_with_the_tbox_as_ont_graph_agrees_with_validate() -> None:
    data = Graph().parse(BAD / "AdmittedAffordanceShape.owl", format="xml")
    conforms, report, _t = pyshacl.validate(
        data, shacl_graph=shapes_graph(), ont_graph=bundled().tbox
    )
    assert not conforms
    assert _source_shapes(report) == _source_shapes(validate(data).report_graph)


# -- a shape added only in a copy of the shapes file -------------------------------------------

NEW_SHAPES = '''
ans:ObjectLabelShape
    a sh:PropertyShape ;
    sh:name "object label" ;
    sh:targetClass an:SemanticObject ;
    sh:path rdfs:label ;
    sh:maxLength 12 ;
    sh:message "rdfs:label must be at most 12 characters" ;
    sh:severity sh:Violation .

ans:ObjectOnRobotShape
    a sh:NodeShape ;
    sh:name "object on the robot" ;
    sh:targetClass an:SemanticObject ;
    sh:message "occupies an:occupiesCell ({?x}, {?y}), where the robot stands" ;
    sh:severity sh:Violation ;
    sh:sparql [
        a sh:SPARQLConstraint ;
        sh:message "occupies an:occupiesCell ({?x}, {?y}), where the robot stands" ;
        sh:prefixes <https://w3id.org/affordnav/shapes> ;
        sh:select """
            SELECT $this ?x ?y WHERE {
                $this an:occupiesCell ?cell .
                ?robot a an:Robot ; an:atCell ?at .
                ?cell an:column ?x ; an:row ?y .
                ?at an:column ?x ; an:row ?y .
            }
        """
    ] .
'''


def _scene_breaking_the_new_shapes() -> Graph:
    graph = owl_io.scene_to_graph(builder.base_scene())
    chair = builder.n("chair_1")
    graph.set((chair, RDFS.label, Literal("a chair with a very long label")))
    robot_cell = graph.value(builder.n("robot"), vocab.atCell)
    graph.add((chair, vocab.occupiesCell, robot_cell))
    return graph


def _new_lines(source: str) -> list[str]:
    chair = f"{NS}chair_1"
    return sorted([
        f"{source}: a chair with a very long label <{chair}> rdfs:label must be at most 12 "
        'characters (found "a chair with a very long label")',
        f"{source}: a chair with a very long label <{chair}> occupies an:occupiesCell (1, 1), "
        "where the robot stands",
    ])


def test_a_shape_added_only_in_a_copy_of_the_shapes_file_is_reported_by_both_engines(
    tmp_path: Path,
) -> None:
    from affordnav.resources import shapes_path

    copy = tmp_path / "scene.shapes.ttl"
    copy.write_text(shapes_path().read_text(encoding="utf-8") + NEW_SHAPES, encoding="utf-8")
    shapes = Graph().parse(copy, format="turtle")
    graph = _scene_breaking_the_new_shapes()
    assert validate(graph, source="s.owl").conforms  # the bundled shapes do not know them
    native = validate(graph, source="s.owl", shapes=shapes)
    reference = validate(graph, source="s.owl", shapes=shapes, engine="pyshacl")
    plain = validate(graph, source="s.owl", shapes=shapes, engine="pyshacl", bulk_sparql=False)
    assert native.messages == reference.messages == plain.messages == _new_lines("s.owl")


def test_the_cli_validates_with_a_copy_of_the_shapes_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """As a knowledge engineer would: edit a copy of the shapes file and run
    ``affordnav --shapes COPY validate SCENE``; no Python changes."""
    from affordnav.cli import main
    from affordnav.resources import shapes_path

    copy = tmp_path / "scene.shapes.ttl"
    copy.write_text(shapes_path().read_text(encoding="utf-8") + NEW_SHAPES, encoding="utf-8")
    scene = tmp_path / "s.owl"
    scene.write_bytes(owl_io.graph_to_rdfxml(_scene_breaking_the_new_shapes()))
    for engine in ("native", "pyshacl"):
        assert main(["--shapes", str(copy), "validate", "--engine", engine, str(scene)]) == 1
        assert capsys.readouterr().err.splitlines() == _new_lines(str(scene))
    assert main(["validate", str(scene)]) == 0  # the bundled shapes do not have them
