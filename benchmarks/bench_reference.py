"""The paper's reference algorithm against ``affordnav bench --profile paper``, CPU, interleaved.

The reference (the paper's own benchmark script, repository
``ah96/affordance_ontology_guided_reasoning_explanations``) is one pure-Python program. Its
algorithm, as docs/results.md and docs/benchmark.md describe it, is re-implemented here from
that description (no code of it is copied): the same generator draw for draw (Python's
``random``, the free cells as the set ``set(direct) | set(detour)`` of (row, col) tuples), a
grid that is a dict from free cell to the cost of entering it, a heapq Dijkstra over that dict
that stops at the goal, and **one fresh Dijkstra per candidate** (object x, unmet affordance
a): the cell of x re-costed with a fulfilled, the whole route replanned. Ranking by (−U, id
as a string, affordance), prediction = the first two with U > 0, the role-based ground truth,
the semantic-only baseline (closeness to the start's row), P@2/R@2, and the reference's
files (pandas' number formatting, ``Series.mean`` = numpy's pairwise sum for summary.json,
``groupby().mean()`` = a compensated sum for the summary CSVs). Each experiment function
computes what it needs on its own, as a script of one function per experiment does (main,
clutter at 0/2/4/6/8 extra distractors, noise at miss rates 0/0.1/0.2/0.3).

The numbers of the world (object types in draw order, their affordances, the blocked and
cleared cell costs, the free-cell cost, Λ) are the reference's; here they are read from the
knowledge base (TBox cost profile ``paper``) by this driver and handed to the reference
process as a small JSON file, so that no domain constant lives in Python.

Each round runs, in fresh processes and in this order, the reference and ``affordnav bench
--profile paper --jobs 1`` on main + clutter + noise together and on each experiment alone;
whole-process CPU (user + system, ``os.wait4``) of each; the outputs of every pair must be
identical (every reference CSV byte for byte, the reference keys of summary.json), and with
1000 seeds also identical to the published files in tests/data/paper-results.

    python benchmarks/bench_reference.py [--rounds 5] [--seeds 1000] [--plots] [--no-oracle]
                                         [--before SRC] [--pyc]

``--plots`` lets both draw their figures (the reference its three, affordnav its own); by
default affordnav runs with ``--no-plots`` and the reference draws none. Without
``--no-oracle`` affordnav runs its default independent oracle (the reference has none).
``--before SRC`` measures another tree's ``src/`` (``PYTHONPATH``) in the same rounds, for a
before/after ratio of one session; ``--pyc`` runs each affordnav tree also with a bytecode
cache of its own, as an installed package runs (the reference's rows stay as they are: a
script run as ``__main__`` is compiled on every run).
"""

from __future__ import annotations

import argparse
import csv
import heapq
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PUBLISHED = ROOT / "tests" / "data" / "paper-results"
SIZE = 15
UNRESOLVED_PROBABILITY = 0.35
CLUTTER_LEVELS = (0, 2, 4, 6, 8)
MISS_RATES = (0.0, 0.1, 0.2, 0.3)
TOP_K = 2
EXPERIMENT_FILES = {
    "main": ("benchmark_cases.csv", "method_comparison.csv", "summary.json"),
    "clutter": ("distractor_robustness_results.csv", "distractor_robustness_summary.csv"),
    "noise": ("ontology_noise_results.csv", "ontology_noise_summary.csv"),
}
SETS = {"main+clutter+noise": ("main", "clutter", "noise"), "main": ("main",),
        "clutter": ("clutter",), "noise": ("noise",)}


# ---------------------------------------------------------------------------------------------
# The reference algorithm (runs in its own process: ``--reference``; stdlib only)
# ---------------------------------------------------------------------------------------------


class World:
    """The reference's constants: types in draw order, affordances, costs, Λ."""

    def __init__(self, spec: dict) -> None:
        self.types = spec["types"]
        self.affordances = {t: tuple(a) for t, a in spec["affordances"].items()}
        self.blocked = spec["blocked_cost"]
        self.cleared = spec["cleared_cost"]
        self.free = spec["free_cost"]
        self.lam = spec["lam"]

    def cost(self, type_name: str, states: dict) -> float:
        """The reference's rule: passable (cleared cost) once every affordance holds."""
        if all(states.values()):
            return self.cleared[type_name]
        return self.blocked[type_name]


def corridor_cells(size: int) -> tuple[list, list]:
    mid = size // 2
    direct = [(mid, c) for c in range(size)]
    detour = [(r, 0) for r in range(mid, -1, -1)]
    detour += [(0, c) for c in range(1, size)]
    detour += [(r, size - 1) for r in range(1, mid + 1)]
    return direct, list(set(direct) | set(detour))


def draw(rnd: random.Random, world: World, index: int, cell: tuple, shortcut: bool) -> dict:
    t = rnd.choice(world.types)
    affs = world.affordances[t]
    if shortcut:
        states = {a: 0 for a in affs}
    else:
        states = {a: (0 if rnd.random() < UNRESOLVED_PROBABILITY else 1) for a in affs}
    role = "shortcut" if shortcut else "distractor"
    return {"id": f"o{index}", "type": t, "cell": cell, "states": states, "role": role}


def make_env(seed: int, world: World) -> dict:
    rnd = random.Random(seed)
    direct, free = corridor_cells(SIZE)
    start, goal = direct[0], direct[-1]
    shortcut = rnd.sample(direct[2:-2], rnd.randint(2, 4))
    objects = [draw(rnd, world, i, c, True) for i, c in enumerate(shortcut)]
    taken = {start, goal, *shortcut}
    pool = [c for c in free if c not in taken]
    for c in rnd.sample(pool, rnd.randint(3, 6)):
        objects.append(draw(rnd, world, len(objects), c, False))
    return {"seed": seed, "start": start, "goal": goal, "free": free, "objects": objects}


def with_clutter(env: dict, extra: int, world: World) -> dict:
    rnd = random.Random(50000 + env["seed"] + 17 * extra)
    taken = {env["start"], env["goal"], *(o["cell"] for o in env["objects"])}
    pool = [c for c in env["free"] if c not in taken]
    objects = list(env["objects"])
    for c in rnd.sample(pool, min(extra, len(pool))):
        objects.append(draw(rnd, world, len(objects), c, False))
    return {**env, "objects": objects}


def corrupted(env: dict, rate: float) -> dict:
    """Each unmet affordance dropped with probability ``rate``; its state goes with it."""
    rnd = random.Random(10000 + env["seed"])
    objects = []
    for o in env["objects"]:
        affs = list(o["states"])
        kept = [a for a in affs if not (o["states"][a] == 0 and rnd.random() < rate)]
        if not kept and affs:
            kept = [rnd.choice(affs)]
        objects.append({**o, "states": {a: o["states"][a] for a in kept}})
    return {**env, "objects": objects}


def grid_of(env: dict, world: World) -> dict:
    grid = {c: world.free for c in env["free"]}
    for o in env["objects"]:
        grid[o["cell"]] = world.cost(o["type"], o["states"])
    grid[env["start"]] = world.free
    grid[env["goal"]] = world.free
    return grid


def dijkstra(grid: dict, start: tuple, goal: tuple) -> float:
    """The cheapest route cost (entering a cell costs its value; inf cells are walls)."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        d, cell = heapq.heappop(heap)
        if cell in done:
            continue
        if cell == goal:
            return d
        done.add(cell)
        r, c = cell
        for nxt in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            w = grid.get(nxt)
            if w is None or w == math.inf or nxt in done:
                continue
            nd = d + w
            if nd < dist.get(nxt, math.inf):
                dist[nxt] = nd
                heapq.heappush(heap, (nd, nxt))
    return math.inf


def utility(base: float, new: float, lam: float) -> float:
    if base == math.inf:
        return lam if new != math.inf else 0.0
    if new == math.inf:
        return 0.0
    return max(0.0, base - new)


def relation(start: tuple, cell: tuple) -> str:
    d_row, d_col = cell[0] - start[0], cell[1] - start[1]
    if abs(d_row) >= abs(d_col):
        return "front" if d_row > 0 else "back"
    return "right" if d_col > 0 else "left"


def reason(env: dict, world: World) -> tuple[float, list[dict]]:
    """C0 and every candidate h(x, a), ranked; one Dijkstra per candidate."""
    grid = grid_of(env, world)
    base = dijkstra(grid, env["start"], env["goal"])
    ranked = []
    for o in env["objects"]:
        for a, state in o["states"].items():
            if state:
                continue
            changed = dict(grid)
            changed[o["cell"]] = world.cost(o["type"], {**o["states"], a: 1})
            cost = dijkstra(changed, env["start"], env["goal"])
            ranked.append({"id": o["id"], "type": o["type"], "cell": o["cell"], "aff": a,
                           "role": o["role"], "cost": cost,
                           "u": utility(base, cost, world.lam)})
    ranked.sort(key=lambda c: (-c["u"], c["id"], c["aff"]))
    return base, ranked


def top(ranked: list[dict]) -> list[tuple]:
    return [(c["id"], c["aff"]) for c in ranked[:TOP_K] if c["u"] > 0]


def truth(ranked: list[dict]) -> set:
    return {(c["id"], c["aff"]) for c in ranked if c["role"] == "shortcut" and c["u"] > 0}


def semantic_only(env: dict) -> list[tuple]:
    row = env["start"][0]
    scored = [(-abs(o["cell"][0] - row), o["id"], a)
              for o in env["objects"]
              for a in [next((a for a, s in o["states"].items() if s == 0), None)] if a]
    scored.sort(key=lambda t: (-t[0], t[1]))
    return [(oid, a) for _, oid, a in scored[:TOP_K]]


def pr(pred: list[tuple], gt: set) -> tuple[float, float]:
    hits = len(set(pred) & gt)
    return hits / max(1, len(set(pred))), hits / len(gt)


def pairwise_sum(a: list[float], lo: int, n: int) -> float:
    """numpy's pairwise summation (what pandas' ``Series.mean`` adds with)."""
    if n < 8:
        s = -0.0
        for i in range(lo, lo + n):
            s += a[i]
        return s
    if n <= 128:
        r = a[lo:lo + 8]
        i = 8
        while i < n - (n % 8):
            for j in range(8):
                r[j] += a[lo + i + j]
            i += 8
        s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        while i < n:
            s += a[lo + i]
            i += 1
        return s
    n2 = n // 2
    n2 -= n2 % 8
    return pairwise_sum(a, lo, n2) + pairwise_sum(a, lo + n2, n - n2)


def series_mean(values: list[float]) -> float:
    return pairwise_sum(values, 0, len(values)) / len(values) if values else math.nan


def groupby_mean(values: list[float]) -> float:
    return math.fsum(values) / len(values)


def write_csv(path: Path, header: tuple, rows: list) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def run_main(seeds: range, world: World, out: Path) -> dict:
    cases, comparison = [], []
    for seed in seeds:
        env = make_env(seed, world)
        base, ranked = reason(env, world)
        pred, gt = top(ranked), truth(ranked)
        positive = [c for c in ranked if c["u"] > 0]
        best = ranked[0] if positive else None
        sentence = ""
        if best:
            sentence = (f"Please make the {best['type']} {relation(env['start'], best['cell'])}"
                        f" of me satisfy the {best['aff']} affordance so that I can continue "
                        "safely.")
        cases.append((seed, base, int(base != math.inf), len(positive),
                      best["u"] if best else 0.0, len(gt), sentence))
        if gt:
            for method, p in (("semantic_only", semantic_only(env)), ("ontology_guided", pred)):
                comparison.append((seed, method, *pr(p, gt)))
    write_csv(out / "benchmark_cases.csv", ("seed", "base_cost", "base_feasible",
              "num_positive_candidates", "top_delta", "gt_size", "example_explanation"), cases)
    write_csv(out / "method_comparison.csv",
              ("seed", "method", "precision_at_2", "recall_at_2"), comparison)
    onto = [r for r in comparison if r[1] == "ontology_guided"]
    base_rows = [r for r in comparison if r[1] == "semantic_only"]
    summary = {
        "num_envs": len(cases),
        "finite_base_fraction": series_mean([float(c[2] == 1) for c in cases]),
        "cases_with_ground_truth_fraction": series_mean([float(c[5] > 0) for c in cases]),
        "mean_positive_candidates": series_mean([float(c[3]) for c in cases]),
        "mean_top_delta_positive_cases": series_mean([c[4] for c in cases if c[4] > 0]),
        "ontology_precision_at_2": series_mean([r[2] for r in onto]),
        "ontology_recall_at_2": series_mean([r[3] for r in onto]),
        "baseline_precision_at_2": series_mean([r[2] for r in base_rows]),
        "baseline_recall_at_2": series_mean([r[3] for r in base_rows]),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return summary


def run_clutter(seeds: range, world: World, out: Path) -> list:
    rows = []
    for extra in CLUTTER_LEVELS:
        for seed in seeds:
            env = with_clutter(make_env(seed, world), extra, world)
            _base, ranked = reason(env, world)
            gt = truth(ranked)
            if gt:
                rows.append((seed, extra, "semantic_only", *pr(semantic_only(env), gt)))
                rows.append((seed, extra, "ontology_guided", *pr(top(ranked), gt)))
    write_csv(out / "distractor_robustness_results.csv",
              ("seed", "extra_distractors", "method", "precision_at_2", "recall_at_2"), rows)
    summary = []
    for extra in CLUTTER_LEVELS:
        for method in ("ontology_guided", "semantic_only"):
            sel = [r for r in rows if r[1] == extra and r[2] == method]
            summary.append((extra, method, groupby_mean([r[3] for r in sel]),
                            groupby_mean([r[4] for r in sel])))
    write_csv(out / "distractor_robustness_summary.csv",
              ("extra_distractors", "method", "precision_at_2", "recall_at_2"), summary)
    return summary


def run_noise(seeds: range, world: World, out: Path) -> list:
    rows = []
    for seed in seeds:
        clean = make_env(seed, world)
        gt = truth(reason(clean, world)[1])
        for rate in MISS_RATES:
            _base, ranked = reason(corrupted(clean, rate), world)
            if gt:
                rows.append((seed, rate, *pr(top(ranked), gt)))
    write_csv(out / "ontology_noise_results.csv",
              ("seed", "miss_rate", "precision_at_2", "recall_at_2"), rows)
    summary = []
    for rate in MISS_RATES:
        sel = [r for r in rows if r[1] == rate]
        summary.append((rate, groupby_mean([r[2] for r in sel]),
                        groupby_mean([r[3] for r in sel])))
    write_csv(out / "ontology_noise_summary.csv",
              ("miss_rate", "precision_at_2", "recall_at_2"), summary)
    return summary


def reference_plots(out: Path, main: dict | None, clutter: list | None,
                    noise: list | None) -> None:
    """The reference's three figures (matplotlib, as a plotting script draws them)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if main:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        xs = range(2)
        ax.bar([x - 0.2 for x in xs], [main["ontology_precision_at_2"],
               main["baseline_precision_at_2"]], 0.4, label="P@2")
        ax.bar([x + 0.2 for x in xs], [main["ontology_recall_at_2"],
               main["baseline_recall_at_2"]], 0.4, label="R@2")
        ax.set_xticks(list(xs), ["ontology-guided", "semantic-only"])
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "precision_recall_barplot.png", dpi=150)
        plt.close(fig)
    if clutter:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for method in ("ontology_guided", "semantic_only"):
            sel = [r for r in clutter if r[1] == method]
            ax.plot([r[0] for r in sel], [r[2] for r in sel], marker="o", label=method)
        ax.set_xlabel("extra distractors")
        ax.set_ylabel("P@2")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "distractor_robustness.png", dpi=150)
        plt.close(fig)
    if noise:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot([r[0] for r in noise], [r[1] for r in noise], marker="o", label="P@2")
        ax.plot([r[0] for r in noise], [r[2] for r in noise], marker="s", label="R@2")
        ax.set_xlabel("miss rate")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "ontology_noise_robustness.png", dpi=150)
        plt.close(fig)


def reference_main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", type=Path, required=True)
    ap.add_argument("--experiments", required=True)
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--plots", action="store_true")
    args = ap.parse_args(argv)
    world = World(json.loads(args.world.read_text(encoding="utf-8")))
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = range(args.seeds)
    todo = args.experiments.split(",")
    main = run_main(seeds, world, args.out) if "main" in todo else None
    clutter = run_clutter(seeds, world, args.out) if "clutter" in todo else None
    noise = run_noise(seeds, world, args.out) if "noise" in todo else None
    if args.plots:
        reference_plots(args.out, main, clutter, noise)


# ---------------------------------------------------------------------------------------------
# The driver
# ---------------------------------------------------------------------------------------------


def world_spec() -> dict:
    """The reference's constants, read from the knowledge base (TBox cost profile ``paper``)."""
    sys.path.insert(0, str(ROOT / "src"))
    from affordnav.bench.profiles import get_profile

    p = get_profile("paper")
    blocked, cleared = {}, {}
    for t in p.types:
        affs = p.type_affordances[t]
        blocked[t] = p.object_cost(t, {a: 0 for a in affs})
        cleared[t] = p.object_cost(t, {a: 1 for a in affs})
    return {"types": list(p.types), "affordances": {t: list(a) for t, a in
            p.type_affordances.items()}, "blocked_cost": blocked, "cleared_cost": cleared,
            "free_cost": p.free_cost, "lam": p.lam}


def measure(cmd: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """(CPU = user + system, wall) seconds of one command in a fresh process (environment
    ``env``, default this one's)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env=env)
    assert proc.stderr is not None
    err = proc.stderr.read()
    _pid, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(cmd)}\n{err.decode()[-2000:]}")
    return usage.ru_utime + usage.ru_stime, wall


def compare(ours: Path, theirs: Path, experiments: tuple[str, ...]) -> list[str]:
    """Names of the reference files that differ (summary.json: its reference keys)."""
    bad = []
    for exp in experiments:
        for name in EXPERIMENT_FILES[exp]:
            a, b = ours / name, theirs / name
            if not (a.exists() and b.exists()):
                bad.append(f"{name} (missing)")
            elif name == "summary.json":
                ref = json.loads(b.read_text(encoding="utf-8"))
                mine = json.loads(a.read_text(encoding="utf-8"))
                # affordnav writes a mean over nothing as null (strict JSON), the reference NaN
                ref = {k: None if isinstance(v, float) and math.isnan(v) else v
                       for k, v in ref.items()}
                if {k: mine.get(k) for k in ref} != ref:
                    bad.append(name)
            elif a.read_bytes() != b.read_bytes():
                bad.append(name)
    return bad


def environments(tmp: Path, before: Path | None, pyc: bool) -> dict[str, dict[str, str]]:
    """The environment of each affordnav variant: this tree; ``before`` (``PYTHONPATH`` to
    another tree's ``src/``); with ``pyc`` each also with a bytecode cache of its own
    (``PYTHONPYCACHEPREFIX``, warmed by round 0), as an installed package runs (pip compiles
    a wheel's modules at install; under ``PYTHONDONTWRITEBYTECODE=1`` every run compiles
    every module of the package again)."""
    base = dict(os.environ)
    trees = {"affordnav": base}
    if before is not None:
        trees["before"] = {**base, "PYTHONPATH": os.pathsep.join(
            [str(before.resolve()), *filter(None, [base.get("PYTHONPATH")])])}
    out = dict(trees)
    if pyc:
        for name, env in trees.items():
            cached = {k: v for k, v in env.items() if k != "PYTHONDONTWRITEBYTECODE"}
            cached["PYTHONPYCACHEPREFIX"] = str(tmp / f"pyc-{name}")
            out[f"{name}+pyc"] = cached
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--plots", action="store_true", help="both draw their figures")
    ap.add_argument("--no-oracle", action="store_true", help="affordnav without its oracle")
    ap.add_argument("--only", choices=tuple(SETS), action="append",
                    help="measure only these experiment sets (repeatable)")
    ap.add_argument("--before", type=Path, default=None,
                    help="the src/ folder of an earlier tree (e.g. of a git archive of main), "
                         "measured in the same rounds")
    ap.add_argument("--pyc", action="store_true",
                    help="also run each affordnav tree with a bytecode cache")
    args = ap.parse_args()
    sets = {k: v for k, v in SETS.items() if not args.only or k in args.only}
    tmp = Path(tempfile.mkdtemp(prefix="bench-reference-"))
    world = tmp / "world.json"
    world.write_text(json.dumps(world_spec()), encoding="utf-8")
    envs = environments(tmp, args.before, args.pyc)

    def commands(name: str, exps: tuple[str, ...]
                 ) -> dict[str, tuple[list[str], Path, dict[str, str] | None]]:
        ref_out = tmp / f"ref-{name}"
        ref = [sys.executable, __file__, "--reference", "--world", str(world),
               "--experiments", ",".join(exps), "--seeds", str(args.seeds),
               "--out", str(ref_out)] + (["--plots"] if args.plots else [])
        out: dict[str, tuple[list[str], Path, dict[str, str] | None]] = {
            "reference": (ref, ref_out, None)}
        for who, env in envs.items():
            our_out = tmp / f"{who}-{name}"
            ours = [sys.executable, "-m", "affordnav", "bench", "--profile", "paper",
                    "--experiment", ",".join(exps), "--seeds", str(args.seeds), "--jobs", "1",
                    "--out", str(our_out)]
            ours += ([] if args.plots else ["--no-plots"]) + (["--no-oracle"] if args.no_oracle
                                                              else [])
            out[who] = (ours, our_out, env)
        return out

    loads = [os.getloadavg()[0]]
    cpu: dict[tuple[str, str], list[float]] = {}
    wall: dict[tuple[str, str], list[float]] = {}
    for rnd in range(args.rounds + 1):  # round 0 warms the caches and checks the outputs
        for name, exps in sets.items():
            cmds = commands(name, exps)
            for who, (cmd, _out, env) in cmds.items():
                c, w = measure(cmd, env)
                if rnd:
                    cpu.setdefault((name, who), []).append(c)
                    wall.setdefault((name, who), []).append(w)
            if rnd == 0:
                for who in envs:
                    bad = compare(cmds[who][1], cmds["reference"][1], exps)
                    if bad:
                        raise SystemExit(f"{name} ({who}): outputs differ: {', '.join(bad)}")
                    if args.seeds == 1000:
                        bad = compare(cmds[who][1], PUBLISHED, exps)
                        if bad:
                            raise SystemExit(f"{name} ({who}): differs from the published: "
                                             f"{bad}")
        loads.append(os.getloadavg()[0])
    print(f"{args.seeds} seeds, {args.rounds} interleaved rounds (outputs identical"
          f"{' and equal to the published files' if args.seeds == 1000 else ''}); "
          f"affordnav: --jobs 1{'' if args.plots else ' --no-plots'}"
          f"{' --no-oracle' if args.no_oracle else ', oracle on'}; reference "
          f"{'with' if args.plots else 'without'} plots; load average "
          f"{min(loads):.1f}–{max(loads):.1f}; Python {sys.version.split()[0]}"
          + (f"; before = {args.before}" if args.before is not None else ""))
    print(f"{'experiments':<20} {'run':<15} {'cpu s':>8} {'wall s':>8} {'ratio (cpu)':>12}")
    for name in sets:
        ref_cpu = cpu[(name, "reference")]
        print(f"{name:<20} {'reference':<15} {statistics.median(ref_cpu):8.3f} "
              f"{statistics.median(wall[(name, 'reference')]):8.2f}")
        for who in envs:
            ratios = [r / o for r, o in zip(ref_cpu, cpu[(name, who)], strict=True)]
            print(f"{'':<20} {who:<15} {statistics.median(cpu[(name, who)]):8.3f} "
                  f"{statistics.median(wall[(name, who)]):8.2f} "
                  f"{statistics.median(ratios):11.2f}×")
    print("ratio = median over rounds of reference CPU / that run's CPU in the same round")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--reference"]:
        reference_main(sys.argv[2:])
    else:
        main()
