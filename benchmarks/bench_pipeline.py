"""Timing: the 1000-environment main experiment through the fast path, with brute-force
replanning, and through the ontology pipeline (``explain``: ABox, SHACL, rules, SPARQL,
planner), all in one process, one after another, so the ratios come from one run. Each
variant is timed in wall time and in CPU time of this process (``time.process_time``: on a
shared machine the CPU figures and ratios are the ones to read).

Every variant must give identical per-seed results (checked before the ratios are printed).
The ontology pipeline runs with and without SHACL validation; a stage breakdown of
``explain`` (its own ``Explanation.timings``) is taken over the same environments.

    python benchmarks/bench_pipeline.py [--seeds 1000] [--repeats 3] [--profile paper]
                                        [--json out.json]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

from affordnav.bench.experiments import Pipeline, SeedResult, run_seed
from affordnav.bench.methods import EvalMethod
from affordnav.bench.paper import make_environment
from affordnav.bench.pipeline import explain_env
from affordnav.bench.profiles import get_profile

sys.path.insert(0, str(Path(__file__).parent))
from bench_paper import machine  # noqa: E402

_CPU: dict[int, float] = {}  #: CPU seconds of the last timed call, by the id of its result


def _timed(fn: Callable[[], list[SeedResult]]) -> tuple[float, list[SeedResult]]:
    start, cpu = time.perf_counter(), time.process_time()
    out = fn()
    _CPU[id(out)] = time.process_time() - cpu
    return time.perf_counter() - start, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3, help="repeats of the fast/brute runs")
    ap.add_argument("--profile", default="paper")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    seeds = range(args.seeds)
    exps = ("main",)
    prof = args.profile

    def variant(method: EvalMethod, pipeline: Pipeline, shacl: bool = True) -> list[SeedResult]:
        return [run_seed(s, exps, prof, method, pipeline=pipeline, shacl=shacl) for s in seeds]

    explain_env(make_environment(0, get_profile(prof)), get_profile(prof))  # warm caches
    fast_t, brute_t, fast_c, brute_c = [], [], [], []
    for _ in range(args.repeats):  # alternate, so drifting machine load hits both alike
        t, fast = _timed(lambda: variant("fast", "fast"))
        fast_t.append(t)
        fast_c.append(_CPU[id(fast)])
        t, brute = _timed(lambda: variant("brute", "fast"))
        brute_t.append(t)
        brute_c.append(_CPU[id(brute)])
    onto_t, onto = _timed(lambda: variant("fast", "ontology", True))
    onto_c = _CPU[id(onto)]
    bare_t, bare = _timed(lambda: variant("fast", "ontology", False))
    bare_c = _CPU[id(bare)]
    assert fast == brute == onto == bare, "the variants disagree"

    stages: dict[str, float] = {}
    profile = get_profile(prof)
    for s in seeds:
        e = explain_env(make_environment(s, profile), profile)
        for k, v in e.timings.items():
            stages[k] = stages.get(k, 0.0) + v

    fast_m, brute_m = statistics.median(fast_t), statistics.median(brute_t)
    fast_cm, brute_cm = statistics.median(fast_c), statistics.median(brute_c)
    report = {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", *sys.argv]),
        "machine": machine(),
        "seeds": args.seeds,
        "profile": prof,
        "seconds": {
            "fast": fast_m,
            "brute": brute_m,
            "ontology": onto_t,
            "ontology_no_shacl": bare_t,
        },
        "cpu_seconds": {
            "fast": fast_cm,
            "brute": brute_cm,
            "ontology": onto_c,
            "ontology_no_shacl": bare_c,
        },
        "cpu_ratios": {
            "brute/fast": brute_cm / fast_cm,
            "ontology/fast": onto_c / fast_cm,
            "ontology_no_shacl/fast": bare_c / fast_cm,
        },
        "cpu_ms_per_env": {
            "fast": 1000 * fast_cm / args.seeds,
            "ontology": 1000 * onto_c / args.seeds,
            "ontology_no_shacl": 1000 * bare_c / args.seeds,
        },
        "load_average": os.getloadavg(),
        "all_fast": fast_t,
        "all_brute": brute_t,
        "ratios": {
            "brute/fast": brute_m / fast_m,
            "ontology/fast": onto_t / fast_m,
            "ontology_no_shacl/fast": bare_t / fast_m,
            "ontology/brute": onto_t / brute_m,
        },
        "ms_per_env": {
            "fast": 1000 * fast_m / args.seeds,
            "brute": 1000 * brute_m / args.seeds,
            "ontology": 1000 * onto_t / args.seeds,
            "ontology_no_shacl": 1000 * bare_t / args.seeds,
        },
        "explain_stage_ms_per_env": {k: 1000 * v / args.seeds for k, v in stages.items()},
        "identical_results": True,
    }
    print(json.dumps(report, indent=2))
    if args.json:
        args.json.write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
