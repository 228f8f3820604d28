"""The compiled knowledge base: the TBox and the shapes read once, for every path to share.

:class:`KnowledgeBase` is the one object every stage takes its domain knowledge from: object
types, affordances, cost profiles, efforts and labels (``vocabulary``), the SWRL rules as an
executable program (``rules``), the SHACL shapes (``shapes``), the bundled SPARQL queries the
pipeline runs (``query``) and the TBox graph itself (``tbox``). Nothing of the domain is a
Python constant; edit ``ontology/affordnav.owl`` or ``shapes/scene.shapes.ttl`` (or pass other
files to :func:`load`) and every command follows.

Compiling costs a few hundred milliseconds (parsing RDF/XML and Turtle, reading the rules and
axioms), so the result is cached on disk (``knowledge/cache.py``) under the SHA-256 of the
TBox, the shapes, the bundled queries and the compiler's own source: an edit to any of them is
a new key, so a stale entry is never used; a corrupt one is compiled again. The part a fast
path needs (``vocabulary``, and what engines derive from it through :meth:`derived`) reads
back without importing rdflib; the graphs and the rule program load on first use.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import re
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from affordnav import arguments, resources
from affordnav.errors import ShapesError, TBoxError
from affordnav.inputs import ledger
from affordnav.knowledge import cache as disk
from affordnav.knowledge.frozen import FrozenDict
from affordnav.knowledge.imports import Dependency
from affordnav.knowledge.model import CostProfile, Vocabulary

if TYPE_CHECKING:
    from rdflib import Graph

    from affordnav.knowledge.imports import Closure
    from affordnav.knowledge.rules import RuleProgram

T = TypeVar("T")

#: the TBox and shapes files are read whole; beyond these sizes they are refused
MAX_TBOX_BYTES = 32 * 1024 * 1024
MAX_SHAPES_BYTES = 8 * 1024 * 1024
#: the packages whose source decides what a compiled entry holds
_COMPILER_PACKAGES = ("knowledge", "reasoning", "validation")


@dataclass
class _Lazy:
    """The parts of a knowledge base that load on first use (kept out of equality/pickles)."""

    lock: threading.RLock = field(default_factory=threading.RLock)
    tbox: Any = None
    shapes: Any = None
    rules: Any = None
    derived: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class KnowledgeBase:
    """Everything affordnav knows of the domain, compiled once (see the module docstring)."""

    tbox_path: Path
    shapes_path: Path
    #: SHA-256 of the sources; equal digests mean equal knowledge
    digest: str
    vocabulary: Vocabulary
    #: the bundled SPARQL queries (``ontology/queries/*.rq``) by name
    queries: FrozenDict[str, str]
    _tbox_bytes: bytes = field(repr=False)
    _shapes_bytes: bytes = field(repr=False)
    #: the modules the TBox imports and the catalogs that resolved them (in ``digest``)
    imports: tuple[Dependency, ...] = field(default=(), repr=False)
    #: the same for the shapes
    shapes_imports: tuple[Dependency, ...] = field(default=(), repr=False)
    _lazy: _Lazy = field(default_factory=_Lazy, repr=False)

    def __reduce__(self) -> tuple[object, ...]:
        """Pickled as the files it was compiled from (a worker process loads them again,
        from the disk cache, and checks they still hash the same)."""
        return (_reload, (self.tbox_path, self.shapes_path, self.digest))

    # -- the data ------------------------------------------------------------------------------

    @property
    def source(self) -> str:
        """How messages name the TBox."""
        return str(self.tbox_path)

    def profile(self, name: str | None = None) -> CostProfile:
        """The named cost profile (the TBox's default one for None); an UnknownName (a
        KeyError) names the known ones."""
        return self.vocabulary.profile(name)

    def query(self, name: str) -> str:
        """The text of a bundled query; a TBoxError if the TBox names one that does not exist."""
        try:
            return self.queries[name]
        except KeyError:
            raise TBoxError(self.source, name, "names a bundled query that does not exist "
                            f"(ontology/queries/{name}.rq)") from None

    # -- the programs (load on first use) -----------------------------------------------------

    @property
    def tbox(self) -> Graph:
        """The TBox as an rdflib Graph (shared: never modify it)."""
        self._programs()
        return self._lazy.tbox

    @property
    def shapes(self) -> Graph:
        """The SHACL shapes as an rdflib Graph (shared: never modify it)."""
        self._programs()
        return self._lazy.shapes

    @property
    def rules(self) -> RuleProgram:
        """The enabled SWRL rules, the axiom tables and the rule vocabulary."""
        self._programs()
        return self._lazy.rules

    def derived(self, key: str, build: Callable[[KnowledgeBase], T]) -> T:
        """What an engine computes from this knowledge base once, cached with it.

        ``key`` names the result and its format (e.g. ``"object-semantics/1"``); ``build``
        computes it when neither this process nor the disk cache has it. The result must be
        picklable plain data.
        """
        lazy = self._lazy
        with lazy.lock:
            if key in lazy.derived:
                return lazy.derived[key]
            name = f"kb-{self.digest}-{_slug(key)}"
            value = disk.read(name)
            if value is None:
                value = build(self)
                disk.write(name, value)
            lazy.derived[key] = value
            return value

    def _programs(self) -> None:
        lazy = self._lazy
        if lazy.rules is not None:
            return
        with lazy.lock:
            if lazy.rules is not None:
                return
            from rdflib import Graph

            name = f"kb-{self.digest}-programs"
            cached = disk.read(name)
            if cached is not None:
                tbox_triples, shapes_triples, rules = cached
                tbox, shapes = Graph(), Graph()
                tbox.addN((s, p, o, tbox) for s, p, o in tbox_triples)
                shapes.addN((s, p, o, shapes) for s, p, o in shapes_triples)
                _bind_prefixes(tbox, shapes)
            else:
                from affordnav.knowledge.rules import compile_rules

                tbox = lazy.tbox if lazy.tbox is not None else self._read_tbox()
                shapes = self._read_shapes()
                rules = compile_rules(tbox, source=self.source)
                disk.write(name, (list(tbox), list(shapes), rules))
            lazy.tbox, lazy.shapes, lazy.rules = tbox, shapes, rules

    def _read_tbox(self) -> Graph:
        """The TBox with its imported modules, parsed again (see :func:`_as_recorded`)."""
        return _as_recorded(_read_closure(self._tbox_bytes, self.tbox_path), self.imports,
                            TBoxError, self.tbox_path)

    def _read_shapes(self) -> Graph:
        """The shapes with their imported modules, parsed again (see :func:`_as_recorded`)."""
        return _as_recorded(_read_shapes_closure(self._shapes_bytes, self.shapes_path),
                            self.shapes_imports, ShapesError, self.shapes_path)


def _as_recorded(closure: Closure, recorded: tuple[Dependency, ...],
                 error: type[TBoxError] | type[ShapesError], path: Path) -> Graph:
    """The closure's graph, if it read the very files the digest was taken over; else an
    error (what is built now would be kept under that digest)."""
    if closure.dependencies != recorded:
        raise error(str(path), "owl:imports", "a module it imports changed while affordnav "
                    "was running; run again")
    return closure.graph


def _slug(key: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in key)


def _bind_prefixes(*graphs: Graph) -> None:
    from affordnav.knowledge import vocab

    for g in graphs:
        g.bind("an", vocab.AN)


def _parse_tbox(data: bytes, path: Path) -> Graph:
    from rdflib import Graph

    from affordnav.errors import SceneError
    from affordnav.inputs.rdfxml import BUFFERED_XML, screen, sniff_other_format, wrong_format

    try:  # DTD tricks and oversized structure refused first, as in a scene
        screen(data, str(path))
    except SceneError as exc:
        reason = exc.reason
        if reason == wrong_format("OWL/XML"):
            reason = wrong_format("OWL/XML", "TBox")
        raise TBoxError(str(path), "file", reason) from None
    graph = Graph()
    try:
        graph.parse(data=data, format=BUFFERED_XML, publicID=path.resolve().as_uri())
    except Exception as exc:  # rdflib raises many kinds for a malformed file
        other = sniff_other_format(data)  # Protégé's other syntaxes: say which, and the remedy
        if other is not None:
            raise TBoxError(str(path), "file", wrong_format(other, "TBox")) from None
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise TBoxError(str(path), "file", f"is not RDF/XML ({reason[:200]})") from None
    _bind_prefixes(graph)
    return graph


def _read_closure(data: bytes, path: Path) -> Closure:
    """The TBox file's graph merged with every module it imports (``knowledge/imports.py``),
    each module screened and parsed like the TBox."""
    from affordnav.knowledge.imports import read_closure
    from affordnav.knowledge.tbox import check_not_an_extension

    root = _parse_tbox(data, path)
    check_not_an_extension(root, str(path))
    closure = read_closure(root, path, MAX_TBOX_BYTES - len(data), _parse_tbox)
    if closure.graph is not root:
        _bind_prefixes(closure.graph)
    return closure


def _read_shapes_closure(data: bytes, path: Path) -> Closure:
    """The shapes file's graph merged with every module it imports, each a Turtle file read
    like the shapes; the bundled shapes' IRI resolves to the bundled file."""
    from affordnav.knowledge.imports import read_closure

    return read_closure(_parse_shapes(data, path), path, MAX_SHAPES_BYTES - len(data),
                        _parse_shapes, error=ShapesError, what="shapes module",
                        bundled={BUNDLED_SHAPES_IRI: resources.shapes_path()})


def _may_import(turtle: bytes) -> bool:
    """Whether a Turtle file may state an ``owl:imports`` (else it need not be parsed to know
    it imports nothing): Turtle is UTF-8, and the predicate is written with the letters
    ``imports`` unless an IRI spells them with ``\\u`` escapes."""
    return b"imports" in turtle or b"\\u" in turtle or b"\\U" in turtle


#: the ontology IRI of the bundled shapes (``shapes/scene.shapes.ttl``): shapes that extend
#: them import it, and it resolves to the bundled file with no catalog
BUNDLED_SHAPES_IRI = "https://w3id.org/affordnav/shapes"

#: ``@prefix`` / ``PREFIX`` tokens anywhere in a shapes file (an upper bound on its prefix
#: declarations): rdflib binds each in time linear in those before it, so 16 000 took 44 s
_PREFIX_TOKEN = re.compile(rb"(?i)(?:@prefix|\bprefix)\s")


def _parse_shapes(data: bytes, path: Path) -> Graph:
    from rdflib import Graph

    from affordnav.inputs.rdfxml import MAX_NAMESPACES

    declared = sum(1 for _ in itertools.islice(_PREFIX_TOKEN.finditer(data), MAX_NAMESPACES + 1))
    if declared > MAX_NAMESPACES:
        raise ShapesError(str(path), "file", f"refused: more than {MAX_NAMESPACES} prefix "
                          "declarations; the bundled shapes need about twenty")
    graph = Graph()
    try:
        graph.parse(data=data, format="turtle", publicID=path.resolve().as_uri())
    except Exception as exc:
        if data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<") and not \
                data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<http"):
            raise ShapesError(str(path), "file", "holds XML (RDF/XML?), not Turtle; affordnav "
                              "reads a shapes file only in Turtle: save it as Turtle") from None
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise ShapesError(str(path), "file", f"is not Turtle ({reason[:200]})") from None
    return graph


def _read(path: Path, limit: int, error: type[TBoxError] | type[ShapesError]) -> bytes:
    """A knowledge file's bytes, read bounded (``affordnav.inputs``: a regular file only, its
    size checked before reading, entered in the command's input ledger); one-line errors."""
    from affordnav.errors import SceneError
    from affordnav.inputs.files import read_input

    what = "TBox" if error is TBoxError else "shapes file"
    try:
        return read_input(path, limit=limit, what=what, source=str(path))
    except SceneError as exc:
        raise error(str(path), "file", exc.reason) from None


@cache
def _compiler_fingerprint() -> bytes:
    """A hash of the compiler's source, so that a code change never reuses an old entry."""
    h = hashlib.sha256(sys.version.encode())
    package = Path(__file__).resolve().parent.parent
    for sub in _COMPILER_PACKAGES:
        for f in sorted((package / sub).rglob("*.py")):
            h.update(f.relative_to(package).as_posix().encode())
            h.update(f.read_bytes())
    return h.digest()


def _bundled_queries() -> dict[str, bytes]:
    folder = resources.ontology_dir() / "queries"
    return {p.stem: p.read_bytes() for p in sorted(folder.glob("*.rq"))}


_memo: dict[str, KnowledgeBase] = {}
_memo_lock = threading.Lock()


def load(tbox: str | Path | None = None, shapes: str | Path | None = None) -> KnowledgeBase:
    """The knowledge base of a TBox and a shapes file (default: the bundled ones).

    Cached in this process by content and on disk (``knowledge/cache.py``). Every defect of
    either file is a one-line TBoxError/ShapesError naming the file, the term and the reason.
    """
    tbox_path = resources.tbox_path() if tbox is None else \
        arguments.path("tbox", tbox, "the path of a TBox file")
    shapes_path = resources.shapes_path() if shapes is None else \
        arguments.path("shapes", shapes, "the path of a shapes file")
    stamp = _stamp(tbox_path, shapes_path)
    if stamp is not None:
        with _memo_lock:
            hit = _by_stamp.get(stamp)
        if hit is not None and _imports_hold(hit.imports) and _imports_hold(
                hit.shapes_imports, MAX_SHAPES_BYTES):
            # not read again, but inputs of the running command all the same
            for path, what in ((tbox_path, "TBox"), (shapes_path, "shapes file")):
                with contextlib.suppress(OSError):
                    ledger.record(path.stat(), path, what)
            return hit
    kb = _load(tbox_path, shapes_path)
    if stamp is not None:
        with _memo_lock:
            _by_stamp[stamp] = kb
    return kb


def _stamp(*paths: Path) -> tuple[object, ...] | None:
    """The files' identities and modification times (and the queries folder's), so that an
    unchanged set of files is not read and hashed again; None if one cannot be stat'ed."""
    out: list[object] = []
    try:
        for p in (*paths, resources.ontology_dir() / "queries"):
            st = p.stat()
            out.append((str(p.resolve()), st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns))
    except OSError:
        return None
    return tuple(out)


_by_stamp: dict[tuple[object, ...], KnowledgeBase] = {}


def _load(tbox_path: Path, shapes_path: Path) -> KnowledgeBase:
    tbox_bytes = _read(tbox_path, MAX_TBOX_BYTES, TBoxError)
    shapes_bytes = _read(shapes_path, MAX_SHAPES_BYTES, ShapesError)
    queries = _bundled_queries()
    h = hashlib.sha256(b"affordnav-knowledge-base\0%d\0" % disk.FORMAT)
    h.update(_compiler_fingerprint())
    for part in (tbox_bytes, shapes_bytes, *(n.encode() + b"\0" + q for n, q in queries.items())):
        h.update(hashlib.sha256(part).digest())
    files = f"{tbox_path.resolve()}\0{shapes_path.resolve()}"
    # which modules the TBox imports depends on its bytes and on the files it names: kept
    # under the files' digest, used only while every module and catalog is as recorded
    imports_name = "imports-" + hashlib.sha256(f"{h.hexdigest()}\0{files}".encode()).hexdigest()
    graph = None
    recorded = disk.read(imports_name)
    if (isinstance(recorded, tuple) and len(recorded) == 2
            and all(isinstance(d, Dependency) for deps in recorded for d in deps)
            and _imports_hold(recorded[0]) and _imports_hold(recorded[1], MAX_SHAPES_BYTES)):
        imported, shapes_imported = recorded
    else:
        closure = _read_closure(tbox_bytes, tbox_path)
        graph, imported = closure.graph, closure.dependencies
        shapes_imported = (_read_shapes_closure(shapes_bytes, shapes_path).dependencies
                           if _may_import(shapes_bytes) else ())
        disk.write(imports_name, (imported, shapes_imported))
    for dep in (*imported, *shapes_imported):
        h.update(f"{dep.path}\0{dep.sha256}\0".encode())
    digest = h.hexdigest()
    key = f"{digest}\0{files}"
    with _memo_lock:
        hit = _memo.get(key)
    if hit is not None:
        return hit
    name = f"kb-{digest}"
    vocabulary = disk.read(name)
    if not isinstance(vocabulary, Vocabulary):
        from affordnav.knowledge.tbox import vocabulary_from_graph

        if graph is None:
            graph = _as_recorded(_read_closure(tbox_bytes, tbox_path), imported, TBoxError,
                                 tbox_path)
        vocabulary = vocabulary_from_graph(graph, source=str(tbox_path))
        disk.write(name, vocabulary)
    kb = KnowledgeBase(
        tbox_path=tbox_path,
        shapes_path=shapes_path,
        digest=digest,
        vocabulary=vocabulary,
        queries=FrozenDict({n: q.decode("utf-8") for n, q in queries.items()}),
        _tbox_bytes=tbox_bytes,
        _shapes_bytes=shapes_bytes,
        imports=imported,
        shapes_imports=shapes_imported,
    )
    kb._lazy.tbox = graph  # parsed already: the programs need not parse it again
    for profile in vocabulary.profiles.values():  # a criterion naming a missing query
        if profile.criterion.query is not None:
            kb.query(profile.criterion.query)
    with _memo_lock:
        _memo[key] = kb
    return kb


def _imports_hold(imported: tuple[Dependency, ...], limit: int = MAX_TBOX_BYTES) -> bool:
    """Whether every module and catalog a closure read is still as recorded (bounded); each
    file read is entered in the command's input ledger."""
    from affordnav.knowledge.imports import unchanged

    what = "TBox module" if limit == MAX_TBOX_BYTES else "shapes module"
    return not imported or unchanged(imported, limit, what)


def _reload(tbox: Path, shapes: Path, digest: str) -> KnowledgeBase:
    kb = load(tbox, shapes)
    if kb.digest != digest:
        raise TBoxError(str(tbox), "file", "changed while affordnav was running; run again")
    return kb


def bundled() -> KnowledgeBase:
    """The knowledge base of the bundled TBox and shapes."""
    return load()


def or_bundled(kb: KnowledgeBase | None) -> KnowledgeBase:
    """``kb``, or the bundled knowledge base for None; anything else (a TBox's path, say) is
    an ArgumentError naming ``kb``, not an AttributeError deep inside."""
    if kb is None:
        return bundled()
    return arguments.instance("kb", kb, KnowledgeBase,
                              "a KnowledgeBase (affordnav.load_knowledge(path) reads a TBox)")
