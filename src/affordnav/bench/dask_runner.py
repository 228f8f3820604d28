"""Run a benchmark on a Dask distributed cluster (optional extra ``dask``).

The unit of work is the local runner's: ``runner.run_chunk(seeds, options)`` on chunks of
seeds; ``collect`` orders the results by seed, so the files are identical to a local run
whatever the cluster. ``distributed`` is imported only when this runner is used.
"""

from __future__ import annotations

import re
import socket
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from affordnav.bench.experiments import BenchResults, Pipeline, SeedResult, collect
from affordnav.bench.methods import EvalMethod
from affordnav.bench.runner import Options, Progress, chunks, run_chunk
from affordnav.bench.varied import MAX_SIZE
from affordnav.errors import UsageError
from affordnav.knowledge.base import KnowledgeBase

if TYPE_CHECKING:
    from distributed import Client

#: chunks per worker thread (more chunks balance better; fewer cost less scheduling)
CHUNKS_PER_THREAD = 4
#: how long to wait for a scheduler to answer before saying there is none
CONNECT_SECONDS = 10.0
#: ``tcp://host:port``, ``tls://host:port``, ``host:port`` (IPv6 hosts in brackets)
_ADDRESS = re.compile(r"((tcp|tls|ws|wss)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):\d{1,5}")


def check_address(address: str) -> str:
    """A UsageError (``--dask``) unless ``address`` looks like a scheduler address."""
    match = _ADDRESS.fullmatch(address)
    if match is None or not 0 < int(address.rsplit(":", 1)[1]) < 65536:
        raise UsageError("--dask", f"expected a scheduler address such as "
                                   f"tcp://127.0.0.1:8786, got {address[:80]!r}")
    return address


def _probe(address: str) -> None:
    """A UsageError unless a Dask scheduler seems to listen at the ``tcp://`` ``address``.

    distributed's ``Client`` honours its timeout while it connects but then waits for the
    scheduler's handshake without one, so a port that accepts and stays silent (a web server,
    say) made ``--dask`` hang. A scheduler writes its handshake as soon as a connection opens;
    a listener that sends nothing within CONNECT_SECONDS is no scheduler. (TLS and WebSocket
    addresses are left to the Client: their servers wait for the client to speak first.)
    """
    scheme, _, rest = address.rpartition("://")
    if scheme not in ("", "tcp"):
        return
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    try:
        with socket.create_connection((host, int(port)), timeout=CONNECT_SECONDS) as sock:
            sock.settimeout(CONNECT_SECONDS)
            first = sock.recv(1)
    except TimeoutError:
        raise UsageError("--dask", f"{address} accepts connections but sent no Dask handshake "
                                   f"within {CONNECT_SECONDS:g} s: not a Dask scheduler") from None
    except OSError as exc:
        raise UsageError("--dask", f"no Dask scheduler at {address} "
                                   f"({exc.strerror or type(exc).__name__})") from None
    if not first:
        raise UsageError("--dask", f"{address} closed the connection at once: not a Dask "
                                   "scheduler")


def _client(address: str | Client) -> tuple[Client, bool]:
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise UsageError(
            "--dask", "the Dask executor needs the 'dask' extra: pip install 'affordnav[dask]'"
        ) from exc
    if isinstance(address, Client):
        return address, False
    check_address(address)
    _probe(address)
    try:
        return Client(address, timeout=CONNECT_SECONDS), True
    except (OSError, TimeoutError) as exc:  # nothing listens, or it is no Dask scheduler
        reason = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise UsageError(
            "--dask", f"no Dask scheduler answered at {address} within {CONNECT_SECONDS:g} s "
            f"({reason})"
        ) from None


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
