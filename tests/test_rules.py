"""Tests of affordnav.reasoning.rules: SWRL parsing, the native engine, and native == Pellet."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, Namespace, URIRef

import affordnav.knowledge.vocab as v
from affordnav.errors import ReasonerError, TBoxError
from affordnav.knowledge.base import bundled
from affordnav.knowledge.rules import compile_rules
from affordnav.knowledge.swrl import (
    SWRL,
    ClassAtom,
    DataPropertyAtom,
    DifferentFromAtom,
    ObjectPropertyAtom,
    RuleError,
    SameAsAtom,
    Var,
    parse_rules,
)
from affordnav.reasoning.rules import infer
from affordnav.reasoning.rules.native import canonical
from tracked import tracked

DATA = Path(__file__).parent / "data" / "rules"
EX = Namespace("http://example.org/fixture#")
S = Namespace("http://example.org/scene#")
AN = v.AN
REPO = Path(__file__).resolve().parent.parent


def fixture(name: str) -> Graph:
    return Graph().parse(DATA / f"{name}.owl", format="xml")


def values(graph: Graph) -> set[tuple]:
    """Triples compared by value (literals canonicalised)."""
    return {(s, p, canonical(o)) for s, p, o in graph}


# --- parser --------------------------------------------------------------------------------


def test_parse_basic_fixture_atoms() -> None:
    rules = {r.name: r for r in parse_rules(fixture("basic"))}
    assert set(rules) == {"candidate", "passable", "reach_start", "reach_step", "near_flag",
                          "priority", "needs_action"}
    x, a = Var("urn:swrl:var#x"), Var("urn:swrl:var#a")
    assert rules["candidate"].body == (
        ClassAtom(EX.Object, x),
        ObjectPropertyAtom(EX.hasAff, x, a),
        DataPropertyAtom(EX.fulfilled, a, Literal(False)),
    )
    assert rules["candidate"].head == (ClassAtom(EX.Candidate, a),)
    assert rules["near_flag"].body == (ObjectPropertyAtom(EX.hasDistance, x, EX.near),)
    assert rules["priority"].head == (
        DataPropertyAtom(EX.priority, a, Literal(1, datatype=XSD.integer)),)
    assert str(rules["candidate"]) == (
        'Object(?x) ^ hasAff(?x, ?a) ^ fulfilled(?a, "false"^^<http://www.w3.org/2001/XMLSchema'
        '#boolean>) -> Candidate(?a)')


def test_parse_equality_atoms() -> None:
    rules = {r.name: r for r in parse_rules(fixture("equality"))}
    x, y = Var("urn:swrl:var#x"), Var("urn:swrl:var#y")
    assert rules["twins"].head == (SameAsAtom(x, y),)
    assert rules["distinct"].body[1] == DifferentFromAtom(x, y)


def test_parse_real_tbox_rules() -> None:
    rules = {r.name: r for r in bundled().rules.rules}
    assert "R1_intervention_candidate" in rules
    r1 = rules["R1_intervention_candidate"]
    assert r1.head == (ClassAtom(v.InterventionCandidate, Var(
        str(next(iter(r1.head_variables())).iri))),)
    assert any(isinstance(a, DataPropertyAtom) and a.prop == v.fulfilled and
               a.value == Literal(False) for a in r1.body)


@pytest.mark.parametrize("name, message", [
    ("builtin", "built-ins"),
    ("unsafe", "not DL-safe, head variable(s) ?y"),
    ("mixed", "both for individuals and data values"),
])
def test_rejected_rules(name: str, message: str) -> None:
    with pytest.raises(RuleError, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("?", r"\?")):
        parse_rules(fixture(f"reject_{name}"))


def _one_atom_rule(g: Graph, body_atom: BNode, head_cls: URIRef) -> None:
    imp, head_atom, b, h = BNode(), BNode(), BNode(), BNode()
    g.add((imp, RDF.type, SWRL.Imp))
    for lst, atom in ((b, body_atom), (h, head_atom)):
        g.add((lst, RDF.type, SWRL.AtomList))
        g.add((lst, RDF.first, atom))
        g.add((lst, RDF.rest, RDF.nil))
    g.add((imp, SWRL.body, b))
    g.add((imp, SWRL.head, h))
    g.add((head_atom, RDF.type, SWRL.ClassAtom))
    g.add((head_atom, SWRL.classPredicate, head_cls))
    g.add((head_atom, SWRL.argument1, URIRef("urn:swrl:var#x")))
    g.add((URIRef("urn:swrl:var#x"), RDF.type, SWRL.Variable))


def test_rejects_class_expression_and_data_range() -> None:
    g = Graph()
    atom, restriction = BNode(), BNode()
    g.add((restriction, RDF.type, OWL.Restriction))
    g.add((atom, RDF.type, SWRL.ClassAtom))
    g.add((atom, SWRL.classPredicate, restriction))
    g.add((atom, SWRL.argument1, URIRef("urn:swrl:var#x")))
    _one_atom_rule(g, atom, EX.Flagged)
    with pytest.raises(RuleError, match="must be a named entity"):
        parse_rules(g)
    g = Graph()
    atom = BNode()
    g.add((atom, RDF.type, SWRL.DataRangeAtom))
    _one_atom_rule(g, atom, EX.Flagged)
    with pytest.raises(RuleError, match="data-range"):
        parse_rules(g)


def test_rejects_an_undeclared_variable() -> None:
    """``?y`` written without its ``swrl:Variable`` declaration was read as the individual
    <urn:swrl:var#y>, so the rule silently never fired (or concluded about that individual)."""
    g = Graph()
    atom = BNode()
    g.add((atom, RDF.type, SWRL.ClassAtom))
    g.add((atom, SWRL.classPredicate, EX.Door))
    g.add((atom, SWRL.argument1, URIRef("urn:swrl:var#y")))
    _one_atom_rule(g, atom, EX.Flagged)
    g.add((next(g.subjects(RDF.type, SWRL.Imp)), RDFS.label, Literal("undeclared")))
    with pytest.raises(RuleError, match=r"rule undeclared: <urn:swrl:var#y> is named as a rule "
                                        "variable but not declared a swrl:Variable"):
        parse_rules(g)


def test_native_rejects_variable_bound_only_by_sameas() -> None:
    g = Graph()
    atom = BNode()
    g.add((atom, RDF.type, SWRL.SameIndividualAtom))
    g.add((atom, SWRL.argument1, URIRef("urn:swrl:var#x")))
    g.add((atom, SWRL.argument2, URIRef("urn:swrl:var#x")))
    _one_atom_rule(g, atom, EX.Flagged)
    with pytest.raises(TBoxError, match="only in sameAs/differentFrom"):
        compile_rules(g)


# --- native engine on hand-made ABoxes -------------------------------------------------------


def basic_abox() -> Graph:
    g = Graph()
    t = RDF.type
    # d1: a glass door (Door ⊑ Object by subclass), open; linked only through affOf (inverse)
    g.add((S.d1, t, EX.GlassDoor))
    g.add((S.d1_open, t, EX.Openable))
    g.add((S.d1_open, EX.affOf, S.d1))
    g.add((S.d1_open, EX.fulfilled, Literal(True)))
    # d2: a door, closed
    g.add((S.d2, t, EX.Door))
    g.add((S.d2, EX.hasAff, S.d2_open))
    g.add((S.d2_open, t, EX.Openable))
    g.add((S.d2_open, EX.fulfilled, Literal(False)))
    # a chain reached from the passable d1: hasPart ⊑ connected
    g.add((S.d1, EX.hasPart, S.c1))
    g.add((S.c1, EX.connected, S.c2))
    g.add((S.c2, EX.hasPart, S.c3))
    g.add((S.d2, EX.connected, S.c9))  # d2 is not passable: c9 is not reached
    g.add((S.c3, EX.hasDistance, EX.near))
    # u: not an Object, closed affordance: no candidate
    g.add((S.u, EX.hasAff, S.u_aff))
    g.add((S.u_aff, EX.fulfilled, Literal(False)))
    return g


def test_native_basic_exact() -> None:
    got = infer(basic_abox(), fixture("basic"))
    t = RDF.type
    expected = {
        (S.d1, t, EX.Passable),
        (S.d2_open, t, EX.Candidate),
        (S.d2_open, EX.priority, Literal(1, datatype=XSD.integer)),
        (S.d2, EX.needsAction, S.d2_open),
        (S.d2_open, EX.actionFor, S.d2),  # inverse of a head property
        (S.c1, t, EX.Reachable),
        (S.c2, t, EX.Reachable),
        (S.c3, t, EX.Reachable),
        (S.c3, t, EX.Flagged),
    }
    assert values(got) == expected


def test_native_fixpoint_chain_length() -> None:
    """reach_step must fire repeatedly: a chain of 30 links is reached to the end."""
    g = Graph()
    g.add((S.d, RDF.type, EX.Door))
    g.add((S.d, EX.hasAff, S.a))
    g.add((S.a, RDF.type, EX.Openable))
    g.add((S.a, EX.fulfilled, Literal(True)))
    nodes = [S[f"n{i}"] for i in range(31)]
    g.add((S.d, EX.connected, nodes[0]))
    for a, b in zip(nodes, nodes[1:], strict=False):
        g.add((a, EX.connected if len(str(a)) % 2 else EX.hasPart, b))
    got = infer(g, fixture("basic"))
    reached = set(got.subjects(RDF.type, EX.Reachable))
    assert reached == set(nodes)


def test_native_does_not_report_stated_facts_and_in_place_is_idempotent() -> None:
    abox = basic_abox()
    abox.add((S.d1, RDF.type, EX.Passable))  # stated: must not be reported
    tbox = fixture("basic")
    got = infer(abox, tbox, in_place=True)
    assert (S.d1, RDF.type, EX.Passable) not in got
    assert (S.c1, RDF.type, EX.Reachable) in got
    assert (S.c1, RDF.type, EX.Reachable) in abox
    assert len(infer(abox, tbox)) == 0


def test_native_value_comparison_of_literals() -> None:
    g = Graph()
    g.add((S.d, RDF.type, EX.Door))
    g.add((S.d, EX.hasAff, S.a))
    # a non-canonical lexical form of false, as another tool could write it
    lit = Literal("0", datatype=XSD.boolean, normalize=False)
    assert str(lit) == "0"
    g.add((S.a, EX.fulfilled, lit))
    got = infer(g, fixture("basic"))
    assert (S.a, RDF.type, EX.Candidate) in got


def test_native_equality() -> None:
    g = Graph()
    t = RDF.type
    g.add((S.a, EX.twinOf, S.b))
    g.add((S.a, t, EX.Marked))
    g.add((S.d, t, EX.Door))
    g.add((S.w, t, EX.Window))
    g.add((S.d, EX.adjacent, S.w))        # Door ⊓ Window disjoint: different
    g.add((S.d, EX.adjacent, S.d2))       # not known different
    g.add((S.d2, t, EX.Door))
    g.add((S.p, EX.adjacent, S.q))
    g.add((S.p, OWL.differentFrom, S.q))  # stated different
    got = values(infer(g, fixture("equality")))
    assert got == {
        (S.a, OWL.sameAs, S.b), (S.b, OWL.sameAs, S.a),
        (S.a, t, EX.Twin), (S.b, t, EX.Twin),
        (S.d, t, EX.Distinct), (S.p, t, EX.Distinct),
    }


def test_native_inconsistent_equality_raises() -> None:
    g = Graph()
    g.add((S.a, EX.twinOf, S.b))
    g.add((S.a, OWL.differentFrom, S.b))
    g.add((S.a, EX.adjacent, S.b))  # puts differentFrom into the vocabulary via the rule
    with pytest.raises(ReasonerError, match="inconsistent"):
        infer(g, fixture("equality"))


def test_unknown_reasoner() -> None:
    with pytest.raises(ReasonerError, match="unknown reasoner"):
        infer(Graph(), fixture("basic"), reasoner="hermit")  # type: ignore[arg-type]


# --- scene ABoxes following docs/architecture.md ---------------------------------------------


def admitted_affordances(tbox: Graph) -> dict[URIRef, list[URIRef]]:
    out: dict[URIRef, list[URIRef]] = {}
    for cls in tbox.transitive_subjects(RDFS.subClassOf, v.SemanticObject):
        affs = sorted(tbox.objects(cls, v.admitsAffordance))
        if affs and isinstance(cls, URIRef):
            out[cls] = affs  # type: ignore[assignment]
    return out


def random_scene(rng: random.Random, name: str, n_objects: int,
                 types: dict[URIRef, list[URIRef]], graph: Graph | None = None) -> Graph:
    """One timestep's ABox with the layout of docs/architecture.md, with random variations
    that exercise the entailment the rules depend on (missing inverse links, untyped
    affordances, objects not linked from the scene)."""
    g = graph if graph is not None else Graph()
    onto = URIRef(f"{v.SCENE_BASE}{name}/t000")
    ns = Namespace(str(onto) + "#")
    t = RDF.type

    def ind(node: URIRef, cls: URIRef, label: str) -> URIRef:
        g.add((node, t, cls))
        g.add((node, t, OWL.NamedIndividual))
        g.add((node, RDFS.label, Literal(label)))
        return node

    g.add((onto, t, OWL.Ontology))
    g.add((onto, OWL.imports, URIRef(v.ONTOLOGY_IRI)))
    scene = ind(ns.scene, v.Scene, "scene")
    g.add((scene, v.timestep, Literal(0)))
    gmap = ind(ns.map, v.GridMap, "map")
    g.add((scene, v.hasMap, gmap))
    g.add((gmap, v.width, Literal(10)))
    g.add((gmap, v.height, Literal(10)))
    g.add((gmap, v.occupancyRows, Literal("\n".join(["." * 10] * 10))))
    cells: dict[tuple[int, int], URIRef] = {}

    def cell(x: int, y: int) -> URIRef:
        if (x, y) not in cells:
            c = ind(ns[f"cell_{x}_{y}"], v.Cell, f"cell {x},{y}")
            g.add((c, v.column, Literal(x)))
            g.add((c, v.row, Literal(y)))
            cells[(x, y)] = c
        return cells[(x, y)]

    robot = ind(ns.robot, v.Robot, "robot")
    g.add((scene, v.hasRobot, robot))
    g.add((robot, v.atCell, cell(0, 0)))
    g.add((robot, v.heading, Literal("east")))
    task = ind(ns.task, v.NavigationTask, "task")
    g.add((scene, v.hasTask, task))
    g.add((task, v.startCell, cell(0, 0)))
    g.add((task, v.goalCell, cell(9, 9)))
    g.add((task, v.goalLabel, Literal("goal")))
    type_list = sorted(types)
    for i in range(n_objects):
        cls = rng.choice(type_list)
        oid = f"o{i}"
        obj = ind(ns[oid], cls, oid)
        g.add((obj, v.objectId, Literal(oid)))
        if rng.random() > 0.1:
            g.add((scene, v.hasObject, obj))
        g.add((obj, v.occupiesCell, cell(rng.randrange(10), rng.randrange(10))))
        g.add((obj, v.hasDirection, rng.choice([v.front, v.behind, v.left, v.right])))
        g.add((obj, v.hasDistance, rng.choice([v.near, v.far])))
        g.add((obj, v.distanceToRobot, Literal(round(rng.uniform(0, 9), 3))))
        for aff in types[cls]:
            if rng.random() < 0.15:
                continue  # an admitted affordance the object does not list
            node = URIRef(ns[f"{oid}__{aff.split('#')[-1]}"])
            if len(types[cls]) == 1 and rng.random() < 0.15:
                # untyped: the class must come from ∀hasAffordance.A (cls-avf). Only for types
                # admitting one affordance: with a union (Cabinet) only reasoning by cases
                # could type it — see test_documented_gap_reasoning_by_cases
                g.add((node, t, OWL.NamedIndividual))
                g.add((node, RDFS.label, Literal(str(node))))
            else:
                ind(node, aff, str(node))
            link = rng.random()
            if link < 0.7:
                g.add((obj, v.hasAffordance, node))
            if link > 0.2:
                g.add((node, v.affordanceOf, obj))
            g.add((node, v.fulfilled, Literal(rng.random() < 0.5)))
            if rng.random() < 0.5:
                g.add((node, v.stateProbability, Literal(round(rng.random(), 3))))
    return g


def by_scene(graph: Graph, name: str) -> set[tuple]:
    prefix = f"{v.SCENE_BASE}{name}/"
    return {tr for tr in values(graph) if str(tr[0]).startswith(prefix)}


def test_native_real_tbox_hand_scene_exact() -> None:
    ns = Namespace(f"{v.SCENE_BASE}hand/t000#")
    g = Graph()
    t = RDF.type
    g.add((ns.scene, t, v.Scene))
    rows = [("door", AN.Door, AN.Openable, False), ("chair", AN.Chair, AN.Movable, True),
            ("cab", AN.Cabinet, AN.Openable, True), ("bob", AN.Person, AN.CanStepAside, False)]
    for oid, cls, aff, ful in rows:
        g.add((ns[oid], t, cls))
        g.add((ns.scene, v.hasObject, ns[oid]))
        a = ns[f"{oid}__x"]
        g.add((ns[oid], v.hasAffordance, a))
        g.add((a, t, aff))
        g.add((a, v.fulfilled, Literal(ful)))
    got = values(infer(g))
    assert got == {
        (ns.door, t, AN.AffordsOpening), (ns.door__x, t, v.InterventionCandidate),
        (ns.chair, t, AN.AffordsMoving), (ns.chair, t, v.PassableObject),
        (ns.cab, t, AN.AffordsMoving), (ns.cab, t, AN.AffordsOpening),
        (ns.cab, t, v.PassableObject),
        (ns.bob, t, AN.AffordsSteppingAside), (ns.bob__x, t, v.InterventionCandidate),
    }


def test_native_merged_equals_per_scene() -> None:
    tbox = bundled().tbox
    types = admitted_affordances(tbox)
    rng = random.Random(7)
    merged = Graph()
    singles = {}
    for i in range(20):
        name = f"m{i}"
        state = rng.getstate()
        random_scene(rng, name, 6, types, merged)
        rng2 = random.Random()
        rng2.setstate(state)
        singles[name] = random_scene(rng2, name, 6, types)
    all_inferred = infer(merged)
    for name, g in singles.items():
        assert by_scene(all_inferred, name) == values(infer(g))


# --- native == Pellet -----------------------------------------------------------------------


@pytest.mark.java
def test_pellet_equals_native_basic_fixture() -> None:
    tbox = fixture("basic")
    abox = basic_abox()
    native = values(infer(abox, tbox))
    assert native  # the comparison is not vacuous
    assert values(infer(abox, tbox, reasoner="pellet")) == native


@pytest.mark.java
def test_pellet_equals_native_equality_fixture() -> None:
    g = Graph()
    t = RDF.type
    g.add((S.a, EX.twinOf, S.b))
    g.add((S.a, t, EX.Marked))
    g.add((S.d, t, EX.Door))
    g.add((S.w, t, EX.Window))
    g.add((S.d, EX.adjacent, S.w))
    g.add((S.d2, t, EX.Door))
    g.add((S.d, EX.adjacent, S.d2))
    g.add((S.p, EX.adjacent, S.q))
    g.add((S.p, OWL.differentFrom, S.q))
    tbox = fixture("equality")
    native = values(infer(g, tbox))
    assert (S.d, t, EX.Distinct) in native and (S.b, t, EX.Twin) in native
    # owlready2's Pellet bridge does not return individual equality (documented limitation)
    native_without_equality = {tr for tr in native if tr[1] != OWL.sameAs}
    assert values(infer(g, tbox, reasoner="pellet")) == native_without_equality


@pytest.mark.java
def test_pellet_equals_native_on_200_random_scenes() -> None:
    tbox = bundled().tbox
    types = admitted_affordances(tbox)
    assert types, "the TBox names object types with admitted affordances"
    rng = random.Random(20240501)
    merged = Graph()
    singles: dict[str, Graph] = {}
    for i in range(200):
        name = f"rand{i:03d}"
        n = rng.randrange(1, 9)
        seed = rng.randrange(2**32)
        random_scene(random.Random(seed), name, n, types, merged)
        singles[name] = random_scene(random.Random(seed), name, n, types)
    native = values(infer(merged))
    pellet = values(infer(merged, reasoner="pellet"))
    assert len(native) > 500
    missing, extra = native - pellet, pellet - native
    assert not missing and not extra, (sorted(missing)[:5], sorted(extra)[:5])
    for name, g in singles.items():
        assert values(infer(g)) == by_scene(pellet, name), name


@pytest.mark.java
def test_documented_gap_reasoning_by_cases() -> None:
    """An affordance of a Cabinet without its class (the layout forbids this) is Movable or
    Openable by ``Cabinet ⊑ ∀hasAffordance.(Movable ⊔ Openable)``; if fulfilled, either way a
    passability rule fires. Pellet reasons by cases; the native engine (OWL RL) does not."""
    ns = Namespace(f"{v.SCENE_BASE}gap/t000#")
    g = Graph()
    g.add((ns.cab, RDF.type, AN.Cabinet))
    g.add((ns.cab, v.hasAffordance, ns.cab__a))
    g.add((ns.cab__a, v.fulfilled, Literal(True)))
    fact = (ns.cab, RDF.type, v.PassableObject)
    assert fact in values(infer(g, reasoner="pellet"))
    assert fact not in values(infer(g))
    g.add((ns.cab__a, RDF.type, AN.Openable))  # typed as docs/architecture.md requires
    assert fact in values(infer(g))


EXAMPLES = tracked(REPO / "examples" / "library", "*.owl")


def test_the_library_example_scenes_are_there() -> None:
    """The test below is parametrized by them: with none it would pass by running nothing."""
    assert len(EXAMPLES) == 5


@pytest.mark.java
@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_pellet_equals_native_on_examples(path: Path) -> None:
    abox = Graph().parse(path)
    native = values(infer(abox))
    assert values(infer(abox, reasoner="pellet")) == native


@pytest.mark.java
def test_pellet_inconsistent_ontology_is_reasoner_error() -> None:
    g = Graph()
    g.add((S.d, RDF.type, EX.Door))
    g.add((S.d, EX.hasAff, S.a))
    g.add((S.a, EX.fulfilled, Literal(True)))
    g.add((S.a, EX.fulfilled, Literal(False)))  # fulfilled is functional
    with pytest.raises(ReasonerError, match="inconsistent") as info:
        infer(g, fixture("basic"), reasoner="pellet")
    assert "\n" not in str(info.value)


@pytest.mark.java
def test_pellet_inconsistency_names_the_scene_and_the_tbox_file(tmp_path: Path) -> None:
    """A TBox edit that makes a chair impossible (disjoint with SemanticObject): the one line
    (exit 4) names what was reasoned over — the scene and the TBox file — not only "the
    ontology is inconsistent"."""
    from affordnav.knowledge.base import load as load_kb
    from kb_edits import edited_tbox

    copy = edited_tbox(tmp_path, insert='<owl:Class rdf:about="&an;Chair">'
                       '<owl:disjointWith rdf:resource="&an;SemanticObject"/></owl:Class>')
    abox = Graph().parse(EXAMPLES[0])
    with pytest.raises(ReasonerError) as info:
        infer(abox, load_kb(copy), reasoner="pellet", source="scene_t000.owl")
    message = str(info.value)
    assert message.startswith(f"scene_t000.owl with the TBox {copy}: Pellet: the ontology is "
                              "inconsistent"), message
    assert "\n" not in message and info.value.exit_code == 4


def test_pellet_without_java_is_reasoner_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import owlready2

    import affordnav.reasoning.java

    def broken() -> str:
        monkeypatch.setattr(owlready2, "JAVA_EXE", "/nonexistent/bin/java")
        return "/nonexistent/bin/java"

    monkeypatch.setattr(affordnav.reasoning.java, "configure_owlready", broken)
    with pytest.raises(ReasonerError, match="Java") as info:
        infer(basic_abox(), fixture("basic"), reasoner="pellet")
    assert "\n" not in str(info.value)


# --- data values: literals compared as OWL 2 values ------------------------------------------

INT = Literal("1", datatype=XSD.integer)
VALUE_CASES = [
    # (the ABox's value, the rule's constant, equal as OWL 2 data values)
    (Literal("01", datatype=XSD.integer, normalize=False), Literal("1", datatype=XSD.int), True),
    (Literal("1", datatype=XSD.nonNegativeInteger), INT, True),
    (Literal("1.0", datatype=XSD.decimal, normalize=False),
     Literal("1", datatype=XSD.decimal, normalize=False), True),
    (Literal("2.50", datatype=XSD.decimal, normalize=False), Literal("2.5", datatype=XSD.decimal),
     True),
    (Literal("1.0", datatype=XSD.decimal, normalize=False), INT, True),  # Pellet: False
    (Literal("abc", datatype=XSD.string), Literal("abc"), True),
    (Literal("abc", lang="EN"), Literal("abc", lang="en"), True),  # Pellet: False
    (Literal("1", datatype=XSD.boolean, normalize=False), Literal(True), True),
    (Literal("1", datatype=XSD.double), INT, False),
    (Literal("1", datatype=XSD.float), Literal("1", datatype=XSD.double), False),
    (Literal("abc", lang="en"), Literal("abc"), False),
    (Literal("2", datatype=XSD.integer), INT, False),
]


def value_rule_graphs(cases: list[tuple[Literal, Literal, bool]]) -> tuple[Graph, Graph]:
    """One block per case: ``d(?x, constant) -> C(?x)`` and ``a d value``."""
    from swrl_random import Block, RuleWriter, merged

    blocks = []
    for k, (stated, constant, _) in enumerate(cases):
        ns = Namespace(f"http://example.org/value{k}#")
        b = Block(k, ns)
        b.tbox.add((ns.d, RDF.type, OWL.DatatypeProperty))
        b.tbox.add((ns.C, RDF.type, OWL.Class))
        w = RuleWriter(b.tbox, ns)
        x = w.var("x")
        w.rule("r", [w.atom("data", ns.d, x, constant)], [w.atom("class", ns.C, x)])
        b.abox.add((ns.a, ns.d, stated))
        blocks.append(b)
    return merged(blocks)


def matched(inferred: Graph, k: int) -> bool:
    ns = Namespace(f"http://example.org/value{k}#")
    return (ns.a, RDF.type, ns.C) in inferred


def test_native_compares_literals_as_owl_values() -> None:
    """A rule constant matches a stated value of the same OWL 2 data value in any lexical form
    or datatype of its value space (``"1"^^xsd:int`` matched ``"01"^^xsd:integer`` only after
    the fix; ``"abc"^^xsd:string`` the plain ``"abc"``); doubles, floats and decimals stay
    apart, and a language tag is part of the value."""
    tbox, abox = value_rule_graphs(VALUE_CASES)
    got = infer(abox, tbox)
    assert [matched(got, k) for k in range(len(VALUE_CASES))] == [e for *_, e in VALUE_CASES]


def test_native_reports_a_derived_value_in_one_form() -> None:
    """A head value equal to a stated one is not new, whatever its lexical form; a new one is
    reported as the canonical term of its value (an integral decimal as an xsd:integer)."""
    g = Graph()
    g.add((S.d, RDF.type, EX.Door))
    g.add((S.d, EX.hasAff, S.a))
    g.add((S.a, RDF.type, EX.Openable))
    g.add((S.a, EX.fulfilled, Literal(False)))
    g.add((S.a, EX.priority, Literal("1.0", datatype=XSD.decimal, normalize=False)))
    assert (S.a, EX.priority, INT) not in infer(g, fixture("basic"))
    g.remove((S.a, EX.priority, None))
    assert (S.a, EX.priority, INT) in infer(g, fixture("basic"))


@pytest.mark.java
def test_pellet_compares_rule_literals_as_values_but_two_cases() -> None:
    """Pellet agrees with every case but two. In a SWRL atom it does not match an integer
    constant against a decimal of the same value (its DL reasoning does:
    ``∃d.{"1"^^xsd:integer}`` holds of ``a d "1.0"^^xsd:decimal``), nor language tags that
    differ in case. OWL 2 makes each pair one value (xsd:integer ⊂ xsd:decimal; the value
    space of rdf:PlainLiteral has lower-case tags), so the native engine matches them;
    docs/rules.md."""
    tbox, abox = value_rule_graphs(VALUE_CASES)
    got = infer(abox, tbox, reasoner="pellet")
    expected = [e for *_, e in VALUE_CASES]
    expected[4] = expected[6] = False
    assert [matched(got, k) for k in range(len(VALUE_CASES))] == expected


def test_native_carries_a_universal_restriction_along_a_transitive_property() -> None:
    """``a ∈ ∀p.D``, ``a p b`` and p transitive: ``b ∈ ∀p.D`` too (every p-successor of b
    is one of a), so ``b`` is a ``C ≡ ∀p.D``, and so is c. Pellet concluded it, the native
    engine did not (found by random rule sets)."""
    from swrl_random import Block, RuleWriter

    ns = Namespace("http://example.org/forall#")
    b = Block(0, ns)
    t = b.tbox
    restriction = BNode()
    t.add((ns.p, RDF.type, OWL.TransitiveProperty))
    t.add((restriction, RDF.type, OWL.Restriction))
    t.add((restriction, OWL.onProperty, ns.p))
    t.add((restriction, OWL.allValuesFrom, ns.D))
    t.add((ns.C, OWL.equivalentClass, restriction))
    w = RuleWriter(t, ns)
    x = w.var("x")
    w.rule("mark", [w.atom("class", ns.C, x)], [w.atom("class", ns.Marked, x)])
    b.abox.add((ns.a, RDF.type, ns.C))
    b.abox.add((ns.a, ns.p, ns.b))
    b.abox.add((ns.b, ns.p, ns.c))
    got = values(infer(b.abox, t))
    assert got == {(n, RDF.type, ns.Marked) for n in (ns.a, ns.b, ns.c)}
    b.abox.remove((ns.a, RDF.type, ns.C))
    b.abox.add((ns.b, RDF.type, ns.C))  # not backwards: a is not ∀p.D
    assert values(infer(b.abox, t)) == {(n, RDF.type, ns.Marked) for n in (ns.b, ns.c)}
