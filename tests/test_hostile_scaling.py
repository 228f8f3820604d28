"""Adversarial layouts grow about linearly: benchmarks/bench_hostile.py on small n in CI.

Each case is timed at n and 4n (interleaved, best of three, CPU seconds, the cyclic garbage
collector paused: see ``bench_hostile.measure``); the total and every stage that takes at
least a quarter of the 4n total (and 0.25 s) may grow at most MAX_RATIO (8 = 4^1.5) times.
Linear work gives ≈ 4, n log n a little more, memory-bound stages up to ≈ 6.3 while another
worker shares the caches, and a quadratic stage (the per-change occupant scan with all
objects on one cell, rdflib's literal joining) gives 16.
Sizes are small so the suite stays quick; docs/performance.md has the curves up to the
limits.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
import bench_hostile  # noqa: E402

#: n per case: large enough that a quadratic stage would dominate its 4n run
SMALL = {"one-cell": 1000, "many-cells": 4000, "many-affordances": 1000,
         "huge-literal": 50_000, "one-line": 500, "restrictions": 1000}


@pytest.mark.timeout(900)
@pytest.mark.parametrize("case", sorted(bench_hostile.CASES))
def test_time_grows_about_linearly(case: str) -> None:
    small, large = bench_hostile.measure(case, SMALL[case], repeats=3)
    ratios = bench_hostile.ratios(small, large)
    assert max(ratios.values()) <= bench_hostile.MAX_RATIO, (
        f"{case}: t(4n)/t(n) {ratios} (n={SMALL[case]}: {small['total']:.2f} s, "
        f"4n: {large['total']:.2f} s)")


def test_every_case_has_a_small_size() -> None:
    assert set(SMALL) == set(bench_hostile.CASES)


def test_the_quadratic_literal_join_would_be_caught() -> None:
    """rdflib's stock RDF/XML parser (``format="xml"``) on a literal of n lines is O(n²);
    the ratio test sees it, so it would catch the parser falling back to it."""
    import time

    from rdflib import Graph

    def parse(n: int) -> float:
        body = "\n".join(["ab"] * n)
        doc = ('<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
               f'xmlns:x="urn:x#"><rdf:Description rdf:about="urn:a"><x:p>{body}</x:p>'
               '</rdf:Description></rdf:RDF>').encode()
        start = time.process_time()
        Graph().parse(data=doc, format="xml")
        return time.process_time() - start

    growth = min(parse(160_000) for _ in range(2)) / min(parse(40_000) for _ in range(2))
    assert growth > bench_hostile.MAX_RATIO


# -- explain --uncertain: what is kept per world, and the per-candidate look-ups -----------

def _uncertain_corridor(chairs: int, uncertain: int) -> object:
    """A corridor of ``chairs`` immovable chairs, the first ``uncertain`` of them possibly
    moved aside already (P = 0.5 each, so the uncertain ones are the relevant states)."""
    from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

    width = 2 * chairs + 3
    rows = ["#" * width, "#" + "." * (width - 2) + "#", "#" * width]
    objects = tuple(SceneObject(f"chair_{i}", "chair", ((2 + 2 * i, 1),), {"movable": False},
                                {"movable": 0.5} if i < uncertain else {})
                    for i in range(chairs))
    return Scene(GridMap.from_rows(rows), Robot((1, 1), Heading.EAST),
                 Task((1, 1), (width - 2, 1), "bookshelf"), objects, 0, "uncertain_corridor")


def _counting_worlds(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """Wrap the per-world evaluation: count the worlds alive at once (each Evaluated holds
    map-sized distance fields) and every step through a world's candidates."""
    import weakref

    from affordnav.explanation import uncertainty

    counts = {"evaluations": 0, "max_alive": 0, "candidate_steps": 0}
    alive: weakref.WeakSet[object] = weakref.WeakSet()
    real = uncertainty.evaluate_candidates

    class Counted(tuple):  # type: ignore[type-arg]
        def __iter__(self):  # type: ignore[no-untyped-def]
            for c in super().__iter__():
                counts["candidate_steps"] += 1
                yield c

    def evaluate(*args, **kwargs):  # type: ignore[no-untyped-def]
        from dataclasses import replace

        ev = replace(real(*args, **kwargs))
        ev = replace(ev, candidates=Counted(ev.candidates))
        counts["evaluations"] += 1
        alive.add(ev)
        counts["max_alive"] = max(counts["max_alive"], len(alive))
        return ev

    monkeypatch.setattr(uncertainty, "evaluate_candidates", evaluate)
    return counts


def test_uncertain_worlds_are_not_kept_alive(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each world's Evaluated holds the map's distance fields: keeping every one (the 1 024
    exact worlds, or up to 4 096 sampled ones) needed 13 GB for 4 000 uncertain doors on a
    300 × 300 map. Only a few may be alive at once, however many worlds there are."""
    from affordnav.explanation.uncertainty import explain_uncertain

    counts = _counting_worlds(monkeypatch)
    explain_uncertain(_uncertain_corridor(12, 8), validate=False)  # 256 exact worlds
    assert counts["evaluations"] >= 256
    assert counts["max_alive"] <= 8, counts
    counts.update(evaluations=0, max_alive=0)
    explain_uncertain(_uncertain_corridor(12, 11), validate=False, samples=600)  # repeats
    assert counts["max_alive"] <= 8, counts


def test_uncertain_candidate_lookups_grow_linearly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each candidate was found in its representative world by a scan of that world's
    candidates: n² steps for n candidates (53 of 85 s at 16 000 chairs). Steps through the
    worlds' candidates must grow like n (a few worlds, two uncertain states)."""
    from affordnav.explanation.uncertainty import explain_uncertain

    counts = _counting_worlds(monkeypatch)
    steps = []
    for n in (100, 400):
        counts["candidate_steps"] = 0
        explain_uncertain(_uncertain_corridor(n, 2), validate=False)
        steps.append(counts["candidate_steps"])
    assert steps[1] / steps[0] <= bench_hostile.MAX_RATIO, steps


# -- tables and look-ups by id: info and query -----------------------------------------------

def _wide_scene(n: int) -> object:
    """n chairs and one cart of n cells (its cells column is ≈ 10n characters wide)."""
    from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

    side = 4 * int(n ** 0.5) + 6
    cart = tuple((x, y) for y in range(side // 2, side) for x in range(side))[:n]
    spots = [(x, y) for y in range(1, side // 2 - 1, 2) for x in range(1, side - 1, 2)][:n]
    assert len(spots) == n and len(cart) == n
    objects = (SceneObject("cart_1", "cart", cart, {"movable": False}),
               *(SceneObject(f"chair_{i}", "chair", (c,), {"movable": False})
                 for i, c in enumerate(spots)))
    return Scene(GridMap.empty(side, side), Robot((0, 0), Heading.EAST),
                 Task((0, 0), (side - 1, 0), "bookshelf"), objects, 0, "wide")


def test_info_grows_linearly() -> None:
    """``info`` asked ``scene.object(id)`` (a scan of all objects) once per object, and
    padded every row to the widest value: 16 000 objects took 10 s in the scans, and a cart
    of n cells made each of the n rows ≈ 10n characters. Steps through the objects and the
    text's length must grow like n."""
    from affordnav.cli.info import describe

    class Counted(tuple):  # type: ignore[type-arg]
        steps = 0

        def __iter__(self):  # type: ignore[no-untyped-def]
            for o in super().__iter__():
                Counted.steps += 1
                yield o

    steps, chars = [], []
    for n in (200, 800):
        scene = _wide_scene(n)
        object.__setattr__(scene, "objects", Counted(scene.objects))  # type: ignore[attr-defined]
        Counted.steps = 0
        chars.append(len(describe(scene)))  # type: ignore[arg-type]
        steps.append(Counted.steps)
    assert steps[1] / steps[0] <= bench_hostile.MAX_RATIO, steps
    assert chars[1] / chars[0] <= bench_hostile.MAX_RATIO, chars


def test_query_table_grows_linearly() -> None:
    """``query --format table`` padded every row to the widest value: an answer of 27 000
    rows beside one 38 000-character literal (a map's an:occupancyRows) was a gigabyte."""
    from rdflib import Literal, URIRef

    from affordnav.cli.query import to_table
    from affordnav.outputs.query import QueryResult

    chars = []
    for n in (500, 2000):
        rows = [(Literal("." * n), URIRef("urn:x#map"))]
        rows += [(Literal(i), URIRef(f"urn:x#s{i}")) for i in range(n)]
        chars.append(len(to_table(QueryResult(("o", "s"), tuple(rows)))))
    assert chars[1] / chars[0] <= bench_hostile.MAX_RATIO, chars


# -- the rule engine's closed tables: refused within the limit, not built past it ----------

def test_schema_closure_stops_at_its_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    """A chain of n subclasses closes into n²/2 pairs (a scene or --tbox with 8 000 took
    60 s and 4.9 GB). Past MAX_PAIRS it is refused, after work bounded by the limit: the
    closure's steps are the same for a chain of 4n as of n."""
    from rdflib import OWL, RDF, RDFS, Graph, URIRef

    from affordnav.errors import TBoxError
    from affordnav.knowledge import rules, schema

    monkeypatch.setattr(schema, "MAX_PAIRS", 5_000)

    def chain(n: int) -> Graph:
        g = Graph()
        for i in range(1, n):
            g.add((URIRef(f"urn:x:c{i}"), RDFS.subClassOf, URIRef(f"urn:x:c{i - 1}")))
        return g

    steps = []
    for n in (500, 2000):
        calls = [0]
        real = schema._closure

        def closure(edges, nodes, what, calls=calls, real=real):  # type: ignore[no-untyped-def]
            class Counting(dict):  # type: ignore[type-arg]
                def get(self, key, default=None):  # type: ignore[no-untyped-def]
                    calls[0] += 1
                    return super().get(key, default)
            return real(Counting(edges), nodes, what)

        monkeypatch.setattr(schema, "_closure", closure)
        with pytest.raises(TBoxError, match="more than 5000 class-superclass pairs"):
            rules.compile_rules(chain(n), source="chain.owl")
        monkeypatch.setattr(schema, "_closure", real)
        steps.append(calls[0])
    assert steps[1] <= 1.5 * steps[0], steps

    from rdflib.collection import Collection

    g = Graph()  # owl:AllDisjointClasses of n members: n² pairs at once
    members = [URIRef(f"urn:x:d{i}") for i in range(200)]
    head, node = URIRef("urn:x:list"), URIRef("urn:x:all")
    Collection(g, head, members)
    g.add((node, RDF.type, OWL.AllDisjointClasses))
    g.add((node, OWL.members, head))
    with pytest.raises(TBoxError, match="more than 5000 pairs of disjoint classes"):
        rules.compile_rules(g, source="disjoint.owl")


def test_nested_definitions_are_closed_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """n nested definitions ``c_i ≡ c_(i-1) ⊓ D`` and a class below c_0 and D: the rule
    engine's classification added n²/2 redundant edges (c_j to every c_i it already reached)
    and closed every class again over them in every round (800 definitions: 25 s, n³). The
    edges the closures walk must grow like the closure itself (n²/2 pairs here)."""
    from rdflib import OWL, RDFS, BNode, Graph, URIRef
    from rdflib.collection import Collection

    from affordnav.knowledge import schema

    def nested(n: int) -> tuple[Graph, URIRef, list[URIRef], URIRef]:
        g = Graph()
        c = [URIRef(f"urn:x:c{i}") for i in range(n)]
        d, x = URIRef("urn:x:D"), URIRef("urn:x:x")
        g.add((x, RDFS.subClassOf, c[0]))
        g.add((x, RDFS.subClassOf, d))
        for i in range(1, n):
            node, members = BNode(), BNode()
            Collection(g, members, [c[i - 1], d])
            g.add((node, OWL.intersectionOf, members))
            g.add((c[i], OWL.equivalentClass, node))
        return g, x, c, d

    visits = [0]

    class Counting(dict):  # type: ignore[type-arg]
        def get(self, key, default=None):  # type: ignore[no-untyped-def]
            out = super().get(key, default)
            visits[0] += len(out or ())
            return out

    for name in ("_closure", "_reclose"):
        real = getattr(schema, name, None)
        if real is not None:
            monkeypatch.setattr(schema, name, lambda edges, *a, real=real: real(
                Counting(edges), *a))
    walked, pairs = [], []
    for n in (30, 120):
        g, x, c, d = nested(n)
        visits[0] = 0
        built = schema.build_schema([g])
        assert built.supers(x) == frozenset({x, d, *c})  # x climbed every definition
        walked.append(visits[0])
        pairs.append(sum(len(v) for v in built.superclasses.values()))
    assert walked[1] / walked[0] <= 1.5 * pairs[1] / pairs[0], (walked, pairs)
