"""Joint explanations: the layered search against exhaustive replanning, timed in one run.

Each scene is a square map split by a thick wall; the only way through is a corridor that
two chairs block, so no single change restores the route (``restore``: the answer is the two
chairs). Distractor candidates are scattered over both halves: chairs, carts, cabinets (two
affordances each), doors and persons, some with several or disconnected cells, with clutter.
The ``improve`` scenes leave the corridor open behind a closed door and a person, and put
half of the distractor doors and persons on the way, so C0 is finite and every subset of at
most k changes must be replanned by the reference.

Candidates are the unfulfilled affordances (as the SPARQL enumeration admits them); costs come
from the default cost profile through ``affordnav.reasoning.costs``. Both solvers must choose the
same set, or the script stops.

    python3 benchmarks/bench_joint.py [--sizes 50 100] [--counts 10 30 60] [--ks 2 3]
                                      [--repeats 5] [--seed 1]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time
from collections.abc import Callable
from datetime import date

import numpy as np
import scipy

from affordnav.knowledge.base import bundled
from affordnav.planning.joint import JointProblem, JointResult, exhaustive, layered
from affordnav.scene.model import Cell, GridMap, Heading, Robot, Scene, SceneObject, Task

KINDS = ("chair", "cart", "cabinet", "door", "person")


def scene(size: int, count: int, variant: str, rng: np.random.Generator) -> Scene:
    """A split map whose one corridor is blocked twice, with ~``count`` candidate changes."""
    walls = rng.random((size, size)) < 0.06
    mid, row = size // 2, size // 2
    walls[:, mid - 3 : mid + 3] = True
    walls[row, :] = False  # the corridor and the way to and from it
    objects: list[SceneObject] = []
    if variant == "restore":
        objects.append(SceneObject("chair_1", "chair", ((mid - 2, row),), {"movable": False}))
        objects.append(SceneObject("chair_2", "chair", ((mid + 1, row),), {"movable": False}))
    else:
        objects.append(SceneObject("door_1", "door", ((mid - 2, row),), {"openable": False}))
        objects.append(
            SceneObject("person_1", "person", ((mid + 1, row),), {"can_step_aside": False})
        )
    changes = 2
    n = 2
    free = [
        (x, y)
        for y in range(size)
        for x in range(size)
        if not walls[y, x] and abs(x - mid) > 4 and abs(y - row) > 1
    ]
    while changes < count:
        kind = KINDS[int(rng.integers(len(KINDS)))]
        if kind == "cabinet" and count - changes < 2:
            continue
        n += 1
        x, y = free[int(rng.integers(len(free)))]
        if variant == "improve" and kind in ("door", "person") and rng.random() < 0.5:
            y = row  # on the way: the best set must be searched for, not read off the row
        cells: list[Cell] = [(x, y)]
        if rng.random() < 0.4:  # a multi-cell footprint, now and then disconnected
            dx, dy = (1, 0) if rng.random() < 0.5 else (int(rng.integers(2, 4)), 1)
            if x + dx < size and y + dy < size:
                cells.append((x + dx, y + dy))
        states = {a: False for a in bundled().vocabulary.types[kind].affordances}
        objects.append(SceneObject(f"{kind}_{n}", kind, tuple(cells), states))
        changes += len(states)
    return Scene(
        map=GridMap(walls),
        robot=Robot((1, row), Heading.EAST),
        task=Task(start=(1, row), goal=(size - 2, row), goal_label="bookshelf"),
        objects=tuple(objects),
        name=f"bench_{variant}_{size}_{count}",
    )


def problem(s: Scene, connectivity: int) -> JointProblem:
    from affordnav.explanation.joint import build_problem
    from affordnav.reasoning.candidates import CandidatePair

    vocab = bundled().vocabulary
    pairs = [
        CandidatePair(o.id, a, None, None)  # type: ignore[arg-type]
        for o in s.objects
        for a in o.unfulfilled()
    ]
    return build_problem(s, pairs, vocab.profile(), bundled(), connectivity)


def timed(fn: Callable[[], JointResult], repeats: int) -> tuple[float, JointResult]:
    times = []
    result = None
    for _ in range(repeats):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    assert result is not None
    return statistics.median(times), result


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return (
        f"{cpu}, {os.cpu_count()} logical CPUs, Python {platform.python_version()}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}, {platform.system()}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 100])
    ap.add_argument("--counts", type=int, nargs="+", default=[10, 30, 60])
    ap.add_argument("--ks", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--variants", nargs="+", default=["restore", "improve"])
    ap.add_argument("--connectivity", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ref-repeats", type=int, default=3, help="repeats of the exhaustive run")
    ap.add_argument("--max-replans", type=int, default=5000, help="skip larger references")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    print(f"# bench_joint — {date.today().isoformat()} — {machine()}")
    print(
        f"# connectivity {args.connectivity}, seed {args.seed}, medians over "
        f"{args.repeats} (layered) / {args.ref_repeats} (exhaustive) runs"
    )
    print(
        "| variant | map | changes | k | set | layered (s) | states | exhaustive (s) "
        "| replans | ratio |"
    )
    print("| --- | --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: |")
    for variant in args.variants:
        for size in args.sizes:
            for count in args.counts:
                rng = np.random.default_rng([args.seed, size, count])
                p = problem(scene(size, count, variant, rng), args.connectivity)
                m = len(p.interventions)
                for k in args.ks:
                    replans = sum(math.comb(m, r) for r in range(1, k + 1))
                    t_fast, fast = timed(lambda: layered(p, k), args.repeats)  # noqa: B023
                    label = "+".join(f"{i.object_id}" for i in fast.members) or "—"
                    if variant == "improve" and replans > args.max_replans:
                        print(
                            f"| {variant} | {size}×{size} | {m} | {k} | {label} | "
                            f"{t_fast:.3f} | {fast.work} | skipped | {replans} | — |"
                        )
                        continue
                    t_ref, ref = timed(lambda: exhaustive(p, k), args.ref_repeats)  # noqa: B023
                    if ref.members != fast.members or ref.cost != fast.cost:
                        raise SystemExit(f"disagreement: {ref} vs {fast}")
                    print(
                        f"| {variant} | {size}×{size} | {m} | {k} | {label} | {t_fast:.3f} | "
                        f"{fast.work} | {t_ref:.3f} | {ref.work} | {t_ref / t_fast:.0f}× |",
                        flush=True,
                    )


if __name__ == "__main__":
    main()
