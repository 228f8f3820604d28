"""The tabulated object semantics equal the engines run on whole scenes.

``reasoning/semantics.py`` answers "what do the rules and queries conclude about an object of
this type in these states?" from a table computed once per knowledge base. These tests run the
rule engine, the candidate query and each profile's passability criterion on random whole
scenes and compare, object by object; and they check that a rule which is not object-local is
refused rather than tabulated wrongly.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.errors import TBoxError
from affordnav.explanation.explainer import reason
from affordnav.knowledge.base import KnowledgeBase, bundled
from affordnav.reasoning.semantics import Pattern, object_semantics
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from kb_edits import edited_kb

KB = bundled()
TYPES = sorted(KB.vocabulary.types)


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    """Up to 8 objects of any type, any subset of their affordances, any states."""
    n = draw(st.integers(1, 8))
    objects = []
    for i in range(n):
        kind = draw(st.sampled_from(TYPES))
        affs = KB.vocabulary.types[kind].affordances
        kept = draw(st.lists(st.sampled_from(affs), min_size=1, max_size=len(affs), unique=True))
        states = {a: draw(st.booleans()) for a in kept}
        objects.append(SceneObject(f"{kind}_{i}", kind, ((i + 1, 0),), states))
    return Scene(GridMap.empty(n + 2, 1), Robot((0, 0), Heading.EAST),
                 Task((0, 0), (n + 1, 0), "bookshelf"), tuple(objects), 0, "random")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_the_table_equals_the_engines_on_whole_scenes(scene: Scene) -> None:
    assert_table_equals_the_engines(scene, KB)


def assert_table_equals_the_engines(scene: Scene, kb: KnowledgeBase) -> None:
    """For every profile, each object's tabulated candidates and passability are what the
    rules and queries conclude on the whole scene."""
    semantics = object_semantics(kb)
    for profile in kb.vocabulary.profiles.values():
        reasoned = reason(scene, profile, kb=kb, validate=False)
        by_object: dict[str, list[str]] = {}
        for pair in reasoned.pairs:
            by_object.setdefault(pair.object_id, []).append(pair.affordance)
        for obj in scene.objects:
            said = semantics.conclusions(Pattern.of(obj.type, obj.affordances))
            assert said.passable[profile.name] == (obj.id in reasoned.passable), (obj, profile)
            assert said.candidates == tuple(sorted(by_object.get(obj.id, ()))), obj


def test_every_pattern_is_tabulated_ahead_and_unfulfilled_ones_are_candidates() -> None:
    table = object_semantics(KB)._table
    for kind, info in KB.vocabulary.types.items():
        full = Pattern.of(kind, dict.fromkeys(info.affordances, False))
        assert full in table
        assert table[full].candidates == info.affordances
        done = Pattern.of(kind, dict.fromkeys(info.affordances, True))
        assert table[done].candidates == () and all(table[done].passable.values())


NON_LOCAL = '''
    <swrl:Variable rdf:about="&var;y"/>
    <swrl:Imp>
        <rdfs:label>X_blocked_by_a_neighbour</rdfs:label>
        <swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>
        <swrl:body>
            <swrl:AtomList>
                <rdf:first>
                    <swrl:IndividualPropertyAtom>
                        <swrl:propertyPredicate rdf:resource="&an;hasDirection"/>
                        <swrl:argument1 rdf:resource="&var;x"/>
                        <swrl:argument2 rdf:resource="&var;y"/>
                    </swrl:IndividualPropertyAtom>
                </rdf:first>
                <rdf:rest rdf:resource="&rdf;nil"/>
            </swrl:AtomList>
        </swrl:body>
        <swrl:head>
            <swrl:AtomList>
                <rdf:first>
                    <swrl:ClassAtom>
                        <swrl:classPredicate rdf:resource="&an;PassableObject"/>
                        <swrl:argument1 rdf:resource="&var;x"/>
                    </swrl:ClassAtom>
                </rdf:first>
                <rdf:rest rdf:resource="&rdf;nil"/>
            </swrl:AtomList>
        </swrl:head>
    </swrl:Imp>
'''


def test_a_rule_that_is_not_object_local_is_refused(tmp_path: Path) -> None:
    kb = edited_kb(tmp_path, insert=NON_LOCAL)
    with pytest.raises(TBoxError, match="X_blocked_by_a_neighbour.*hasDirection"):
        object_semantics(kb)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_the_compiled_rules_give_the_engine_s_triples(scene: Scene) -> None:
    """``infer_scene`` (the rules' conclusions instantiated per object pattern) equals the
    native engine run on the scene's own ABox, triple for triple."""
    from affordnav.reasoning.rules import infer
    from affordnav.reasoning.semantics import infer_scene
    from affordnav.scene.owl_io import scene_to_graph

    abox = scene_to_graph(scene, KB)
    assert set(infer_scene(scene, abox, KB)) == set(infer(abox, KB))


def test_the_compiled_rules_follow_a_disabled_rule(tmp_path: Path) -> None:
    from affordnav.reasoning.rules import infer
    from affordnav.reasoning.semantics import infer_scene
    from affordnav.scene.owl_io import scene_to_graph

    on = ('<rdfs:label>R1_intervention_candidate</rdfs:label>\n'
          '        <rdfs:comment xml:lang="en">An unfulfilled affordance of an object in the '
          'scene is an intervention candidate.</rdfs:comment>\n'
          '        <swrla:isRuleEnabled rdf:datatype="&xsd;boolean">true</swrla:isRuleEnabled>')
    kb = edited_kb(tmp_path, [(on, on.replace(">true<", ">false<"))])
    scene = Scene(GridMap.empty(4, 1), Robot((0, 0)), Task((0, 0), (3, 0), "bookshelf"),
                  (SceneObject("door_1", "door", ((1, 0),), {"openable": False}),), 0, "d")
    abox = scene_to_graph(scene, kb)
    compiled = set(infer_scene(scene, abox, kb))
    assert compiled == set(infer(abox, kb))
    assert not any("InterventionCandidate" in str(o) for _s, _p, o in compiled)


NAMED_INDIVIDUAL = '''
    <swrl:Variable rdf:about="&var;y"/>
    <swrl:Imp>
        <rdfs:label>X_flag_when_one_is_passable</rdfs:label>
        <swrl:body><swrl:AtomList>
            <rdf:first><swrl:ClassAtom>
                <swrl:classPredicate rdf:resource="&an;PassableObject"/>
                <swrl:argument1 rdf:resource="&var;x"/>
            </swrl:ClassAtom></rdf:first>
            <rdf:rest rdf:resource="&rdf;nil"/>
        </swrl:AtomList></swrl:body>
        <swrl:head><swrl:AtomList>
            <rdf:first><swrl:ClassAtom>
                <swrl:classPredicate rdf:resource="&an;Flagged"/>
                <swrl:argument1 rdf:resource="&an;front"/>
            </swrl:ClassAtom></rdf:first>
            <rdf:rest rdf:resource="&rdf;nil"/>
        </swrl:AtomList></swrl:head>
    </swrl:Imp>
    <swrl:Imp>
        <rdfs:label>X_all_passable_when_flagged</rdfs:label>
        <swrl:body><swrl:AtomList>
            <rdf:first><swrl:ClassAtom>
                <swrl:classPredicate rdf:resource="&an;Flagged"/>
                <swrl:argument1 rdf:resource="&an;front"/>
            </swrl:ClassAtom></rdf:first>
            <rdf:rest><swrl:AtomList>
                <rdf:first><swrl:ClassAtom>
                    <swrl:classPredicate rdf:resource="&an;SemanticObject"/>
                    <swrl:argument1 rdf:resource="&var;y"/>
                </swrl:ClassAtom></rdf:first>
                <rdf:rest rdf:resource="&rdf;nil"/>
            </swrl:AtomList></rdf:rest>
        </swrl:AtomList></swrl:body>
        <swrl:head><swrl:AtomList>
            <rdf:first><swrl:ClassAtom>
                <swrl:classPredicate rdf:resource="&an;PassableObject"/>
                <swrl:argument1 rdf:resource="&var;y"/>
            </swrl:ClassAtom></rdf:first>
            <rdf:rest rdf:resource="&rdf;nil"/>
        </swrl:AtomList></swrl:head>
    </swrl:Imp>
'''


def test_a_rule_naming_an_individual_is_refused(tmp_path: Path) -> None:
    """``PassableObject(?x) -> Flagged(an:front)`` and ``Flagged(an:front) ^
    SemanticObject(?y) -> PassableObject(?y)``: one passable object makes every object
    passable. The table, computed over all patterns in one ABox, called a closed door passable
    that the engine, on a scene with that door alone, did not; such rules are refused."""
    kb = edited_kb(tmp_path, insert=NAMED_INDIVIDUAL)
    with pytest.raises(TBoxError) as info:
        object_semantics(kb)
    message = str(info.value)
    assert "X_all_passable_when_flagged" in message and "names the individual" in message
    assert str(kb.source) in message and "\n" not in message
