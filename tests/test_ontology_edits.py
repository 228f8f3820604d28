"""Editing the TBox changes every path the same way: the ontology is the only source.

Each test edits a copy of ``ontology/affordnav.owl`` the way a knowledge engineer would (a
cost, an admitted affordance, a SWRL rule switched off in SWRLTab, a new object type) and
checks that every way of asking follows the edit: ``explain`` (Python and CLI), the joint,
uncertain and streaming explainers, ``render``, ``validate``, ``info`` and both benchmark
pipelines. Nothing in Python is edited, so a Python copy of the knowledge would show up as a
path that did not change.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rdflib import Graph

from affordnav.bench.experiments import run_seed
from affordnav.bench.profiles import get_profile
from affordnav.explanation.explainer import explain
from affordnav.explanation.joint import explain_joint
from affordnav.explanation.stream import Explainer, SetState
from affordnav.explanation.uncertainty import explain_uncertain
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.outputs.render import figure
from affordnav.scene.json_io import dumps
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.validation.load import load_input
from kb_edits import edited_kb, edited_tbox

# -- the scene: a corridor, one object on the way ------------------------------------------

ROWS = ["#########", "#.......#", "#########"]
START, GOAL, BLOCKER = (1, 1), (7, 1), (4, 1)


def corridor(obj: SceneObject, name: str = "corridor") -> Scene:
    walls = np.array([[c == "#" for c in row] for row in ROWS])
    return Scene(GridMap(walls), Robot(START, Heading.EAST), Task(START, GOAL, "goal"),
                 (obj,), 0, name)


DOOR = SceneObject("door_1", "door", (BLOCKER,), {"openable": False})
#: entering the six cells from the start to the goal: five free ones and the blocker's
FREE_STEPS = 5


def cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "affordnav", *map(str, args)],
                          capture_output=True, text=True, timeout=600, cwd=cwd)


def save_json(scene: Scene, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{scene.name}.json"
    path.write_text(dumps(scene), encoding="utf-8")
    return path


def every_baseline_cost(scene: Scene, kb: KnowledgeBase, profile: str, tmp: Path) -> set[float]:
    """C0 as every path reports it (they must agree, so the set has one element)."""
    costs = {
        explain(scene, kb=kb, profile=profile).baseline_cost,
        explain_joint(scene, kb=kb, profile=profile).baseline_cost,
        explain_uncertain(scene, kb=kb, profile=profile).explanation.baseline_cost,
        Explainer(scene, kb=kb, profile=profile).explanation.baseline_cost,
    }
    path = save_json(scene, tmp / "scene")
    tbox = ["--tbox", str(kb.tbox_path)]
    for extra in ([], ["--joint"], ["--uncertain"]):
        done = cli(*tbox, "explain", path, "--profile", profile, "--format", "json", *extra)
        assert done.returncode == 0, done.stderr
        value = json.loads(done.stdout)["baseline_cost"]
        costs.add(math.inf if value is None else float(value))
    return costs


def legend(scene: Scene, kb: KnowledgeBase, profile: str) -> list[str]:
    fig = figure(scene, explain(scene, kb=kb, profile=profile), kb)
    return [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def bench_rows(kb: KnowledgeBase | None, profile: str, pipeline: str, seeds: int) -> list[object]:
    return [run_seed(s, ("main", "noise"), profile, pipeline=pipeline, kb=kb)
            for s in range(seeds)]


# -- 1. a cost -----------------------------------------------------------------------------

DOOR_5 = ('<appliesToType rdf:resource="&an;Door"/>\n'
          '        <blockedCost rdf:datatype="&xsd;double">5.0</blockedCost>')
DOOR_50 = DOOR_5.replace(">5.0<", ">50.0<")


def test_the_paper_door_cost_5_to_50_changes_every_path(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path / "tbox", [(DOOR_5, DOOR_50)])  # both profiles' door rules
    scene = corridor(DOOR)
    assert every_baseline_cost(scene, bundled(), "paper", tmp_path / "a") == {FREE_STEPS + 5.0}
    assert every_baseline_cost(scene, kb, "paper", tmp_path / "b") == {FREE_STEPS + 50.0}
    assert f"route now (cost {FREE_STEPS + 50:g})" in legend(scene, kb, "paper")
    # the benchmark's fast path costs doors by the same rule, and agrees with the ontology
    fast = bench_rows(kb, "paper", "fast", 12)
    assert fast == bench_rows(kb, "paper", "ontology", 12)
    before = bench_rows(None, "paper", "fast", 12)
    changed = [(a.case.base_cost, b.case.base_cost) for a, b in zip(before, fast, strict=True)
               if a.case.base_cost != b.case.base_cost]
    assert changed, "no environment's baseline passes a closed door"
    for old, new in changed:  # each closed door on the route now costs 45 more
        assert new > old and math.isclose((new - old) % 45, 0) or math.isinf(old)


def test_the_bench_command_follows_the_tbox(tmp_path: Path) -> None:
    tbox = edited_tbox(tmp_path / "tbox", [(DOOR_5, DOOR_50)])
    outs = {}
    for name, extra in (("bundled", []), ("edited", ["--tbox", str(tbox)])):
        done = cli(*extra, "bench", "--experiment", "main", "--seeds", "12", "--jobs", "1",
                   "--no-plots", "--no-oracle", "--out", tmp_path / name)
        assert done.returncode == 0, done.stderr
        with (tmp_path / name / "benchmark_cases.csv").open(newline="") as fh:
            outs[name] = [row["base_cost"] for row in csv.DictReader(fh)]
    assert outs["bundled"] != outs["edited"]


# -- 2. an admitted affordance -------------------------------------------------------------

CABINET_MOVABLE = [
    ('''        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:someValuesFrom rdf:resource="&an;Movable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:someValuesFrom rdf:resource="&an;Openable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:allValuesFrom>
                    <owl:Class>
                        <owl:unionOf rdf:parseType="Collection">
                            <rdf:Description rdf:about="&an;Movable"/>
                            <rdf:Description rdf:about="&an;Openable"/>
                        </owl:unionOf>
                    </owl:Class>
                </owl:allValuesFrom>
            </owl:Restriction>
        </rdfs:subClassOf>
        <admitsAffordance rdf:resource="&an;Movable"/>
        <admitsAffordance rdf:resource="&an;Openable"/>''',
     '''        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:someValuesFrom rdf:resource="&an;Openable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:allValuesFrom rdf:resource="&an;Openable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <admitsAffordance rdf:resource="&an;Openable"/>'''),
]


def test_an_affordance_removed_from_a_type_is_gone_from_every_path(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path / "tbox", CABINET_MOVABLE)
    assert kb.vocabulary.types["cabinet"].affordances == ("openable",)
    both = corridor(SceneObject("cabinet_1", "cabinet", (BLOCKER,),
                                {"movable": False, "openable": False}), "both")
    only = corridor(SceneObject("cabinet_1", "cabinet", (BLOCKER,), {"openable": False}), "only")
    tbox = ["--tbox", str(kb.tbox_path)]
    paths = {name: save_json(s, tmp_path / name) for name, s in (("both", both), ("only", only))}
    # validation: a movable cabinet is valid only while the TBox admits it (an object may
    # lack an admitted affordance: descriptions may be incomplete, docs/shapes.md)
    assert cli("validate", paths["both"]).returncode == 0
    assert cli(*tbox, "validate", paths["only"]).returncode == 0
    invalid = cli(*tbox, "validate", paths["both"])
    assert invalid.returncode == 1 and "movable" in invalid.stderr
    # candidates: the cabinet can be opened, no longer moved, on every path
    for found in (
        {(c.object_id, c.affordance) for c in explain(only, kb=kb).candidates},
        {(c.object_id, c.affordance)
         for c in Explainer(only, kb=kb).explanation.candidates},
        set(explain_joint(only, kb=kb).candidates),
    ):
        assert found == {("cabinet_1", "openable")}
    done = cli(*tbox, "info", paths["only"])
    assert done.returncode == 0 and "movable" not in done.stdout and "openable" in done.stdout
    # the benchmark draws one affordance for a cabinet now, and both pipelines agree
    fast = bench_rows(kb, "affordnav", "fast", 12)
    assert fast == bench_rows(kb, "affordnav", "ontology", 12)
    profile = get_profile("affordnav", kb)
    assert profile.type_affordances["cabinet"] == ("openable",)


# -- 3. a SWRL rule switched off -----------------------------------------------------------

R2A_ON = ('<rdfs:label>R2a_passable_when_opened</rdfs:label>\n'
          '        <rdfs:comment xml:lang="en">An object whose openable affordance is fulfilled '
          '(it is open) is passable (default profile: any passage-clearing affordance '
          'suffices).</rdfs:comment>\n'
          '        <swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>')
R2A_OFF = R2A_ON.replace(">true</swrla", ">false</swrla")


def test_a_disabled_rule_changes_every_path(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path / "tbox", [(R2A_ON, R2A_OFF)])
    assert "R2a_passable_when_opened" not in {r.name for r in kb.rules.rules}
    scene = corridor(DOOR)
    # with R2a, opening the door saves 4; without it an open door is still "blocked" (cost 5)
    bundled_top = explain(scene)
    assert [(f.object_id, f.affordance, f.utility) for f in bundled_top.factors] == [
        ("door_1", "openable", 4.0)]
    for explanation in (explain(scene, kb=kb), Explainer(scene, kb=kb).explanation,
                        explain_uncertain(scene, kb=kb).explanation):
        assert explanation.factors == ()
        assert explanation.candidates[0].hypothetical_cost == explanation.baseline_cost
    assert explain_joint(scene, kb=kb).members == ()
    # the stream: opening the door changes nothing now
    stream = Explainer(scene, kb=kb)
    after = stream.update([SetState("door_1", "openable", True)])
    assert after.baseline_cost == FREE_STEPS + 5.0
    assert Explainer(scene).update([SetState("door_1", "openable", True)]).baseline_cost == 6.0
    path = save_json(scene, tmp_path / "scene")
    done = cli("--tbox", kb.tbox_path, "render", path, "-o", tmp_path / "door.png")
    assert done.returncode == 0, done.stderr
    assert "open the door" not in done.stdout.lower()
    fast = bench_rows(kb, "affordnav", "fast", 12)
    assert fast == bench_rows(kb, "affordnav", "ontology", 12)
    assert fast != bench_rows(None, "affordnav", "fast", 12)


@pytest.mark.parametrize(("flag", "found"), [
    ("<swrla:isRuleEnabled>false</swrla:isRuleEnabled>", "'false' (a plain string)"),
    ('<swrla:isRuleEnabled rdf:datatype="&xsd;boolean">yes</swrla:isRuleEnabled>',
     "an ill-typed xsd:boolean"),
    ('<swrla:isRuleEnabled rdf:datatype="&xsd;boolean">false</swrla:isRuleEnabled>\n'
     '        <swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>',
     "'false'^^boolean, 'true'^^boolean"),
])
def test_a_rule_switch_that_is_not_one_boolean_is_one_line_naming_the_rule(
        tmp_path: Path, flag: str, found: str) -> None:
    """Typed by hand, the switch can be a plain string "false" (it was read as enabled), an
    ill-typed "yes" (read as disabled) or two values (one chosen at random): each is a TBox
    defect naming the file and the rule, exit 2."""
    edited = edited_tbox(tmp_path / "tbox", [(
        R2A_ON, R2A_ON.replace(
            '<swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>', flag))])
    for args in (["validate"], ["explain", "examples/library/scene_t000.owl"]):
        done = cli("--tbox", edited, *args, cwd=Path(__file__).resolve().parent.parent)
        assert done.returncode == 2, done.stderr
        assert done.stderr.splitlines() == [
            f"affordnav: {edited}: SWRL: rule R2a_passable_when_opened: swrla:isRuleEnabled "
            f"must be one xsd:boolean, true or false (found {found})"]


@pytest.mark.java
def test_pellet_skips_a_disabled_rule_too(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path / "tbox", [(R2A_ON, R2A_OFF)])
    scene = corridor(SceneObject("door_1", "door", (BLOCKER,), {"openable": True}))
    assert explain(scene, kb=kb, reasoner="pellet").baseline_cost == FREE_STEPS + 5.0
    assert explain(scene, reasoner="pellet").baseline_cost == 6.0


# -- 4. a new object type, only in the TBox ------------------------------------------------

SOFA = '''
    <owl:Class rdf:about="&an;Sofa">
        <rdfs:subClassOf rdf:resource="&an;SemanticObject"/>
        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:someValuesFrom rdf:resource="&an;Movable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <rdfs:subClassOf>
            <owl:Restriction>
                <owl:onProperty rdf:resource="&an;hasAffordance"/>
                <owl:allValuesFrom rdf:resource="&an;Movable"/>
            </owl:Restriction>
        </rdfs:subClassOf>
        <admitsAffordance rdf:resource="&an;Movable"/>
        <rdfs:label xml:lang="en">sofa</rdfs:label>
        <skos:definition xml:lang="en">A sofa; it can be moved, with some effort.</skos:definition>
    </owl:Class>
    <owl:NamedIndividual rdf:about="&an;paper_sofa">
        <rdf:type rdf:resource="&an;CostRule"/>
        <inProfile rdf:resource="&an;paper"/>
        <appliesToType rdf:resource="&an;Sofa"/>
        <blockedCost rdf:datatype="&xsd;double">30.0</blockedCost>
        <clearedCost rdf:datatype="&xsd;double">2.0</clearedCost>
        <rdfs:label xml:lang="en">paper: sofa</rdfs:label>
        <skos:definition xml:lang="en">Paper: climbing over a sofa costs 30.</skos:definition>
    </owl:NamedIndividual>
    <owl:NamedIndividual rdf:about="&an;affordnav_sofa">
        <rdf:type rdf:resource="&an;CostRule"/>
        <inProfile rdf:resource="&an;affordnav"/>
        <appliesToType rdf:resource="&an;Sofa"/>
        <blockedCost rdf:datatype="&xsd;double">30.0</blockedCost>
        <clearedCost rdf:datatype="&xsd;double">2.0</clearedCost>
        <rdfs:label xml:lang="en">affordnav: sofa</rdfs:label>
        <skos:definition xml:lang="en">Default: climbing over a sofa costs 30.</skos:definition>
    </owl:NamedIndividual>
'''


def test_a_new_object_type_added_only_in_the_tbox_works_everywhere(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path / "tbox", insert=SOFA)
    tbox = ["--tbox", str(kb.tbox_path)]
    scene = corridor(SceneObject("sofa_1", "sofa", (BLOCKER,), {"movable": False}), "sofa")
    path = save_json(scene, tmp_path / "scene")
    assert cli("validate", path).returncode == 1  # the bundled TBox knows no sofa
    assert cli(*tbox, "validate", path).returncode == 0
    info = cli(*tbox, "info", path)
    assert info.returncode == 0 and "sofa" in info.stdout and "not moved" in info.stdout
    explained = explain(scene, kb=kb)
    assert explained.baseline_cost == FREE_STEPS + 30.0  # costed by its own rule
    assert explained.factors[0].hypothetical_cost == FREE_STEPS + 2.0
    assert explained.sentence == (
        "Please move the sofa in front of me so my route to the goal is 28 steps shorter."
    )
    done = cli(*tbox, "explain", path, "--format", "json")
    assert done.returncode == 0 and json.loads(done.stdout)["factors"][0]["type"] == "sofa"
    owl = tmp_path / "sofa.owl"
    assert cli(*tbox, "convert", path, owl).returncode == 0
    assert cli(*tbox, "validate", owl).returncode == 0
    done = cli(*tbox, "render", owl, "-o", tmp_path / "sofa.png")
    assert done.returncode == 0, done.stderr
    assert "sofa" in done.stdout
    # the benchmark's affordnav profile draws the sofa too and costs it by its rule
    profile = get_profile("affordnav", kb)
    assert "sofa" in profile.types
    assert profile.object_cost("sofa", {"movable": 0}) == 30.0
    fast = bench_rows(kb, "affordnav", "fast", 15)
    assert fast == bench_rows(kb, "affordnav", "ontology", 15)
    done = cli(*tbox, "bench", "--profile", "affordnav", "--experiment", "main", "--seeds", "15",
               "--jobs", "1", "--no-plots", "--out", tmp_path / "bench")
    assert done.returncode == 0, done.stderr
    cases = (tmp_path / "bench" / "benchmark_cases.csv").read_text(encoding="utf-8")
    assert "sofa" in cases


def test_an_owl_scene_of_a_new_type_loads_unvalidated_with_its_knowledge_base(
    tmp_path: Path,
) -> None:
    """``load(path, validate=False, kb=kb)`` and ``explain_uncertain(path, kb=kb)`` read the
    file with the bundled TBox, which knows no sofa: 'sofa_1 <...>: needs exactly one object
    type, found none'."""
    from affordnav.scene.io import save
    from affordnav.validation.load import load

    kb = edited_kb(tmp_path / "tbox", insert=SOFA)
    scene = corridor(SceneObject("sofa_1", "sofa", (BLOCKER,), {"movable": False}), "sofa")
    path = tmp_path / "sofa.owl"
    save(scene, path, kb)
    assert load(path, validate=False, kb=kb) == scene
    assert explain_uncertain(path, kb=kb).explanation == explain(scene, kb=kb)


# -- 5. the spatial relations --------------------------------------------------------------

NEAR_3 = '<maxDistanceToRobot rdf:datatype="&xsd;double">3.0</maxDistanceToRobot>'
FRONT_PHRASE = '<phrase xml:lang="en">in front of me</phrase>'


def test_the_near_radius_and_a_phrase_edited_in_the_tbox_change_every_path(
        tmp_path: Path) -> None:
    """an:near up to 2 cells instead of 3 and an:front said "ahead of me": the door three cells
    ahead becomes far in the ABox, ``info`` and ``convert``, and every sentence says it anew."""
    kb = edited_kb(tmp_path / "tbox", [
        (NEAR_3, NEAR_3.replace(">3.0<", ">2.0<")),
        (FRONT_PHRASE, FRONT_PHRASE.replace("in front of", "ahead of")),
    ])
    tbox = ["--tbox", str(kb.tbox_path)]
    scene = corridor(DOOR)
    path = save_json(scene, tmp_path / "scene")
    for k, said, distance in ((bundled(), "in front of me", "near"), (kb, "ahead of me", "far")):
        assert said in explain(scene, kb=k).sentence
        assert said in explain_joint(scene, kb=k).sentence
        assert said in explain_uncertain(scene, kb=k).explanation.sentence
        assert said in Explainer(scene, kb=k).explanation.sentence
        args = [] if k is bundled() else tbox
        done = cli(*args, "explain", path)
        assert done.returncode == 0 and said in done.stdout, done.stderr
        info = cli(*args, "info", path)
        row = next(line.split() for line in info.stdout.splitlines() if line.startswith("door_1"))
        assert info.returncode == 0 and row[-3:] == ["front", distance, "(3.0)"], info.stdout
        owl = tmp_path / f"{distance}.owl"
        assert cli(*args, "convert", path, owl).returncode == 0
        abox = Graph().parse(owl, format="xml")
        assert set(abox.objects(None, vocab.hasDistance)) == {vocab.AN[distance]}
    moved = Explainer(scene, kb=kb)
    assert "ahead of me" in moved.update([SetState("door_1", "openable", False)]).sentence
    # a file written under the bundled TBox (near): its ABox, as the rules and queries read
    # it, states the edited TBox's relation
    abox = load_input(tmp_path / "near.owl", kb=kb).abox
    assert set(abox.objects(None, vocab.hasDistance)) == {vocab.AN["far"]}


def test_a_broken_relation_in_the_tbox_is_one_line_naming_it(tmp_path: Path) -> None:
    for edits, term in (([(NEAR_3, "")], "an:maxDistanceToRobot"),
                        ([(FRONT_PHRASE, "")], "an:front")):
        bad = edited_tbox(tmp_path / term.replace(":", "_"), edits)
        done = cli("--tbox", bad, "explain", "examples/library/scene_t000.owl",
                   cwd=Path(__file__).resolve().parent.parent)
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and str(bad) in lines[0] and term in lines[0], lines



# -- 5b. the words of a type, and a new affordance ------------------------------------------

CART_MOVABLE_ONLY = (
    '<owl:allValuesFrom rdf:resource="&an;Movable"/>\n'
    '            </owl:Restriction>\n'
    '        </rdfs:subClassOf>\n'
    '        <admitsAffordance rdf:resource="&an;Movable"/>\n'
    '        <rdfs:label xml:lang="en">cart</rdfs:label>')
#: the cart is called a trolley and may also be pushed (∃ and ∀ axioms, annotation)
TROLLEY_PUSHABLE = (
    '<owl:allValuesFrom>\n'
    '                    <owl:Class>\n'
    '                        <owl:unionOf rdf:parseType="Collection">\n'
    '                            <rdf:Description rdf:about="&an;Movable"/>\n'
    '                            <rdf:Description rdf:about="&an;Pushable"/>\n'
    '                        </owl:unionOf>\n'
    '                    </owl:Class>\n'
    '                </owl:allValuesFrom>\n'
    '            </owl:Restriction>\n'
    '        </rdfs:subClassOf>\n'
    '        <rdfs:subClassOf>\n'
    '            <owl:Restriction>\n'
    '                <owl:onProperty rdf:resource="&an;hasAffordance"/>\n'
    '                <owl:someValuesFrom rdf:resource="&an;Pushable"/>\n'
    '            </owl:Restriction>\n'
    '        </rdfs:subClassOf>\n'
    '        <admitsAffordance rdf:resource="&an;Movable"/>\n'
    '        <admitsAffordance rdf:resource="&an;Pushable"/>\n'
    '        <rdfs:label xml:lang="en">trolley</rdfs:label>')
PUSHABLE = """
    <owl:Class rdf:about="&an;Pushable">
        <rdfs:subClassOf rdf:resource="&an;Affordance"/>
        <rdfs:label xml:lang="en">pushable</rdfs:label>
        <skos:definition xml:lang="en">Can be pushed aside a little.</skos:definition>
        <verb>push</verb>
        <pastParticiple>pushed</pastParticiple>
        <fulfilledStateLabel>pushed</fulfilledStateLabel>
        <unfulfilledStateLabel>not pushed</unfulfilledStateLabel>
        <interventionEffort rdf:datatype="&xsd;double">0.5</interventionEffort>
    </owl:Class>
    <swrl:Imp>
        <rdfs:label>R2d_passable_when_pushed</rdfs:label>
        <rdfs:comment xml:lang="en">A pushed object is passable.</rdfs:comment>
        <swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>
        <swrl:body><swrl:AtomList>
            <rdf:first><swrl:IndividualPropertyAtom>
                <swrl:propertyPredicate rdf:resource="&an;hasAffordance"/>
                <swrl:argument1 rdf:resource="&var;x"/><swrl:argument2 rdf:resource="&var;a"/>
            </swrl:IndividualPropertyAtom></rdf:first>
            <rdf:rest><swrl:AtomList>
                <rdf:first><swrl:ClassAtom><swrl:classPredicate rdf:resource="&an;Pushable"/>
                    <swrl:argument1 rdf:resource="&var;a"/></swrl:ClassAtom></rdf:first>
                <rdf:rest><swrl:AtomList>
                    <rdf:first><swrl:DatavaluedPropertyAtom>
                        <swrl:propertyPredicate rdf:resource="&an;fulfilled"/>
                        <swrl:argument1 rdf:resource="&var;a"/>
                        <swrl:argument2 rdf:datatype="&xsd;boolean">true</swrl:argument2>
                    </swrl:DatavaluedPropertyAtom></rdf:first>
                    <rdf:rest rdf:resource="&rdf;nil"/>
                </swrl:AtomList></rdf:rest>
            </swrl:AtomList></rdf:rest>
        </swrl:AtomList></swrl:body>
        <swrl:head><swrl:AtomList>
            <rdf:first><swrl:ClassAtom><swrl:classPredicate rdf:resource="&an;PassableObject"/>
                <swrl:argument1 rdf:resource="&var;x"/></swrl:ClassAtom></rdf:first>
            <rdf:rest rdf:resource="&rdf;nil"/>
        </swrl:AtomList></swrl:head>
    </swrl:Imp>
"""


def test_a_renamed_type_and_a_new_affordance_reach_every_sentence_of_the_cli(
        tmp_path: Path) -> None:
    """The cart called "trolley" that may also be pushed: the text and JSON reports of
    ``explain`` (plain, --uncertain, --series) say every sentence — the suggestion, the
    descriptive and the counterfactual one — with the edited TBox's words. (They read the
    descriptive and counterfactual words from the bundled TBox: "cart", and the new
    affordance was an internal error, exit 70.)"""
    kb = edited_kb(tmp_path / "tbox", [(CART_MOVABLE_ONLY, TROLLEY_PUSHABLE)], PUSHABLE)
    assert kb.vocabulary.types["cart"].affordances == ("movable", "pushable")
    tbox = ["--tbox", str(kb.tbox_path)]
    scene = corridor(SceneObject("cart_1", "cart", (BLOCKER,),
                                 {"movable": False, "pushable": False}), "scene_t000")
    path = save_json(scene, tmp_path / "scene")
    words = ("Please push the trolley in front of me",
             "because the trolley in front of me is not pushed",
             "If the trolley in front of me were pushed")
    for extra in ([], ["--uncertain"]):
        done = cli(*tbox, "explain", path, *extra)
        assert done.returncode == 0, done.stderr
        assert all(w in done.stdout for w in words), done.stdout
        assert "the cart" not in done.stdout, done.stdout  # ("(cart, front)" is its name)
        done = cli(*tbox, "explain", path, "--format", "json", *extra)
        assert done.returncode == 0, done.stderr
        top = json.loads(done.stdout)["factors"][0]
        said = (top["sentence"], top["descriptive"], top["counterfactual"])
        assert [w in s for w, s in zip(words, said, strict=True)] == [True] * 3, said
    done = cli(*tbox, "explain", "--series", path.parent, "--format", "json")
    assert done.returncode == 0, done.stderr
    top = json.loads(done.stdout)[0]["factors"][0]
    assert words[1] in top["descriptive"] and words[2] in top["counterfactual"], top


def test_query_and_the_store_read_the_tbox_of_the_tbox_option(tmp_path: Path) -> None:
    """``affordnav --tbox X query`` queries the scene with X, and converts a ``.json`` scene
    with X; ``store add`` stores X as the TBox graph. (All three used the bundled TBox: the
    trolley was a "cart", the new affordance had no row, a scene with it "unknown affordance".)"""
    kb = edited_kb(tmp_path / "tbox", [(CART_MOVABLE_ONLY, TROLLEY_PUSHABLE)], PUSHABLE)
    tbox = ["--tbox", str(kb.tbox_path)]
    scene = corridor(SceneObject("cart_1", "cart", (BLOCKER,),
                                 {"movable": False, "pushable": False}), "scene_t000")
    path = save_json(scene, tmp_path / "scene")
    owl = tmp_path / "scene" / "scene_t000.owl"
    assert cli(*tbox, "convert", path, owl).returncode == 0
    label = tmp_path / "label.rq"
    label.write_text("# Question: what is the cart called?\n"
                     "PREFIX an: <https://w3id.org/affordnav/affordnav.owl#>\n"
                     "PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>\n"
                     "SELECT ?label WHERE { an:Cart rdfs:label ?label }\n", encoding="utf-8")
    for scene_file in (owl, path):
        done = cli(*tbox, "query", scene_file, "objects-and-states", "--format", "csv")
        assert done.returncode == 0, done.stderr
        classes = [row["affordanceClass"].rsplit("#", 1)[-1]
                   for row in csv.DictReader(done.stdout.splitlines())]
        assert classes == ["Movable", "Pushable"], done.stdout
        done = cli(*tbox, "query", scene_file, label, "--format", "csv")
        assert done.stdout.splitlines() == ["label", "trolley"], done.stderr
    assert cli("query", owl, label, "--format", "csv").stdout.splitlines() == ["label", "cart"]
    explained = tmp_path / "scene" / "scene_t000.explained.owl"
    assert cli(*tbox, "explain", owl, "--format", "owl").returncode == 0
    store = tmp_path / "store"
    done = cli(*tbox, "store", "add", store, explained)
    assert done.returncode == 0, done.stderr
    done = cli("store", "query", store, label, "--format", "csv")
    assert done.returncode == 0 and done.stdout.splitlines() == ["label", "trolley"], (
        done.stdout + done.stderr)

# -- 6. checking an edited TBox ------------------------------------------------------------


def test_validate_without_scenes_checks_the_knowledge_base(tmp_path: Path) -> None:
    ok = cli("validate")
    assert ok.returncode == 0 and "valid knowledge base" in ok.stdout
    # the annotation and the OWL axiom state the chair's affordance twice: drop one
    drifted = edited_tbox(tmp_path / "a", [(
        '<admitsAffordance rdf:resource="&an;Movable"/>\n'
        '        <rdfs:label xml:lang="en">chair</rdfs:label>',
        '<rdfs:label xml:lang="en">chair</rdfs:label>',
    )])
    done = cli("--tbox", drifted, "validate")
    assert done.returncode == 1
    assert f"{drifted}: admitted-affordance-without-only-axiom: an:Chair, an:Movable" in (
        done.stderr.splitlines())
    # a cost or effort rule that applies to nothing (a typo of the type, an affordance its
    # type does not admit) is never used: it was silently valid, its cost never took effect
    dead = edited_tbox(tmp_path / "c", [(
        '<appliesToAffordance rdf:resource="&an;Movable"/>',
        '<appliesToAffordance rdf:resource="&an;Moveable"/>',
    )], insert='''
    <owl:NamedIndividual rdf:about="&an;paper_chiar">
        <rdf:type rdf:resource="&an;CostRule"/>
        <inProfile rdf:resource="&an;paper"/>
        <appliesToType rdf:resource="&an;Chiar"/>
        <blockedCost rdf:datatype="&xsd;double">2.0</blockedCost>
        <clearedCost rdf:datatype="&xsd;double">1.0</clearedCost>
        <rdfs:label xml:lang="en">paper: chair (typo)</rdfs:label>
        <skos:definition xml:lang="en">Paper profile: an unmoved chair costs 2.</skos:definition>
    </owl:NamedIndividual>''')
    done = cli("--tbox", dead, "validate")
    assert done.returncode == 1, done.stderr
    assert done.stderr.splitlines() == [
        f"{dead}: rule-for-no-object-type: an:effort_cabinet_movable, an:Moveable",
        f"{dead}: rule-for-no-object-type: an:paper_chiar, an:Chiar",
    ]
    # a defect the compiler cannot work around: one line naming file, term and reason, exit 2
    two_defaults = edited_tbox(tmp_path / "b", [(
        '<isDefaultProfile rdf:datatype="&xsd;boolean">false</isDefaultProfile>',
        '<isDefaultProfile rdf:datatype="&xsd;boolean">true</isDefaultProfile>',
    )])
    for args in (["validate"], ["explain", "examples/library/scene_t000.owl"]):
        done = cli("--tbox", two_defaults, *args, cwd=Path(__file__).parent.parent)
        assert done.returncode == 2, done.stderr
        assert done.stderr.strip().splitlines() == [
            f"affordnav: {two_defaults}: an:isDefaultProfile: exactly one cost profile must be "
            "the default, found 2 (affordnav, paper)"
        ]


OFFICE_CHAIR = '''
    <owl:Class rdf:about="&an;OfficeChair">
        <rdfs:subClassOf rdf:resource="&an;Chair"/>
        <rdfs:label xml:lang="en">office chair</rdfs:label>
        <skos:definition xml:lang="en">A chair on castors.</skos:definition>
    </owl:Class>
'''


def test_a_subtype_added_in_the_tbox_leaves_the_scenes_of_its_supertype_valid(
    tmp_path: Path,
) -> None:
    """Adding ``OfficeChair ⊑ Chair`` (docs/ontology.md: "step 1 is enough") made every scene
    with a plain chair invalid: an object's type had to be a leaf, so chair_1 "has 0 object
    types (none)". An object's type is now its most specific asserted object type: a chair
    is still a chair, an object typed office chair and chair is an office chair, one typed
    office chair and cart has two types."""
    from affordnav.errors import ValidationFailed

    kb = edited_kb(tmp_path / "kb", insert=OFFICE_CHAIR)
    scene = Path(__file__).resolve().parent.parent / "examples" / "library" / "scene_t003.owl"
    expected = explain(load_input(scene).scene).sentence
    assert explain(load_input(scene, kb=kb).scene, kb=kb).sentence == expected
    done = cli("--tbox", tmp_path / "kb" / "affordnav.owl", "validate", scene)
    assert done.returncode == 0, done.stdout + done.stderr

    text = scene.read_text(encoding="utf-8")
    chair = '<rdf:type rdf:resource="https://w3id.org/affordnav/affordnav.owl#Chair"/>'
    assert text.count(chair) == 1, "the library scene at t3 has one chair"
    office = chair.replace("#Chair", "#OfficeChair")
    both = tmp_path / "both.owl"
    both.write_text(text.replace(chair, chair + office), encoding="utf-8")
    loaded = load_input(both, kb=kb).scene
    assert {o.type for o in loaded.objects if o.id == "chair_1"} == {"office_chair"}
    two = tmp_path / "two.owl"
    two.write_text(text.replace(chair, office + chair.replace("#Chair", "#Cart")),
                   encoding="utf-8")
    with pytest.raises(ValidationFailed, match=r"chair_1 .* has 2 object types \(Cart, "
                                               r"OfficeChair\)"):
        load_input(two, kb=kb)


def test_the_bundled_queries_name_an_object_by_its_most_specific_type(tmp_path: Path) -> None:
    """A scene whose chair is typed office chair and chair (Protégé asserts what you pick;
    valid, docs/shapes.md): objects-and-states gave each affordance twice, once per type."""
    from affordnav.outputs.query import run_query

    kb = edited_kb(tmp_path / "kb", insert=OFFICE_CHAIR)
    scene = Path(__file__).resolve().parent.parent / "examples" / "library" / "scene_t003.owl"
    chair = '<rdf:type rdf:resource="https://w3id.org/affordnav/affordnav.owl#Chair"/>'
    both = tmp_path / "both.owl"
    both.write_text(scene.read_text(encoding="utf-8").replace(
        chair, chair + chair.replace("#Chair", "#OfficeChair")), encoding="utf-8")
    result = run_query(both, "objects-and-states", kb=kb)
    rows = [dict(zip(result.columns, r, strict=True)) for r in result.values()]
    chairs = [r for r in rows if r["objectId"] == "chair_1"]
    assert [(r["type"], r["affordanceClass"]) for r in chairs] == [
        (vocab.AN + "OfficeChair", vocab.AN + "Movable")]


def test_a_class_renamed_in_the_tbox_but_not_in_the_scene_is_named(tmp_path: Path) -> None:
    """Protégé's rename refactoring changes the TBox, not the scenes that use the class: a
    scene whose chair is still typed an:Chair, with the TBox's class renamed an:Seat, said
    only that chair_1 "has 0 object types (none)". ObjectClassShape names the class."""
    renamed = edited_tbox(tmp_path / "kb", [('"&an;Chair"', '"&an;Seat"')])
    scene = Path(__file__).resolve().parent.parent / "examples" / "library" / "scene_t003.owl"
    done = cli("--tbox", renamed, "validate", scene)
    assert done.returncode == 1, done.stdout + done.stderr
    lines = done.stdout.splitlines() + done.stderr.splitlines()
    assert any("chair_1" in line and "is typed <https://w3id.org/affordnav/affordnav.owl#Chair>,"
               " a class the TBox does not declare (renamed or misspelt?)" in line
               for line in lines), lines
