"""Worker processes that stop when told to: the benchmark's process pool.

``concurrent.futures.ProcessPoolExecutor`` waits for the running tasks when its ``with``
block is left by an exception, so Ctrl-C during a benchmark took 72–77 s (the chunks in
flight ran to the end), and SIGTERM ended the command while its workers ran on. Here:

- on any exception leaving :func:`worker_pool` (Ctrl-C, SIGTERM raised as an exception by the
  CLI, an error in a worker) the workers are terminated at once and reaped before it
  propagates;
- workers ignore SIGINT (the command alone decides, so no worker prints a traceback);
- a worker whose parent dies (SIGKILL, a crash) exits too: the kernel signals it on Linux
  (``PR_SET_PDEATHSIG``) and, everywhere, a watchdog thread notices the new parent.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing.pool import Pool

from affordnav.process_guard import die_with_parent

#: how often a worker's watchdog looks for its parent
WATCHDOG_SECONDS = 1.0


@contextmanager
def worker_pool(jobs: int) -> Iterator[Pool]:
    """A pool of ``jobs`` worker processes, terminated at once if the block fails.

    SIGINT and SIGTERM are held back while the workers are forked: a signal arriving inside
    the fork's handlers was swallowed there (the run went on to the end), and a worker not yet
    in :func:`_init_worker` ran this process's handler and printed a traceback. Held, the
    signal is delivered here once the pool exists, and to each worker once it has set its
    own handlers."""
    held = _hold_signals()
    try:
        pool = _context().Pool(
            processes=jobs, initializer=_init_worker, initargs=(os.getpid(), held)
        )
    finally:
        _release_signals(held)
    try:
        yield pool
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()


def _context() -> multiprocessing.context.BaseContext:
    """Forked workers where the platform has fork: they start with this process's imports and
    knowledge base instead of importing and loading them again (spawn, forkserver)."""
    if "fork" in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context()


_HELD = (signal.SIGINT, signal.SIGTERM)


def _hold_signals() -> bool:
    """Block SIGINT and SIGTERM in this thread (threads and processes started meanwhile
    inherit the mask); False where the platform cannot."""
    if not hasattr(signal, "pthread_sigmask"):
        return False
    signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    return True


def _release_signals(held: bool) -> None:
    """Unblock what :func:`_hold_signals` blocked (a pending signal is delivered now)."""
    if held:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)


def _init_worker(parent: int, held: bool = False) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _release_signals(held)  # forked with them blocked: a pending SIGTERM ends us quietly now
    die_with_parent()
    threading.Thread(target=_watch, args=(parent,), daemon=True, name="parent-watch").start()


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCHDOG_SECONDS)
    os._exit(1)  # orphaned: nobody will read our results
