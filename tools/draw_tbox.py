"""Draw the affordnav TBox as PNG diagrams (matplotlib only; graphviz is not needed).

    python tools/draw_tbox.py [--tbox ontology/affordnav.owl] [--out docs/img]

Writes ``tbox-classes.png`` (classes, subclass links, object properties from domain to range)
and ``affordance-model.png`` (object types, admitted affordances, state names, efforts and
the costs of each profile). Everything drawn is read from the TBox; only the placement of the
top-level classes in two bands is chosen here.
"""

from __future__ import annotations

import argparse
import math
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402
from rdflib import Graph, URIRef  # noqa: E402
from rdflib.namespace import OWL, RDF, RDFS  # noqa: E402

from affordnav.knowledge import model, tbox, vocab  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
# Top-level classes of the lower band (everything else goes to the upper band).
LOWER_BAND = {
    "Affordance",
    "SpatialRelation",
    "ExplanationFactor",
    "CostProfile",
    "CostRule",
    "EffortRule",
    "PassabilityCriterion",
}
SLOT = 3.4  # horizontal room per leaf class, in data units
SWRL = "http://www.w3.org/2003/11/swrl#"
COLOURS = {"class": "#e8eef7", "inferred": "#fdf1dc", "edge": "#1f5fa8", "isa": "#8a8a8a"}


def _local(iri: object) -> str:
    return model.local_name(str(iri))


def _classes(g: Graph) -> list[URIRef]:
    return sorted(
        c
        for c in g.subjects(RDF.type, OWL.Class)
        if isinstance(c, URIRef) and str(c).startswith(str(vocab.AN))
    )


def _parents(g: Graph, cls: URIRef, named: set[URIRef]) -> list[URIRef]:
    return sorted(p for p in g.objects(cls, RDFS.subClassOf) if p in named)


def _layout(g: Graph) -> dict[URIRef, tuple[float, float]]:
    """Trees of named subclasses, roots left to right in two bands."""
    named = set(_classes(g))
    children: dict[URIRef, list[URIRef]] = defaultdict(list)
    roots: list[URIRef] = []
    for cls in sorted(named):
        parents = _parents(g, cls, named)
        if parents:
            children[parents[0]].append(cls)
        elif (cls, OWL.equivalentClass, None) not in g:
            roots.append(cls)
    positions: dict[URIRef, tuple[float, float]] = {}

    def width(c: URIRef) -> float:
        return max(SLOT, sum(width(k) for k in children[c]))

    def place(c: URIRef, x0: float, y: float) -> None:
        w = width(c)
        positions[c] = (x0 + w / 2, y)
        x = x0
        for k in children[c]:
            place(k, x, y - 2.2)
            x += width(k)

    for band, y in ((False, 0.0), (True, -5.6)):
        x = 0.0
        for r in roots:
            if (_local(r) in LOWER_BAND) == band:
                place(r, x, y)
                x += width(r) + 0.4
    # defined (equivalent-class) helpers sit to the right of the upper band
    defined = sorted(c for c in named if c not in positions)
    right = max(x for x, _ in positions.values()) + SLOT
    for i, c in enumerate(defined):
        positions[c] = (right, -0.6 - 1.2 * i)
    return positions


def _box(ax: plt.Axes, xy: tuple[float, float], text: str, colour: str) -> None:
    x, y = xy
    w = 0.15 * len(text) + 0.3
    ax.add_patch(
        FancyBboxPatch(
            (x - w / 2, y - 0.35), w, 0.7, boxstyle="round,pad=0.04", fc=colour, ec="#333", lw=0.8
        )
    )
    ax.text(x, y, text, ha="center", va="center", fontsize=10, zorder=5)


def _rule_head_classes(g: Graph) -> set[URIRef]:
    """Classes that some SWRL rule concludes (class atoms in rule heads)."""
    found: set[URIRef] = set()
    for imp in g.subjects(RDF.type, URIRef(SWRL + "Imp")):
        node = g.value(imp, URIRef(SWRL + "head"))
        while node is not None and node != RDF.nil:
            cls = g.value(g.value(node, RDF.first), URIRef(SWRL + "classPredicate"))
            if isinstance(cls, URIRef):
                found.add(cls)
            node = g.value(node, RDF.rest)
    return found


def draw_classes(g: Graph, out: Path) -> None:
    positions = _layout(g)
    fig, ax = plt.subplots(figsize=(24, 7))
    named = set(positions)
    for cls, (x, y) in positions.items():
        for parent in _parents(g, cls, named):
            px, py = positions[parent]
            ax.plot([x, px], [y + 0.35, py - 0.35], color=COLOURS["isa"], lw=0.9, zorder=1)
    # object properties, merged per (domain, range); inverses drawn once
    edges: dict[tuple[URIRef, URIRef], list[str]] = defaultdict(list)
    inverse_of = {s for s in g.subjects(OWL.inverseOf, None)}
    for prop in sorted(g.subjects(RDF.type, OWL.ObjectProperty)):
        domain, rng = g.value(prop, RDFS.domain), g.value(prop, RDFS.range)
        if not isinstance(prop, URIRef) or domain not in named or rng not in named:
            continue
        if prop not in inverse_of and (None, OWL.inverseOf, prop) in g:
            continue
        inverse = g.value(prop, OWL.inverseOf)
        label = _local(prop) + (f" / {_local(inverse)}" if inverse is not None else "")
        edges[(domain, rng)].append(label)  # type: ignore[index]
    for (domain, rng), labels in edges.items():
        (x1, y1), (x2, y2) = positions[domain], positions[rng]
        rad = 0.25 if abs(y1 - y2) < 0.1 else 0.12
        ax.add_patch(
            FancyArrowPatch(
                (x1, y1),
                (x2, y2),
                connectionstyle=f"arc3,rad={rad}",
                arrowstyle="-|>",
                mutation_scale=10,
                color=COLOURS["edge"],
                lw=0.9,
                alpha=0.75,
                shrinkA=12,
                shrinkB=12,
                zorder=2,
            )
        )
        mx, my = (x1 + x2) / 2, (y1 + y2) / 2
        # the midpoint of matplotlib's arc3 quadratic Bezier (equal aspect: data = display)
        ax.text(
            mx + rad * (y2 - y1) / 2,
            my - rad * (x2 - x1) / 2,
            "\n".join(labels),
            fontsize=9,
            color=COLOURS["edge"],
            ha="center",
            va="center",
            zorder=6,
            bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 0.5},
        )
    inferred_classes = _rule_head_classes(g)
    for cls, xy in positions.items():
        inferred = cls in inferred_classes
        _box(ax, xy, _local(cls), COLOURS["inferred" if inferred else "class"])
    xs = [x for x, _ in positions.values()]
    ys = [y for _, y in positions.values()]
    ax.set_xlim(min(xs) - 1.2, max(xs) + 1.6)
    ax.set_ylim(min(ys) - 1.2, max(ys) + 3.5)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(
        "affordnav TBox: classes (grey lines: subclass of; orange: concluded by SWRL rules) "
        "and object properties (blue arrows: domain → range)",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def draw_affordance_model(g: Graph, out: Path) -> None:
    v = tbox.vocabulary_from_graph(g)
    types = sorted(v.types)
    affordances = sorted(v.affordances)
    fig, ax = plt.subplots(figsize=(12, 5.2))
    ty = {t: -i * 1.0 for i, t in enumerate(types)}
    ay = {a: -i * 1.6 - 0.8 for i, a in enumerate(affordances)}
    for t in types:
        for a in v.types[t].affordances:
            ax.plot([1.2, 4.0], [ty[t], ay[a]], color=COLOURS["edge"], lw=1.2, zorder=1)
            ax.text(
                1.2 + 0.22 * 2.8,
                ty[t] + 0.22 * (ay[a] - ty[t]),
                f"effort {v.effort(t, a):g}",
                fontsize=7,
                color=COLOURS["edge"],
                ha="center",
                bbox={"fc": "white", "ec": "none", "pad": 0.3},
            )
    for t in types:
        _box(ax, (0.5, ty[t]), v.types[t].label, COLOURS["class"])
        costs = "   ".join(
            f"{p}: {_cost(v.profiles[p].rule(t).blocked_cost)} → "
            f"{_cost(v.profiles[p].rule(t).cleared_cost)}"
            for p in sorted(v.profiles)
        )
        ax.text(-0.6, ty[t], costs, fontsize=7.5, ha="right", va="center")
    for a in affordances:
        info = v.affordances[a]
        _box(ax, (4.6, ay[a]), info.label, COLOURS["inferred"])
        ax.text(
            5.5,
            ay[a],
            f'verb "{info.verb}", states "{info.fulfilled_label}" / "{info.unfulfilled_label}"'
            f"\ndefault effort {info.effort:g}",
            fontsize=7.5,
            va="center",
        )
    combos = ";  ".join(f"{p}: {v.profiles[p].criterion.label}" for p in sorted(v.profiles))
    ax.set_title(
        "Object types → admitted affordances (an:admitsAffordance), with blocked → cleared cell "
        f"costs per profile\n({combos}; default profile: {v.default_profile})",
        fontsize=10,
    )
    ax.set_xlim(-6.2, 9.5)
    ax.set_ylim(min(min(ty.values()), min(ay.values())) - 0.8, 0.8)
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def _cost(value: float) -> str:
    return "∞" if math.isinf(value) else f"{value:g}"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tbox", type=Path, default=ROOT / "ontology" / "affordnav.owl")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    args = parser.parse_args(argv)
    g = Graph().parse(str(args.tbox), format="xml")
    args.out.mkdir(parents=True, exist_ok=True)
    draw_classes(g, args.out / "tbox-classes.png")
    draw_affordance_model(g, args.out / "affordance-model.png")
    print(f"wrote {args.out / 'tbox-classes.png'} and {args.out / 'affordance-model.png'}")


if __name__ == "__main__":
    main()
