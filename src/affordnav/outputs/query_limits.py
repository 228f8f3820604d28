"""Running a user's SPARQL query under limits: wall time, rows, characters and memory.

A query from a ``.rq`` file can ask for a cartesian product, a catastrophic regular
expression or a ``GROUP_CONCAT`` of everything; rdflib evaluates it in Python with no limit
of its own, and a regular expression cannot be interrupted at all. So the query runs in a
child process (forked: the scene graph is already in memory and is shared, not copied):

- the child's address space may grow by at most ``QueryLimits.memory`` bytes beyond the
  command's (``RLIMIT_AS``); running out is a :class:`QueryTooLarge`;
- the child counts rows and the characters of their terms as it produces them and stops at
  ``rows`` / ``characters`` (:class:`QueryTooLarge`, exit code 6);
- the command waits at most ``seconds`` and then kills the child (:class:`QueryTimeout`,
  exit code 5); Ctrl-C kills it at once (exit code 130).

Where ``fork`` is not available (Windows, macOS' default) the query runs in this process and
the limits on rows, characters and time are checked between rows only.

Either way it runs under a recursion limit of :data:`RECURSION_LIMIT` frames, in a thread of
its own with a stack of :data:`STACK_BYTES`: rdflib's SPARQL parser and evaluator recurse
about ten frames per triple of a group, so at Python's default of 1 000 a group of 100
triples could not be parsed, and a recursion through a C slot (``+`` calling
``Literal.__add__``) needs C stack for every frame, which the main thread's 8 MiB ran out of
before 20 000 frames (a segmentation fault instead of a ``RecursionError``).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from affordnav.errors import AffordnavError, QueryError, QueryTimeout, QueryTooLarge
from affordnav.process_guard import die_with_parent

#: the one line for a RecursionError while rdflib evaluates a query
NESTS_TOO_DEEPLY_TO_EVALUATE = (
    "the query nests too deeply for rdflib's SPARQL evaluator (Python's recursion limit)")
#: frames a query may recurse: a group of 1 000 triples parses in ≈ 1 s at 20 000 (2 000
#: triples then fail, as a clear "nests too deeply" error). Python 3.11's calls between
#: Python functions take no C stack: 50 000 frames of rdflib's parser ran on the main
#: thread's default stack without a crash
RECURSION_LIMIT = 20_000
#: the stack of the thread a query runs in: 20 000 frames of a recursion through ``+``
#: (``Literal.__add__``) crashed on the main thread's 8 MiB and ran on 16 MiB; this leaves
#: ≈ 13 KiB of C stack a frame (address space, counted in the memory limit, not memory used)
STACK_BYTES = 256 << 20
DEFAULT_SECONDS = 30.0
DEFAULT_ROWS = 100_000
DEFAULT_CHARACTERS = 16_000_000
DEFAULT_MEMORY = 1 << 30
#: the ranges the command line accepts (the upper ends keep a query within the 2 GiB bound)
MAX_SECONDS = 86_400.0
MAX_ROWS = 1_000_000
MAX_CHARACTERS = 64_000_000

T = TypeVar("T")


@dataclass(frozen=True)
class QueryLimits:
    """What one query may cost: wall time, rows, characters of the answer, extra memory."""

    seconds: float = DEFAULT_SECONDS
    rows: int = DEFAULT_ROWS
    characters: int = DEFAULT_CHARACTERS
    memory: int = DEFAULT_MEMORY

    def __post_init__(self) -> None:
        if not 0 < self.seconds <= MAX_SECONDS:
            raise ValueError(f"seconds must lie in (0, {MAX_SECONDS:g}]")
        if not 1 <= self.rows <= MAX_ROWS:
            raise ValueError(f"rows must lie in 1..{MAX_ROWS}")
        if not 1 <= self.characters <= MAX_CHARACTERS:
            raise ValueError(f"characters must lie in 1..{MAX_CHARACTERS}")
        if self.memory < 1 << 20:
            raise ValueError("memory must be at least 1 MiB")


class Budget:
    """Counts what a query has produced; raises :class:`QueryTooLarge` past a limit."""

    def __init__(self, limits: QueryLimits | None, source: str) -> None:
        self.limits = limits
        self.source = source
        self.rows = 0
        self.characters = 0
        self._deadline = time.monotonic() + limits.seconds if limits else None

    def add_row(self, characters: int) -> None:
        """Count one more row of ``characters`` characters."""
        self.rows += 1
        self.characters += characters
        limits = self.limits
        if limits is None:
            return
        if self.rows > limits.rows:
            raise QueryTooLarge(
                self.source, f"the answer has more than {limits.rows} rows (the limit; "
                "--max-rows raises it)")
        if self.characters > limits.characters:
            raise QueryTooLarge(
                self.source, f"the answer holds more than {limits.characters} characters (the "
                "limit; --max-chars raises it)")
        if self._deadline is not None and time.monotonic() > self._deadline:
            raise _timeout(self.source, limits)


def _timeout(source: str, limits: QueryLimits) -> QueryTimeout:
    return QueryTimeout(source, f"stopped after {limits.seconds:g} s (the time limit; "
                                "--timeout raises it)")


def run_limited(work: Callable[[Budget], T], limits: QueryLimits, source: str) -> T:
    """``work(budget)`` under ``limits``: in a forked child where possible (module doc)."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return on_deep_stack(lambda: work(Budget(limits, source)))
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(send, work, limits, source), daemon=True)
    child.start()
    send.close()
    try:
        message = _wait(receive, child, limits, source)
    finally:
        if child.is_alive():
            child.kill()
        child.join()
        receive.close()
    kind, value = message
    if kind == "ok":
        return value
    raise _rebuilt(value, source)


def _portable(exc: AffordnavError) -> tuple[str, str, tuple[str, ...]]:
    """An error as plain strings (its class's module and name, its arguments) for the pipe:
    in the full test suite, pickling the error's class by reference failed with a
    RecursionError in a child that had just parsed a query into Python's recursion limit,
    though strings pickled; the command rebuilds the error from them (:func:`_rebuilt`)."""
    args = exc.__reduce__()[1]
    return (type(exc).__module__, type(exc).__qualname__, tuple(str(a) for a in args))


def _rebuilt(value: Any, source: str) -> BaseException:
    """The error a child sent, as :func:`_portable` wrote it (or as it was, if pickled)."""
    if isinstance(value, BaseException):
        return value
    import importlib

    module, name, args = value
    try:
        cls = getattr(importlib.import_module(module), name)
        error = cls(*args)
    except Exception:  # noqa: BLE001 - a class that takes other arguments: say what it said
        return QueryError(source, " ".join(args))
    return error if isinstance(error, BaseException) else QueryError(source, " ".join(args))


def _wait(receive: Any, child: Any, limits: QueryLimits, source: str) -> tuple[str, Any]:
    """The child's one message, waiting at most the time limit (Ctrl-C stops the wait)."""
    deadline = time.monotonic() + limits.seconds
    while True:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise _timeout(source, limits)
        if receive.poll(min(remaining, 0.2)):
            try:
                return receive.recv()
            except EOFError:
                break
        elif not child.is_alive():
            if receive.poll(0):
                continue
            break
    child.join()
    code = child.exitcode
    if code == -signal.SIGSEGV:
        raise QueryError(source, "rdflib's SPARQL evaluator crashed (a segmentation fault, "
                         "most likely a recursion deeper than its stack)")
    raise QueryTooLarge(
        source, f"the query stopped without an answer (exit status {code}); it most likely "
        f"ran out of the {limits.memory >> 20} MiB a query may use")


@contextlib.contextmanager
def _deep_recursion() -> Any:
    """Raise the recursion limit to :data:`RECURSION_LIMIT` for a block (never lower it)."""
    before = sys.getrecursionlimit()
    sys.setrecursionlimit(max(before, RECURSION_LIMIT))
    try:
        yield
    finally:
        sys.setrecursionlimit(before)


def on_deep_stack(fn: Callable[[], T]) -> T:
    """``fn()`` under :data:`RECURSION_LIMIT` in a thread with a :data:`STACK_BYTES` stack,
    so that running out of frames is a ``RecursionError``, never a crash; what ``fn`` raises
    is raised here."""
    outcome: list[tuple[bool, Any]] = []

    def target() -> None:
        try:
            with _deep_recursion():
                outcome.append((True, fn()))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            outcome.append((False, exc))

    with _THREAD_STACK:
        before = threading.stack_size(STACK_BYTES)
        try:
            thread = threading.Thread(target=target, name="affordnav-query", daemon=True)
            thread.start()
        finally:
            threading.stack_size(before)
    thread.join()
    done, value = outcome[0]
    if done:
        return value
    raise value


#: ``threading.stack_size`` is process-wide: one thread is started with it at a time
_THREAD_STACK = threading.Lock()


def _child(send: Any, work: Callable[[Budget], Any], limits: QueryLimits, source: str) -> None:
    """Run ``work`` in the forked child and send ``("ok", result)`` or ``("error", exc)``
    (the error as :func:`_portable` strings)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command handles Ctrl-C and kills us
    # should the command itself be killed, the child must not run on: it dies with its
    # parent (Linux) and, everywhere, a second past the time limit (SIGALRM's default action
    # ends the process even inside a regular expression)
    die_with_parent()
    signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.alarm(int(limits.seconds) + 2)
    _limit_memory(limits.memory + STACK_BYTES)
    try:
        message: tuple[str, Any] = ("ok", on_deep_stack(lambda: work(Budget(limits, source))))
    except AffordnavError as exc:
        message = ("error", _portable(exc))
    except MemoryError:
        message = ("error", _portable(QueryTooLarge(
            source, f"the query needed more than the {limits.memory >> 20} MiB of memory a "
            "query may use")))
    except RecursionError:
        message = ("error", _portable(QueryError(source, NESTS_TOO_DEEPLY_TO_EVALUATE)))
    except Exception as exc:  # noqa: BLE001 - rdflib raises bare Exceptions, re.error, ...
        reason = " ".join(str(exc).split())[:300] or type(exc).__name__
        message = ("error", _portable(QueryError(source, f"query failed: {reason}")))
    try:
        send.send(message)
    except Exception as exc:  # noqa: BLE001 - e.g. an answer too large to pickle in memory
        with contextlib.suppress(Exception):
            send.send(("error", _portable(QueryTooLarge(
                source, f"the answer could not be handed back ({type(exc).__name__})"))))
    finally:
        send.close()
        os._exit(0)


def _limit_memory(extra: int) -> None:
    """Cap the address space at what the process maps now plus ``extra`` bytes (Linux)."""
    try:
        import resource

        with open("/proc/self/statm", encoding="ascii") as fh:
            pages = int(fh.read().split()[0])
        now = pages * os.sysconf("SC_PAGE_SIZE")
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        cap = now + extra
        if hard != resource.RLIM_INFINITY:
            cap = min(cap, hard)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    except (ImportError, OSError, ValueError):
        return  # no /proc or no RLIMIT_AS: the time limit still holds
