"""Every benchmark script and tool still runs: each on its smallest inputs, in a fresh
process, in a scratch folder, and must exit 0 and print its table (the TBox drawing tool: write
its two pictures).

The benchmarks are how the project measures speed (docs/performance.md); nothing else runs
them, and one that no longer runs is found only when a figure is needed. These runs measure
nothing: no time is asserted. (bench_hostile.py has its own test, test_hostile_scaling.py;
tools/cli_reference.py is run by test_cli_docs.py, tools/OwlProfileChecker.java by the
ontology tests.)
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT / "benchmarks"

#: script -> (its smallest options, a line of the table it must print)
RUNS: dict[str, tuple[list[str], str]] = {
    "bench_counterfactual.py": (["--size", "30", "--ks", "5", "--repeats", "1", "--maps", "1"],
                                "speedup"),
    "bench_explain.py": (["--objects", "20", "--size", "30", "--repeats", "1"],
                         "planning (explain)"),
    "bench_joint.py": (["--sizes", "20", "--counts", "5", "--ks", "2", "--repeats", "1",
                        "--ref-repeats", "1"], "| restore | 20×20 |"),
    "bench_large_map.py": (["--sizes", "200", "--rounds", "1"], "load average at the end"),
    "bench_paper.py": (["--seeds", "20", "--repeats", "1"], "whole main experiment"),
    "bench_pipeline.py": (["--seeds", "10", "--repeats", "1"], '"identical_results": true'),
    "bench_planner.py": (["--sizes", "15", "--rounds", "1", "--seeds", "10",
                          "--heapq-max", "15"], "load average at the end"),
    "bench_quirks.py": (["--seeds", "20", "--jobs", "1"], "affordnav,ontology_guided,"),
    "bench_rdfxml.py": (["--objects", "100", "--repeats", "1"], "100 objects"),
    # the reference's own algorithm against `affordnav bench`; with 3 seeds the P@2 of no
    # ground truth is NaN in the reference's summary.json and null in ours
    "bench_reference.py": (["--rounds", "1", "--seeds", "3", "--only", "main"], "reference"),
    "bench_rosbag.py": (["--minutes", "0.2", "--size", "60", "--objects", "5"],
                        "from scratch (first step"),
    "bench_rules.py": (["--repeat", "1", "--pellet-repeat", "1", "--objects", "20"],
                       "| 20 objects |"),
    "bench_size.py": (["--objects", "100", "--map", "60", "--only", "json"], "json"),
    "bench_startup.py": (["--rounds", "1"], "affordnav --version"),
    "bench_stream.py": (["--objects", "20", "--size", "30", "--repeat", "2", "--rounds", "1"],
                        "from-scratch explain, with SHACL"),
    "bench_validate.py": (["--quick", "--repeats", "1", "--no-pyshacl", "--check-growth", "6"],
                          "growth from n to 4n"),
}
ELSEWHERE = {"bench_hostile.py"}  # tests/test_hostile_scaling.py runs it


def _run(script: Path, options: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(ROOT / "src")  # this tree, wherever affordnav is installed
    env["MPLBACKEND"] = "Agg"
    done = subprocess.run([sys.executable, str(script), *options], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:] or done.stdout[-3000:]
    return done


def test_every_benchmark_script_is_run_here() -> None:
    scripts = {p.name for p in BENCHMARKS.glob("bench_*.py")}
    assert scripts - ELSEWHERE == RUNS.keys()


@pytest.mark.parametrize("script", sorted(RUNS))
def test_the_benchmark_runs(script: str, tmp_path: Path) -> None:
    options, expected = RUNS[script]
    assert expected in _run(BENCHMARKS / script, options, tmp_path).stdout


def test_the_tbox_drawing_tool_runs(tmp_path: Path) -> None:
    _run(ROOT / "tools" / "draw_tbox.py", ["--out", str(tmp_path)], tmp_path)
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "affordance-model.png", "tbox-classes.png"]
