"""Reusable pyoxigraph stores (``affordnav.store_pool``), the query store they back
(``affordnav.reasoning.sparql``): a borrower sees the fixed statements and nothing another
borrower left behind, a store is rebuilt after its loans (and after an error), and a changed
TBox is never answered from the store of the old one; and the collector pause
(``affordnav.gc_pause``) the ABox build and validation run in, and the frozen heap of a
one-scene command."""

from __future__ import annotations

import threading

import pyoxigraph as ox
import pytest
from rdflib import Graph, URIRef

from affordnav.knowledge import vocab
from affordnav.knowledge.base import bundled
from affordnav.reasoning import sparql
from affordnav.reasoning.candidates import admissible_candidates
from affordnav.reasoning.rules import infer
from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import scene_to_graph
from affordnav.store_pool import StorePool

FIXED = ox.NamedNode("urn:test:fixed")
S, P = ox.NamedNode("urn:test:s"), ox.NamedNode("urn:test:p")
COUNT = "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }"


def _pool(renew_after: int = 3) -> StorePool:
    def build() -> ox.Store:
        store = ox.Store()
        store.add(ox.Quad(S, P, ox.Literal("fixed"), FIXED))
        return store

    return StorePool(build, (ox.DefaultGraph(), ox.NamedNode("urn:test:scratch")),
                     renew_after=renew_after)


def _count(store: ox.Store) -> int:
    (row,) = list(store.query(COUNT, use_default_graph_as_union=True))  # type: ignore[arg-type]
    return int(row[0].value)


def test_a_loan_sees_the_fixed_statements_and_no_scratch_of_an_earlier_loan() -> None:
    pool = _pool(renew_after=100)
    for i in range(5):
        with pool.loan() as store:
            assert _count(store) == 1
            store.add(ox.Quad(S, P, ox.Literal(str(i))))
            store.add(ox.Quad(S, P, ox.Literal(str(i)), ox.NamedNode("urn:test:scratch")))
            assert _count(store) == 3
    assert pool.builds == 1


def test_a_store_is_rebuilt_after_its_loans() -> None:
    pool = _pool(renew_after=3)
    seen = []
    for _ in range(7):
        with pool.loan() as store:
            seen.append(id(store))
    assert pool.builds == 3  # loans 1-3, 4-6, 7
    assert seen[0] == seen[1] == seen[2]


def test_a_store_whose_borrower_raised_is_not_lent_again() -> None:
    pool = _pool(renew_after=100)
    with pytest.raises(RuntimeError), pool.loan() as store:
        store.add(ox.Quad(S, P, ox.Literal("left behind")))
        raise RuntimeError("boom")
    with pool.loan() as store:
        assert _count(store) == 1
    assert pool.builds == 2


def test_two_loans_at_once_get_two_stores() -> None:
    pool = _pool(renew_after=100)
    with pool.loan() as first, pool.loan() as second:
        assert first is not second
    barrier = threading.Barrier(4)
    counts: list[int] = []

    def borrow() -> None:
        with pool.loan() as store:
            store.add(ox.Quad(S, P, ox.Literal(threading.current_thread().name)))
            barrier.wait(timeout=10)
            counts.append(_count(store))

    threads = [threading.Thread(target=borrow) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert counts == [2, 2, 2, 2]


def test_renew_after_must_be_positive() -> None:
    with pytest.raises(ValueError):
        _pool(renew_after=0)


def _scene(name: str, objects: tuple[SceneObject, ...]) -> Scene:
    return Scene(GridMap.empty(6, 4), Robot((0, 0)), Task((0, 0), (5, 3), "bookshelf"), objects,
                 0, name)


def _pairs(scene: Scene, engine: str, tbox: Graph | None = None) -> list[tuple[str, str]]:
    g = scene_to_graph(scene)
    kb = bundled()
    if tbox is None:
        found = admissible_candidates(g, infer(g), kb, engine=engine)  # type: ignore[arg-type]
        return [(p.object_id, p.affordance) for p in found]
    rows = sparql.select(kb.query("admissible-candidates"), g, infer(g), tbox, engine)  # type: ignore[arg-type]
    return sorted((r[0], r[1]) for r in rows)


def test_scenes_asked_one_after_another_get_independent_answers(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Many scenes through the pooled query store (renewed every 2 loans here) give the rows
    rdflib gives on each scene alone."""
    store = sparql._store_for(bundled().tbox)
    monkeypatch.setattr(store.pool, "renew_after", 2)
    store.pool.clear()
    door = SceneObject("door", "door", ((2, 1),), {"openable": False})
    person = SceneObject("person", "person", ((3, 2),), {"can_step_aside": False})
    scenes = [_scene(f"s{i}", objs) for i, objs in enumerate(
        [(door,), (person,), (), (door, person), (door,)])]
    for scene in scenes * 2:
        assert _pairs(scene, "oxigraph") == _pairs(scene, "rdflib")
    assert _pairs(scenes[2], "oxigraph") == []


def test_focused_validations_share_a_pooled_store_and_see_only_their_own_data(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A focused validation borrows a store holding the ontology; the next one sees none of
    the data or focus nodes the previous one loaded, and an error drops the store."""
    from affordnav.validation.program import Evaluation
    from affordnav.validation.shacl import bundled_program, validate

    pool = bundled_program()._ontology_pool()[0]
    pool.clear()
    builds = pool.builds
    a = SceneObject("door_a", "door", ((2, 1),), {"openable": False})
    b = SceneObject("door_b", "door", ((3, 1),), {"openable": False})
    twins = scene_to_graph(_scene("twins", (a, b)))
    ns = str(next(twins.subjects(vocab.objectId, None))).rsplit("#", 1)[0] + "#"
    twins.set((URIRef(ns + "door_b"), vocab.objectId, next(twins.objects(URIRef(ns + "door_a"),
                                                                          vocab.objectId))))
    focus = [URIRef(ns + "door_a")]
    found = validate(twins, source="twins", focus_nodes=focus)
    assert not found.conforms and any("another object has too" in m for m in found.messages)
    alone = scene_to_graph(_scene("twins", (a,)))  # the same IRIs, no twin
    assert validate(alone, source="alone", focus_nodes=focus).conforms
    assert validate(twins, source="twins", focus_nodes=focus).messages == found.messages
    assert pool.builds == builds + 1  # one store served all three
    with monkeypatch.context() as m:
        def broken(self: Evaluation, text: str) -> list[object]:
            raise RuntimeError("a query failed")

        m.setattr(Evaluation, "_query", broken)
        with pytest.raises(RuntimeError):
            validate(alone, source="alone", focus_nodes=focus)
    assert validate(alone, source="alone", focus_nodes=focus).conforms
    assert pool.builds == builds + 2  # the store of the failed validation was not lent again


def test_an_edited_tbox_is_not_answered_from_the_old_store() -> None:
    """A TBox in which the door no longer admits its affordance: the candidate query, asked
    with it, no longer finds the door (with the bundled TBox it does)."""
    kb = bundled()
    door = SceneObject("door", "door", ((2, 1),), {"openable": False})
    scene = _scene("edited", (door,))
    assert _pairs(scene, "oxigraph", kb.tbox) == _pairs(scene, "rdflib", kb.tbox) != []
    edited = Graph()
    for triple in kb.tbox:
        edited.add(triple)
    removed = [t for t in edited.triples((None, vocab.AN.admitsAffordance, None))
               if t[0] == URIRef(kb.vocabulary.type_iri("door"))]
    assert removed
    for t in removed:
        edited.remove(t)
    assert _pairs(scene, "oxigraph", edited) == _pairs(scene, "rdflib", edited)
    assert _pairs(scene, "oxigraph", edited) != _pairs(scene, "oxigraph", kb.tbox)


def test_paused_gc_restores_the_collector_and_leaves_a_disabled_one_alone() -> None:
    import gc

    from affordnav.gc_pause import paused_gc

    assert gc.isenabled()
    with paused_gc():
        assert not gc.isenabled()
    assert gc.isenabled()
    with pytest.raises(KeyError), paused_gc():
        raise KeyError("x")
    assert gc.isenabled()
    gc.disable()
    try:
        with paused_gc():
            assert not gc.isenabled()
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_frozen_heap_hands_every_object_back_to_the_collector() -> None:
    import gc

    from affordnav.gc_pause import frozen_heap

    assert gc.get_freeze_count() == 0
    with frozen_heap():
        assert gc.get_freeze_count() > 0
    assert gc.get_freeze_count() == 0
    with pytest.raises(KeyError), frozen_heap():
        raise KeyError("x")
    assert gc.get_freeze_count() == 0


def test_the_cli_explain_leaves_nothing_frozen(capsys: pytest.CaptureFixture[str]) -> None:
    import gc
    from pathlib import Path

    from affordnav.cli import main

    scene = Path(__file__).resolve().parent.parent / "examples" / "library" / "scene_t000.owl"
    assert main(["explain", str(scene)]) == 0
    assert "open the cabinet" in capsys.readouterr().out
    assert gc.get_freeze_count() == 0
