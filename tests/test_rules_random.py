"""Property tests of the SWRL engines on random rule sets, class hierarchies and ABoxes.

``tests/swrl_random.py`` generates the problems, each in a vocabulary of its own so that many
merged into one ontology keep their own answers: the native engine is compared with Pellet on
a batch of them in one Pellet run (one JVM start), and with itself block by block. The
object-pattern table (``reasoning/semantics.py``) is compared with the engine on random edits
of the bundled TBox that stay inside what the table accepts, and rules outside it must be
refused with one line naming the file, the rule and the reason.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import OWL, Graph

import swrl_random as sr
from affordnav.errors import TBoxError
from affordnav.knowledge.base import KnowledgeBase
from affordnav.reasoning.rules import infer
from affordnav.reasoning.rules.values import canonical
from affordnav.reasoning.semantics import infer_scene, object_semantics
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import scene_to_graph
from kb_edits import edited_kb
from test_semantics import assert_table_equals_the_engines

EQUALITY = (OWL.sameAs, OWL.differentFrom)


def values(graph: Graph) -> set[tuple]:
    return {(s, p, canonical(o)) for s, p, o in graph}


def usable_blocks(seed: int, count: int, literals: tuple = sr.LITERALS,
                  equality: bool = True, constants: bool = True) -> list[sr.Block]:
    """``count`` random blocks, without those the native engine finds inconsistent."""
    rng = random.Random(seed)
    blocks = [sr.block(rng, i, literals, equality, constants) for i in range(count)]
    return [b for b in blocks if not sr.clashes(b)]


def native_by_block(blocks: list[sr.Block]) -> dict[int, set[tuple]]:
    return {b.index: values(infer(b.abox, b.tbox)) for b in blocks}


@pytest.mark.java
def test_native_equals_pellet_on_random_rule_sets() -> None:
    """About 80 random problems in two Pellet runs: the native engine's answer for each, alone,
    equals Pellet's on the merged ontology (sameAs/differentFrom head facts aside, which
    owlready2 does not return). Pellet 2 fails ("Could not remove fact",
    IndexOutOfBoundsException) or runs out of memory on some rule sets with sameAs/differentFrom
    atoms or individuals named in a body, so those are left to the fixtures and the native
    tests."""
    for seed in (2, 11):
        blocks = usable_blocks(seed, 40, sr.PELLET_LITERALS, equality=False, constants=False)
        native = native_by_block(blocks)
        assert sum(map(len, native.values())) > 80  # the comparison is not vacuous
        tbox, abox = sr.merged(blocks)
        pellet = values(infer(abox, tbox, reasoner="pellet"))
        for b in blocks:
            mine = {f for f in native[b.index] if f[1] not in EQUALITY}
            theirs = {f for f in pellet if sr.in_block(f, b)}
            assert mine == theirs, (seed, b.index, sorted(mine - theirs), sorted(theirs - mine))


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_native_answers_each_block_alone_as_in_the_merge(seed: int) -> None:
    """Every value form, sameAs and differentFrom atoms included: the merged answer split by
    block equals each block's own answer (no fact leaks between vocabularies, and the value
    comparison does not depend on which other literals are loaded). Equality facts themselves
    are left out: they are reported when *any* rule head uses sameAs, a merge-wide choice."""
    blocks = usable_blocks(seed, 8)
    tbox, abox = sr.merged(blocks)
    merged = {f for f in values(infer(abox, tbox)) if f[1] not in EQUALITY}
    for b, alone in native_by_block(blocks).items():
        mine = {f for f in merged if str(f[0]).startswith(f"http://example.org/r{b}#")}
        assert mine == {f for f in alone if f[1] not in EQUALITY}, b


def test_native_answers_do_not_depend_on_the_lexical_forms() -> None:
    """Writing every stated value in another form of the same OWL 2 value changes nothing."""
    from rdflib import XSD, Literal

    other = {
        canonical(lit): lit for lit in (
            Literal("+1", datatype=XSD.integer, normalize=False),
            Literal("2.500", datatype=XSD.decimal, normalize=False),
            Literal("abc", datatype=XSD.string), Literal("0", datatype=XSD.boolean,
                                                         normalize=False),
            Literal("1", datatype=XSD.boolean, normalize=False),
            Literal("1.0E0", datatype=XSD.double, normalize=False),
        )
    }
    for b in usable_blocks(20261218, 60):
        again = Graph()
        for s, p, o in b.abox:
            again.add((s, p, other.get(canonical(o), o)))
        assert values(infer(again, b.tbox)) == values(infer(b.abox, b.tbox)), b.index


# --- the object-pattern table on random TBox edits ------------------------------------------


def random_scene(rng: random.Random, kb: KnowledgeBase) -> Scene:
    types = sorted(kb.vocabulary.types)
    objects = []
    for i in range(rng.randint(1, 6)):
        kind = rng.choice(types)
        affs = kb.vocabulary.types[kind].affordances
        kept = rng.sample(affs, rng.randint(1, len(affs)))
        objects.append(SceneObject(f"{kind}_{i}", kind, ((i + 1, 0),),
                                   {a: rng.random() < 0.5 for a in kept}))
    n = len(objects)
    return Scene(GridMap.empty(n + 2, 1), Robot((0, 0), Heading.EAST),
                 Task((0, 0), (n + 1, 0), "bookshelf"), tuple(objects), 0, "random")


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1))
def test_the_table_equals_the_engine_under_random_local_rules(tmp_path: Path, seed: int) -> None:
    """Random object-local rules added to the bundled TBox: on random scenes, the compiled
    facts (``infer_scene``) equal the engine's triple for triple, and the tabulated candidates
    and passability equal what the engines conclude on the scene itself."""
    rng = random.Random(seed)
    insert, _ = sr.local_rules(rng, rng.randint(1, 4))
    kb = edited_kb(tmp_path / str(seed), insert=insert)
    for _ in range(3):
        scene = random_scene(rng, kb)
        abox = scene_to_graph(scene, kb)
        assert set(infer_scene(scene, abox, kb)) == set(infer(abox, kb))
        assert_table_equals_the_engines(scene, kb)


@pytest.mark.parametrize("atom, reason_text", sr.NON_LOCAL_ATOMS,
                         ids=[w for _, w in sr.NON_LOCAL_ATOMS])
def test_a_rule_outside_the_table_is_refused_in_one_line(tmp_path: Path, atom: tuple[str, ...],
                                                         reason_text: str) -> None:
    """A random local rule with one atom the table cannot tabulate: one TBoxError line that
    names the TBox file, the rule and the reason."""
    rng = random.Random(len(reason_text))
    insert, labels = sr.local_rules(rng, 1)
    bad = sr.xml_rule("X_outside", [("class", "Door", "?x"),
                                    ("object", "hasAffordance", "?x", "?a"), atom],
                      [("class", "PassableObject", "?x")])
    kb = edited_kb(tmp_path, insert=insert + bad)
    with pytest.raises(TBoxError) as info:
        object_semantics(kb)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{kb.source}: SWRL rule X_outside: "), message
    assert reason_text in message, message


@pytest.mark.java
def test_documented_gap_reasoning_by_cases_over_equality() -> None:
    """``C1(?z) ^ p(?x, ?y) ^ differentFrom(?z, ?x) -> C0(?z)``, ``a : C1``, ``b q c`` with
    ``q ⊑ p`` and domain(q) = C0: either a = b, and a is C0 by the domain, or a ≠ b, and the
    rule makes it C0. Pellet reasons by these cases; the native engine, which binds
    differentFrom only to what is known different, does not (found by random rule sets; the
    same gap as reasoning by cases over a union, docs/rules.md)."""
    from rdflib import RDF, RDFS, Namespace

    ns = Namespace("http://example.org/cases#")
    b = sr.Block(0, ns)
    w = sr.RuleWriter(b.tbox, ns)
    for c in (ns.C0, ns.C1):
        b.tbox.add((c, RDF.type, OWL.Class))
    for p in (ns.p, ns.q):
        b.tbox.add((p, RDF.type, OWL.ObjectProperty))
    b.tbox.add((ns.q, RDFS.subPropertyOf, ns.p))
    b.tbox.add((ns.q, RDFS.domain, ns.C0))
    z, x, y = w.var("z"), w.var("x"), w.var("y")
    w.rule("r", [w.atom("class", ns.C1, z), w.atom("object", ns.p, x, y),
                 w.atom("different", None, z, x)], [w.atom("class", ns.C0, z)])
    b.abox.add((ns.a, RDF.type, ns.C1))
    b.abox.add((ns.b, ns.q, ns.c))
    fact = (ns.a, RDF.type, ns.C0)
    assert fact in values(infer(b.abox, b.tbox, reasoner="pellet"))
    assert fact not in values(infer(b.abox, b.tbox))
    b.abox.add((ns.a, OWL.differentFrom, ns.b))  # the case stated: the native engine follows
    assert fact in values(infer(b.abox, b.tbox))


def test_a_rule_concluding_sameas_against_a_stated_differentfrom_is_inconsistent() -> None:
    """C(?x) ^ d(?y, ?v) -> sameAs(?x, ?y) makes a = b while the ABox says a ≠ b. The engine
    loaded differentFrom only when a rule named it, so it answered this inconsistent ontology
    (Pellet: inconsistent); it showed when another problem's rule named differentFrom in a
    merged batch (seed 438 of the merge test)."""
    from rdflib import OWL, RDF, Graph, Literal, Namespace

    from affordnav.errors import ReasonerError

    ns = Namespace("http://example.org/eq#")
    tbox, abox = Graph(), Graph()
    w = sr.RuleWriter(tbox, ns)
    x, y, v = w.var("x"), w.var("y"), w.var("v")
    tbox.add((ns.C, RDF.type, OWL.Class))
    tbox.add((ns.d, RDF.type, OWL.DatatypeProperty))
    w.rule("r", [w.atom("class", ns.C, x), w.atom("data", ns.d, y, v)],
           [w.atom("same", None, x, y)])
    abox.add((ns.a, RDF.type, ns.C))
    abox.add((ns.b, ns.d, Literal(1)))
    assert (ns.a, OWL.sameAs, ns.b) in infer(abox, tbox)  # consistent without the ≠
    abox.add((ns.a, OWL.differentFrom, ns.b))
    with pytest.raises(ReasonerError, match="inconsistent ontology: .* is both owl:sameAs and "
                                            "owl:differentFrom"):
        infer(abox, tbox)
