"""The bench command's runner: progress on a terminal and in a log, experiment lists, jobs."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from affordnav.bench import outputs
from affordnav.bench.experiments import EXPERIMENTS
from affordnav.bench.runner import chunks, run
from affordnav.cli import bench as bench_cli

ROOT = Path(__file__).resolve().parent.parent


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_piped_progress_is_a_line_every_few_seconds(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock()
    monkeypatch.setattr(bench_cli.time, "monotonic", clock)
    out = io.StringIO()
    report = bench_cli.progress_reporter(clock.now, out, tty=False, every=5.0)
    for done in range(50, 1001, 50):  # one chunk of 50 seeds a second
        clock.now += 1.0
        report(done, 1000)
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    # a line at 5, 10, 15 s and one when the last seed is done
    assert [ln.split()[1] for ln in lines] == ["250/1000", "500/1000", "750/1000", "1000/1000"]
    assert "left" in lines[0] and "left" not in lines[-1]


def test_terminal_progress_rewrites_one_line() -> None:
    out = io.StringIO()
    report = bench_cli.progress_reporter(0.0, out, tty=True)
    report(1, 2)
    report(2, 2)
    text = out.getvalue()
    assert text.startswith("\rbench: 1/2 seeds") and "\rbench: 2/2 seeds" in text
    assert text.endswith("\n") and text.count("\n") == 1


def test_a_piped_bench_run_reports_progress_on_stderr(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "affordnav", "bench", "--experiment", "main,noise",
         "--seeds", "8", "--jobs", "1", "--no-plots", "--no-oracle", "--out", str(tmp_path)],
        capture_output=True, text=True, cwd=ROOT, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    assert "bench: 8/8 seeds" in done.stderr.splitlines()[-1]
    assert (tmp_path / "ontology_noise_results.csv").exists()
    assert not (tmp_path / "distractor_robustness_results.csv").exists()


def test_experiment_lists() -> None:
    assert bench_cli.experiment_list("all") == EXPERIMENTS
    assert bench_cli.experiment_list("noise,main") == ("main", "noise")
    assert bench_cli.experiment_list(" clutter ") == ("clutter",)
    for bad in ("mian", "main,foo", ",", ""):
        with pytest.raises(Exception, match="unknown experiment"):
            bench_cli.experiment_list(bad)


def test_a_bad_experiment_is_a_usage_error(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "affordnav", "bench", "--experiment", "main,bogus",
         "--out", str(tmp_path / "x")], capture_output=True, text=True, cwd=ROOT, timeout=300,
        check=False)
    assert done.returncode == 2
    assert "unknown experiment bogus" in done.stderr
    assert "Traceback" not in done.stderr


def test_chunks_cover_every_seed_once() -> None:
    for n in (1, 7, 50, 999, 1000):
        for jobs in (1, 2, 3, 8):
            parts = chunks(range(n), jobs)
            assert [s for p in parts for s in p] == list(range(n))
            assert max(map(len, parts)) <= 50


def test_progress_is_reported_per_chunk_for_any_jobs() -> None:
    seen: list[tuple[int, int]] = []
    res = run(range(30), ("main",), "paper", jobs=2, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (30, 30) and [d for d, _t in seen] == sorted(d for d, _t in seen)
    assert outputs.render_files(res) == outputs.render_files(run(range(30), ("main",), "paper",
                                                                 jobs=1))
