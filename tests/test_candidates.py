"""The SPARQL candidate enumeration: both engines agree, and the set is the admissible one."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from affordnav.knowledge.base import bundled
from affordnav.reasoning.candidates import admissible_candidates
from affordnav.reasoning.rules import infer
from affordnav.scene.model import GridMap, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import scene_to_graph
from affordnav.validation import load
from tracked import tracked

LIBRARY = Path(__file__).resolve().parent.parent / "examples" / "library"


def _random_scene(seed: int) -> Scene:
    rnd = random.Random(seed)
    vocab = bundled().vocabulary
    types = sorted(vocab.types)
    w, h = rnd.randint(3, 12), rnd.randint(3, 12)
    objects = []
    for i in range(rnd.randint(0, 12)):
        kind = rnd.choice(types)
        cells = {(rnd.randrange(w), rnd.randrange(h)) for _ in range(rnd.randint(1, 3))}
        states = {a: rnd.random() < 0.5 for a in vocab.types[kind].affordances}
        objects.append(SceneObject(f"obj \"{i}\" <x>", kind, tuple(sorted(cells)), states))
    return Scene(GridMap.empty(w, h), Robot((0, 0)), Task((0, 0), (w - 1, h - 1), "bookshelf"),
                 tuple(objects), 0, f"r{seed}")


def _pairs(scene: Scene, engine: str) -> list[tuple[str, str]]:
    g = scene_to_graph(scene)
    found = admissible_candidates(g, infer(g), bundled(), engine=engine)
    return [(p.object_id, p.affordance) for p in found]


def _expected(scene: Scene) -> list[tuple[str, str]]:
    return sorted((o.id, a) for o in scene.objects for a, state in o.affordances.items()
                  if not state)


@pytest.mark.parametrize("seed", range(40))
def test_engines_agree_and_match_the_unfulfilled_affordances(seed: int) -> None:
    scene = _random_scene(seed)
    oxi = _pairs(scene, "oxigraph")
    assert oxi == _pairs(scene, "rdflib")
    assert oxi == _expected(scene)


@pytest.mark.parametrize("path", tracked(LIBRARY, "scene_t*.owl"), ids=lambda p: p.name)
def test_library_candidates(path: Path) -> None:
    scene = load.load(path)
    assert _pairs(scene, "oxigraph") == _pairs(scene, "rdflib") == _expected(scene)


def test_no_rule_inferences_no_candidates() -> None:
    scene = _random_scene(3)
    g = scene_to_graph(scene)
    from rdflib import Graph

    assert admissible_candidates(g, Graph(), bundled()) == []


def test_predicates_of_a_query() -> None:
    from rdflib import RDF, RDFS
    from rdflib.plugins.sparql import prepareQuery

    from affordnav.reasoning.sparql import predicates_of

    q = prepareQuery(
        "SELECT * WHERE { ?s a ?c . ?c <http://www.w3.org/2000/01/rdf-schema#subClassOf>+ ?d }"
    )
    assert predicates_of(q) == frozenset({RDF.type, RDFS.subClassOf})
    assert predicates_of(prepareQuery("SELECT * WHERE { ?s ?p ?o }")) is None
    assert predicates_of(prepareQuery("SELECT * WHERE { ?s !(<urn:x>) ?o }")) is None


def test_a_scene_blank_node_is_not_one_of_the_tboxs() -> None:
    """The pyoxigraph engine holds the TBox in a named graph and the scene in the default
    graph, asked as one: a blank node of the scene must stay apart from the TBox's (a scene's
    first blank node was once numbered like the TBox's first restriction, and joined it)."""
    from rdflib import BNode, Graph, URIRef

    from affordnav.reasoning.sparql import select

    kb = bundled()
    abox = scene_to_graph(Scene(GridMap.from_wall_cells(3, 3, set()), Robot((0, 0)),
                                Task((0, 0), (2, 2), "bookshelf"), (), 0, "blank"))
    abox.add((URIRef("urn:x-test:s"), URIRef("urn:x-test:p"), BNode()))
    text = "SELECT (COUNT(?t) AS ?n) WHERE { <urn:x-test:s> <urn:x-test:p> ?b . ?b a ?t }"
    for _ in range(2):  # the engine's converter is kept from one question to the next
        rows = select(text, abox, Graph(), kb.tbox, engine="oxigraph")
        assert rows == select(text, abox, Graph(), kb.tbox, engine="rdflib") == [("0",)]
