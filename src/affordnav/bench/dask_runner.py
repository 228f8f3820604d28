"""Run a benchmark on a Dask distributed cluster (optional extra ``dask``).

The unit of work is the local runner's: ``runner.run_chunk(seeds, options)`` on chunks of
seeds; ``collect`` orders the results by seed, so the files are identical to a local run
whatever the cluster. ``distributed`` is imported only when this runner is used.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from affordnav.bench.experiments import BenchResults, Pipeline, SeedResult, collect
from affordnav.bench.methods import EvalMethod
from affordnav.bench.runner import Options, Progress, chunks, run_chunk
from affordnav.bench.varied import MAX_SIZE
from affordnav.knowledge.base import KnowledgeBase

if TYPE_CHECKING:
    from distributed import Client

#: chunks per worker thread (more chunks balance better; fewer cost less scheduling)
CHUNKS_PER_THREAD = 4


def _client(address: str | Client) -> tuple[Client, bool]:
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(
            "the Dask executor needs the 'dask' extra: pip install 'affordnav[dask]'"
        ) from exc
    if isinstance(address, Client):
        return address, False
    return Client(address), True


def run_dask(
    seeds: Sequence[int],
    experiments: Sequence[str],
    profile: str = "paper",
    *,
    address: str | Client,
    method: EvalMethod = "fast",
    pipeline: Pipeline = "fast",
    shacl: bool = True,
    oracle: bool = False,
    max_size: int = MAX_SIZE,
    progress: Progress | None = None,
    kb: KnowledgeBase | None = None,
) -> BenchResults:
    """Run ``experiments`` on every seed on the scheduler at ``address`` (or a ``Client``).

    ``progress(done, total)`` is called here after each finished chunk.
    """
    from distributed import as_completed

    client, owned = _client(address)
    try:
        threads = max(1, sum(client.nthreads().values()))
        options = Options(tuple(experiments), profile, method, pipeline, shacl, oracle,
                          max_size, kb)
        parts = chunks(seeds, max(1, threads * CHUNKS_PER_THREAD // 4))
        futures: list[Any] = [
            client.submit(run_chunk, part, options, pure=False) for part in parts
        ]
        results: list[SeedResult] = []
        for fut in as_completed(futures):
            results.extend(fut.result())
            if progress:
                progress(len(results), len(seeds))
    finally:
        if owned:
            client.close()
    return collect(results, experiments, profile, pipeline)
