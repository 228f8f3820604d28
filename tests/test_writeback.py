"""Write-back: ExplanationFactor individuals, file placement, owlready2 loading, HermiT."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest
from rdflib import OWL, RDF, XSD, Graph, Literal, URIRef

from affordnav.errors import OutputError
from affordnav.explanation import verbalize
from affordnav.explanation.result import Candidate, Explanation, Factor, Status
from affordnav.knowledge import vocab
from affordnav.outputs import query, writeback
from affordnav.scene import owl_io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.relations import relation_in
from owl_world import hermit, owlready_world

AN = vocab.AN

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
        Candidate("cabinet_1", "cabinet", "openable", relation_in(scene, "cabinet_1"),
                  math.inf, 7.0, 1000.0, 2.0),
        Candidate(ODD_ID, "person", "can_step_aside", relation_in(scene, ODD_ID),
                  math.inf, 12.5, 1000.0, 1.0),
        Candidate("door_2", "door", "openable", relation_in(scene, "door_2"),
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
