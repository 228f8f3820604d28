"""Adversarial layouts at n and 4n: time must grow about linearly in the input.

Each layout is within the documented limits (docs/errors.md) and built to hit one place where
work could grow faster than the input:

- ``one-cell``: n chairs all on one cell of a corridor (every candidate's change shares that
  cell with n - 1 others; the per-change occupant scan was quadratic) — ``explain``;
- ``many-cells``: one cart covering n cells — ``explain``;
- ``many-affordances``: an RDF/XML scene whose chair has n affordance individuals — ``read``
  (parse and scene model), ``validate`` (the native engine), ``explain``;
- ``huge-literal``: an RDF/XML scene whose ``an:occupancyRows`` literal has n lines (a 2 × n
  map) — ``read``, ``validate``, ``explain``;
- ``one-line``: an RDF/XML scene of n objects written on one line (no line break at all) —
  ``read``, ``explain``;
- ``restrictions``: an RDF/XML scene that declares n classes of its own, each a subclass of
  ``∃p.<the next>`` (restriction subsumption compared every pair) — ``read``, ``infer``.

For each case the script times n and 4n (interleaved, best of ``--repeats``), per stage, in
CPU seconds of this process (``time.process_time``: the machine is shared, and other jobs'
load must not look like growth), and prints the ratio t(4n) / t(n) of the total and of every
stage that takes at least a quarter of the total (and 0.25 s) at 4n; shorter stages follow
CPU cache sizes more than the algorithm. Linear work gives ≈ 4, n log n a little more; the
script exits 1 if a ratio exceeds ``--max-ratio`` (8 = 4^1.5: growth like n^1.5, halfway on
a log scale between linear work, 4, and a quadratic stage, 16; n log n and the noise of a
shared machine stay below it, the quadratic stage this guards against lands far above). The
cyclic garbage collector is paused while a size runs (``--collector`` keeps it on; see
:func:`measure`).
``tests/test_hostile_scaling.py`` runs it on small n in the test suite; ``--sizes`` prints
the curve up to the limits (docs/performance.md), each size in its own process with its
peak RSS.

    python benchmarks/bench_hostile.py                       # every case at its default n, 4n
    python benchmarks/bench_hostile.py --only one-cell --n 1000
    python benchmarks/bench_hostile.py --only one-cell --sizes 1000,4000,16000,48000
"""

from __future__ import annotations

import argparse
import gc
import json
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task

#: t(4n)/t(n) above this counts as growing faster than the input: 4 ** 1.5, the midpoint on
#: a log scale between linear (4) and quadratic (16). 6 was tried first: memory-bound stages
#: reached 6.3 when another process shared the caches (the suite runs on every core).
MAX_RATIO = 4.0 ** 1.5
#: a stage counts in the verdict if it takes this share of the total at 4n and at least
#: STAGE_SECONDS (shorter stages are dominated by CPU cache sizes, not by the algorithm)
STAGE_SHARE = 0.25
STAGE_SECONDS = 0.25
Stages = dict[str, float]


@dataclass(frozen=True)
class Case:
    """One adversarial layout: ``run(n, workdir)`` returns seconds per stage."""

    name: str
    default_n: int
    run: Callable[[int, Path], Stages]
    unit: str


def _timed(stages: Stages, name: str, fn: Callable[[], object]) -> object:
    start = time.process_time()
    value = fn()
    stages[name] = stages.get(name, 0.0) + time.process_time() - start
    return value


def _explain(scene: Scene, stages: Stages, validate: bool = True) -> None:
    """``explain(scene)``, each of its stages timed in CPU seconds (its Clock swapped for one
    that reads ``time.process_time``, so the explainer itself is what runs)."""
    from affordnav.explanation import explainer

    class CpuClock(explainer.Clock):
        @contextmanager
        def stage(self, name: str) -> Iterator[None]:
            start = time.process_time()
            try:
                yield
            finally:
                self.timings[name] = self.timings.get(name, 0.0) + time.process_time() - start

    wall_clock = explainer.Clock
    explainer.Clock = CpuClock  # type: ignore[misc]
    try:
        result = explainer.explain(scene, validate=validate)  # validate: the native engine
    finally:
        explainer.Clock = wall_clock  # type: ignore[misc]
    for stage, seconds in result.timings.items():
        stages[f"explain.{stage}"] = seconds


def _corridor(width: int) -> GridMap:
    return GridMap.from_rows(["#" * width, "#" + "." * (width - 2) + "#", "#" * width])


def one_cell(n: int, _work: Path) -> Stages:
    objects = tuple(SceneObject(f"chair_{i}", "chair", ((5, 1),), {"movable": False})
                    for i in range(n))
    scene = Scene(_corridor(12), Robot((1, 1), Heading.EAST), Task((1, 1), (10, 1), "bookshelf"),
                  objects, 0, "one_cell")
    stages: Stages = {}
    _explain(scene, stages)
    return stages


def many_cells(n: int, _work: Path) -> Stages:
    side = 4
    while (side - 4) ** 2 < n:
        side += 1
    inner = side - 4
    cells = tuple((2 + i % inner, 2 + i // inner) for i in range(n))
    scene = Scene(GridMap.empty(side, side), Robot((0, 0), Heading.EAST),
                  Task((0, 0), (side - 1, side - 1), "bookshelf"),
                  (SceneObject("cart_1", "cart", cells, {"movable": False}),), 0, "many_cells")
    stages: Stages = {}
    _explain(scene, stages)
    return stages


def _library_owl() -> bytes:
    return (Path(__file__).resolve().parent.parent / "examples" / "library" /
            "scene_t000.owl").read_bytes()


def _read_validate_explain(path: Path, stages: Stages, validate: bool = True) -> None:
    from affordnav.scene.owl_io import graph_to_scene, read_scene_graph
    from affordnav.validation.shacl import validate as shacl_validate

    graph = _timed(stages, "read", lambda: read_scene_graph(path))
    scene = _timed(stages, "read", lambda: graph_to_scene(graph, str(path)))  # type: ignore[arg-type]
    if validate:
        _timed(stages, "validate", lambda: shacl_validate(graph, source=path.name,  # type: ignore[arg-type]
                                                          engine="native"))
    assert isinstance(scene, Scene)
    _explain(scene, stages, validate=False)


def many_affordances(n: int, work: Path) -> Stages:
    data = _library_owl()
    anchor = b'<an:hasAffordance rdf:resource="#chair_1__movable"/>'
    assert anchor in data
    links = b"".join(b'<an:hasAffordance rdf:resource="#chair_1__extra_%d"/>' % i
                     for i in range(n))
    individuals = b"".join(
        b'<owl:NamedIndividual rdf:about="#chair_1__extra_%d"><rdf:type rdf:resource='
        b'"https://w3id.org/affordnav/affordnav.owl#Movable"/><an:affordanceOf '
        b'rdf:resource="#chair_1"/><an:fulfilled rdf:datatype="http://www.w3.org/2001/'
        b'XMLSchema#boolean">false</an:fulfilled></owl:NamedIndividual>\n' % i for i in range(n))
    data = data.replace(anchor, anchor + links, 1).replace(b"</rdf:RDF>", individuals +
                                                           b"</rdf:RDF>")
    path = work / f"many_affordances_{n}.owl"
    path.write_bytes(data)
    stages: Stages = {}
    _read_validate_explain(path, stages, validate=False)  # the shapes refuse the duplicates
    from affordnav.scene.owl_io import read_scene_graph
    from affordnav.validation.shacl import validate as shacl_validate

    graph = read_scene_graph(path)
    _timed(stages, "validate", lambda: shacl_validate(graph, source=path.name, engine="native"))
    return stages


def huge_literal(n: int, work: Path) -> Stages:
    from affordnav.scene.owl_io import save_scene

    rows = ["##", *[".."] * (n - 2), "##"]  # a 2-wide corridor of n rows
    scene = Scene(GridMap.from_rows(rows), Robot((0, 1), Heading.SOUTH),
                  Task((0, 1), (1, n - 2), "bookshelf"),
                  (SceneObject("door_1", "door", ((0, n // 2), (1, n // 2)),
                               {"openable": False}),), 0, "huge_literal")
    path = work / f"huge_literal_{n}.owl"
    save_scene(scene, path)
    stages: Stages = {}
    _read_validate_explain(path, stages)
    return stages


def one_line(n: int, work: Path) -> Stages:
    from affordnav.scene.owl_io import scene_to_owl_bytes

    side = 3 * int(n ** 0.5) + 6
    spots = [(x, y) for y in range(2, side - 2, 3) for x in range(2, side - 2, 3)][:n]
    objects = tuple(SceneObject(f"chair_{i}", "chair", (c,), {"movable": i % 3 == 0})
                    for i, c in enumerate(spots))
    scene = Scene(GridMap.empty(side, side), Robot((0, 0), Heading.EAST),
                  Task((0, 0), (side - 1, side - 1), "bookshelf"), objects, 0, "one_line")
    data = scene_to_owl_bytes(scene)
    rows = "\n".join(scene.map.rows()).encode()
    data = data.replace(rows, b"&#10;".join(r.encode() for r in scene.map.rows()), 1)
    data = data.replace(b"\n", b" ")
    assert b"\n" not in data
    path = work / f"one_line_{n}.owl"
    path.write_bytes(data)
    stages: Stages = {}
    _read_validate_explain(path, stages, validate=False)
    return stages


def restrictions(n: int, work: Path) -> Stages:
    """The library scene carrying n classes of its own, each ``⊑ ∃urn:x:p.<the next>``: the
    rule engine classifies the scene's axioms with the TBox's (restriction subsumption tried
    every restriction against every other, quadratic)."""
    from affordnav.reasoning.rules import infer
    from affordnav.scene.owl_io import read_scene_graph

    data = _library_owl()
    extra = b"".join(
        b'<owl:Class rdf:about="urn:x:c%d"><rdfs:subClassOf><owl:Restriction><owl:onProperty '
        b'rdf:resource="urn:x:p"/><owl:someValuesFrom rdf:resource="urn:x:c%d"/>'
        b"</owl:Restriction></rdfs:subClassOf></owl:Class>\n" % (i, i + 1) for i in range(n))
    end = data.rindex(b"</rdf:RDF>")
    path = work / f"restrictions_{n}.owl"
    path.write_bytes(data[:end] + extra + data[end:])
    stages: Stages = {}
    graph = _timed(stages, "read", lambda: read_scene_graph(path))
    _timed(stages, "infer", lambda: infer(graph))  # type: ignore[arg-type]
    return stages


CASES = {c.name: c for c in (
    Case("one-cell", 500, one_cell, "objects on one cell"),
    Case("many-cells", 2000, many_cells, "cells of one object"),
    Case("many-affordances", 1000, many_affordances, "affordance individuals of one object"),
    Case("huge-literal", 20_000, huge_literal, "lines of the an:occupancyRows literal"),
    Case("one-line", 250, one_line, "objects on one line of RDF/XML"),
    Case("restrictions", 1000, restrictions, "restriction classes a scene declares"),
)}


def total(stages: Stages) -> float:
    """Seconds of the whole case (the explainer's stages are disjoint from read/validate)."""
    return sum(stages.values())


def measure(case: str, n: int, repeats: int = 2, collector: bool = False
            ) -> tuple[Stages, Stages]:
    """Best-of-``repeats`` stage times at n and at 4n, measured interleaved.

    CPython's cyclic garbage collector is paused during each run (after a full collection)
    unless ``collector``: at these small sizes its full collections, which traverse every
    live object, add up to ≈ 1.6× to the 4n run and would hide what the algorithms do. The
    curves (``--sizes``) run with it, as a user does.
    """
    run = CASES[case].run
    best: list[Stages] = [{}, {}]
    with tempfile.TemporaryDirectory() as d:
        work = Path(d)
        run(max(1, n // 8), work)  # warm caches (TBox, shapes, imports) outside the timing
        for _ in range(max(1, repeats)):
            for i, size in enumerate((n, 4 * n)):
                gc.collect()
                if not collector:
                    gc.disable()
                try:
                    stages = run(size, work)
                finally:
                    gc.enable()
                stages["total"] = total(stages)
                for k, v in stages.items():
                    best[i][k] = min(best[i].get(k, v), v)
    return best[0], best[1]


def ratios(small: Stages, large: Stages) -> dict[str, float]:
    """t(4n)/t(n) of the total and of each stage holding STAGE_SHARE of the 4n total."""
    out = {"total": large["total"] / max(small["total"], 1e-9)}
    for stage, seconds in large.items():
        if stage == "total" or stage not in small:
            continue
        if seconds >= max(STAGE_SECONDS, STAGE_SHARE * large["total"]):
            out[stage] = seconds / max(small[stage], 1e-3)
    return out


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _one_size(case: str, n: int) -> None:
    """Run one size in this process (a child of ``--sizes``) and print its JSON line."""
    with tempfile.TemporaryDirectory() as d:
        stages = CASES[case].run(n, Path(d))
    print(json.dumps({"case": case, "n": n, "total": total(stages), "stages": stages,
                      "peak_rss_mib": _peak_rss_mib()}))


def curve(case: str, sizes: list[int], timeout: float) -> None:
    """Each size in a fresh process: total seconds, the worst stage and peak RSS."""
    print(f"{case} ({CASES[case].unit})")
    print(f"{'n':>9} {'seconds':>9} {'x prev':>7} {'peak RSS MiB':>13}  largest stages")
    previous = None
    for n in sizes:
        try:
            proc = subprocess.run([sys.executable, __file__, "--child", case, str(n)],
                                  capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            print(f"{n:>9} {'> ' + str(int(timeout)):>9}")
            break
        if proc.returncode != 0:
            print(f"{n:>9} failed: {proc.stderr.strip().splitlines()[-1:]}")
            break
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        grow = "" if previous is None else f"{row['total'] / previous:.1f}"
        top = sorted(row["stages"].items(), key=lambda kv: -kv[1])[:3]
        shown = ", ".join(f"{k} {v:.2f}" for k, v in top)
        print(f"{n:>9} {row['total']:>9.2f} {grow:>7} {row['peak_rss_mib']:>13.0f}  {shown}")
        previous = row["total"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=sorted(CASES), action="append")
    parser.add_argument("--n", type=int, default=None, help="n (default: per case)")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--max-ratio", type=float, default=MAX_RATIO)
    parser.add_argument("--collector", action="store_true",
                        help="keep Python's cyclic garbage collector on while timing")
    parser.add_argument("--sizes", default=None, help="comma-separated sizes: print the curve")
    parser.add_argument("--timeout", type=float, default=1800.0, help="--sizes: per size")
    parser.add_argument("--child", nargs=2, metavar=("CASE", "N"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        _one_size(args.child[0], int(args.child[1]))
        return 0
    cases = args.only or sorted(CASES)
    if args.sizes:
        for case in cases:
            curve(case, [int(s) for s in args.sizes.split(",")], args.timeout)
        return 0
    worst = 0.0
    for case in cases:
        n = args.n or CASES[case].default_n
        small, large = measure(case, n, args.repeats, args.collector)
        found = ratios(small, large)
        worst = max(worst, *found.values())
        shown = ", ".join(f"{k} {v:.1f}" for k, v in found.items())
        print(f"{case:<17} n={n:<7} {small['total']:7.2f} s -> 4n {large['total']:7.2f} s  "
              f"ratios: {shown}")
    verdict = "ok" if worst <= args.max_ratio else "TOO STEEP"
    print(f"worst ratio {worst:.1f} (limit {args.max_ratio:g}): {verdict}")
    return 0 if worst <= args.max_ratio else 1


if __name__ == "__main__":
    sys.exit(main())
