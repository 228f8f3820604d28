"""The TBox declares what the code names, and tbox.py reads its data correctly."""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from pathlib import Path

import owlready2
import pytest
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.collection import Collection
from rdflib.namespace import OWL, RDF, RDFS, SKOS, XSD

from affordnav.errors import TBoxError
from affordnav.knowledge import model, tbox, vocab
from affordnav.knowledge.base import bundled
from affordnav.reasoning.semantics import object_semantics
from affordnav.resources import tbox_path

ROOT = Path(__file__).resolve().parent.parent
AN = vocab.AN
SWRL = "http://www.w3.org/2003/11/swrl#"

_SECTION_KIND = {
    "classes": OWL.Class,
    "object properties": OWL.ObjectProperty,
    "data properties": OWL.DatatypeProperty,
    "annotation properties": OWL.AnnotationProperty,
    "named individuals": OWL.NamedIndividual,
}


def _vocab_terms() -> list[tuple[str, URIRef]]:
    """(section, IRI) for every ``AN.x`` in vocab.py, the section from its ``# ...`` comment."""
    terms: list[tuple[str, URIRef]] = []
    section = ""
    vocab_source = ROOT / "src/affordnav/knowledge/vocab.py"
    for line in vocab_source.read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            section = next((k for k in _SECTION_KIND if line[2:].startswith(k)), "")
        for name in re.findall(r"\bAN\.(\w+)", line):
            if section:
                terms.append((section, AN[name]))
    return terms


@pytest.fixture(scope="module")
def g() -> Graph:
    return bundled().tbox


@pytest.fixture(scope="module")
def v() -> tbox.Vocabulary:
    return bundled().vocabulary


# -- declarations, labels, definitions -----------------------------------------------------


def test_vocab_py_sections_were_found() -> None:
    sections = {s for s, _ in _vocab_terms()}
    assert sections == set(_SECTION_KIND)
    module_terms = {
        value
        for value in vars(vocab).values()
        if isinstance(value, URIRef) and str(value).startswith(str(AN))
    }
    assert module_terms == {term for _, term in _vocab_terms()}


@pytest.mark.parametrize(("section", "term"), _vocab_terms(), ids=lambda t: str(t).split("#")[-1])
def test_every_vocab_term_is_declared_with_its_kind(g: Graph, section: str, term: URIRef) -> None:
    expected = _SECTION_KIND[section]
    kinds = {k for k in g.objects(term, RDF.type) if k in _SECTION_KIND.values()}
    assert kinds == {expected}, f"{term} declared as {kinds}, vocab.py says {section}"


def _an_terms(g: Graph) -> set[URIRef]:
    return {
        s
        for kind in _SECTION_KIND.values()
        for s in g.subjects(RDF.type, kind)
        if isinstance(s, URIRef) and str(s).startswith(str(AN))
    }


def test_every_term_has_an_english_label_and_a_definition(g: Graph) -> None:
    terms = _an_terms(g)
    assert len(terms) > 90
    for term in terms:
        labels = [o for o in g.objects(term, RDFS.label) if isinstance(o, Literal)]
        assert any(lit.language == "en" for lit in labels), f"{term} has no English label"
        assert g.value(term, SKOS.definition) is not None, f"{term} has no skos:definition"


def test_no_punning_in_the_tbox(g: Graph) -> None:
    for term in _an_terms(g):
        kinds = {k for k in g.objects(term, RDF.type) if k in _SECTION_KIND.values()}
        assert len(kinds) == 1, f"{term} is punned: {kinds}"


def test_ontology_header_and_version_match_pyproject(g: Graph) -> None:
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    onto = URIRef(vocab.ONTOLOGY_IRI)
    assert (onto, RDF.type, OWL.Ontology) in g
    assert g.value(onto, OWL.versionIRI) == URIRef(
        f"https://w3id.org/affordnav/{version}/affordnav.owl"
    )
    assert str(g.value(onto, OWL.versionInfo)) == version
    dcterms = "http://purl.org/dc/terms/"
    for prop in ("license", "creator", "description"):
        assert g.value(onto, URIRef(dcterms + prop)) is not None, prop
    assert vocab.ONTOLOGY_IRI.rsplit("/", 1)[-1] == tbox_path().name


# -- the type → affordance model -----------------------------------------------------------


def _restrictions(g: Graph, cls: URIRef, kind: URIRef) -> set[URIRef]:
    """Affordance classes in ``cls ⊑ ∃/∀ hasAffordance.X`` (unions flattened)."""
    found: set[URIRef] = set()
    for r in g.objects(cls, RDFS.subClassOf):
        if g.value(r, OWL.onProperty) != vocab.hasAffordance:
            continue
        filler = g.value(r, kind)
        if isinstance(filler, URIRef):
            found.add(filler)
        elif isinstance(filler, BNode):
            members = g.value(filler, OWL.unionOf)
            found.update(m for m in Collection(g, members) if isinstance(m, URIRef))
    return found


PAPER_MODEL = {
    "chair": {"movable"},
    "door": {"openable"},
    "cabinet": {"movable", "openable"},
    "person": {"can_step_aside"},
    "cart": {"movable"},
}


def test_types_admit_the_papers_affordances(v: tbox.Vocabulary) -> None:
    assert {name: set(info.affordances) for name, info in v.types.items()} == PAPER_MODEL


def test_admits_annotations_mirror_the_owl_axioms(g: Graph, v: tbox.Vocabulary) -> None:
    for info in v.types.values():
        admitted = {URIRef(v.affordance_iri(a)) for a in info.affordances}
        cls = URIRef(info.iri)
        assert _restrictions(g, cls, OWL.someValuesFrom) == admitted, info.name
        assert _restrictions(g, cls, OWL.allValuesFrom) == admitted, info.name


def test_landmarks_are_not_obstacles(g: Graph, v: tbox.Vocabulary) -> None:
    assert v.landmarks == {"bookshelf": str(AN.Bookshelf)}
    assert "bookshelf" not in v.types
    assert (AN.Bookshelf, RDFS.subClassOf, vocab.SemanticObject) not in g


def test_helper_classes_below_semantic_object_are_not_types(v: tbox.Vocabulary) -> None:
    assert "passable_object" not in v.types
    assert "affords_moving" not in v.types


def test_names_and_iris_round_trip(v: tbox.Vocabulary) -> None:
    assert model.snake_case("CanStepAside") == "can_step_aside"
    assert model.snake_case("GridMap") == "grid_map"
    assert model.name_of(str(AN.Cabinet)) == "cabinet"
    for name in v.types:
        assert v.type_name(v.type_iri(name)) == name
    for name in v.affordances:
        assert v.affordance_name(v.affordance_iri(name)) == name
    with pytest.raises(KeyError):
        v.type_name(str(AN.Bookshelf))


def test_affordance_state_names_and_verbs(v: tbox.Vocabulary) -> None:
    openable = v.affordances["openable"]
    assert (openable.verb, openable.past_participle) == ("open", "opened")
    assert (openable.state_label(True), openable.state_label(False)) == ("open", "closed")
    movable = v.affordances["movable"]
    assert (movable.fulfilled_label, movable.unfulfilled_label) == ("moved", "not moved")
    step = v.affordances["can_step_aside"]
    assert (step.verb, step.fulfilled_label, step.unfulfilled_label) == (
        "step aside",
        "stepped aside",
        "in the way",
    )


def test_vocabulary_is_cached_and_frozen(v: tbox.Vocabulary) -> None:
    assert bundled().vocabulary is v
    assert bundled().tbox is bundled().tbox
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.default_profile = "paper"  # type: ignore[misc]
    with pytest.raises(TypeError):
        v.types["sofa"] = v.types["chair"]  # type: ignore[index]


# -- costs and profiles --------------------------------------------------------------------


def test_paper_costs(v: tbox.Vocabulary) -> None:
    paper = v.profile("paper")
    assert paper.criterion.query == "passable-all-fulfilled"
    assert paper.criterion.passable_class is None
    assert paper.free_cell_cost == 1.0
    assert [paper.cell_cost("door", p) for p in (False, True)] == [5.0, 1.0]
    assert [paper.cell_cost("person", p) for p in (False, True)] == [8.0, 1.0]
    for impassable in ("chair", "cart", "cabinet"):
        assert [paper.cell_cost(impassable, p) for p in (False, True)] == [math.inf, 1.0]


def test_default_profile_is_affordnav(v: tbox.Vocabulary) -> None:
    assert v.default_profile == "affordnav"
    assert v.profile() is v.profiles["affordnav"]
    assert v.profile().criterion.passable_class == str(vocab.PassableObject)
    assert v.profile().criterion.query is None
    assert not v.profiles["paper"].is_default


def test_cabinet_opened_only_is_passable_under_affordnav_not_under_paper() -> None:
    """What the rules (R2, affordnav) and the query (paper) conclude, tabulated."""
    kb = bundled()
    semantics = object_semantics(kb)
    states = {"openable": True, "movable": False}
    assert semantics.cell_cost(kb.profile("affordnav"), "cabinet", states) == 1.0
    assert semantics.cell_cost(kb.profile("paper"), "cabinet", states) == math.inf
    both = {"openable": True, "movable": True}
    assert semantics.cell_cost(kb.profile("paper"), "cabinet", both) == 1.0


def test_object_without_affordance_states_stays_blocked() -> None:
    kb = bundled()
    semantics = object_semantics(kb)
    for profile in kb.vocabulary.profiles.values():
        assert semantics.cell_cost(profile, "chair", {}) == math.inf


def test_cell_cost_rejects_unknown_types_and_profiles(v: tbox.Vocabulary) -> None:
    with pytest.raises(KeyError, match="sofa"):
        v.profile().cell_cost("sofa", True)
    with pytest.raises(KeyError, match="nonsense"):
        v.profile("nonsense")


def test_every_type_has_a_cost_rule_in_every_profile(v: tbox.Vocabulary) -> None:
    for profile in v.profiles.values():
        assert set(profile.rules) == set(v.types), profile.name


def test_effort_ordering(v: tbox.Vocabulary) -> None:
    step = v.effort("person", "can_step_aside")
    open_door = v.effort("door", "openable")
    move_chair = v.effort("chair", "movable")
    assert step < open_door < move_chair
    assert v.effort("cabinet", "movable") > move_chair  # the EffortRule override
    assert v.effort("cabinet", "openable") == open_door
    with pytest.raises(KeyError):
        v.effort("chair", "openable")


def test_the_tbox_writes_no_infinite_literal(g: Graph) -> None:
    """Impassable is the boolean an:impassableWhileBlocked, not "INF"^^xsd:double, so every
    RDF and OWL tool reads and writes the TBox without special handling."""
    for _s, _p, o in g:
        if isinstance(o, Literal) and o.datatype in (XSD.double, XSD.float, XSD.decimal):
            assert math.isfinite(float(o)), o
    assert g.value(AN.paper_chair, vocab.impassableWhileBlocked) == Literal(True)
    assert g.value(AN.paper_chair, vocab.blockedCost) is None
    world = owlready2.World()
    onto = world.get_ontology(tbox_path().as_uri()).load()
    assert onto.paper_chair.impassableWhileBlocked in (True, [True])
    assert onto.paper_door.blockedCost in (5.0, [5.0])
    world.close()


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        ('an:paper_door an:impassableWhileBlocked true .', "states both blockedCost"),
        ('an:paper_chair an:blockedCost "INF"^^xsd:double .', "states both blockedCost"),
    ],
)
def test_contradictory_blocked_costs_are_a_tbox_error(edit: str, reason: str) -> None:
    with pytest.raises(tbox.TBoxError, match=reason):
        tbox.vocabulary_from_graph(_edited_tbox(edit))


def test_an_infinite_blocked_cost_is_refused_with_the_fix() -> None:
    graph = _edited_tbox("")
    graph.remove((AN.paper_chair, vocab.impassableWhileBlocked, None))
    graph.add((AN.paper_chair, vocab.blockedCost, Literal("INF", datatype=XSD.double)))
    with pytest.raises(tbox.TBoxError, match="write impassableWhileBlocked true"):
        tbox.vocabulary_from_graph(graph)


def _edited_tbox(extra: str) -> Graph:
    """The TBox plus some Turtle, as a knowledge engineer might add in Protégé."""
    graph = Graph()
    for triple in bundled().tbox:
        graph.add(triple)
    graph.parse(
        data="@prefix an: <https://w3id.org/affordnav/affordnav.owl#> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n" + extra,
        format="turtle",
    )
    return graph


def test_subtype_inherits_affordances_cost_rules_and_efforts() -> None:
    graph = _edited_tbox(
        'an:OfficeChair a owl:Class ; rdfs:subClassOf an:Chair ; rdfs:label "office chair"@en .'
    )
    v = tbox.vocabulary_from_graph(graph)
    assert v.types["office_chair"].affordances == ("movable",)
    assert v.types["office_chair"].leaf and not v.types["chair"].leaf
    assert v.profile("paper").cell_cost("office_chair", False) == math.inf
    assert v.effort("office_chair", "movable") == v.effort("chair", "movable")


def test_costs_come_from_the_tbox_not_python() -> None:
    graph = _edited_tbox("")
    graph.set((AN.paper_door, vocab.blockedCost, Literal("7.5", datatype=XSD.double)))
    assert tbox.vocabulary_from_graph(graph).profile("paper").cell_cost("door", False) == 7.5


@pytest.mark.parametrize(("edit", "term", "reason"), [
    ("an:affordnav an:freeCellCost 2.0 .", "an:affordnav", "freeCellCost"),
    ('an:allAffordancesFulfilled an:passableClass an:PassableObject .',
     "an:allAffordancesFulfilled", "exactly one of"),
    ('an:Sofa a owl:Class ; rdfs:subClassOf an:SemanticObject ; rdfs:label "sofa"@en ; '
     "an:admitsAffordance an:Movable .", "an:Sofa", "has no cost rule in profile"),
    ("an:Chair an:admitsAffordance an:Cell .", "an:Chair", "not an affordance class"),
])
def test_tbox_defects_name_the_term_and_the_reason(edit: str, term: str, reason: str) -> None:
    graph = _edited_tbox(edit)
    if "freeCellCost" in edit:  # a second value: the property is functional
        graph.remove((AN.affordnav, vocab.freeCellCost, Literal(1.0)))
        graph.set((AN.affordnav, vocab.freeCellCost, Literal(-1.0)))
    with pytest.raises(TBoxError) as info:
        tbox.vocabulary_from_graph(graph, source="edited.owl")
    assert str(info.value).startswith(f"edited.owl: {term}: ")
    assert reason in str(info.value)
    assert info.value.exit_code == 2 and "\n" not in str(info.value)


def test_an_ill_typed_boolean_is_a_tbox_error_not_false() -> None:
    """"yes"^^xsd:boolean is no xsd:boolean; rdflib reads it as False, so the chair's rule
    silently lost its impassable flag (and then asked for a blockedCost)."""
    graph = _edited_tbox("")
    graph.set((AN.paper_chair, vocab.impassableWhileBlocked, Literal("yes", datatype=XSD.boolean)))
    with pytest.raises(TBoxError) as info:
        tbox.vocabulary_from_graph(graph, source="edited.owl")
    assert str(info.value) == ("edited.owl: an:paper_chair: an:impassableWhileBlocked must be "
                               "an xsd:boolean (true or false), found an ill-typed xsd:boolean")


def test_two_default_profiles_are_rejected() -> None:
    graph = _edited_tbox('an:paper an:isDefaultProfile "true"^^xsd:boolean .')
    graph.remove((AN.paper, vocab.isDefaultProfile, Literal(False)))
    with pytest.raises(tbox.TBoxError, match="isDefaultProfile"):
        tbox.vocabulary_from_graph(graph)


# -- SWRL rules ----------------------------------------------------------------------------

EXPECTED_RULES = {
    "Scene(?s), hasObject(?s, ?x), hasAffordance(?x, ?a), fulfilled(?a, false)"
    " -> InterventionCandidate(?a)",
    "hasAffordance(?x, ?a), Openable(?a), fulfilled(?a, true) -> PassableObject(?x)",
    "hasAffordance(?x, ?a), Movable(?a), fulfilled(?a, true) -> PassableObject(?x)",
    "hasAffordance(?x, ?a), CanStepAside(?a), fulfilled(?a, true) -> PassableObject(?x)",
    "Chair(?x) -> AffordsMoving(?x)",
    "Door(?x) -> AffordsOpening(?x)",
    "Cabinet(?x) -> AffordsMoving(?x), AffordsOpening(?x)",
    "Person(?x) -> AffordsSteppingAside(?x)",
    "Cart(?x) -> AffordsMoving(?x)",
}


def test_owlready2_loads_the_swrl_rules_in_a_fresh_world() -> None:
    world = owlready2.World()
    onto = world.get_ontology(tbox_path().as_uri()).load()
    assert {str(rule) for rule in onto.rules()} == EXPECTED_RULES
    assert len(list(world.rules())) == len(EXPECTED_RULES)
    world.close()


def _atoms(g: Graph, imp: URIRef | BNode, part: str) -> list[URIRef | BNode]:
    return list(Collection(g, g.value(imp, URIRef(SWRL + part))))  # type: ignore[arg-type]


def test_rules_are_dl_safe_and_use_only_plain_atoms(g: Graph) -> None:
    allowed = {
        URIRef(SWRL + k) for k in ("ClassAtom", "IndividualPropertyAtom", "DatavaluedPropertyAtom")
    }
    imps = list(g.subjects(RDF.type, URIRef(SWRL + "Imp")))
    assert len(imps) == len(EXPECTED_RULES)
    for imp in imps:
        assert g.value(imp, RDFS.label) is not None, "SWRLTab shows rdfs:label as the rule name"
        body_vars: set[URIRef] = set()
        for part in ("body", "head"):
            for atom in _atoms(g, imp, part):
                assert g.value(atom, RDF.type) in allowed
                args = [g.value(atom, URIRef(SWRL + f"argument{i}")) for i in (1, 2)]
                variables = {a for a in args if (a, RDF.type, URIRef(SWRL + "Variable")) in g}
                if part == "body":
                    body_vars |= variables
                else:
                    assert variables <= body_vars, f"unsafe head variable in {imp}"


def test_the_relations_come_from_the_tbox() -> None:
    """The phrases of the directions and the distance bands, as a knowledge engineer edits
    them: a third band with its own bound is used with no code change."""
    graph = _edited_tbox('an:medium a an:DistanceRelation ; an:maxDistanceToRobot 6.0 .')
    graph.set((AN.front, vocab.phrase, Literal("ahead of me", lang="en")))
    relations = tbox.vocabulary_from_graph(graph).relations
    assert relations.phrases["front"] == "ahead of me"
    assert relations.distances == (("near", 3.0), ("medium", 6.0), ("far", math.inf))
    assert [relations.distance_of(d) for d in (0.0, 3.0, 3.1, 6.0, 6.5)] == [
        "near", "near", "medium", "medium", "far"]


@pytest.mark.parametrize(("edit", "term", "reason"), [
    ("an:medium a an:DistanceRelation .", "an:maxDistanceToRobot",
     "must have no bound (the one beyond all others), found 2 (far, medium)"),
    ("an:medium a an:DistanceRelation ; an:maxDistanceToRobot 3.0 .", "an:medium, an:near",
     "same distance (3)"),
    ('an:medium a an:DistanceRelation ; an:maxDistanceToRobot "-1"^^xsd:double .', "an:medium",
     "finite number of cells (0 or more), found -1"),
    ("", "an:right", "lacks an:phrase"),  # the phrase deleted
])
def test_broken_relations_name_the_term_and_the_reason(edit: str, term: str, reason: str) -> None:
    graph = _edited_tbox(edit)
    if not edit:
        graph.remove((AN.right, vocab.phrase, None))
    with pytest.raises(TBoxError) as info:
        tbox.vocabulary_from_graph(graph, source="edited.owl")
    assert str(info.value).startswith(f"edited.owl: {term}: ")
    assert reason in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("english", ['"cabinet"@en-GB', '"cabinet"@EN', '"cabinet"@en-us'])
def test_a_translation_beside_a_regional_english_label_is_not_the_word_used(english: str) -> None:
    """Before, only an untagged or exactly ``@en`` literal was preferred: beside
    ``"cabinet"@en-GB`` (as Protégé writes with its language set to British English) a
    German ``"Schrank"@de`` sorted first, and the robot asked to "open the schrank"."""
    graph = _edited_tbox("")
    graph.remove((AN.Cabinet, RDFS.label, None))
    graph.remove((AN.Openable, vocab.verb, None))
    graph.parse(data="@prefix an: <https://w3id.org/affordnav/affordnav.owl#> .\n"
                "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
                f'an:Cabinet rdfs:label {english}, "Schrank"@de .\n'
                f'an:Openable an:verb "open"@en-GB, "\\u00f6ffnen"@de .', format="turtle")
    v = tbox.vocabulary_from_graph(graph)
    assert v.types["cabinet"].label == "cabinet"
    assert v.affordances["openable"].verb == "open"


def test_a_type_without_a_label_is_named_with_the_rdfs_prefix() -> None:
    """A subclass added in Protégé without a label: before, the line said
    ``lacks <http://www.w3.org/2000/01/rdf-schema#label>``."""
    graph = _edited_tbox('an:OfficeChair a owl:Class ; rdfs:subClassOf an:Chair .')
    with pytest.raises(TBoxError) as caught:
        tbox.vocabulary_from_graph(graph, source="my.owl")
    assert str(caught.value) == "my.owl: an:OfficeChair: lacks rdfs:label"


@pytest.mark.parametrize(("edit", "term", "reason"), [
    ('an:Openable an:interventionEffort "4.0"^^xsd:double .', "an:Openable",
     "has 2 values of an:interventionEffort ('2.0', '4.0'); it takes one"),
    ("an:affordnav_door an:appliesToType an:Cabinet .", "an:affordnav_door",
     "has 2 values of an:appliesToType (an:Cabinet, an:Door); it takes one"),
    ('an:paper_door an:blockedCost "7.0"^^xsd:double .', "an:paper_door",
     "has 2 values of an:blockedCost"),
    ('an:CanStepAside an:performedByObject false .', "an:CanStepAside",
     "has 2 values of an:performedByObject"),
], ids=["effort", "cost rule type", "blocked cost", "switch"])
def test_a_second_value_added_beside_the_first_is_one_line_not_a_random_pick(
    edit: str, term: str, reason: str,
) -> None:
    """Protégé adds a value beside the old one as readily as it replaces it. Before, one of
    the two was used, whichever rdflib returned first: an effort of 2 or 4, a cost rule for
    the door or the cabinet, without a word."""
    graph = _edited_tbox(edit)
    with pytest.raises(TBoxError) as info:
        tbox.vocabulary_from_graph(graph, source="edited.owl")
    assert str(info.value).startswith(f"edited.owl: {term}: ") and reason in str(info.value)
    assert "\n" not in str(info.value)
