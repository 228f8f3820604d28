"""validation.validate: the API, the one-line message format and determinism."""

from __future__ import annotations

import dataclasses
import random
import re
from collections import Counter
from pathlib import Path

import pytest
from rdflib import Graph, URIRef
from rdflib.namespace import RDF, SH

from affordnav.errors import SceneError
from affordnav.scene import owl_io
from affordnav.validation.shacl import ANS, ValidationResult, validate

BAD = Path(__file__).resolve().parent / "data" / "bad_scenes"
NS = "https://w3id.org/affordnav/scene/bad/t000#"
LINE = re.compile(r"^(?P<file>[^:]+): (?P<label>.+?) <(?P<iri>https://[^>]+)> (?P<reason>.+)$")


def test_valid_scene_conforms_with_an_empty_report() -> None:
    result = validate(BAD / "valid.owl")
    assert isinstance(result, ValidationResult)
    assert result.conforms and result.messages == []
    assert (None, SH.conforms, None) in result.report_graph


def test_result_is_frozen() -> None:
    result = validate(BAD / "valid.owl")
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.conforms = False  # type: ignore[misc]


def test_path_graph_and_default_source_agree() -> None:
    path = BAD / "several_violations.owl"
    by_path = validate(path)
    graph = Graph().parse(path, format="xml")
    by_graph = validate(graph, source=str(path))
    assert by_path.messages == by_graph.messages
    assert all(m.startswith(f"{path}: ") for m in by_path.messages)
    assert all(m.startswith("<graph>: ") for m in validate(graph).messages)


def test_every_message_is_one_line_naming_file_individual_property_and_reason() -> None:
    for path in sorted(BAD.glob("*.owl")):
        for message in validate(path, source=path.name).messages:
            match = LINE.match(message)
            assert match, message
            assert match["file"] == path.name
            assert match["iri"].startswith(NS)
            assert re.search(r"\ban:[a-zA-Z]+", match["reason"]), message  # the property


def test_messages_are_sorted_and_independent_of_triple_order() -> None:
    path = BAD / "several_violations.owl"
    first = validate(path, source="s.owl").messages
    assert first == sorted(first)
    triples = list(Graph().parse(path, format="xml"))
    for seed in range(3):
        random.Random(seed).shuffle(triples)
        shuffled = Graph()
        for t in triples:
            shuffled.add(t)
        assert validate(shuffled, source="s.owl").messages == first


def test_the_input_graph_is_not_modified() -> None:
    graph = Graph().parse(BAD / "AdmittedAffordanceShape.owl", format="xml")
    before = len(graph)
    validate(graph)
    assert len(graph) == before


def test_focus_nodes_restrict_validation_to_those_individuals() -> None:
    path = BAD / "several_violations.owl"
    chair = URIRef(NS + "chair_1")
    result = validate(path, source="s.owl", focus_nodes=[chair])
    assert not result.conforms
    shapes = {str(s) for s in result.report_graph.objects(None, SH.sourceShape)}
    assert shapes == {str(ANS.AdmittedAffordanceShape)}
    robot = validate(path, source="s.owl", focus_nodes=[URIRef(NS + "robot")])
    assert [m for m in robot.messages if "an:heading" in m] == robot.messages != []


def test_ros_map_base_dir_can_be_given_for_a_graph() -> None:
    graph = Graph().parse(BAD / "TaskGoalPlacementShape-rosmap.owl", format="xml")
    found = validate(graph, source="g.owl", base_dir=BAD)
    assert found.messages == [
        f"g.owl: task <{NS}task> leads to an:goalCell (5, 2), which is a wall"
    ]


def test_unreadable_ros_map_is_reported_as_a_violation(tmp_path: Path) -> None:
    (tmp_path / "s.owl").write_bytes((BAD / "valid-rosmap.owl").read_bytes())
    result = validate(tmp_path / "s.owl", source="s.owl")
    assert not result.conforms
    assert len(result.messages) == 1
    assert result.messages[0].startswith(f"s.owl: map <{NS}map> an:rosMap 'bad_scenes_map.yaml'")
    assert "cannot be read" in result.messages[0]


def test_ros_map_of_the_wrong_size_is_reported(tmp_path: Path) -> None:
    from affordnav.scene.model import GridMap
    from affordnav.scene.ros_map import write_ros_map

    write_ros_map(GridMap.empty(7, 4), tmp_path / "bad_scenes_map.yaml")
    (tmp_path / "s.owl").write_bytes((BAD / "valid-rosmap.owl").read_bytes())
    (message,) = validate(tmp_path / "s.owl", source="s.owl").messages
    assert "is 7x4 cells, but an:width 6 and an:height 4 say 6x4" in message


def test_an_unreadable_path_is_a_scene_error(tmp_path: Path) -> None:
    (tmp_path / "t.owl").write_text("@prefix a: <urn:a#> . a:x a a:Y .", encoding="utf-8")
    with pytest.raises(SceneError, match="Turtle"):
        validate(tmp_path / "t.owl")


def test_a_scene_built_in_memory_validates() -> None:
    scene = owl_io.load_scene(BAD / "valid.owl")
    assert validate(owl_io.scene_to_graph(scene), source="mem").conforms


def _results(result: ValidationResult) -> Counter[tuple[str, str, str, str]]:
    g = result.report_graph
    return Counter(
        (
            str(g.value(r, SH.focusNode)),
            str(g.value(r, SH.sourceShape)),
            str(g.value(r, SH.sourceConstraintComponent)),
            str(g.value(r, SH.resultMessage)),
        )
        for r in g.objects(None, SH.result)
    )


@pytest.mark.parametrize("path", sorted(BAD.glob("*.owl")), ids=lambda p: p.stem)
def test_bulk_sparql_gives_what_pyshacl_gives_per_focus_node(path: Path) -> None:
    fast = validate(path, source=path.name, engine="pyshacl")
    reference = validate(path, source=path.name, engine="pyshacl", bulk_sparql=False)
    assert fast.conforms == reference.conforms
    assert fast.messages == reference.messages
    assert _results(fast) == _results(reference)


def test_the_pyshacl_engine_runs_only_free_sparql_shapes_itself() -> None:
    from affordnav.knowledge.shapes import shapes_graph
    from affordnav.validation.shacl import _bulk_shapes, bundled_program

    core, bulk = _bulk_shapes(bundled_program(), shapes_graph())
    assert len(bulk) == 11 and all(c.analysis.free for _s, comp in bulk for c in comp.constraints)
    assert not list(core.triples((None, SH.sparql, None)))
    assert not list(core.triples((None, SH.select, None)))
    assert len(set(core.subjects(SH.name, None))) == 30  # every shape is still there


def test_bulk_sparql_rows_are_limited_to_focus_nodes() -> None:
    chair = URIRef(NS + "chair_1")
    for engine in ("pyshacl", "native"):
        everyone = validate(BAD / "ObjectIdUniqueShape.owl", engine=engine)  # type: ignore[arg-type]
        only_chair = validate(BAD / "ObjectIdUniqueShape.owl", engine=engine,  # type: ignore[arg-type]
                              focus_nodes=[chair])
        g = everyone.report_graph
        assert {g.value(r, SH.focusNode) for r in g.subjects(RDF.type, SH.ValidationResult)} == {
            chair, URIRef(NS + "door_1")}
        assert len(only_chair.messages) == 1 and "chair_1" in only_chair.messages[0]


def test_an_empty_focus_list_checks_nothing() -> None:
    for engine in ("pyshacl", "native"):
        result = validate(BAD / "several_violations.owl", engine=engine,  # type: ignore[arg-type]
                          focus_nodes=[])
        assert result.conforms and result.messages == []


def test_an_unknown_engine_is_refused() -> None:
    with pytest.raises(ValueError, match="^engine: must be .native., .pyshacl. or .shacl."):
        validate(BAD / "valid.owl", engine="owlapi")  # type: ignore[arg-type]


def test_shacl_is_an_alias_of_pyshacl_and_native_is_the_default(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import pyshacl

    calls: list[str] = []
    original = pyshacl.validate

    def spy(*args: object, **kwargs: object) -> object:
        calls.append("pyshacl")
        return original(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(pyshacl, "validate", spy)
    path = BAD / "several_violations.owl"
    default = validate(path, source="s.owl")
    assert calls == []
    alias = validate(path, source="s.owl", engine="shacl")
    assert calls == ["pyshacl"]
    assert validate(path, source="s.owl", engine="pyshacl").messages == alias.messages
    assert default.messages == alias.messages


def test_native_engine_returns_a_report_graph_like_pyshacl() -> None:
    valid = validate(BAD / "valid.owl", engine="native")
    assert valid.conforms and valid.messages == []
    assert (None, SH.conforms, None) in valid.report_graph
    bad = validate(BAD / "several_violations.owl", source="s.owl", engine="native")
    assert not bad.conforms
    reference = validate(BAD / "several_violations.owl", source="s.owl", engine="pyshacl")
    assert bad.messages == reference.messages
    assert len(set(bad.report_graph.subjects(RDF.type, SH.ValidationResult))) == len(bad.messages)


def test_the_explainer_validates_with_the_native_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    import affordnav.validation.shacl as validation
    from affordnav.explanation.explainer import reason, resolve_profile

    engines: list[str] = []
    original = validation.validate

    def spy(*args: object, **kwargs: object) -> ValidationResult:
        engines.append(str(kwargs.get("engine", "shacl")))
        return original(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(validation, "validate", spy)
    reason(owl_io.load_scene(BAD / "valid.owl"), resolve_profile(None))
    assert engines == ["native"]


def test_untyped_object_and_affordance_are_reported_not_crashed() -> None:
    """An object typed only an:SemanticObject and an affordance with no class: pyshacl used to
    crash in rdflib's MIN over an unbound type; both engines now give the same two lines."""
    from rdflib import OWL, RDF

    from affordnav.knowledge import vocab
    from affordnav.scene.owl_io import scene_to_graph
    from affordnav.validation import load

    root = Path(__file__).resolve().parent.parent
    g = scene_to_graph(load.load(root / "examples" / "library" / "scene_t000.owl"))
    chair = next(g.subjects(vocab.objectId, None))
    aff = next(g.objects(chair, vocab.hasAffordance))
    for node in (chair, aff):
        for t in list(g.objects(node, RDF.type)):
            if t != OWL.NamedIndividual:
                g.remove((node, RDF.type, t))
    g.add((chair, RDF.type, vocab.SemanticObject))
    shacl = validate(g, source="x.owl", engine="pyshacl")
    native = validate(g, source="x.owl", engine="native")
    assert shacl.messages == native.messages
    assert len(shacl.messages) == 2
    assert "has 0 object types (none)" in shacl.messages[0]
    assert "has 0 affordance classes (none)" in shacl.messages[1]


def test_pyshacl_runs_shapes_the_generic_engine_refuses() -> None:
    """A SPARQL-based constraint component (which pyshacl supports) is refused when compiling
    for the generic engine, with one line; the pyshacl engine still runs the shapes."""
    from affordnav.errors import ShapesError

    shapes = Graph().parse(data="""
        @prefix sh: <http://www.w3.org/ns/shacl#> . @prefix ex: <urn:ex#> .
        ex:NoBadComponent a sh:ConstraintComponent ;
            sh:parameter [ sh:path ex:forbidden ] ;
            sh:validator [ a sh:SPARQLAskValidator ;
                           sh:ask "ASK { FILTER NOT EXISTS { $value $forbidden ?x } }" ] .
        ex:S a sh:NodeShape ; sh:targetNode ex:a ; ex:forbidden ex:p ; sh:message "has ex:p" .
        """, format="turtle")
    data = Graph().parse(data="<urn:ex#a> <urn:ex#p> 1 .", format="turtle")
    with pytest.raises(ShapesError, match="custom constraint components"):
        validate(data, shapes=shapes)
    result = validate(data, source="d.ttl", shapes=shapes, engine="pyshacl")
    assert result.messages == ["d.ttl: a <urn:ex#a> has ex:p"]


def test_pyshacl_is_given_a_copy_of_the_shapes() -> None:
    """pyshacl adds its system triples (owl:Class rdfs:subClassOf rdfs:Class, ...) to the
    shapes graph it reads: it was the knowledge base's shared graph, which a later compile
    (and the disk cache of the compiled programs) then read with them, and a caller's own."""
    from affordnav.knowledge.base import bundled

    kb = bundled()
    before = set(kb.shapes)
    scene = BAD.parent.parent.parent / "examples" / "library" / "scene_t000.owl"
    cabinet = URIRef("https://w3id.org/affordnav/scene/library/t000#cabinet_1")
    validate(scene, source="t0", engine="pyshacl", kb=kb, bulk_sparql=False)
    validate(scene, source="t0", engine="pyshacl", kb=kb, focus_nodes=[cabinet])
    assert set(kb.shapes) == before
    mine = Graph()
    mine += kb.shapes
    validate(scene, source="t0", engine="pyshacl", kb=kb, shapes=mine, bulk_sparql=False)
    assert set(mine) == before
