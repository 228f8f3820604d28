"""Validation speed: the generic engine against pyshacl.

Every case is an in-memory scene ABox (an rdflib ``Graph`` laid out as ``scene_to_graph``
lays it out) validated against the bundled shapes with the TBox, by

- ``generic``: ``ShapesProgram.validate`` (the default engine, ``affordnav validate``),
- ``pyshacl``: ``validate(engine="pyshacl")``, the reference (in a forked child, killed after
  ``--pyshacl-timeout`` seconds; a size is skipped once a smaller one of the same layout timed
  out).

Cases: regular scenes of 100, 1 000 and 10 000 objects (one object every third cell), and
adversarial layouts at n and 4n: all objects on one cell, one object on many cells, one
object with many affordances, an inline map of many one-cell rows (one huge literal), a
20 MB goal label of short lines, a 20 MB inline map of short rows, many objects sharing one
id.

Each engine runs ``--repeats`` times interleaved (median wall time and CPU time of the
process, which includes pyoxigraph's threads); ratios are against ``generic`` in the same
run, and the growth of each engine from n to 4n is printed (CPU time; 4 is linear, 16
quadratic). ``--check-growth G`` exits 1 if the generic engine grows more than G× on any
layout (a guard for CI on ``--quick`` sizes).

    python benchmarks/bench_validate.py                  # everything (~30 min, pyshacl bound)
    python benchmarks/bench_validate.py --quick          # small sizes, a minute or two
    python benchmarks/bench_validate.py --quick --no-pyshacl --check-growth 6
    python benchmarks/bench_validate.py --no-pyshacl --json out.json
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD

sys.path.insert(0, str(Path(__file__).resolve().parent))

from affordnav.knowledge import vocab  # noqa: E402
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task  # noqa: E402
from affordnav.scene.owl_io import scene_iri, scene_to_graph  # noqa: E402
from affordnav.validation.shacl import bundled_program, validate  # noqa: E402

AN = vocab.AN


# -- scenes ----------------------------------------------------------------------------------


def regular(n: int) -> Graph:
    """n objects of all types on a square map, one every third cell (bench_size's layout)."""
    from affordnav.knowledge.base import bundled

    voc = bundled().vocabulary
    types = sorted(voc.types)
    side = 30
    while (side // 3) ** 2 < n:
        side += 30
    spots = [(x, y) for y in range(1, side - 1, 3) for x in range(1, side - 1, 3)]
    objects = tuple(
        SceneObject(f"{types[i % len(types)]}_{i}", types[i % len(types)], (cell,),
                    {a: i % 3 == 0 for a in voc.types[types[i % len(types)]].affordances})
        for i, cell in enumerate(spots[:n])
    )
    return scene_to_graph(Scene(GridMap.empty(side, side), Robot((0, 0), Heading.EAST),
                                Task((0, 0), (side - 1, side - 1), "bookshelf"), objects, 0,
                                "regular"))


class _Builder:
    """Adds individuals to a scene graph the way ``scene_to_graph`` writes them."""

    def __init__(self, width: int, height: int, rows: list[str] | None = None) -> None:
        scene = Scene(GridMap.empty(width, height) if rows is None else GridMap.from_rows(rows),
                      Robot((0, 0), Heading.EAST), Task((0, 0), (width - 1, height - 1), "shelf"),
                      (), 0, "adversarial")
        self.g = scene_to_graph(scene)
        self.ns = scene_iri(scene) + "#"
        self.scene = URIRef(self.ns + "scene")
        self.cells: dict[tuple[int, int], URIRef] = {}

    def cell(self, x: int, y: int) -> URIRef:
        node = self.cells.get((x, y))
        if node is None:
            node = self.cells[(x, y)] = URIRef(f"{self.ns}c_{x}_{y}")
            self.individual(node, vocab.Cell, f"cell ({x}, {y})")
            self.g.add((node, AN.column, Literal(x, datatype=XSD.integer)))
            self.g.add((node, AN.row, Literal(y, datatype=XSD.integer)))
        return node

    def individual(self, node: URIRef, cls: URIRef, label: str) -> None:
        self.g.add((node, RDF.type, OWL.NamedIndividual))
        self.g.add((node, RDF.type, cls))
        self.g.add((node, RDFS.label, Literal(label)))

    def door(self, local: str, object_id: str, cells: list[URIRef], affordances: int = 1) -> None:
        o = URIRef(self.ns + local)
        self.individual(o, AN.Door, object_id)
        self.g.add((self.scene, AN.hasObject, o))
        self.g.add((o, AN.objectId, Literal(object_id, datatype=XSD.string)))
        for c in cells:
            self.g.add((o, AN.occupiesCell, c))
        for k in range(affordances):
            a = URIRef(f"{self.ns}{local}__openable_{k}")
            self.individual(a, AN.Openable, f"{object_id} openable {k}")
            self.g.add((o, AN.hasAffordance, a))
            self.g.add((a, AN.affordanceOf, o))
            self.g.add((a, AN.fulfilled, Literal(k % 2 == 0)))


def one_cell(n: int) -> Graph:
    b = _Builder(10, 10)
    cell = b.cell(5, 5)
    for i in range(n):
        b.door(f"door_{i}", f"door_{i}", [cell])
    return b.g


def many_cells(n: int) -> Graph:
    side = 2 * int(n**0.5) + 2
    b = _Builder(side, side)
    b.door("door_0", "door_0", [b.cell(i % side, i // side) for i in range(n)])
    return b.g


def many_affordances(n: int) -> Graph:
    b = _Builder(10, 10)
    b.door("door_0", "door_0", [b.cell(5, 5)], affordances=n)
    return b.g


def tall_map(n: int) -> Graph:
    """An inline map of n rows of one cell: one literal of 2n - 1 characters."""
    return _Builder(1, n, ["."] * n).g


def big_label(megabytes: int) -> Graph:
    """A goal label of ``megabytes`` MB of 9-character lines."""
    b = _Builder(10, 10)
    text = "abcdefgh\n" * (megabytes * (1 << 20) // 9)
    b.g.set((URIRef(b.ns + "task"), AN.goalLabel, Literal(text, datatype=XSD.string)))
    return b.g


def big_map(megabytes: int) -> Graph:
    """An inline map of ``megabytes`` MB of 9-cell rows (beyond the map size limit, which
    the loader checks after validation): one literal that the grid and placement shapes
    scan."""
    height = megabytes * (1 << 20) // 10
    return _Builder(9, height, ["........."] * height).g


def shared_id(n: int) -> Graph:
    b = _Builder(100, 100)
    for i in range(n):
        b.door(f"door_{i}", "the same id", [b.cell(i % 100, (i // 100) % 100)])
    return b.g


@dataclass(frozen=True)
class Case:
    layout: str
    n: int
    build: Callable[[int], Graph]


def cases(quick: bool) -> list[Case]:
    if quick:
        sizes = {"regular": [100, 400], "one cell": [250, 1000], "many cells": [2500, 10_000],
                 "many affordances": [250, 1000], "tall map": [25_000, 100_000],
                 "label MB": [1, 4], "map MB": [1, 4], "shared id": [250, 1000]}
    else:
        sizes = {"regular": [100, 1000, 10_000], "one cell": [12_500, 50_000],
                 "many cells": [25_000, 100_000], "many affordances": [2500, 10_000],
                 "tall map": [250_000, 1_000_000], "label MB": [5, 20], "map MB": [5, 20],
                 "shared id": [2500, 10_000]}
    builders = {"regular": regular, "one cell": one_cell, "many cells": many_cells,
                "many affordances": many_affordances, "tall map": tall_map,
                "label MB": big_label, "map MB": big_map, "shared id": shared_id}
    return [Case(layout, n, builders[layout]) for layout, ns in sizes.items() for n in ns]


# -- timing ----------------------------------------------------------------------------------


def _timed(fn: Callable[[], object]) -> tuple[float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def _child(graph: Graph, queue: multiprocessing.Queue) -> None:  # type: ignore[type-arg]
    queue.put(_timed(lambda: validate(graph, engine="pyshacl")))


def pyshacl_time(graph: Graph, timeout: float) -> tuple[float, float] | None:
    """(wall, cpu) of the reference in a forked child; None if it ran out of time."""
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_child, args=(graph, queue))
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return None
    return queue.get() if not queue.empty() else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-pyshacl", action="store_true")
    parser.add_argument("--pyshacl-timeout", type=float, default=120.0)
    parser.add_argument("--json", type=Path, help="write the rows here as well")
    parser.add_argument("--check-growth", type=float, metavar="G",
                        help="exit 1 if the generic engine grows more than G times from n to 4n")
    args = parser.parse_args()

    program = bundled_program()
    print(f"# {time.strftime('%Y-%m-%d %H:%M')}  python {platform.python_version()}  "
          f"cpus {os.cpu_count()}  load {os.getloadavg()[0]:.1f}  "
          f"(generic: median of {args.repeats}; seconds wall, cpu)")
    header = (f"{'layout':17} {'n':>9} {'triples':>8} {'generic':>14} "
              f"{'pyshacl':>15} {'pyshacl/gen':>11} {'results':>7}")
    print(header)
    rows: list[dict[str, object]] = []
    timed_out: set[str] = set()
    for case in cases(args.quick):
        graph = case.build(case.n)
        generic = [_timed(lambda g=graph: program.validate(g))  # type: ignore[misc]
                   for _ in range(max(1, args.repeats))]
        found = len(program.validate(graph))
        g_wall = statistics.median(w for w, _c in generic)
        g_cpu = statistics.median(c for _w, c in generic)
        ref: tuple[float, float] | None = None
        ref_text = "-"
        if not args.no_pyshacl and case.layout not in timed_out:
            ref = pyshacl_time(graph, args.pyshacl_timeout)
            if ref is None:
                timed_out.add(case.layout)
                ref_text = f">{args.pyshacl_timeout:.0f}"
            else:
                ref_text = f"{ref[0]:.2f}, {ref[1]:.2f}"
        elif case.layout in timed_out:
            ref_text = f">{args.pyshacl_timeout:.0f}"
        if ref:
            ratio = f"{ref[0] / g_wall:.1f}"
        else:
            ratio = "-" if ref_text == "-" else f">{args.pyshacl_timeout / g_wall:.0f}"
        print(f"{case.layout:17} {case.n:>9} {len(graph):>8} {g_wall:>6.3f}, {g_cpu:<6.3f} "
              f"{ref_text:>15} {ratio:>11} "
              f"{found:>7}", flush=True)
        rows.append({"layout": case.layout, "n": case.n, "triples": len(graph),
                     "generic": [g_wall, g_cpu],
                     "pyshacl": list(ref) if ref else ref_text, "results": found})
    print("\n# growth from n to 4n (CPU time; 4 is linear, 16 quadratic)")
    by_layout: dict[str, list[dict[str, object]]] = {}
    for row in rows:
        by_layout.setdefault(str(row["layout"]), []).append(row)
    worst = 0.0
    for layout, found_rows in by_layout.items():
        for small, big in zip(found_rows, found_rows[1:], strict=False):
            if big["n"] != 4 * small["n"]:  # type: ignore[operator]
                continue
            parts = []
            for engine in ("generic", "pyshacl"):
                a, b = small[engine], big[engine]
                if isinstance(a, list) and isinstance(b, list):
                    growth = b[1] / max(a[1], 1e-6)
                    parts.append(f"{engine} {growth:.1f}")
                    if engine == "generic":
                        worst = max(worst, growth)
            print(f"{layout:17} {small['n']:>9} -> {big['n']:<9} " + "  ".join(parts))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2), encoding="utf-8")
    if args.check_growth is not None and worst > args.check_growth:
        print(f"the generic engine grew {worst:.1f}x from n to 4n (limit {args.check_growth})")
        raise SystemExit(1)


if __name__ == "__main__":
    main()
