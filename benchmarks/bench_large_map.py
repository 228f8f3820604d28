"""Large maps: ``explain`` on S × S maps with 20 doors, this tree against an earlier one.

For each map size (default 1000 and 2000; bench_size.py's ``map-S`` scene, JSON rows: a wall
every 50 rows with a door-sized gap, 20 doors, every other one closed) and each source tree
(this one, and ``--before SRC`` if given, e.g. a ``git archive`` of main before the C kernel,
run with ``PYTHONPATH=SRC``), in fresh subprocesses, interleaved round by round:

- ``explain()``: ``explain(scene, validate=False)`` after loading, its wall and CPU time, the
  planner's stages from ``Explanation.timings`` (baseline, interventions, factors; wall) and
  the process's peak RSS;
- ``CLI``: the whole ``python -m affordnav explain scene.json`` command (load, pyshacl
  validation, explain, output), wall time, CPU time and peak RSS (``os.wait4``).

On a shared machine wall times grow with the load; CPU times much less.

Medians over ``--rounds``; the ratios before / after are of runs in the same session.

    python benchmarks/bench_large_map.py [--sizes 1000,2000] [--rounds 3] [--before SRC]
        [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

CHILD = """
import json, resource, sys, time
from affordnav.explanation.explainer import explain
from affordnav.scene import io
t = time.perf_counter()
read = getattr(io, "read", None)  # io.load(path, validate=False) in older trees
scene = read(sys.argv[1]) if read else io.load(sys.argv[1], validate=False)
load = time.perf_counter() - t
t, c = time.perf_counter(), time.process_time()
result = explain(scene, validate=False)
seconds, cpu = time.perf_counter() - t, time.process_time() - c
print(json.dumps({"load": load, "explain": seconds, "explain_cpu": cpu,
                  "stages": result.timings,
                  "status": result.status.value, "candidates": len(result.candidates),
                  "c0": result.baseline_cost,
                  "factors": [(f.object_id, f.affordance, f.candidate.hypothetical_cost,
                               len(f.hypothetical_path)) for f in result.factors],
                  "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _env(src: Path | None) -> dict[str, str]:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    return env


def run_explain(scene: Path, src: Path | None) -> dict[str, Any]:
    done = subprocess.run([sys.executable, "-c", CHILD, str(scene)], env=_env(src),
                          capture_output=True, text=True, check=True, timeout=1800)
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def run_cli(scene: Path, src: Path | None) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "affordnav", "explain", str(scene)]
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, env=_env(src), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        err = proc.stderr.read().decode() if proc.stderr else ""
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {err[-300:]}")
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime,
            "peak_rss_mib": usage.ru_maxrss / 1024}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,2000")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--before", type=Path, default=None,
                    help="the src/ folder of an earlier tree to compare with")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    sys.path.insert(0, str(HERE))
    from bench_size import _scene_on_map

    from affordnav.planning import engine
    from affordnav.scene import io

    trees: dict[str, Path | None] = {"after": None}
    if args.before is not None:
        trees["before"] = args.before.resolve()
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}  {platform.platform()}  "
          f"{os.cpu_count()} CPUs  load {os.getloadavg()[0]:.2f}  planner: {engine.describe()}")
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as d:
        for size in (int(s) for s in args.sizes.split(",")):
            scene = Path(d) / f"map{size}.json"
            io.save(_scene_on_map(size), scene)
            runs: dict[str, dict[str, list[dict[str, Any]]]] = {
                t: {"explain": [], "cli": []} for t in trees}
            for _ in range(args.rounds):
                for name, src in trees.items():
                    runs[name]["explain"].append(run_explain(scene, src))
                    runs[name]["cli"].append(run_cli(scene, src))
            same = {json.dumps(r["explain"][0]["factors"]) for r in runs.values()}
            summary: dict[str, dict[str, float]] = {}
            for name, r in runs.items():
                ex, cli = r["explain"], r["cli"]
                stages = ("baseline", "interventions", "factors")
                summary[name] = {
                    "explain_s": statistics.median(x["explain"] for x in ex),
                    "explain_cpu_s": statistics.median(x["explain_cpu"] for x in ex),
                    "explain_peak_mib": max(x["peak_rss_mib"] for x in ex),
                    "planning_s": statistics.median(
                        sum(x["stages"].get(k, 0.0) for k in stages) for x in ex),
                    "cli_s": statistics.median(x["wall"] for x in cli),
                    "cli_cpu_s": statistics.median(x["cpu"] for x in cli),
                    "cli_peak_mib": max(x["peak_rss_mib"] for x in cli),
                }
                for k in stages:
                    summary[name][k + "_s"] = statistics.median(x["stages"][k] for x in ex)
            out[str(size)] = {"summary": summary, "runs": runs}
            first = runs["after"]["explain"][0]
            print(f"\n{size}x{size}, 20 doors: {first['candidates']} candidates, "
                  f"C0 = {first['c0']:g}, {first['status']}; same factors in every tree: "
                  f"{'yes' if len(same) == 1 else 'NO'}")
            cols = ("explain_s", "explain_cpu_s", "planning_s", "baseline_s",
                    "interventions_s", "factors_s", "explain_peak_mib", "cli_s", "cli_cpu_s",
                    "cli_peak_mib")
            labels = ("explain s", "cpu s", "planning", "baseline", "interv.", "factors",
                      "peak MiB", "CLI s", "CLI cpu", "CLI MiB")
            print(f"{'tree':<13}" + "".join(f"{c:>11}" for c in labels))
            for name, row in summary.items():
                print(f"{name:<13}" + "".join(f"{row[c]:>11.3f}" for c in cols))
            if "before" in summary:
                b, a = summary["before"], summary["after"]
                print(f"{'before/after':<13}" + "".join(
                    f"{b[c] / a[c]:>11.2f}" if a[c] else f"{'-':>11}" for c in cols))
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
