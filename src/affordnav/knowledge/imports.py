"""``owl:imports`` of the TBox and of the shapes, followed to local files only: the closure
each is read as.

A knowledge engineer may keep part of a TBox (or of the shapes) in modules it imports (Protégé
writes them so, with a ``catalog-v001.xml`` beside the files mapping each module's IRI to its
file). affordnav reads the file and every module it imports, transitively, into one graph, and
fetches nothing: an imported IRI is resolved, in this order, by

1. an ontology already read (the file itself, a module, or one of their version IRIs): a
   module that imports the TBox it extends, or two modules importing each other;
2. the first ``uri`` entry naming it in the ``catalog-v001.xml`` beside the importing file;
3. a bundled file the caller names for it (the bundled shapes, for shapes that extend them);
4. a ``file:`` IRI, as the file it names.

Anything else is a one-line TBoxError (ShapesError) naming the importing file, ``owl:imports``
and the IRI: the module's axioms would otherwise be missing without a word. At most
:data:`MAX_MODULES` files are read, together no more than the caller's size limit.

The result records every file it read or looked for (:class:`Dependency`), with a SHA-256 of
its bytes (None for a catalog that was not there): the knowledge base's cache key includes
them, and :func:`unchanged` tells whether a recorded closure still holds without parsing.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from affordnav.errors import KnowledgeError, SceneError, TBoxError

if TYPE_CHECKING:  # rdflib and the readers load with the first TBox that imports anything
    from rdflib import Graph

#: the most files an import closure may read (the TBox itself not counted)
MAX_MODULES = 64


@dataclass(frozen=True)
class Dependency:
    """A file the closure read (or looked for): its resolved path, the SHA-256 of its bytes
    (None if it was not there) and, for a module, the IRIs it goes by: those it was imported
    as, its ontology IRI and its version IRI (a catalog written beside a scene maps them to
    it, so that Protégé finds the module by whichever IRI an import names)."""

    path: str
    sha256: str | None
    names: tuple[str, ...] = ()


@dataclass(frozen=True)
class Closure:
    """The TBox with every module it imports, as one graph, and the files that decided it."""

    graph: Graph
    dependencies: tuple[Dependency, ...]


def read_closure(root: Graph, root_path: Path, limit: int,
                 parse: Callable[[bytes, Path], Graph], *,
                 error: type[KnowledgeError] = TBoxError, what: str = "TBox module",
                 bundled: Mapping[str, Path] | None = None) -> Closure:
    """``root`` (the parsed file ``root_path``) merged with every module it imports;
    ``parse`` reads a module's bytes (screened like the root), ``limit`` bounds all of them,
    ``error`` and ``what`` say what failed, ``bundled`` maps IRIs to bundled files."""
    from rdflib import OWL, Graph

    if not any(True for _ in root.triples((None, OWL.imports, None))):
        return Closure(root, ())
    fail = _Failure(error, what)
    merged = Graph()
    for prefix, namespace in root.namespaces():
        merged.bind(prefix, namespace, override=False)
    merged += root
    known = _ontologies(root)
    read: dict[str, Dependency] = {}
    budget = limit
    pending = [(root_path, iri) for iri in _imported(root, root_path, fail)]
    seen_files = {str(root_path.resolve())}
    while pending:
        importer, iri = pending.pop(0)
        if iri in known:
            continue
        path = _resolve(importer, iri, read, bundled or {}, fail)
        resolved = str(path.resolve())
        if resolved in seen_files:  # the same file under another IRI: read once
            known.add(iri)
            if resolved in read:
                dep = read[resolved]
                read[resolved] = Dependency(dep.path, dep.sha256, (*dep.names, iri))
            continue
        if len(seen_files) > MAX_MODULES:
            raise error(str(importer), "owl:imports", f"imports more than {MAX_MODULES} "
                        "modules in all; affordnav reads at most that many")
        data = fail.read(path, budget, importer, iri)
        budget -= len(data)
        seen_files.add(resolved)
        module = parse(data, path)
        declared = _ontologies(module)
        # every name the module goes by (the IRI it was imported by, its ontology IRI and
        # version IRI): another module may import it by any of them, and Protégé, opening a
        # written scene, resolves each through the catalog written beside it
        read[resolved] = Dependency(resolved, hashlib.sha256(data).hexdigest(),
                                    tuple(dict.fromkeys((iri, *sorted(declared)))))
        known |= declared | {iri}
        merged += module
        pending.extend((path, i) for i in _imported(module, path, fail))
    return Closure(merged, tuple(read[k] for k in sorted(read)))


@dataclass(frozen=True)
class _Failure:
    """How a closure's errors are raised: the error class and the kind of module."""

    error: type[KnowledgeError]
    what: str

    def read(self, path: Path, limit: int, importer: Path, iri: str,
             what: str | None = None) -> bytes:
        """A module's or catalog's bytes, read bounded; an error naming the importing file."""
        from affordnav.inputs.files import read_input

        try:
            return read_input(path, limit=max(limit, 0), what=what or self.what,
                              source=str(path))
        except SceneError as exc:
            raise self.error(str(importer), "owl:imports",
                             f"imports <{iri}> from {path}: {exc.reason}") from None


def unchanged(dependencies: Iterable[Dependency], limit: int,
              what: str = "TBox module") -> bool:
    """Whether every recorded file still has the bytes it had (and an absent one is still
    absent). A file that cannot be read, is no longer a regular file or has grown past
    ``limit`` bytes counts as changed, unread: reading it again reports why.

    Each file read is entered in the running command's input ledger (``inputs/ledger.py``,
    as ``what`` for a module, ``"catalog"`` for a catalog), as when the closure is parsed:
    a closure that comes from the cache is an input all the same, and no output of the
    command may replace one of its files."""
    from affordnav.inputs import ledger

    for dep in dependencies:
        path = Path(dep.path)
        if dep.sha256 is None:
            if path.exists():
                return False
            continue
        try:
            if not path.is_file() or path.stat().st_size > limit:
                return False
            with path.open("rb") as f:
                data = f.read(limit + 1)
                status = os.fstat(f.fileno())
        except OSError:
            return False
        if len(data) > limit or hashlib.sha256(data).hexdigest() != dep.sha256:
            return False
        ledger.record(status, path, what if dep.names else "catalog")
    return True


def _ontologies(graph: Graph) -> set[str]:
    """The ontology IRIs and version IRIs a graph declares."""
    from rdflib import OWL, RDF, URIRef

    out: set[str] = set()
    for onto in graph.subjects(RDF.type, OWL.Ontology):
        if isinstance(onto, URIRef):
            out.add(str(onto))
        out.update(str(v) for v in graph.objects(onto, OWL.versionIRI) if isinstance(v, URIRef))
    return out


def _imported(graph: Graph, path: Path, fail: _Failure) -> list[str]:
    """The IRIs a graph imports, sorted (a literal or blank node is refused)."""
    from rdflib import OWL, URIRef

    out: set[str] = set()
    for value in graph.objects(None, OWL.imports):
        if not isinstance(value, URIRef):
            raise fail.error(str(path), "owl:imports", f"imports {value.n3()}, which is not "
                             "an IRI")
        out.add(str(value))
    return sorted(out)


def _resolve(importer: Path, iri: str, read: dict[str, Dependency],
             bundled: Mapping[str, Path], fail: _Failure) -> Path:
    """The local file ``iri`` names for ``importer`` (see the module docstring)."""
    from affordnav.inputs.catalog import (
        CATALOG_NAME,
        MAX_CATALOG_BYTES,
        CatalogUnreadable,
        local_file,
        mapped_file,
        parse_catalog,
    )

    catalog = importer.resolve().parent / CATALOG_NAME
    if catalog.is_file():
        data = fail.read(catalog, MAX_CATALOG_BYTES, importer, iri, what="catalog")
        read[str(catalog)] = Dependency(str(catalog), hashlib.sha256(data).hexdigest())
        try:
            root = parse_catalog(data)
        except CatalogUnreadable as exc:
            raise fail.error(str(catalog), "catalog", f"{exc}; affordnav resolves the "
                             f"owl:imports of {importer.name} through it") from None
        target = mapped_file(root, catalog.parent, iri)
        if target is not None:
            return target
    else:
        read[str(catalog)] = Dependency(str(catalog), None)
    target = bundled.get(iri) or local_file(iri)
    if target is not None:
        return target
    raise fail.error(str(importer), "owl:imports",
                     f"imports <{iri}>, which no {CATALOG_NAME} beside it maps to a local file; "
                     "affordnav fetches nothing from the network: add a <uri name=\"...\" "
                     "uri=\"FILE\"/> entry for it, or merge the module into the file")
