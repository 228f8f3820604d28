"""SHACL property paths (SHACL 1.0 §2.3.1): read from the shapes graph, evaluated on a graph.

``compile_path`` turns an ``sh:path`` value into a small immutable tree; ``values`` gives the
value nodes of a focus node; ``sparql`` renders the path for ``$PATH`` in SPARQL constraints.
Evaluation follows the SPARQL 1.1 property-path semantics SHACL defines, with one difference
from pyshacl 0.40 on purpose: the inverse of a sequence ``[ sh:inversePath ( ex:a ex:b ) ]``
is ``^ex:b/^ex:a`` (pyshacl walks ``^ex:a/^ex:b``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.namespace import RDF, SH
from rdflib.term import Node

#: objects(s, p) and subjects(p, o) of the graph the paths are evaluated on
Lookup = Callable[[Node, URIRef], Collection[Node]]

_MAX_DEPTH = 32


class PathError(ValueError):
    """An ``sh:path`` value that is not a well-formed SHACL property path."""


@dataclass(frozen=True)
class Predicate:
    iri: URIRef


@dataclass(frozen=True)
class Inverse:
    path: Path


@dataclass(frozen=True)
class Sequence:
    steps: tuple[Path, ...]


@dataclass(frozen=True)
class Alternative:
    options: tuple[Path, ...]


@dataclass(frozen=True)
class Repeat:
    """``sh:zeroOrMorePath`` (least 0, unbounded), ``sh:oneOrMorePath`` (1, unbounded) or
    ``sh:zeroOrOnePath`` (0, at most one step)."""

    path: Path
    least: int
    unbounded: bool


Path = Predicate | Inverse | Sequence | Alternative | Repeat

_REPEATS = {
    SH.zeroOrMorePath: (0, True),
    SH.oneOrMorePath: (1, True),
    SH.zeroOrOnePath: (0, False),
}


def _items(graph: Graph, node: Node) -> list[Node]:
    try:
        return list(graph.items(node))
    except ValueError as exc:  # a cyclic rdf:rest
        raise PathError(f"a path list is not a well-formed RDF list ({exc})") from None


def compile_path(graph: Graph, node: Node, depth: int = 0) -> Path:
    """The path ``node`` of shapes graph ``graph`` (PathError if it is malformed)."""
    if depth > _MAX_DEPTH:
        raise PathError("a property path nested too deeply")
    if isinstance(node, URIRef):
        return Predicate(node)
    if isinstance(node, Literal) or not isinstance(node, BNode):
        raise PathError(f"a property path cannot be a literal ({node})")
    if (node, RDF.first, None) in graph:
        steps = tuple(compile_path(graph, s, depth + 1) for s in _items(graph, node))
        if len(steps) < 2:
            raise PathError("a sequence path needs at least two members")
        return Sequence(steps)
    predicates = set(graph.predicates(node))
    if len(predicates) != 1:
        names = ", ".join(sorted(str(p) for p in predicates)) or "nothing"
        raise PathError(f"a path blank node needs exactly one path property (has {names})")
    (kind,) = predicates
    values = list(graph.objects(node, kind))
    if len(values) != 1:
        raise PathError(f"{kind} needs exactly one value")
    (value,) = values
    if kind == SH.inversePath:
        return Inverse(compile_path(graph, value, depth + 1))
    if kind == SH.alternativePath:
        options = tuple(compile_path(graph, o, depth + 1) for o in _items(graph, value))
        if len(options) < 2:
            raise PathError("an alternative path needs at least two members")
        return Alternative(options)
    if isinstance(kind, URIRef) and kind in _REPEATS:
        least, unbounded = _REPEATS[kind]
        return Repeat(compile_path(graph, value, depth + 1), least, unbounded)
    raise PathError(f"{kind} is not a SHACL path property")


def predicates(path: Path) -> set[URIRef]:
    """The predicates a path can follow."""
    if isinstance(path, Predicate):
        return {path.iri}
    if isinstance(path, (Inverse, Repeat)):
        return predicates(path.path)
    parts = path.steps if isinstance(path, Sequence) else path.options
    return set().union(*(predicates(p) for p in parts))


def values(
    path: Path, focus: Node, objects: Lookup, subjects: Lookup, inverse: bool = False
) -> Collection[Node]:
    """The value nodes of ``focus`` for ``path`` (each once)."""
    if isinstance(path, Predicate):
        return (subjects if inverse else objects)(focus, path.iri)
    return _step(path, {focus}, objects, subjects, inverse)


def _step(
    path: Path, start: set[Node], objects: Lookup, subjects: Lookup, inverse: bool
) -> set[Node]:
    if isinstance(path, Predicate):
        look = subjects if inverse else objects
        out: set[Node] = set()
        for node in start:
            out.update(look(node, path.iri))
        return out
    if isinstance(path, Inverse):
        return _step(path.path, start, objects, subjects, not inverse)
    if isinstance(path, Sequence):
        current = start
        for step in reversed(path.steps) if inverse else path.steps:
            current = _step(step, current, objects, subjects, inverse)
            if not current:
                break
        return current
    if isinstance(path, Alternative):
        found: set[Node] = set()
        for option in path.options:
            found |= _step(option, start, objects, subjects, inverse)
        return found
    # Repeat
    reached: set[Node] = set(start) if path.least == 0 else set()
    frontier = _step(path.path, start, objects, subjects, inverse)
    if not path.unbounded:
        return reached | frontier
    seen: set[Node] = set()
    while frontier:
        fresh = frontier - seen
        if not fresh:
            break
        seen |= fresh
        frontier = _step(path.path, fresh, objects, subjects, inverse)
    return reached | seen


def sparql(path: Path, top: bool = True) -> str:
    """The path in SPARQL 1.1 syntax, with full IRIs (for ``$PATH``).

    The operand of ``^`` and of a modifier is bracketed unless it is an IRI: the grammar
    allows one modifier per primary (``<p>*?`` does not parse; ``(<p>*)?`` does) and no
    ``^^``."""
    if isinstance(path, Predicate):
        return f"<{path.iri}>"
    if isinstance(path, Inverse):
        return "^" + _primary(path.path)
    if isinstance(path, Repeat):
        mod = "*" if path.unbounded and path.least == 0 else "+" if path.unbounded else "?"
        return _primary(path.path) + mod
    joiner = " / " if isinstance(path, Sequence) else " | "
    parts = path.steps if isinstance(path, Sequence) else path.options
    text = joiner.join(sparql(p, top=False) for p in parts)
    return text if top else f"({text})"


def _primary(path: Path) -> str:
    """``path`` as a SPARQL PathPrimary: an IRI, or any other path in brackets."""
    text = sparql(path, top=True)
    return text if isinstance(path, Predicate) else f"({text})"
