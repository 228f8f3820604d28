"""A store of explained timesteps: an on-disk Oxigraph store, queried across time.

A robot re-explains at every timestep; :func:`add` writes each explained file (``explain
--format owl``, ``--joint``, ``--uncertain``, ``--series``) into a pyoxigraph
``Store(path)``: **one named graph per timestep** (``<scene IRI>``: the scene's individuals
and the rule conclusions), one per explanation of it, named by the file's ontology IRI
(``<scene IRI>/explained``, ``…/explained-joint``, ``…/explained-uncertain``: header,
explanation, factors), and the TBox in ``<https://w3id.org/affordnav/affordnav.owl>``. No
triple is stored in two graphs, so the union default graph has set semantics like one merged
file. Adding a timestep again replaces its graphs; one call is one transaction (all files or
none). :func:`query` runs a read-only
query with the default graph as the union of all graphs (each explained file is
materialised, so the bundled queries need nothing else); :func:`serve` serves the store over
the SPARQL 1.1 Protocol with the ``oxigraph`` server binary (the ``oxigraph`` package),
read-only unless asked, on the loopback interface unless asked, with a query timeout.

While ``serve`` runs it holds an advisory lock on ``<store>/affordnav-serve.lock`` (shared
when read-only) so that ``add`` refuses to write under a running server (Oxigraph calls
reading a store another process writes "undefined behaviour"). See docs/store.md.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import socket
import subprocess
import sys
import sysconfig
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.term import Identifier, Node

from affordnav.errors import ArgumentError, OutputError, QueryError, SceneError, UsageError
from affordnav.knowledge import vocab
from affordnav.outputs.query import (
    BindingValue,
    QueryResult,
    check_bindings,
    prepare,
    query_file,
)
from affordnav.outputs.query_limits import Budget, QueryLimits, run_limited

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase

TBOX_GRAPH = vocab.ONTOLOGY_IRI
LOCK_NAME = "affordnav-serve.lock"
DEFAULT_PORT = 7878
DEFAULT_TIMEOUT_S = 30
_LOOPBACK = {"127.0.0.1", "::1", "localhost"}


@dataclass(frozen=True)
class Added:
    """One file added to the store: where from, its explanation graph and scene graph, its
    timestep and the number of triples it put in each."""

    path: Path
    graph: str
    scene_graph: str
    timestep: int
    triples: int
    scene_triples: int


# -- opening -------------------------------------------------------------------------------


def _is_store(path: Path) -> bool:
    return (path / "CURRENT").is_file()  # RocksDB's marker file


def _check_store_path(path: Path, *, create: bool) -> None:
    name = str(path)
    if path.exists() and not path.is_dir():
        raise SceneError(name, "is a file, not a store directory")
    if path.is_dir():
        if not _is_store(path) and any(p.name != LOCK_NAME for p in path.iterdir()):
            raise SceneError(name, "is a directory that is not an Oxigraph store (not empty, "
                             "no CURRENT file); give a new or empty directory")
        if not _is_store(path) and not create:
            raise SceneError(name, "is an empty directory, not a store yet; add explained "
                             "files with affordnav store add")
        return
    if not create:
        raise SceneError(name, "no such store; create it with affordnav store add")
    if not path.parent.is_dir():
        raise OutputError(name, f"directory {str(path.parent)!r} does not exist")


def _store_error(path: Path, exc: OSError, writing: bool) -> OutputError | SceneError:
    reason = " ".join(str(exc).split())
    if "lock" in reason.lower():
        return OutputError(str(path), "is in use by another process (a running affordnav "
                           "store add, or a server started with --writable); stop it first")
    if writing:
        return OutputError(str(path), f"cannot open the store for writing ({reason})")
    return SceneError(str(path), f"cannot open the store ({reason})")


@contextlib.contextmanager
def _writable(path: Path) -> Iterator[Any]:
    import pyoxigraph

    _check_store_path(path, create=True)
    with _serve_lock(path, shared=False, purpose="add"):
        try:
            store = pyoxigraph.Store(str(path))
        except OSError as exc:
            raise _store_error(path, exc, writing=True) from None
        try:
            yield store
            store.flush()
        finally:
            del store


def _readable(path: Path) -> Any:
    import pyoxigraph

    _check_store_path(path, create=False)
    try:
        return pyoxigraph.Store.read_only(str(path))
    except OSError as exc:
        raise _store_error(path, exc, writing=False) from None


@contextlib.contextmanager
def _serve_lock(path: Path, *, shared: bool, purpose: str) -> Iterator[None]:
    """The advisory lock on ``<store>/affordnav-serve.lock``: a read-only server holds it
    shared (several may serve one store), ``add`` and a writable server exclusively. Never
    waits. POSIX only; elsewhere Oxigraph's own lock still guards writers."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    path.mkdir(exist_ok=True)
    lock = path / LOCK_NAME
    try:
        handle: IO[str] = lock.open("a", encoding="utf-8")
    except OSError as exc:
        raise OutputError(str(lock), f"cannot open the lock file ({exc.strerror or exc})") \
            from None
    with handle:
        try:
            fcntl.flock(handle, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            raise OutputError(str(path), "is being served by affordnav store serve (or "
                              f"written by another affordnav store add); stop that before "
                              f"you {purpose}") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


# -- adding --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Explained:
    """An explained file split for the store: its own triples (ontology header, explanation,
    factors) and the scene's (individuals and rule conclusions); the TBox-module triples the
    file repeats for engines without the TBox are left out, the store has the TBox."""

    path: Path
    graph: str
    scene_graph: str
    timestep: int
    own: Graph
    scene: Graph


def read_explained(path: Path) -> Explained:
    """Read and split an explained file; SceneError (exit 2) for anything that is not an
    explained timestep affordnav wrote."""
    from rdflib import OWL, RDF

    from affordnav.outputs.writeback import EXPLANATION_SUFFIXES, PROV
    from affordnav.scene.owl_io import read_scene_graph

    graph = read_scene_graph(path)  # bounded, no DTD tricks, no fetching, one-line errors
    ontologies = [str(o) for o in graph.subjects(RDF.type, OWL.Ontology)]
    explained = [o for o in ontologies if o.endswith(EXPLANATION_SUFFIXES)]
    explanations = list(graph.subjects(RDF.type, vocab.AN.Explanation))
    if len(explained) != 1 or len(explanations) != 1:
        raise SceneError(path.name, "is not an explained timestep (no single explained "
                         "ontology with an an:Explanation); write one with affordnav explain "
                         "SCENE --format owl")
    name = explained[0]
    source = graph.value(URIRef(name), PROV.wasDerivedFrom)
    scene = graph.value(explanations[0], vocab.AN.explainsScene)
    timestep = graph.value(scene, vocab.timestep) if scene is not None else None
    if not isinstance(timestep, Literal) or not isinstance(timestep.toPython(), int) or \
            not isinstance(source, URIRef) or not str(scene).startswith(f"{source}#"):
        raise SceneError(path.name, "its an:Explanation names no scene of the ontology it "
                         "was derived from (prov:wasDerivedFrom) with an an:timestep")
    own, scene_part = Graph(), Graph()
    for triple in graph:
        subject = str(triple[0])
        if subject == name or subject.startswith(f"{name}#"):
            own.add(triple)
        elif subject.startswith(f"{source}#"):
            scene_part.add(triple)
        # else: TBox terms (the materialised module, the prov declaration): the TBox graph
    return Explained(path, name, str(source), int(timestep.toPython()), own, scene_part)


def add(store_path: str | Path, files: Sequence[str | Path],
        kb: KnowledgeBase | None = None) -> list[Added]:
    """Write explained files into the store, one transaction for all of them.

    Each file's own triples go to the graph ``<ontology IRI>`` (``…/explained``,
    ``…/explained-joint``, ``…/explained-uncertain``), its scene's to the graph
    ``<scene IRI>`` (shared by every explanation of that timestep, so no triple is stored
    twice), the TBox (of ``kb``, ``--tbox``; by default the bundled one) to
    ``<https://w3id.org/affordnav/affordnav.owl>``; each replaces the graph of that name.
    """
    from rdflib import OWL, RDF

    from affordnav.knowledge.base import bundled
    from affordnav.outputs.writeback import PROV

    if not files:
        raise UsageError("store add", "give at least one explained .owl file")
    path = Path(store_path)
    read: dict[str, Explained] = {}
    scenes: dict[str, Graph] = {}
    for file in map(Path, files):
        if not file.is_file():
            raise SceneError(str(file), "no such file")
        item = read_explained(file)
        if item.graph in read:
            raise UsageError(str(file), f"holds the same explanation as {read[item.graph].path}"
                             f" (graph <{item.graph}>); add one of them")
        read[item.graph] = item
        scenes[item.scene_graph] = item.scene  # the last file of a timestep gives its scene
    vocabulary = Graph()
    vocabulary += (kb or bundled()).tbox
    vocabulary.add((PROV.wasDerivedFrom, RDF.type, OWL.AnnotationProperty))
    parts = [_replace_graph(TBOX_GRAPH, vocabulary)]
    parts += [_replace_graph(name, graph) for name, graph in scenes.items()]
    parts += [_replace_graph(name, item.own) for name, item in read.items()]
    with _writable(path) as store:
        try:
            store.update(" ;\n".join(parts))
        except (OSError, SyntaxError, ValueError) as exc:
            raise OutputError(str(path), f"cannot write the store ({exc})") from None
    return [Added(i.path, i.graph, i.scene_graph, i.timestep, len(i.own), len(i.scene))
            for i in read.values()]


def _replace_graph(name: str, graph: Graph) -> str:
    """``DROP SILENT GRAPH <name> ; INSERT DATA { GRAPH <name> { … } }``, every term written
    by pyoxigraph's N-Triples serialiser (IRIs validated, literals escaped)."""
    import pyoxigraph

    node = pyoxigraph.NamedNode(name)
    triples = "\n".join(f"{_ox(s)} {_ox(p)} {_ox(o)} ." for s, p, o in graph)
    return f"DROP SILENT GRAPH {node} ;\nINSERT DATA {{ GRAPH {node} {{\n{triples}\n}} }}"


def _ox(term: Node) -> Any:
    import pyoxigraph

    if isinstance(term, URIRef):
        return pyoxigraph.NamedNode(str(term))
    if isinstance(term, BNode):
        return pyoxigraph.BlankNode(re.sub(r"[^A-Za-z0-9_]", "_", str(term)) or "b")
    if isinstance(term, Literal):
        if term.language:
            return pyoxigraph.Literal(str(term), language=term.language)
        if term.datatype is not None:
            return pyoxigraph.Literal(str(term), datatype=pyoxigraph.NamedNode(term.datatype))
        return pyoxigraph.Literal(str(term))
    raise ValueError(f"cannot store the term {term!r}")


# -- querying ------------------------------------------------------------------------------


def values_clause(bindings: Mapping[str, Identifier]) -> str:
    """A trailing ``VALUES (?a ?b) { (… …) }`` block for a SPARQL endpoint, each term written
    by pyoxigraph (an IRI it cannot parse is refused, literals are escaped); "" if empty."""
    if not bindings:
        return ""
    names = sorted(bindings)
    try:
        terms = [str(_ox(bindings[n])) for n in names]
    except ValueError as exc:
        raise ArgumentError("bindings", str(exc)) from None
    return "\nVALUES (" + " ".join(f"?{n}" for n in names) + ") { (" + " ".join(terms) + ") }\n"


def endpoint_text(query_name: str | Path, bindings: Mapping[str, BindingValue]) -> str:
    """The text to send to any SPARQL engine for ``query_name`` with ``bindings``: the query
    as written plus :func:`values_clause` (checked like ``affordnav query`` checks them:
    unknown names and missing parameters are usage errors)."""
    prepared = prepare(query_name)
    return prepared.text + values_clause(check_bindings(prepared, bindings))


def query(
    store_path: str | Path,
    query_name: str | Path,
    bindings: Mapping[str, BindingValue] | None = None,
    *,
    limits: QueryLimits | None = None,
) -> QueryResult:
    """Run a bundled query (or a ``.rq`` file) on the store, the default graph being the
    union of all its graphs.

    ``limits`` bounds time, rows, characters and memory as ``affordnav query``'s do
    (``outputs.query_limits``; the CLI always passes them): the query is checked, run and
    read in a forked child, since pyoxigraph's evaluation cannot be interrupted (a cartesian
    product ran on for minutes, past Ctrl-C and SIGTERM)."""
    _check_store_path(Path(store_path), create=False)
    source = query_file(query_name).name

    def work(budget: Budget) -> QueryResult:
        text = endpoint_text(query_name, bindings or {})
        _check_slices(query_name, source)
        store = _readable(Path(store_path))
        try:
            result = store.query(text, use_default_graph_as_union=True)
            return from_oxigraph(result, budget)
        except (OSError, SyntaxError, ValueError) as exc:
            raise SceneError(source, f"query failed: {' '.join(str(exc).split())}") from None

    if limits is None:
        return work(Budget(None, source))
    return run_limited(work, limits, source)


#: the largest LIMIT or OFFSET pyoxigraph reads (an unsigned 64-bit integer)
MAX_OXIGRAPH_SLICE = (1 << 64) - 1


def _check_slices(query_name: str | Path, source: str) -> None:
    """A one-line QueryError for a LIMIT or OFFSET pyoxigraph cannot read (its parser said
    "expected one of The query limit should be a non negative integer, ['0'..='9']")."""
    for offset, limit in prepare(query_name).slices:
        for word, number in (("OFFSET", offset), ("LIMIT", limit)):
            if number is not None and number > MAX_OXIGRAPH_SLICE:
                raise QueryError(source, f"{word} {number} is beyond {MAX_OXIGRAPH_SLICE}, the "
                                 "largest pyoxigraph reads; no answer has that many rows")


def from_oxigraph(result: Any, budget: Budget | None = None) -> QueryResult:
    """A pyoxigraph query result as a :class:`QueryResult` of rdflib terms (each row counted
    against ``budget``, if given)."""
    if isinstance(result, bool):
        return QueryResult(("ask",), ((Literal(result),),))

    def counted(row: tuple[Node | None, ...]) -> tuple[Node | None, ...]:
        if budget is not None:
            budget.add_row(sum(len(str(v)) for v in row if v is not None))
        return row

    variables = getattr(result, "variables", None)
    if variables is None:  # CONSTRUCT / DESCRIBE
        triples = sorted(
            (counted(tuple(_rdflib(t) for t in (x.subject, x.predicate, x.object)))
             for x in result),
            key=lambda t: tuple(n.n3() if n is not None else "" for n in t),
        )
        return QueryResult(("subject", "predicate", "object"), tuple(triples))
    columns = tuple(v.value for v in variables)
    rows = tuple(counted(tuple(_rdflib(solution[v]) for v in variables))
                 for solution in result)
    return QueryResult(columns, rows)


def _rdflib(term: Any) -> Node | None:
    """An answer's pyoxigraph term as rdflib's (``rdf_terms.to_rdflib``); an unbound
    cell stays None and a term RDF 1.1 lacks (an RDF-star triple) becomes its text."""
    import pyoxigraph

    from affordnav.rdf_terms import to_rdflib

    if term is None:
        return None
    if isinstance(term, pyoxigraph.NamedNode | pyoxigraph.BlankNode | pyoxigraph.Literal):
        return to_rdflib(term)
    return Literal(str(term))


# -- serving -------------------------------------------------------------------------------


def oxigraph_binary() -> str:
    """The ``oxigraph`` server executable of the ``oxigraph`` package (this environment's
    scripts directory first, then ``PATH``); UsageError if it is not installed."""
    name = "oxigraph.exe" if os.name == "nt" else "oxigraph"
    for folder in (sysconfig.get_path("scripts"), str(Path(sys.executable).parent)):
        candidate = Path(folder) / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    found = shutil.which("oxigraph")
    if found:
        return found
    raise UsageError("store serve", "the oxigraph server is not installed; "
                     "pip install oxigraph (the package that ships the server binary)")


def server_command(
    store_path: Path, host: str, port: int, *, writable: bool, timeout_s: int
) -> list[str]:
    """The ``oxigraph serve-read-only`` (or ``serve``) command line for the store."""
    mode = "serve" if writable else "serve-read-only"
    address = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
    return [oxigraph_binary(), mode, "--location", str(store_path), "--bind", address,
            "--union-default-graph", "--timeout-s", str(timeout_s)]


def _port_free(host: str, port: int) -> None:
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        try:
            probe.bind((host, port))
        except OSError as exc:
            if exc.errno in (98, 48, 10048):  # EADDRINUSE on Linux, macOS, Windows
                raise UsageError(f"{host}:{port}", "the port is in use; choose another "
                                 "with --port") from None
            raise UsageError(f"{host}:{port}", f"cannot listen there ({exc.strerror or exc})") \
                from None


def _wait_until_listening(process: subprocess.Popen[bytes], host: str, port: int,
                          seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if process.poll() is not None:
            err = (process.stderr.read() if process.stderr else b"").decode(errors="replace")
            last = next((line for line in reversed(err.splitlines()) if line.strip()), "")
            raise UsageError("store serve", f"the oxigraph server stopped at once "
                             f"(exit {process.returncode}): {last.strip() or 'no message'}")
        with contextlib.suppress(OSError), socket.create_connection((host, port), timeout=0.5):
            return
        time.sleep(0.1)
    raise UsageError("store serve", f"the oxigraph server did not listen on {host}:{port} "
                     f"within {seconds:g} s")


def serve(
    store_path: str | Path,
    *,
    host: str = "127.0.0.1",
    port: int = DEFAULT_PORT,
    writable: bool = False,
    timeout_s: int = DEFAULT_TIMEOUT_S,
    ready: Callable[[str], None] = print,
    startup_s: float = 20.0,
) -> int:
    """Serve the store until interrupted; ``ready(url)`` is called once it listens.

    Returns the server's exit status (0 after Ctrl-C).
    """
    path = Path(store_path)
    if not 0 < port < 65536:  # the options first, as every command checks them (docs/cli.md)
        raise ArgumentError("port", f"{port} is not a port number (1-65535)")
    if timeout_s < 1:
        raise ArgumentError("timeout_s", "must be at least 1 second")
    _check_store_path(path, create=False)
    command = server_command(path, host, port, writable=writable, timeout_s=timeout_s)
    with _serve_lock(path, shared=not writable, purpose="serve it writable"), \
            _terminate_on_sigterm():
        _port_free(host, port)
        process = subprocess.Popen(command, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                   preexec_fn=_die_with_parent if sys.platform == "linux"
                                   else None)
        try:
            _wait_until_listening(process, host, port, startup_s)
            shown = f"[{host}]" if ":" in host else host
            ready(f"http://{shown}:{port}/query")
            assert process.stderr is not None
            for _ in iter(process.stderr.readline, b""):
                pass  # drain the server's log so it never blocks on a full pipe
            return process.wait()
        except KeyboardInterrupt:
            return 0
        finally:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


@contextlib.contextmanager
def _terminate_on_sigterm() -> Iterator[None]:
    """Turn SIGTERM into KeyboardInterrupt while serving, so the server is stopped too."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _die_with_parent() -> None:  # pragma: no cover - runs in the child before exec
    """Linux: the server gets SIGTERM if affordnav dies without stopping it."""
    import ctypes
    import signal

    with contextlib.suppress(Exception):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def is_loopback(host: str) -> bool:
    return host in _LOOPBACK or host.startswith("127.")
