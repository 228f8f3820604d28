"""Joint explanations out of the library: ``explain --joint`` and the OWL write-back."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from rdflib import RDF, RDFS, XSD, Graph, Literal

from affordnav.cli import main
from affordnav.errors import ArgumentError, OutputError
from affordnav.explanation.joint import JointExplanation, explain_joint
from affordnav.knowledge import vocab
from affordnav.outputs import query, writeback
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.validation import load
from owl_world import hermit, owlready_world

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "joint" / "scene.owl"
SENTENCE = "Please move the chair and the cart in front of me so I can continue to the bookshelf."
JSON_KEYS = {
    "scene", "timestep", "status", "sentence", "members", "baseline_cost", "resulting_cost",
    "total_effort", "restores_feasibility", "max_changes", "method", "profile", "connectivity",
    "baseline_path", "resulting_path", "candidates",
}


@pytest.fixture
def example(tmp_path: Path) -> Path:
    """A copy of the worked example, so outputs beside it land in ``tmp_path``."""
    target = tmp_path / "scene.owl"
    shutil.copy(EXAMPLE, target)
    return target


def _joint(path: Path) -> tuple[Scene, JointExplanation]:
    scene = load.load(path)
    return scene, explain_joint(scene)


# -- CLI ----------------------------------------------------------------------------------------


def test_cli_joint_text(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(example), "--joint"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == SENTENCE
    assert lines[1:3] == [  # in the order the sentence names them
        "  movable chair_1 (chair, front), effort 3",
        "  movable cart_1 (cart, front), effort 3",
    ]
    assert lines[3].startswith("cost no route -> 10, effort 6  (profile affordnav")


def test_cli_joint_json(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["explain", str(example), "--joint", "--format", "json",
                 "--method", "exhaustive"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == JSON_KEYS
    assert doc["sentence"] == SENTENCE and doc["status"] == "blocked_explained"
    assert doc["baseline_cost"] is None and doc["resulting_cost"] == 10.0
    assert [(m["object"], m["affordance"]) for m in doc["members"]] == [
        ("chair_1", "movable"), ("cart_1", "movable")
    ]
    assert set(doc["members"][0]) == {"object", "type", "affordance", "relation", "distance",
                                      "effort"}
    assert doc["method"] == "exhaustive" and doc["max_changes"] == 3
    assert doc["total_effort"] == 6.0 and doc["restores_feasibility"] is True
    assert doc["baseline_path"] == [] and doc["resulting_path"][-1] == [11, 3]


def test_cli_joint_too_few_changes_is_an_honest_result(
    example: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["explain", str(example), "--joint", "--max-changes", "1",
                 "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["members"] == [] and doc["status"] == "blocked_unexplained"
    assert doc["resulting_cost"] is None and doc["max_changes"] == 1
    assert doc["sentence"] == "No change I know of would let me reach the bookshelf."


@pytest.mark.parametrize("value", ["0", "-2", "two", "1.5"])
def test_cli_max_changes_must_be_a_positive_integer(
    example: Path, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Out of range: the house's one line; not an integer at all: argparse's usage error."""
    args = ["explain", str(example), "--joint", "--max-changes", value]
    if value in ("0", "-2"):
        assert main(args) == 2
        err = capsys.readouterr().err
        assert err == f"affordnav: --max-changes: must be at least 1, got {value}\n"
        return
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2
    assert "--max-changes" in capsys.readouterr().err


def test_cli_joint_refuses_series_and_uncertain(
    example: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["explain", str(example), "--joint", "--uncertain"]) == 2
    assert "--uncertain" in capsys.readouterr().err
    assert main(["explain", "--joint", "--series", str(example.parent)]) == 2
    assert "--series" in capsys.readouterr().err


def test_cli_joint_exit_codes_of_bad_inputs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nope.owl"
    assert main(["explain", str(missing), "--joint"]) == 2
    doc = json.loads((ROOT / "examples" / "joint" / "scene.json").read_text())
    doc["objects"][0]["affordances"] = {"openable": False}  # no chair or cart affords that
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["explain", str(bad), "--joint"]) == 1
    capsys.readouterr()


def test_cli_joint_output_file_and_owl(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = example.read_bytes()
    out = example.with_name("joint.json")
    assert main(["explain", str(example), "--joint", "--format", "json", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["sentence"] == SENTENCE
    assert main(["explain", str(example), "--joint", "-o", str(example)]) == 3
    assert main(["explain", str(example), "--joint", "--format", "owl"]) == 0
    written = example.with_name("scene.joint.explained.owl")
    assert f"-> {written}" in capsys.readouterr().out
    assert example.read_bytes() == before
    g = Graph().parse(written, format="xml")
    assert len(list(g.subjects(RDF.type, vocab.ExplanationFactor))) == 1


# -- write-back ---------------------------------------------------------------------------------


def test_joint_graph_has_one_factor_for_the_set(example: Path) -> None:
    scene, joint = _joint(example)
    g = writeback.joint_explanation_graph(scene, joint)
    (node,) = g.subjects(RDF.type, vocab.ExplanationFactor)
    objects = {str(g.value(o, vocab.objectId)) for o in g.objects(node, vocab.aboutObject)}
    assert objects == {"cart_1", "chair_1"}
    affs = list(g.objects(node, vocab.aboutAffordance))
    assert len(affs) == 2
    assert {str(g.value(a, vocab.affordanceOf)) for a in affs} == {
        str(o) for o in g.objects(node, vocab.aboutObject)
    }
    assert all(str(a).endswith("__movable") for a in affs)
    assert g.value(node, vocab.rank) == Literal(1, datatype=XSD.integer)
    assert g.value(node, vocab.baselineCost) is None  # no route now: a boolean, no number
    assert query.python_value(g.value(node, vocab.AN.baselineFeasible)) is False
    assert query.python_value(g.value(node, vocab.AN.hypotheticalFeasible)) is True
    assert query.python_value(g.value(node, vocab.hypotheticalCost)) == 10.0
    (explanation,) = g.subjects(vocab.AN.hasFactor, node)
    assert str(g.value(explanation, vocab.AN.explanationStatus)) == joint.status.value
    assert query.python_value(g.value(node, vocab.utility)) == 1000.0
    assert query.python_value(g.value(node, vocab.restoresFeasibility)) is True
    assert str(g.value(node, vocab.sentence)) == SENTENCE
    assert "movable cart_1" in str(g.value(node, RDFS.label))


def test_one_object_two_affordances_give_one_object_and_two_affordances() -> None:
    rows = ["#########", "#.......#", "#########"]
    cab = SceneObject("cabinet_1", "cabinet", ((4, 1),), {"movable": False, "openable": False})
    scene = Scene(GridMap.from_rows(rows), Robot((1, 1), Heading.EAST),
                  Task((1, 1), (7, 1), "bookshelf"), (cab,), name="cab")
    joint = explain_joint(scene, profile="paper")
    g = writeback.joint_explanation_graph(scene, joint)
    (node,) = g.subjects(RDF.type, vocab.ExplanationFactor)
    assert len(list(g.objects(node, vocab.aboutObject))) == 1
    assert sorted(str(a).rsplit("__", 1)[1] for a in g.objects(node, vocab.aboutAffordance)) == [
        "movable", "openable"
    ]


def test_joint_writeback_file_answers_all_factors(example: Path) -> None:
    scene, joint = _joint(example)
    before = example.read_bytes()
    out = writeback.write_explained_joint(scene, joint, None, example)
    assert out == example.with_name("scene.joint.explained.owl")
    assert example.read_bytes() == before and b"INF<" not in out.read_bytes()
    assert (out.parent / "catalog-v001.xml").is_file()
    result = query.run_query(out, "all-factors")
    rows = [dict(zip(result.columns, r, strict=True)) for r in result.values()]
    iri = writeback.scene_ontology_iri(writeback.joint_explanation_graph(scene, joint))
    assert rows and {str(r["factor"]) for r in rows} == {f"{iri}#factor_1"}
    assert {r["objectId"] for r in rows} == {"cart_1", "chair_1"}
    assert all(r["rank"] == 1 and r["baselineCost"] is None and r["baselineFeasible"] is False
               and r["hypotheticalCost"] == 10.0
               and r["restoresFeasibility"] is True and r["sentence"] == SENTENCE for r in rows)
    with pytest.raises(OutputError):
        writeback.write_explained_joint(scene, joint, example, example)
    assert writeback.joint_rdfxml(scene, joint) == out.read_bytes()  # deterministic


def test_empty_joint_set_writes_no_factor(example: Path) -> None:
    scene = load.load(example)
    joint = explain_joint(scene, max_changes=1)
    assert joint.members == ()
    g = writeback.joint_explanation_graph(scene, joint)
    assert not list(g.subjects(RDF.type, vocab.ExplanationFactor))


def test_joint_graph_refuses_another_scene(example: Path) -> None:
    from dataclasses import replace

    scene, joint = _joint(example)
    with pytest.raises(ArgumentError, match="^joint: the explanation of .* does not belong"):
        writeback.joint_explanation_graph(replace(scene, timestep=7), joint)



def test_joint_writeback_loads_in_a_fresh_owlready2_world(example: Path) -> None:
    scene, joint = _joint(example)
    out = writeback.write_explained_joint(scene, joint, None, example)
    _, world, onto = owlready_world(out)
    try:
        assert onto.base_iri.startswith(str(writeback.scene_ontology_iri(
            writeback.joint_explanation_graph(scene, joint))))
        (factor,) = world[str(vocab.ExplanationFactor)].instances()
        assert (factor.rank, factor.baselineFeasible, factor.baselineCost,
                factor.hypotheticalCost) == (1, False, None, 10.0)
        assert factor.restoresFeasibility is True
    finally:
        world.close()



@pytest.mark.java
def test_single_member_joint_writeback_is_hermit_consistent(tmp_path: Path) -> None:
    rows = ["#########", "#.......#", "#########"]
    chair = SceneObject("chair_1", "chair", ((4, 1),), {"movable": False})
    scene = Scene(GridMap.from_rows(rows), Robot((1, 1), Heading.EAST),
                  Task((1, 1), (7, 1), "bookshelf"), (chair,), name="one")
    joint = explain_joint(scene)
    assert [m.object_id for m in joint.members] == ["chair_1"]
    hermit(writeback.write_explained_joint(scene, joint, tmp_path / "one.owl"))


@pytest.mark.java
def test_joint_writeback_with_several_members_is_hermit_consistent(example: Path) -> None:
    """A joint factor is about each of its objects: aboutObject/aboutAffordance are not
    functional in the TBox, so a set of two disjoint objects stays consistent."""
    scene, joint = _joint(example)
    assert len({m.object_id for m in joint.members}) >= 2
    hermit(writeback.write_explained_joint(scene, joint, None, example))


@pytest.mark.parametrize("command", ["explain", "render"])
def test_cli_exhaustive_search_too_large_names_the_options(
    tmp_path: Path, command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """The command line words the refusal with its options (the API with its parameters)."""
    from affordnav.scene.io import save

    width = 30
    scene = Scene(
        GridMap.from_rows(["#" * width, "#" + "." * (width - 2) + "#", "#" * width]),
        Robot((1, 1), Heading.EAST), Task((1, 1), (width - 2, 1), "bookshelf"),
        tuple(SceneObject(f"chair_{i}", "chair", ((2 + i, 1),), {"movable": False})
              for i in range(24)))
    path = tmp_path / "chairs.json"
    save(scene, path)
    out = ["-o", str(tmp_path / "chairs.png")] if command == "render" else []
    assert main([command, str(path), "--joint", "--method", "exhaustive",
                 "--max-changes", "1000", *out]) == 2
    assert capsys.readouterr().err == (
        "affordnav: --max-changes: the exhaustive search would replan more than 100000 sets: "
        "after 55454 smaller ones, the 24 changes give 134596 sets of 6; lower --max-changes "
        "or use --method layered\n")
    assert not (tmp_path / "chairs.png").exists()
