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
