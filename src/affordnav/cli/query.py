"""``affordnav query SCENE QUERY``: run a bundled or own read-only SPARQL query on a scene."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import re
import textwrap
from collections.abc import Sequence

from rdflib import Literal, URIRef
from rdflib.term import Identifier, Node

from affordnav.cli import COMMANDS
from affordnav.errors import UsageError
from affordnav.knowledge import vocab
from affordnav.outputs import query_limits as limits_
from affordnav.outputs import table
from affordnav.outputs.query import (
    MissingBindings,
    QueryResult,
    bundled_queries,
    is_variable_name,
    lexical,
    python_value,
    query_info,
    run_query,
)

_PREFIXES = {
    str(vocab.AN): "an:",
    "http://www.w3.org/1999/02/22-rdf-syntax-ns#": "rdf:",
    "http://www.w3.org/2000/01/rdf-schema#": "rdfs:",
    "http://www.w3.org/2002/07/owl#": "owl:",
    "http://www.w3.org/2001/XMLSchema#": "xsd:",
}


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "query",
        help=COMMANDS["query"],
        description="Run QUERY (a .rq file or the name of a bundled query, see --list) on SCENE "
        "(.owl, explained or not, or .json) together with the TBox. UPDATE, FROM and SERVICE "
        "are refused; nothing is fetched from the network.",
    )
    p.add_argument("scene", metavar="SCENE", nargs="?")
    p.add_argument("query", metavar="QUERY", nargs="?")
    p.add_argument("--format", choices=("table", "csv", "json"), default="table")
    p.add_argument("--bind", action="append", default=[], metavar="NAME=VALUE",
                   help="bind ?NAME to the string VALUE (repeatable); --list shows what each "
                   "bundled query needs")
    p.add_argument("--bind-iri", action="append", default=[], metavar="NAME=IRI",
                   help="bind ?NAME to the IRI (repeatable)")
    p.add_argument("--list", action="store_true", help="list the bundled queries and exit")
    add_limit_arguments(p)
    p.set_defaults(func=run)


def add_limit_arguments(p: argparse.ArgumentParser) -> None:
    """``--timeout``, ``--max-rows``, ``--max-chars``: the limits of one query (docs/queries.md)."""
    p.add_argument("--timeout", type=float, default=limits_.DEFAULT_SECONDS, metavar="SECONDS",
                   help="stop the query after SECONDS of wall time, exit code 5 "
                   f"({limits_.DEFAULT_SECONDS:g}; at most {limits_.MAX_SECONDS:g})")
    p.add_argument("--max-rows", type=int, default=limits_.DEFAULT_ROWS, metavar="N",
                   help=f"stop past N rows, exit code 6 ({limits_.DEFAULT_ROWS}; at most "
                   f"{limits_.MAX_ROWS})")
    p.add_argument("--max-chars", type=int, default=limits_.DEFAULT_CHARACTERS, metavar="N",
                   help="stop past N characters of answer text, exit code 6 "
                   f"({limits_.DEFAULT_CHARACTERS}; at most {limits_.MAX_CHARACTERS})")


def query_limits(args: argparse.Namespace) -> limits_.QueryLimits:
    """The limits the options ask for; a UsageError (exit 2) naming an option out of range."""
    if not (math.isfinite(args.timeout) and 0 < args.timeout <= limits_.MAX_SECONDS):
        raise UsageError("--timeout", f"must be a number of seconds in (0, "
                                      f"{limits_.MAX_SECONDS:g}], got {args.timeout:g}")
    if not 1 <= args.max_rows <= limits_.MAX_ROWS:
        raise UsageError("--max-rows", f"must lie in 1..{limits_.MAX_ROWS}, got {args.max_rows}")
    if not 1 <= args.max_chars <= limits_.MAX_CHARACTERS:
        raise UsageError("--max-chars", f"must lie in 1..{limits_.MAX_CHARACTERS}, got "
                                        f"{args.max_chars}")
    return limits_.QueryLimits(args.timeout, args.max_rows, args.max_chars)


def run(args: argparse.Namespace) -> int:
    if args.list:
        print(list_queries())
        return 0
    if args.scene is None or args.query is None:
        raise UsageError("query", "give SCENE and QUERY (or --list for the bundled queries)")
    limits = query_limits(args)
    kb = None
    if getattr(args, "tbox", None) is not None:  # else the bundled TBox, compiled on demand
        from affordnav.cli import knowledge

        kb = knowledge(args)
    try:
        result = run_query(args.scene, args.query, parse_bindings(args.bind, args.bind_iri),
                           limits=limits, kb=kb)
    except MissingBindings as exc:
        raise exc.on_command_line() from None
    print(FORMATS[args.format](result), end="")
    return 0


def parse_bindings(literals: Sequence[str], iris: Sequence[str]) -> dict[str, Identifier]:
    """``--bind NAME=VALUE`` (a string literal) and ``--bind-iri NAME=IRI`` as RDF terms."""
    bindings: dict[str, Identifier] = {}
    for raw, option, make in ((literals, "--bind", Literal), (iris, "--bind-iri", _iri)):
        for item in raw:
            name, sep, value = item.partition("=")
            if not sep or not name:
                raise UsageError(option, f"expected NAME=VALUE, got {item!r}")
            if not is_variable_name(name[1:] if name[:1] in ("?", "$") else name):
                raise UsageError(option, f"{name!r} is not a SPARQL variable name (letters, "
                                         "digits, _)")
            if name.lstrip("?$") in {n.lstrip("?$") for n in bindings}:
                raise UsageError(option, f"?{name.lstrip('?$')} is bound twice")
            bindings[name] = make(value)
    return bindings


def _iri(value: str) -> URIRef:
    if not _ABSOLUTE_IRI.match(value) or _NOT_IN_IRI.search(value):
        raise UsageError("--bind-iri", f"{value!r} is not an absolute IRI")
    return URIRef(value)


_ABSOLUTE_IRI = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*:")
_NOT_IN_IRI = re.compile(r'[\x00-\x20<>"{}|^`\\]')


def list_queries() -> str:
    """Each bundled user query: its name, its whole question and the parameters it needs
    (internal queries, which affordnav runs itself, are left out)."""
    blocks = []
    for name in bundled_queries():
        info = query_info(name)
        lines = [name]
        question = info.question[:1].upper() + info.question[1:]
        lines += textwrap.wrap(question, width=92,
                               initial_indent="    ", subsequent_indent="    ")
        for p in info.parameters:
            lines += textwrap.wrap(f"--bind {p.name}=VALUE: {p.description}", width=92,
                                   initial_indent="    needs ", subsequent_indent="        ")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _short(term: Node | None) -> str:
    if not isinstance(term, URIRef):
        return lexical(term)
    text = str(term)
    for ns, prefix in _PREFIXES.items():
        if text.startswith(ns):
            return prefix + text[len(ns):]
    return text.rsplit("#", 1)[1] if "#" in text else f"<{text}>"


def to_table(result: QueryResult) -> str:
    """Aligned columns for reading; TBox terms as ``an:``, scene individuals by local name."""
    cells = [[_short(t) for t in row] for row in result.rows]
    lines = table.aligned(result.columns, cells)
    n = len(result.rows)
    lines.append(f"({n} row{'s' if n != 1 else ''})")
    return "\n".join(lines) + "\n"


def to_csv(result: QueryResult) -> str:
    """RFC 4180 CSV: full IRIs, literals in their (valid XSD) lexical form, unbound empty."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(result.columns)
    for row in result.rows:
        writer.writerow([lexical(t) for t in row])
    return buffer.getvalue()


def _json_value(term: Node | None) -> object:
    value = python_value(term)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return str(term)


def to_json(result: QueryResult) -> str:
    """``{"columns": [...], "rows": [{column: value}]}``; ∞ and unbound are ``null``."""
    rows = [
        {c: _json_value(t) for c, t in zip(result.columns, row, strict=True)}
        for row in result.rows
    ]
    return json.dumps({"columns": list(result.columns), "rows": rows}, indent=2,
                      ensure_ascii=False) + "\n"


FORMATS = {"table": to_table, "csv": to_csv, "json": to_json}

__all__: Sequence[str] = ("register", "run", "to_table", "to_csv", "to_json", "list_queries")
