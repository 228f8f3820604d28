"""Native SWRL engine vs Pellet on generated scene ABoxes (docs/rules.md has the figures).

Run: python benchmarks/bench_rules.py [--repeat 7] [--pellet-repeat 3] [--objects 100,450]

Scenes follow the ABox layout of docs/architecture.md (every object with its affordance
individuals, cells, relations). Sizes (``--objects``): one 100-object scene, and one of 450
objects (~11k triples). A scene where the two engines infer different facts is marked
``(DIFFERS)`` and makes the script exit 1.
Times are medians of wall-clock runs of ``affordnav.reasoning.rules.infer`` on the same graph; the
native figure excludes the one-off TBox compile (cached), which is reported separately.
"""

from __future__ import annotations

import argparse
import random

from rdflib import OWL, RDF, RDFS, Graph, Literal, Namespace, URIRef
from timing import median_time  # benchmarks/timing.py, beside this script

import affordnav.knowledge.vocab as v
from affordnav.knowledge.base import bundled
from affordnav.knowledge.rules import compile_rules
from affordnav.reasoning.rules import infer


def admitted(tbox: Graph) -> dict[URIRef, list[URIRef]]:
    out: dict[URIRef, list[URIRef]] = {}
    for cls in tbox.transitive_subjects(RDFS.subClassOf, v.SemanticObject):
        affs = sorted(a for a in tbox.objects(cls, v.admitsAffordance) if isinstance(a, URIRef))
        if affs and isinstance(cls, URIRef):
            out[cls] = affs
    return out


def scene(n_objects: int, seed: int = 0, size: int = 60) -> Graph:
    """A valid scene ABox with ``n_objects`` random objects on a ``size``² grid."""
    rng = random.Random(seed)
    types = admitted(bundled().tbox)
    onto = URIRef(f"{v.SCENE_BASE}bench{n_objects}/t000")
    ns = Namespace(str(onto) + "#")
    g = Graph()
    t = RDF.type

    def ind(node: URIRef, cls: URIRef) -> URIRef:
        g.add((node, t, cls))
        g.add((node, t, OWL.NamedIndividual))
        g.add((node, RDFS.label, Literal(node.split("#")[-1])))
        return node

    g.add((onto, t, OWL.Ontology))
    g.add((onto, OWL.imports, URIRef(v.ONTOLOGY_IRI)))
    sc = ind(ns.scene, v.Scene)
    g.add((sc, v.timestep, Literal(0)))
    cells: dict[tuple[int, int], URIRef] = {}

    def cell(x: int, y: int) -> URIRef:
        if (x, y) not in cells:
            c = cells[(x, y)] = ind(ns[f"cell_{x}_{y}"], v.Cell)
            g.add((c, v.column, Literal(x)))
            g.add((c, v.row, Literal(y)))
        return cells[(x, y)]

    robot = ind(ns.robot, v.Robot)
    g.add((sc, v.hasRobot, robot))
    g.add((robot, v.atCell, cell(0, 0)))
    for i in range(n_objects):
        cls = rng.choice(sorted(types))
        obj = ind(ns[f"o{i}"], cls)
        g.add((sc, v.hasObject, obj))
        g.add((obj, v.objectId, Literal(f"o{i}")))
        x, y = rng.randrange(size), rng.randrange(size)
        for dx in range(rng.randrange(1, 3)):
            g.add((obj, v.occupiesCell, cell(min(x + dx, size - 1), y)))
        g.add((obj, v.hasDirection, rng.choice([v.front, v.behind, v.left, v.right])))
        g.add((obj, v.hasDistance, rng.choice([v.near, v.far])))
        g.add((obj, v.distanceToRobot, Literal(round(rng.uniform(0, size), 3))))
        for aff in types[cls]:
            a = ind(ns[f"o{i}__{aff.split('#')[-1]}"], aff)
            g.add((obj, v.hasAffordance, a))
            g.add((a, v.affordanceOf, obj))
            g.add((a, v.fulfilled, Literal(rng.random() < 0.5)))
            g.add((a, v.stateProbability, Literal(round(rng.random(), 3))))
    return g




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--pellet-repeat", type=int, default=3)
    ap.add_argument("--objects", default="100,450", help="comma-separated scene sizes")
    args = ap.parse_args()
    sizes = [int(n) for n in args.objects.split(",")]
    tbox = bundled().tbox
    compile_s = median_time(lambda: compile_rules(tbox), args.repeat)
    print(f"TBox: {len(tbox)} triples; rule compile (once per TBox, cached): "
          f"{compile_s * 1e3:.1f} ms")
    print("| scene | ABox triples | inferred | native median | Pellet median | Pellet / native |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    differ = []
    for n in sizes:
        abox = scene(n)
        label = f"{n} objects"
        infer(abox)  # warm the compile cache
        native = infer(abox)
        pellet = infer(abox, reasoner="pellet")
        same = {(s, p, o.toPython() if isinstance(o, Literal) else o) for s, p, o in native} == {
            (s, p, o.toPython() if isinstance(o, Literal) else o) for s, p, o in pellet}
        t_native = median_time(lambda abox=abox: infer(abox), args.repeat)
        t_pellet = median_time(lambda abox=abox: infer(abox, reasoner="pellet"),
                               args.pellet_repeat)
        print(f"| {label} | {len(abox)} | {len(native)}{'' if same else ' (DIFFERS)'} | "
              f"{t_native * 1e3:.1f} ms | {t_pellet * 1e3:.0f} ms | {t_pellet / t_native:.0f}× |")
        if not same:
            differ.append(label)
    if differ:
        raise SystemExit(f"the native engine and Pellet disagree on: {', '.join(differ)}")


if __name__ == "__main__":
    main()
