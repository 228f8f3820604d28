"""Large maps: ``explain`` on S × S maps with 20 doors, this tree against an earlier one.

For each map size (default 1000 and 2000; bench_size.py's ``map-S`` scene, JSON rows: a wall
every 50 rows with a door-sized gap, 20 doors, every other one closed) and each source tree
(this one, and ``--before SRC`` if given, e.g. the ``src/`` of a ``git archive`` of main,
run with ``PYTHONPATH=SRC``), in fresh subprocesses, interleaved round by round:

- ``explain()``: ``explain(scene, validate=False)`` after loading, its wall and CPU time, the
  planner's stages from ``Explanation.timings`` (baseline, interventions, factors; wall) and
  the process's peak RSS;
- ``CLI``: the whole ``python -m affordnav explain scene.json`` command (load, SHACL
  validation, explain, output), wall time, CPU time and peak RSS (``os.wait4``), run as the
  environment gives it (with ``PYTHONDONTWRITEBYTECODE`` set, as on the project VM, every
  affordnav module is compiled from source on every run);
- ``CLI pyc``: the same command with a bytecode cache (``PYTHONPYCACHEPREFIX``, warmed by one
  uncounted run), the way an installed package runs (pip byte-compiles a wheel);
- ``stages``: the command's steps timed inside one process as ``cli/explain.py`` runs them
  (importing the command, reading + ABox + validation, ``explain()``, the text answer), CPU;
- ``imports``: the baseline ``python -c "import rdflib, numpy, scipy.sparse.csgraph,
  pyoxigraph"`` (bench_startup.py's), the floor under any command of this stack.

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

STAGES = """
import sys, time
c0 = time.process_time()
from affordnav.cli import build_parser, knowledge
parser = build_parser("explain")
import affordnav.cli.explain
from affordnav.cli.formats import to_text
from affordnav.explanation.explainer import explain
from affordnav.validation import load
args = parser.parse_args(["explain", sys.argv[1]])
c1 = time.process_time()
kb = knowledge(args)
loaded = load.load_input(args.scene, kb=kb, engine="native")
c2 = time.process_time()
result = explain(loaded, kb=kb, top_k=args.top)
c3 = time.process_time()
text = to_text(result)
c4 = time.process_time()
print(json.dumps({"imports": c1 - c0, "load_validate": c2 - c1, "explain": c3 - c2,
                  "answer": c4 - c3}))
""".replace("import sys, time", "import json, sys, time")

IMPORTS = "import rdflib, numpy, scipy.sparse.csgraph, pyoxigraph"


def _env(src: Path | None, pycache: Path | None = None) -> dict[str, str]:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(pycache)
    return env


def run_explain(scene: Path, src: Path | None) -> dict[str, Any]:
    done = subprocess.run([sys.executable, "-c", CHILD, str(scene)], env=_env(src),
                          capture_output=True, text=True, check=True, timeout=1800)
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def run_stages(scene: Path, src: Path | None) -> dict[str, float]:
    done = subprocess.run([sys.executable, "-c", STAGES, str(scene)], env=_env(src),
                          capture_output=True, text=True, check=True, timeout=1800)
    result: dict[str, float] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def run_cli(scene: Path, src: Path | None, pycache: Path | None = None) -> dict[str, Any]:
    return _timed([sys.executable, "-m", "affordnav", "explain", str(scene)], src, pycache)


def _timed(cmd: list[str], src: Path | None, pycache: Path | None = None) -> dict[str, Any]:
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, env=_env(src, pycache), stdout=subprocess.DEVNULL,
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
                t: {"explain": [], "cli": [], "cli_pyc": [], "stages": []} for t in trees}
            pycaches = {name: Path(d) / f"pyc-{name}" for name in trees}
            for name, src in trees.items():  # warm each tree's bytecode cache, uncounted
                run_cli(scene, src, pycaches[name])
            imports: list[dict[str, Any]] = []
            for _ in range(args.rounds):
                imports.append(_timed([sys.executable, "-c", IMPORTS], None))
                for name, src in trees.items():
                    runs[name]["explain"].append(run_explain(scene, src))
                    runs[name]["cli"].append(run_cli(scene, src))
                    runs[name]["cli_pyc"].append(run_cli(scene, src, pycaches[name]))
                    runs[name]["stages"].append(run_stages(scene, src))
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
                    "cli_pyc_s": statistics.median(x["wall"] for x in r["cli_pyc"]),
                    "cli_pyc_cpu_s": statistics.median(x["cpu"] for x in r["cli_pyc"]),
                }
                for k in ("imports", "load_validate", "explain", "answer"):
                    summary[name]["stage_" + k] = statistics.median(
                        x[k] for x in r["stages"])
                for k in stages:
                    summary[name][k + "_s"] = statistics.median(x["stages"][k] for x in ex)
            floor = {"wall": statistics.median(x["wall"] for x in imports),
                     "cpu": statistics.median(x["cpu"] for x in imports)}
            out[str(size)] = {"summary": summary, "runs": runs, "imports": floor}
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
            print(f"\nthe CLI with a bytecode cache, its steps (CPU s) and the import floor "
                  f"(`python -c \"{IMPORTS}\"`: {floor['wall']:.3f} s wall, "
                  f"{floor['cpu']:.3f} s CPU)")
            steps = ("cli_pyc_s", "cli_pyc_cpu_s", "stage_imports", "stage_load_validate",
                    "stage_explain", "stage_answer")
            names = ("CLI pyc s", "cpu s", "imports", "load+valid.", "explain()", "answer")
            print(f"{'tree':<13}" + "".join(f"{c:>12}" for c in names)
                  + f"{'CLI/floor':>12}")
            for name, row in summary.items():
                print(f"{name:<13}" + "".join(f"{row[c]:>12.3f}" for c in steps)
                      + f"{row['cli_pyc_cpu_s'] / floor['cpu']:>12.2f}")
            if "before" in summary:
                b, a = summary["before"], summary["after"]
                print(f"{'before/after':<13}" + "".join(
                    f"{b[c] / a[c]:>12.2f}" if a[c] else f"{'-':>12}" for c in steps))
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
