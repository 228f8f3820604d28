"""Cold start: the command line against the imports it cannot avoid, measured interleaved.

Each round runs, in fresh processes and in this order, a bare interpreter, the import baseline
``python -c "import rdflib, numpy, scipy.sparse.csgraph, pyoxigraph"``, ``affordnav
--version``, ``affordnav --help`` and ``affordnav explain examples/library/scene_t000.owl``
(the knowledge base comes from the disk cache, as on any run after the first). It reports the
median wall and CPU time of each over the rounds and the ratios to the import baseline, so a
busy machine slows numerator and denominator alike.

    python benchmarks/bench_startup.py [--rounds 7]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMPORTS = "import rdflib, numpy, scipy.sparse.csgraph, pyoxigraph"
COMMANDS = {
    "bare interpreter": [sys.executable, "-c", "pass"],
    "import baseline": [sys.executable, "-c", IMPORTS],
    "affordnav --version": [sys.executable, "-m", "affordnav", "--version"],
    "affordnav --help": [sys.executable, "-m", "affordnav", "--help"],
    "affordnav explain library t0": [sys.executable, "-m", "affordnav", "explain",
                                     str(ROOT / "examples/library/scene_t000.owl")],
}


def run(cmd: list[str]) -> tuple[float, float]:
    """Wall and CPU (user + system, children) seconds of one run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    for cmd in COMMANDS.values():  # warm the disk caches (page cache, knowledge base)
        run(cmd)
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in COMMANDS}
    for _ in range(args.rounds):
        for name, cmd in COMMANDS.items():
            times[name].append(run(cmd))
    base_wall = statistics.median(w for w, _ in times["import baseline"])
    base_cpu = statistics.median(c for _, c in times["import baseline"])
    print(f"{args.rounds} interleaved rounds, load average {os.getloadavg()[0]:.1f}, "
          f"Python {sys.version.split()[0]}")
    print(f"{'command':<32} {'wall s':>8} {'cpu s':>8} {'wall/base':>10} {'cpu/base':>9}")
    for name, runs in times.items():
        wall = statistics.median(w for w, _ in runs)
        cpu = statistics.median(c for _, c in runs)
        print(f"{name:<32} {wall:8.3f} {cpu:8.3f} {wall / base_wall:10.2f} {cpu / base_cpu:9.2f}")


if __name__ == "__main__":
    main()
