"""Run a benchmark over many seeds, in parallel, with results independent of the job count.

Seeds are split into chunks that worker processes run with ``run_seed``; ``collect`` then
orders everything by seed, so ``jobs`` changes only the wall-clock time. The workers come from
``bench/pool.py``: Ctrl-C or SIGTERM terminates them at once, and none outlives the command.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from functools import partial

from affordnav.bench.experiments import BenchResults, Pipeline, SeedResult, collect, run_seed
from affordnav.bench.methods import EvalMethod
from affordnav.bench.varied import MAX_SIZE
from affordnav.gc_pause import paused_gc
from affordnav.knowledge.base import KnowledgeBase

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class Options:
    """How each seed is run (everything but the seeds; picklable)."""

    experiments: tuple[str, ...]
    profile: str = "paper"
    method: EvalMethod = "fast"
    pipeline: Pipeline = "fast"
    shacl: bool = True
    oracle: bool = False
    max_size: int = MAX_SIZE
    #: the knowledge base (pickled as its file paths; None: the bundled one)
    kb: KnowledgeBase | None = None


def run_chunk(seeds: Sequence[int], options: Options) -> list[SeedResult]:
    """Run ``seeds`` one after another with ``options`` (the unit of work of every executor).

    With the fast pipeline the cyclic collector is paused meanwhile (gc_pause.py): a seed's
    records hold no cycles, and every full collection would walk all results kept so far."""
    with paused_gc() if options.pipeline == "fast" else nullcontext():
        return [
            run_seed(s, options.experiments, options.profile, options.method,
                     pipeline=options.pipeline, shacl=options.shacl, use_oracle=options.oracle,
                     max_size=options.max_size, kb=options.kb)
            for s in seeds
        ]


def chunks(seeds: Sequence[int], jobs: int) -> list[list[int]]:
    """Seeds split into chunks of at most 50, about four per job."""
    size = max(1, min(50, len(seeds) // (jobs * 4) or 1))
    return [list(seeds[i : i + size]) for i in range(0, len(seeds), size)]


def default_jobs() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def max_jobs() -> int:
    """The most worker processes a run may ask for: two per usable core (each worker holds
    its own interpreter, ≈ 150 MiB; more than two per core only queue for the CPU)."""
    return 2 * default_jobs()


def run(
    seeds: Sequence[int],
    experiments: Sequence[str],
    profile: str = "paper",
    *,
    jobs: int | None = None,
    method: EvalMethod = "fast",
    pipeline: Pipeline = "fast",
    shacl: bool = True,
    oracle: bool = False,
    max_size: int = MAX_SIZE,
    progress: Progress | None = None,
    kb: KnowledgeBase | None = None,
) -> BenchResults:
    """Run ``experiments`` on every seed with ``jobs`` processes (default: all cores).

    ``progress(done, total)`` is called in this process after each finished chunk.
    """
    jobs = default_jobs() if jobs is None else jobs
    if not 1 <= jobs <= max_jobs():
        raise ValueError(f"jobs must lie in 1..{max_jobs()}")
    options = Options(tuple(experiments), profile, method, pipeline, shacl, oracle, max_size, kb)
    total = len(seeds)
    results: list[SeedResult] = []
    parts = chunks(seeds, jobs)
    if jobs == 1 or len(parts) <= 1:
        # one pause for all chunks: between chunks a full collection would walk every
        # result kept so far (they hold no cycles; run_chunk's own pause nests in this one)
        with paused_gc() if pipeline == "fast" else nullcontext():
            for chunk in parts:
                results.extend(run_chunk(chunk, options))
                if progress:
                    progress(len(results), total)
    else:  # Ctrl-C / SIGTERM / a failed chunk: the workers are terminated at once
        from affordnav.bench.pool import worker_pool  # multiprocessing: only with workers

        with worker_pool(min(jobs, len(parts))) as pool:
            for done in pool.imap_unordered(partial(run_chunk, options=options), parts):
                results.extend(done)
                if progress:
                    progress(len(results), total)
    return collect(results, experiments, profile, pipeline)
