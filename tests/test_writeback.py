"""Write-back: ExplanationFactor individuals, file placement, owlready2 loading, HermiT."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest
from rdflib import OWL, RDF, RDFS, XSD, Graph, Literal, URIRef

from affordnav.errors import OutputError
from affordnav.explanation import verbalize
from affordnav.explanation.result import Candidate, Explanation, Factor, Status
from affordnav.knowledge import vocab
from affordnav.knowledge.base import bundled
from affordnav.outputs import query, writeback
from affordnav.scene import owl_io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.relations import relation_in
from owl_world import hermit, owlready_world
from tracked import tracked

AN = vocab.AN
RELATIONS = bundled().vocabulary.relations

ROWS = ["##########", "#........#", "#.######.#", "#.#....#.#", "#...##...#", "##########"]
ODD_ID = 'p"<x> SELECT'


def demo() -> tuple[Scene, Explanation]:
    """A blocked scene with two restoring factors, one about an object with an awkward id."""
    scene = Scene(
        GridMap.from_rows(ROWS), Robot((1, 4), Heading.EAST), Task((1, 1), (8, 4), "bookshelf"),
        (
            SceneObject("cabinet_1", "cabinet", ((3, 4),), {"movable": False, "openable": False}),
            SceneObject("door_2", "door", ((1, 2),), {"openable": False}),
            SceneObject(ODD_ID, "person", ((8, 1),), {"can_step_aside": False}),
        ),
        timestep=3, name="demo",
    )
    cands = [
        Candidate("cabinet_1", "cabinet", "openable", relation_in(scene, "cabinet_1", RELATIONS),
                  math.inf, 7.0, 1000.0, 2.0),
        Candidate(ODD_ID, "person", "can_step_aside", relation_in(scene, ODD_ID, RELATIONS),
                  math.inf, 12.5, 1000.0, 1.0),
        Candidate("door_2", "door", "openable", relation_in(scene, "door_2", RELATIONS),
                  math.inf, math.inf, 0.0, 2.0),
    ]
    factors = tuple(
        Factor(i + 1, c, (), ((1, 4), (2, 4)), verbalize.factor_sentence(c, "bookshelf"))
        for i, c in enumerate(cands[:2])
    )
    status = Status.BLOCKED_EXPLAINED
    return scene, Explanation(
        "demo", 3, "bookshelf", status, math.inf, (), tuple(cands), factors,
        verbalize.summary_sentence(status, factors, "bookshelf"), "affordnav", 4,
    )


def test_graph_keeps_the_scene_and_adds_one_factor_per_factor() -> None:
    scene, exp = demo()
    base = owl_io.scene_to_graph(scene)
    g = writeback.explanation_graph(scene, exp)
    source = writeback.scene_ontology_iri(base)
    # every scene statement survives, except the header that moved to the new ontology IRI
    assert {t for t in base if t[0] != source} <= set(g)
    target = writeback.scene_ontology_iri(g)
    assert target != source
    assert (target, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)) in g
    factors = sorted(g.subjects(RDF.type, vocab.ExplanationFactor), key=str)
    assert len(factors) == len(exp.factors) == 2
    (explanation,) = g.subjects(RDF.type, AN.Explanation)
    assert g.value(explanation, AN.explainsScene) == URIRef(str(source) + "#scene")
    assert str(g.value(explanation, AN.explanationStatus)) == "blocked_explained"
    assert g.value(explanation, AN.baselineFeasible) == Literal(False)
    assert str(g.value(explanation, vocab.sentence)) == exp.sentence
    for node, factor in zip(factors, exp.factors, strict=True):
        assert (node, RDF.type, OWL.NamedIndividual) in g
        obj = g.value(node, vocab.aboutObject)
        assert str(g.value(obj, vocab.objectId)) == factor.object_id
        aff = g.value(node, vocab.aboutAffordance)
        assert (obj, vocab.hasAffordance, aff) in g and (aff, vocab.affordanceOf, obj) in g
        assert g.value(node, vocab.rank) == Literal(factor.rank, datatype=XSD.integer)
        # no route now: a boolean and no cost (never an infinite literal)
        assert g.value(node, vocab.baselineCost) is None
        assert g.value(node, AN.baselineFeasible) == Literal(False)
        assert g.value(node, AN.hypotheticalFeasible) == Literal(True)
        assert g.value(node, vocab.hypotheticalCost).toPython() == factor.hypothetical_cost
        assert g.value(node, vocab.restoresFeasibility).toPython() is True
        assert (explanation, AN.hasFactor, node) in g
        assert str(g.value(node, vocab.sentence)) == factor.sentence
        assert g.value(node, vocab.sentence).datatype == XSD.string
        assert g.value(node, vocab.rank).datatype == XSD.integer


def test_written_file_answers_the_bundled_queries(tmp_path: Path) -> None:
    scene, exp = demo()
    src = tmp_path / "demo.owl"
    owl_io.save_scene(scene, src)
    before = src.read_bytes()
    out = writeback.write_explained(scene, exp, None, src)
    assert out == tmp_path / "demo.explained.owl"
    assert src.read_bytes() == before
    assert b"INF<" not in out.read_bytes() and b"inf<" not in out.read_bytes()
    rows = query.run_query(out, "all-factors").values()
    cols = query.run_query(out, "all-factors").columns
    got = [dict(zip(cols, r, strict=True)) for r in rows]
    assert [r["objectId"] for r in got] == ["cabinet_1", ODD_ID]
    assert [r["hypotheticalCost"] for r in got] == [7.0, 12.5]
    assert all(r["baselineCost"] is None and r["baselineFeasible"] is False for r in got)
    assert all(r["hypotheticalFeasible"] is True and r["restoresFeasibility"] is True
               for r in got)
    assert got[1]["sentence"] == (
        "Could the person in front of me please step aside so I can continue to the bookshelf?"
    )
    top = query.run_query(out, "top-restoring-factor").values()
    assert [r[2] for r in top] == ["cabinet_1"]
    odd = query.run_query(out, "factors-about-object", {"objectId": ODD_ID}).values()
    assert [r[:2] for r in odd] == [(ODD_ID, 2)]
    # the plain scene file answers the same object query with nothing
    assert len(query.run_query(src, "factors-about-object", {"objectId": ODD_ID})) == 0


def test_output_is_deterministic(tmp_path: Path) -> None:
    scene, exp = demo()
    a = writeback.write_explained(scene, exp, tmp_path / "a.owl")
    b = writeback.write_explained(scene, exp, tmp_path / "b.owl")
    assert a.read_bytes() == b.read_bytes()


def test_refuses_to_write_over_the_input(tmp_path: Path) -> None:
    scene, exp = demo()
    src = tmp_path / "demo.owl"
    owl_io.save_scene(scene, src)
    before = src.read_bytes()
    for target in (src, tmp_path / "sub" / ".." / "demo.owl"):
        (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(OutputError, match="input"):
            writeback.write_explained(scene, exp, target, src)
    link = tmp_path / "link.owl"
    os.symlink(src, link)
    with pytest.raises(OutputError):
        writeback.write_explained(scene, exp, link, src)
    assert src.read_bytes() == before
    with pytest.raises(OutputError):
        writeback.write_explained(scene, exp, None, None)
    with pytest.raises(OutputError):
        writeback.write_explained(scene, exp, tmp_path / "missing" / "x.owl", src)


def test_inconsistent_inputs_are_refused() -> None:
    scene, exp = demo()
    from dataclasses import replace

    with pytest.raises(ValueError, match="does not belong"):
        writeback.explanation_graph(replace(scene, timestep=4), exp)
    twice = replace(exp, factors=(exp.factors[0], replace(exp.factors[1], rank=1)))
    with pytest.raises(ValueError, match="rank 1"):
        writeback.explanation_graph(scene, twice)
    ghost = replace(exp.factors[0].candidate, object_id="ghost")
    with pytest.raises(ValueError, match="ghost"):
        writeback.explanation_graph(
            scene, replace(exp, factors=(replace(exp.factors[0], candidate=ghost),))
        )
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError):
            writeback.double(bad)


def test_no_factor_still_writes_a_loadable_scene(tmp_path: Path) -> None:
    scene, exp = demo()
    from dataclasses import replace

    clear = replace(exp, status=Status.BLOCKED_UNEXPLAINED, factors=(),
                    sentence="No single change I know of would let me reach the bookshelf.")
    out = writeback.write_explained(scene, clear, tmp_path / "none.owl")
    g = Graph().parse(out, format="xml")
    assert not list(g.subjects(RDF.type, vocab.ExplanationFactor))
    assert len(query.run_query(out, "objects-and-states")) == 4



def test_loads_in_a_fresh_owlready2_world(tmp_path: Path) -> None:
    scene, exp = demo()
    out = writeback.write_explained(scene, exp, tmp_path / "demo.explained.owl")
    _, world, onto = owlready_world(out)
    assert onto.base_iri.startswith(writeback.scene_ontology_iri(
        writeback.explanation_graph(scene, exp)))
    assert [o.base_iri for o in onto.imported_ontologies] == [vocab.ONTOLOGY_IRI + "#"]
    factor_class = world[str(vocab.ExplanationFactor)]
    got = sorted((f.rank, f.baselineFeasible, f.baselineCost, f.hypotheticalCost,
                  f.restoresFeasibility) for f in factor_class.instances())
    assert got == [(1, False, None, 7.0, True), (2, False, None, 12.5, True)]
    world.close()



@pytest.mark.java
def test_explained_scene_is_hermit_consistent(tmp_path: Path) -> None:
    scene, exp = demo()
    hermit(writeback.write_explained(scene, exp, tmp_path / "demo.explained.owl"))


@pytest.mark.java
def test_hermit_would_notice_a_broken_factor(tmp_path: Path) -> None:
    """The consistency test can fail: a factor that is also a Cell (disjoint) is caught."""
    import owlready2

    scene, exp = demo()
    g = writeback.explanation_graph(scene, exp)
    factor = next(iter(g.subjects(RDF.type, vocab.ExplanationFactor)))
    g.add((factor, RDF.type, vocab.CostProfile))
    bad = tmp_path / "bad.owl"
    bad.write_bytes(owl_io.graph_to_rdfxml(g))
    with pytest.raises(owlready2.OwlReadyInconsistentOntologyError):
        hermit(bad)


def test_the_written_file_is_materialised_for_engines_without_the_tbox(tmp_path: Path) -> None:
    scene, exp = demo()
    g = writeback.explanation_graph(scene, exp)
    bare = writeback.explanation_graph(scene, exp, materialized=False)
    assert (AN.Cabinet, RDFS.subClassOf, vocab.SemanticObject) in g
    assert (AN.Cabinet, vocab.admitsAffordance, AN.Openable) in g
    assert (AN.Openable, RDFS.subClassOf, vocab.Affordance) in g
    cabinet_openable = URIRef(owl_io.scene_iri(scene) + "#cabinet_1__openable")
    assert (cabinet_openable, RDF.type, vocab.InterventionCandidate) in g
    # classes the reasoner fills are not materialised: they are not object types
    assert not set(g.subjects(RDF.type, vocab.PassableObject))
    assert not set(g.subjects(RDF.type, vocab.AffordsOpening))
    extra = set(g) - set(bare)
    assert extra and all(p in (RDFS.subClassOf, vocab.admitsAffordance, RDF.type)
                         for _, p, _ in extra)
    from affordnav.knowledge.base import bundled

    tbox = bundled().tbox
    for s, p, o in extra:  # nothing that the TBox and the rules do not already say
        if p == RDF.type:
            assert o == vocab.InterventionCandidate
        elif p == vocab.admitsAffordance:
            assert (s, p, o) in tbox


def test_a_catalog_is_written_beside_the_file(tmp_path: Path) -> None:
    scene, exp = demo()
    out = writeback.write_explained(scene, exp, tmp_path / "sub.explained.owl")
    catalog = (out.parent / "catalog-v001.xml").read_text()
    assert vocab.ONTOLOGY_IRI in catalog


def test_uncertain_write_back(tmp_path: Path) -> None:
    from affordnav.explanation.uncertainty import explain_uncertain
    from affordnav.validation import load

    source = Path(__file__).resolve().parent.parent / "examples" / "uncertain" / \
        "library_uncertain.owl"
    scene = load.load(source)
    result = explain_uncertain(scene, top_k=2)
    out = writeback.write_explained_uncertain(scene, result, tmp_path / "u.owl", source)
    g = Graph().parse(out, format="xml")
    (explanation,) = g.subjects(RDF.type, AN.Explanation)
    assert str(explanation).endswith(writeback.UNCERTAIN_SUFFIX + "#explanation")
    assert query.python_value(g.value(explanation, AN.probabilityNoRoute)) == result.p_blocked
    factors = sorted(g.objects(explanation, AN.hasFactor), key=str)
    assert len(factors) == len(result.explanation.factors) >= 1
    by_pair = {(u.candidate.object_id, u.candidate.affordance): u for u in result.candidates}
    for node, factor in zip(factors, result.explanation.factors, strict=True):
        u = by_pair[(factor.object_id, factor.affordance)]
        assert query.python_value(g.value(node, AN.probabilityUnfulfilled)) == u.p_unfulfilled
        assert query.python_value(g.value(node, AN.probabilityRestores)) == u.p_restores
        assert query.python_value(g.value(node, vocab.utility)) == factor.utility


def test_a_series_that_fails_part_way_writes_no_explained_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``explain --series DIR --format owl`` exits 1 when a later step violates the shapes; the
    steps before it were already written (two explained files and a catalog beside an exit 1).
    Now nothing is, with ``-o`` and beside the scenes alike."""
    import shutil

    from affordnav.cli import main

    library = Path(__file__).resolve().parent.parent / "examples" / "library"
    series = tmp_path / "series"
    series.mkdir()
    for k in range(3):
        shutil.copy(library / f"scene_t{k:03d}.json", series)
    bad = json.loads((series / "scene_t002.json").read_text())
    bad["robot"]["cell"] = [0, 0]  # a wall
    (series / "scene_t002.json").write_text(json.dumps(bad))
    before = sorted(p.name for p in series.iterdir())
    out = tmp_path / "out"
    out.mkdir()
    assert main(["explain", "--series", str(series), "--format", "owl", "-o", str(out)]) == 1
    assert "stands at an:atCell (0, 0), which is a wall" in capsys.readouterr().err
    assert list(out.iterdir()) == []
    assert main(["explain", "--series", str(series), "--format", "owl"]) == 1
    assert sorted(p.name for p in series.iterdir()) == before
    bad["robot"]["cell"] = [1, 3]
    (series / "scene_t002.json").write_text(json.dumps(bad))
    assert main(["explain", "--series", str(series), "--format", "owl", "-o", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "catalog-v001.xml", *(f"scene_t{k:03d}.explained.owl" for k in range(3))]


def test_series_write_back_from_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from affordnav.cli import main

    series = Path(__file__).resolve().parent.parent / "examples" / "series"
    assert main(["explain", "--series", str(series), "--format", "owl",
                 "-o", str(tmp_path / "missing")]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert main(["explain", "--series", str(series), "--format", "owl", "-o", str(tmp_path)]) == 0
    written = sorted(tmp_path.glob("scene_t*.explained.owl"))
    assert len(written) == len(tracked(series, "scene_t*.owl")) == 13
    assert (tmp_path / "catalog-v001.xml").is_file()
    statuses = [query.run_query(p, "explanation-timeline").values()[0][3] for p in written]
    assert statuses[0] == "blocked_explained" and statuses[4] == "route_clear"
