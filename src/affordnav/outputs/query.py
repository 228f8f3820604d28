"""Run a read-only SPARQL query on one scene (explained or not), never touching the network.

The scene is queried as an rdflib graph merged with the TBox it imports (as Protégé queries an
ontology together with its imports), so queries may follow ``rdfs:subClassOf`` and read
labels. Queries are parsed once and cached. Parameters reach a query only as RDF terms in a
``VALUES`` block set on the parsed query (the same join a SPARQL endpoint does with a trailing
``VALUES``), never by editing its text; a bundled query declares its parameters in its header
(``# Parameter: ?objectId …``) and one left unbound is a usage error, as is binding a variable
the query does not have. Refused: SPARQL UPDATE, any ``FROM``/``FROM NAMED`` clause
(affordnav never fetches a graph, remote or not) and ``SERVICE`` (a remote endpoint).
rdflib's own loading of ``FROM`` graphs is switched off.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from decimal import Decimal
from functools import lru_cache
from pathlib import Path
from types import MethodType
from typing import TYPE_CHECKING, Any

import rdflib.plugins.sparql
from pyparsing import ParseBaseException
from rdflib import OWL, BNode, Graph, Literal, URIRef, Variable
from rdflib.plugins.sparql import aggregates, operators
from rdflib.plugins.sparql.algebra import translateQuery, traverse
from rdflib.plugins.sparql.evaluate import evalQuery
from rdflib.plugins.sparql.parser import parseQuery, parseUpdate
from rdflib.plugins.sparql.parserutils import CompValue, Expr
from rdflib.plugins.sparql.sparql import NotBoundError, Query, SPARQLError, SPARQLTypeError
from rdflib.term import Identifier, Node

from affordnav.errors import AffordnavError, ArgumentError, QueryError, SceneError, UsageError
from affordnav.inputs import ledger as input_ledger
from affordnav.inputs.files import read_input_text
from affordnav.knowledge import vocab
from affordnav.outputs.query_limits import (
    NESTS_TOO_DEEPLY_TO_EVALUATE,
    Budget,
    QueryLimits,
    run_limited,
)

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase

# Never let rdflib dereference a FROM / FROM NAMED IRI (it would download it).
rdflib.plugins.sparql.SPARQL_LOAD_GRAPHS = False

BindingValue = Identifier | str | int | float | bool
#: a query file larger than this is refused unread (the bundled ones are < 2 KiB)
MAX_QUERY_BYTES = 1024 * 1024
#: brackets (``{ ( [``) a query may nest: rdflib's parser recurses some 30 to 50 Python frames
#: a level and ran out of Python's recursion limit from 20 levels (nested CONCAT calls) to 40
#: (nested groups)
MAX_QUERY_DEPTH = 16
#: group patterns, UNION, OPTIONAL, MINUS and BIND in one query: rdflib nests each one a
#: level deeper than the last, and 500 to 1000 of them ran out of Python's recursion limit
#: (a UNION of 20 000 branches after 20 s of parsing)
MAX_QUERY_PATTERNS = 256
#: PREFIX declarations in one query: rdflib binds each into a namespace table it scans, so n
#: of them cost n² (4 000 took 2 s, 20 000 more than the 30 s time limit)
MAX_QUERY_PREFIXES = 1024
#: triple patterns in one group (the bundled queries have at most a dozen): rdflib's algebra
#: orders a group's patterns in quadratic time, 0.3 s for 256 and 5 to 12 s for 1 000
MAX_QUERY_TRIPLES = 256


@dataclass(frozen=True)
class QueryResult:
    """Column names and rows of RDF terms (``None`` = unbound), in the query's order.

    ASK gives one column ``ask`` and one row; CONSTRUCT/DESCRIBE give the triples, sorted.
    """

    columns: tuple[str, ...]
    rows: tuple[tuple[Node | None, ...], ...]

    def values(self) -> list[tuple[object, ...]]:
        """The rows as Python values: numbers, booleans, strings, IRIs as ``str``."""
        return [tuple(python_value(term) for term in row) for row in self.rows]

    def __len__(self) -> int:
        return len(self.rows)


def python_value(term: Node | None) -> object:
    """An RDF term as a Python value (numbers, booleans, strings; IRIs as ``str``)."""
    if term is None:
        return None
    if isinstance(term, Literal):
        value = term.toPython()
        if isinstance(value, Decimal):
            return float(value)
        if isinstance(value, Literal):  # ill-typed or unknown datatype: keep the text
            return str(term)
        return value
    if isinstance(term, BNode):
        return f"_:{term}"
    return str(term)


def lexical(term: Node | None) -> str:
    """A term as text: IRIs in full, literals in their lexical form (a valid XSD one: an
    infinite double a user's own file holds is ``INF``, never rdflib's ``inf``)."""
    if term is None:
        return ""
    if isinstance(term, Literal):
        value = term.toPython()
        if isinstance(value, float) and math.isinf(value):
            return "INF" if value > 0 else "-INF"
        if isinstance(value, float) and math.isnan(value):
            return "NaN"
    if isinstance(term, BNode):
        return f"_:{term}"
    return str(term)


@dataclass(frozen=True)
class Parameter:
    """A variable a query needs bound (``# Parameter: ?name  what it is`` in its header)."""

    name: str
    description: str


@dataclass(frozen=True)
class QueryInfo:
    """What a ``.rq`` file's header comment says: its question, parameters and whether it is
    internal (``# Internal: …``, used by affordnav itself and not listed for users)."""

    name: str
    question: str
    parameters: tuple[Parameter, ...]
    internal: bool


def read_header(text: str, name: str) -> QueryInfo:
    """Parse the leading ``#`` comment block of a query: ``Question:``, ``Parameter:`` and
    ``Internal:`` paragraphs (continuation lines belong to the paragraph above; a bare ``#``
    ends it)."""
    paragraphs: list[list[str]] = []
    for raw in text.splitlines():
        line = raw.strip()
        if not line.startswith("#"):
            if line:
                break
            continue
        body = line[1:].strip()
        starts = re.match(r"(Question|Parameter|Internal):", body)
        if starts or not paragraphs:
            paragraphs.append([body])
        elif not body:
            paragraphs.append([])
        elif paragraphs[-1]:
            paragraphs[-1].append(body)
    question, parameters, internal = "", [], False
    for paragraph in paragraphs:
        if not paragraph:
            continue
        joined = " ".join(paragraph)
        key, _, rest = joined.partition(":")
        if key == "Question" and not question:
            question = rest.strip()
        elif key == "Parameter":
            m = re.match(r"\s*[?$](\w+)\s*(.*)", rest)
            if m:
                parameters.append(Parameter(m.group(1), m.group(2).strip()))
        elif key == "Internal":
            internal = True
    return QueryInfo(name, question, tuple(parameters), internal)


def query_info(query: str | Path) -> QueryInfo:
    """The header of a bundled query (by name) or of a ``.rq`` file."""
    return prepare(query).info


@dataclass(frozen=True)
class _Prepared:
    query: Query
    source: str
    text: str
    variables: frozenset[str]
    info: QueryInfo
    #: the (OFFSET, LIMIT) of the query and of each subquery as written (None: no LIMIT)
    slices: tuple[tuple[int, int | None], ...] = ()


def run_query(
    scene: str | Path | Graph,
    query: str | Path,
    bindings: Mapping[str, BindingValue] | None = None,
    *,
    limits: QueryLimits | None = None,
    kb: KnowledgeBase | None = None,
) -> QueryResult:
    """Run ``query`` (a ``.rq`` path or a bundled query name) on ``scene`` (a file or a graph).

    A graph is queried together with the TBox if it imports it, like a file: the TBox of
    ``kb`` (``--tbox``), by default the bundled one.

    ``bindings`` maps variable names (without ``?``) to values; strings become plain literals,
    pass an ``rdflib.URIRef`` for an IRI. ``limits`` bounds time, rows, characters and memory
    (:mod:`affordnav.outputs.query_limits`; the CLI always passes them). Raises ``QueryError``
    (a ``SceneError``) naming the query file for a query it refuses, cannot parse or cannot
    evaluate, ``QueryTimeout``/``QueryTooLarge`` past a limit, ``SceneError`` for an
    unreadable scene, and ``ArgumentError`` for an argument of the wrong kind.
    """
    from affordnav import arguments

    if not isinstance(scene, Graph):
        arguments.path("scene", scene, "the path of a scene file or an rdflib Graph")
    if not arguments.is_path(query):
        raise ArgumentError("query", "expected a .rq path or the name of a bundled query, got "
                                     f"{arguments.shown(query)}")
    if bindings is not None and not isinstance(bindings, Mapping):
        raise ArgumentError("bindings", "expected a mapping of variable names to values, got "
                                        f"{arguments.shown(bindings)}")
    if limits is not None:
        arguments.instance("limits", limits, QueryLimits, "a QueryLimits")
    source = query_file(query).name
    graph = with_tbox(scene, kb) if isinstance(scene, Graph) else scene_graph(scene, kb)

    def work(budget: Budget) -> QueryResult:
        # parsed under the limits too: pyparsing took 67 s for a 400 KB FILTER of 30 000
        # alternatives, past any --timeout when the parse ran before the limited child
        prepared = prepare(query)
        compiled = bound_query(prepared, bindings or {})
        return _evaluate(graph, compiled, prepared.source, budget)

    if limits is None:
        return work(Budget(None, source))
    return run_limited(work, limits, source)


def _evaluate(graph: Graph, query: Query, source: str, budget: Budget) -> QueryResult:
    """Evaluate and collect the answer, counting it against ``budget`` row by row.

    rdflib evaluates lazily, so its errors (bare ``Exception``, ``re.error`` from REGEX and
    REPLACE) surface while the rows are read; all of them become one-line ``QueryError``s.

    The rows are read from rdflib's evaluator itself, not through ``Graph.query``: its
    ``Result`` drops every row that binds none of the selected variables (``SELECT ?x WHERE
    { VALUES ?v { 1 2 } }`` gave no rows), where SPARQL, pyoxigraph and ``store query``
    give one row of unbound values per solution.
    """
    try:
        answer = evalQuery(graph, query)
        kind = answer["type_"]
        if kind == "ASK":
            return QueryResult(("ask",), ((Literal(bool(answer["askAnswer"])),),))
        if kind in ("CONSTRUCT", "DESCRIBE"):
            triples = []
            for t in answer["graph"]:
                budget.add_row(sum(len(str(x)) for x in t))
                triples.append(t)
            triples.sort(key=lambda t: tuple(x.n3() for x in t))
            return QueryResult(("subject", "predicate", "object"),
                               tuple(tuple(t) for t in triples))
        variables = tuple(answer.get("vars_") or ())
        rows = []
        for solution in answer["bindings"]:
            values = tuple(solution.get(v) for v in variables)
            budget.add_row(sum(len(str(v)) for v in values if v is not None))
            rows.append(values)
        return QueryResult(tuple(str(v) for v in variables), tuple(rows))
    except AffordnavError:
        raise
    except RecursionError:
        raise QueryError(source, NESTS_TOO_DEEPLY_TO_EVALUATE) from None
    except Exception as exc:  # noqa: BLE001 - rdflib raises bare Exceptions for evaluation errors
        reason = " ".join(str(exc).split())[:300] or type(exc).__name__
        raise QueryError(source, f"query failed: {reason}") from None


def query_file(query: str | Path) -> Path:
    """The ``.rq`` file for a path or a bundled query name (``top-restoring-factor``)."""
    text = str(query)
    if isinstance(query, Path) or text.endswith(".rq") or "/" in text or "\\" in text:
        path = Path(query)
        if not path.exists():
            raise QueryError(path.name, "no such query file")
        return path
    from affordnav import resources

    try:
        return resources.query_path(text)
    except FileNotFoundError:
        known = ", ".join(bundled_queries())
        raise QueryError(text, f"no bundled query of that name (bundled: {known})") from None


def bundled_queries(*, internal: bool = False) -> list[str]:
    """Names of the bundled user queries (``ontology/queries/*.rq``); ``internal=True`` adds
    the ones affordnav runs itself (``# Internal:`` in the header)."""
    from affordnav import resources

    names = sorted(p.stem for p in (resources.ontology_dir() / "queries").glob("*.rq"))
    return [n for n in names if internal or not prepare(n).info.internal]


def prepare(query: str | Path) -> _Prepared:
    """Parse and check a query file once (cached by path and modification time)."""
    path = query_file(query)
    try:
        stat = path.stat()
    except OSError as exc:
        raise QueryError(path.name, f"cannot read the query ({exc.strerror})") from None
    prepared = _prepare_cached(str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    input_ledger.record(stat, path, "query file")  # maybe read before: still an input now
    return prepared


@lru_cache(maxsize=64)
def _prepare_cached(path: str, mtime_ns: int, size: int) -> _Prepared:
    source = Path(path).name
    try:
        text = read_input_text(path, limit=MAX_QUERY_BYTES, what="query file", source=source)
    except SceneError as exc:
        raise QueryError(source, exc.reason) from None
    slices: list[tuple[int, int | None]] = []
    query = _parse(text, source, slices)
    return _check(query, source, text, read_header(text, Path(path).stem), tuple(slices))


#: the one line for a RecursionError while rdflib parses or translates a query
NESTS_TOO_DEEPLY_TO_PARSE = (
    "the query nests too deeply for rdflib's SPARQL parser (Python's recursion limit; nested "
    "brackets and the triples joined by '.' in one group each count a level)")

# what the screen looks at: strings, comments and IRIs (skipped whole), brackets, and the
# keywords that put rdflib's algebra one level deeper
_SCREEN_TOKEN = re.compile(
    r'"""|' r"'''|" r"""[#<{}()\[\]"']|(?<![?$:\w])(?:UNION|OPTIONAL|MINUS|BIND|PREFIX)(?![\w:])""",
    re.IGNORECASE)
_SHORT_STRING = {'"': re.compile(r'(?:[^"\\\n\r]|\\.)*"'),
                 "'": re.compile(r"(?:[^'\\\n\r]|\\.)*'")}
_IRIREF = re.compile(r'<[^<>"{}|^`\\\x00-\x20]*>')


def _screen(text: str, source: str) -> None:
    """Refuse, before pyparsing sees it, a query whose brackets nest deeper than
    :data:`MAX_QUERY_DEPTH` or that holds more than :data:`MAX_QUERY_PATTERNS` patterns
    (rdflib could only fail on it with a ``RecursionError``, after up to 20 s of parsing)
    or more than :data:`MAX_QUERY_PREFIXES` PREFIX declarations.
    One linear scan; a string, comment or IRI is skipped whole."""
    depth = patterns = prefixes = pos = 0
    previous = ""  # the last bracket or keyword
    while (m := _SCREEN_TOKEN.search(text, pos)) is not None:
        token, pos = m.group(0), m.end()
        if token.upper() == "PREFIX":
            prefixes += 1
            if prefixes > MAX_QUERY_PREFIXES:
                raise QueryError(
                    source, f"refused: more than {MAX_QUERY_PREFIXES} PREFIX declarations "
                    f"(the next at {_where(text, m.start())}); rdflib binds each one in time "
                    "that grows with the number bound before it")
            continue
        if token in ('"""', "'''"):
            end = text.find(token, pos)
            if end < 0:
                return  # an unterminated string: the parser says so
            pos = end + 3
            continue
        if token in _SHORT_STRING:
            closed = _SHORT_STRING[token].match(text, pos)
            pos = closed.end() if closed else pos
            continue
        if token == "#":
            end = text.find("\n", pos)
            if end < 0:
                return
            pos = end + 1
            continue
        if token == "<":
            iri = _IRIREF.match(text, m.start())
            pos = iri.end() if iri else pos
            continue
        before, previous = previous, token
        if token in ")]}":
            depth = max(depth - 1, 0)
            continue
        if token in "([{":
            depth += 1
            if depth > MAX_QUERY_DEPTH:
                raise QueryError(
                    source, f"refused: the query nests brackets more than {MAX_QUERY_DEPTH} "
                    f"deep ({_where(text, m.start())}); rdflib's SPARQL parser recurses once "
                    "per level and fails from about 20")
            # a group after a group (a pattern or a FILTER between) is one more join; the
            # group of a UNION, OPTIONAL or MINUS is counted with its keyword
            if token != "{" or before not in (")", "]", "}"):
                continue
        patterns += 1
        if patterns > MAX_QUERY_PATTERNS:
            raise QueryError(
                source, f"refused: more than {MAX_QUERY_PATTERNS} group patterns, UNION, "
                f"OPTIONAL, MINUS and BIND (the next at {_where(text, m.start())}); rdflib "
                "nests each one a level deeper and fails near 500")


def _count_triples(parsed: Any, source: str) -> None:
    """Refuse a group with more than :data:`MAX_QUERY_TRIPLES` triple patterns before
    rdflib's algebra orders them: its ``reorderTriples`` sorts a group's remaining patterns
    once per pattern it places, and 1 000 patterns in one group took 5 to 12 s."""

    def visit(node: Any) -> None:
        if not isinstance(node, CompValue) or node.name != "GroupGraphPatternSub":
            return
        count = sum(sum(len(t) for t in part.triples) // 3 for part in node.get("part") or ()
                    if isinstance(part, CompValue) and part.name == "TriplesBlock")
        if count > MAX_QUERY_TRIPLES:
            raise QueryError(
                source, f"refused: more than {MAX_QUERY_TRIPLES} triple patterns in one group; "
                "rdflib orders them in time that grows with their square (1 000 took seconds)")

    traverse(parsed, visitPost=visit)


def _where(text: str, index: int) -> str:
    """``line L, column C`` of ``text[index]`` (both from 1)."""
    line = text.count("\n", 0, index) + 1
    return f"line {line}, column {index - text.rfind(chr(10), 0, index)}"


def _harden(query: Query, slices: list[tuple[int, int | None]] | None = None) -> Query:
    """``query`` made safe to evaluate where rdflib is not, on this query's own algebra
    (rdflib itself is not patched, so its other callers see no change):

    - an arithmetic operator or numeric/date function given an ill-typed literal
      (``"abc"^^xsd:integer + 1``) is a SPARQL type error, as SPARQL says: a ``BIND`` leaves
      its variable unbound, a ``FILTER`` is false. rdflib's ``Literal.toPython()`` gives
      the literal itself back, which rdflib then added in ``Literal.__add__`` without end
      (a ``RecursionError``) or handed to ``abs``, ``Decimal`` and ``math.ceil``;
    - a ``LIMIT`` or ``OFFSET`` beyond ``sys.maxsize`` (``itertools.islice`` refuses it)
      means what it says: no answer has that many rows, so the LIMIT is no limit and the
      OFFSET leaves no row. ``slices`` receives each (OFFSET, LIMIT) as written;
    - ``SUM`` and ``AVG`` over a value that is no well-typed number are an error, so the
      aggregate is unbound (SPARQL 1.1 §18.5.1, and what pyoxigraph, the store's engine,
      answers): rdflib failed the whole query with Python's own words ("unsupported
      operand type(s) for +: 'int' and 'Literal'") or, for AVG, skipped the value; and a
      DISTINCT aggregate skips an unbound value, as rdflib's ``COUNT(DISTINCT …)`` does;
    - a ``GROUP BY`` over no solutions has no groups and so no rows: rdflib's
      ``evalAggregateJoin`` yields one empty row for it, which the rows' reader (which keeps
      empty rows, see :func:`_evaluate`) and an enclosing join (an empty row joins with
      every row) would take for an answer. Each group counts its rows into a variable of
      its own, and a row without one is dropped.
    """
    groups = 0

    def visit(node: Any) -> CompValue | None:  # a node returned replaces ``node``
        nonlocal groups
        if isinstance(node, Expr):
            fn = getattr(node._evalfn, "__func__", None)
            if fn in _TYPED and not (fn in _CHAINS and dict.get(node, "other") is None):
                node._evalfn = MethodType(_well_typed(fn), node)
        elif isinstance(node, CompValue) and node.name in _CHECKED_AGGREGATES:
            node.name = _CHECKED_AGGREGATES[node.name]
        elif isinstance(node, CompValue) and node.name == "AggregateJoin" and (
            node.p.expr is not None
        ):
            groups += 1
            return _only_groups(node, Variable(f"__affordnav_group_rows_{groups}__"))
        elif isinstance(node, CompValue) and node.name == "Slice":
            start, length = int(dict.get(node, "start") or 0), dict.get(node, "length")
            if slices is not None:
                slices.append((start, length))
            node["start"] = min(start, sys.maxsize)
            if length is not None and start + length > sys.maxsize:
                node["length"] = None
        return None

    query.algebra = traverse(query.algebra, visitPost=visit)
    return query


def _only_groups(join: CompValue, rows: Variable) -> CompValue:
    """``join`` (a grouped ``AggregateJoin``) counting each group's rows into ``rows``,
    under a filter that drops a row without that count (rdflib's row for no groups)."""
    join["A"] = [*join["A"], CompValue("Aggregate_Count", distinct=[], vars="*", res=rows,
                                       _vars={rows})]
    bound = Expr("Builtin_BOUND", operators.Builtin_BOUND, arg=rows)
    return CompValue("Filter", p=join, expr=bound, no_isolated_scope=True,
                     _vars=set(join.get("_vars") or ()) | {rows})


_CHAINS = {operators.AdditiveExpression, operators.MultiplicativeExpression}
#: rdflib's evaluators that misbehave on an ill-typed literal
_TYPED = _CHAINS | {
    operators.UnaryMinus, operators.UnaryPlus, operators.Builtin_ABS, operators.Builtin_CEIL,
    operators.Builtin_FLOOR, operators.Builtin_ROUND, operators.Builtin_YEAR,
    operators.Builtin_MONTH, operators.Builtin_DAY, operators.Builtin_HOURS,
    operators.Builtin_MINUTES, operators.Builtin_SECONDS, operators.Builtin_TIMEZONE,
    operators.Builtin_TZ,
}


def _numeric_or_error(update: Callable[..., None]) -> Callable[..., None]:
    """An accumulator's ``update`` that turns the aggregate into an error (unbound) on the
    first value that is no well-typed number; unbound values are skipped, as before."""

    def checked(self: Any, row: Any, aggregator: Any) -> None:
        if getattr(self, "failed", False):
            return
        try:
            value = aggregates._eval(self.expr, row)
        except NotBoundError:
            return
        if isinstance(value, SPARQLError) or not _is_number(value):
            self.failed = True
            return
        update(self, row, aggregator)

    return checked


def _unbound_on_error(get_value: Callable[..., Any]) -> Callable[..., Any]:
    """An accumulator's ``get_value``: None (unbound) once ``failed``."""

    def value(self: Any) -> Any:
        return None if getattr(self, "failed", False) else get_value(self)

    return value


def _distinct_skips_unbound(self: Any, row: Any) -> bool:
    """``use_row`` of a DISTINCT aggregate: an unbound value is skipped, as rdflib's COUNT
    does (its other aggregates failed the query with "Variable v is not bound")."""
    try:
        return aggregates._eval(self.expr, row) not in self.seen
    except NotBoundError:
        return False


def _is_number(value: object) -> bool:
    """A well-typed literal of one of SPARQL's numeric datatypes."""
    try:
        operators.numeric(value)  # type: ignore[arg-type]
    except SPARQLTypeError:
        return False
    return not _ill_typed(value)


def _ill_typed(term: object) -> bool:
    """A literal whose lexical form is not of its datatype (``"abc"^^xsd:integer``).

    rdflib decides ``Literal.ill_typed`` only for a literal made from a string; one made from
    another literal, as its SPARQL parser makes ``"abc"^^xsd:integer`` in a query's text,
    says ``None``, so the lexical form is checked again here.
    """
    if not isinstance(term, Literal) or term.datatype is None:
        return False
    if term.ill_typed is not None:
        return term.ill_typed
    return bool(Literal(str(term), datatype=term.datatype).ill_typed)


def _checked_accumulators() -> dict[str, str]:
    """rdflib's aggregate names → affordnav's checked ones, registered beside rdflib's own
    in ``Aggregator.accumulator_classes`` (an addition: a query that does not carry these
    names, as every query not parsed here, is not affected)."""
    table: dict[str, Any] = aggregates.Aggregator.accumulator_classes
    renamed = {}
    for name, cls in list(table.items()):
        if name.endswith("_affordnav"):
            continue
        namespace: dict[str, Any] = {}
        if cls not in (aggregates.Counter, aggregates.Sample):  # these two skip unbound
            namespace["use_row"] = _distinct_skips_unbound
        if cls in (aggregates.Sum, aggregates.Average):
            namespace["update"] = _numeric_or_error(vars(cls)["update"])
            namespace["get_value"] = _unbound_on_error(vars(cls)["get_value"])
        if namespace:
            table[f"{name}_affordnav"] = type(f"Checked{cls.__name__}", (cls,), namespace)
            renamed[name] = f"{name}_affordnav"
    return renamed


_CHECKED_AGGREGATES = _checked_accumulators()


def _well_typed(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` with its operands evaluated once and an ill-typed literal among them a SPARQL
    type error (which rdflib's ``Expr.eval`` turns into an error value)."""

    def evaluate(expr: Expr, ctx: Any) -> Any:
        operands = {key: expr[key] for key in expr}  # evaluated: Expr.eval set expr.ctx
        for value in operands.values():
            for term in value if isinstance(value, list) else (value,):
                if _ill_typed(term):
                    raise SPARQLTypeError(f"{str(term)!r} is no {term.datatype}")
        return fn(CompValue(expr.name, **operands), ctx)

    return evaluate


def _parse(text: str, source: str, slices: list[tuple[int, int | None]] | None = None) -> Query:
    _screen(text, source)
    try:
        parsed = parseQuery(text)
        _count_triples(parsed, source)
        return _harden(translateQuery(parsed), slices)
    except AffordnavError:
        raise
    except RecursionError:
        raise QueryError(source, NESTS_TOO_DEEPLY_TO_PARSE) from None
    except ParseBaseException as exc:
        update = _as_update(text)
        if update is not None and "request" not in update:  # parseUpdate accepts nothing
            raise QueryError(source, "holds no query (only whitespace, comments or a "
                             "prologue); write a SELECT, ASK, CONSTRUCT or DESCRIBE") from None
        if update is not None:
            raise QueryError(
                source, "is a SPARQL UPDATE; affordnav only runs read-only queries"
            ) from None
        near = " ".join(str(exc.line).split())[:60]
        raise QueryError(
            source,
            f"line {exc.lineno}, column {exc.col}: syntax error near {near!r} ({exc.msg})",
        ) from None
    except Exception as exc:  # e.g. "Unknown namespace prefix : foo" from the algebra
        message = " ".join(str(exc).split())
        raise QueryError(source, f"line {_line_of(text, str(exc))}: {message}") from None


def _as_update(text: str) -> Any:
    """The SPARQL UPDATE parse of ``text``, or None if it is none."""
    try:
        return parseUpdate(text)
    except Exception:
        return None


def _line_of(text: str, message: str) -> str:
    """The line of an undefined prefix named in an rdflib message, else ``?``."""
    m = re.search(r"prefix\s*:\s*(\S+)", message)
    if m:
        pattern = re.compile(rf"(?<![\w:<]){re.escape(m.group(1))}:")
        for number, line in enumerate(text.splitlines(), start=1):
            if pattern.search(line.split("#", 1)[0]):
                return str(number)
    return "?"


def _check(query: Query, source: str, text: str, info: QueryInfo,
           slices: tuple[tuple[int, int | None], ...] = ()) -> _Prepared:
    clauses = query.algebra.get("datasetClause") or []
    if clauses:
        iris = [str(dict.get(c, "default") or dict.get(c, "named")) for c in clauses]
        remote = [i for i in iris if re.match(r"(?i)(https?|ftp)://", i)]
        kind = "a remote graph" if remote else "a graph"
        raise QueryError(
            source,
            f"FROM/FROM NAMED <{(remote or iris)[0]}> would load {kind}; affordnav queries "
            "only the scene and its TBox, so remove the clause",
        )
    names: set[str] = set()
    service: list[bool] = []
    graph_patterns: list[bool] = []

    def visit(node: Any) -> None:
        if isinstance(node, CompValue) and node.name == "ServiceGraphPattern":
            service.append(True)
        elif isinstance(node, CompValue) and node.name in ("Graph", "GraphGraphPattern"):
            graph_patterns.append(True)
        elif isinstance(node, Variable):
            if not str(node).startswith("__"):  # rdflib's internal aggregate names
                names.add(str(node))

    traverse(query.algebra, visitPost=visit)
    if service:
        raise QueryError(source, "SERVICE calls a remote endpoint; affordnav runs no such query")
    if graph_patterns:
        raise QueryError(
            source, "uses GRAPH, which needs a dataset of named graphs; affordnav query runs on "
            "one graph (the scene and its TBox), so remove the GRAPH clause")
    declared = {p.name for p in info.parameters}
    if not declared <= names:
        missing = ", ".join(f"?{n}" for n in sorted(declared - names))
        raise QueryError(source, f"declares the parameter {missing}, which the query does not use")
    return _Prepared(query, source, text, frozenset(names), info, slices)


class MissingBindings(UsageError):
    """A query's declared parameters left unbound (exit code 2). ``needs`` names them with
    their descriptions and ``names`` is their names, space-separated (an error's arguments
    cross from a query's child process as strings); the message says how to bind them from
    Python, and :meth:`on_command_line` is the same error worded for ``--bind``."""

    def __init__(self, source: str, needs: str, names: str) -> None:
        self.needs, self.names = needs, names
        keys = ", ".join(f"{n!r}: VALUE" for n in names.split())
        super().__init__(source, f"needs {needs}: pass bindings={{{keys}}}")
        self.source = source

    def on_command_line(self) -> UsageError:
        flags = " ".join(f"--bind {n}=VALUE" for n in self.names.split())
        return UsageError(self.source, f"needs {self.needs}: give {flags}")

    def __reduce__(self) -> tuple[type[MissingBindings], tuple[str, str, str]]:  # type: ignore[override]
        return (type(self), (self.source, self.needs, self.names))


#: SPARQL 1.1's VARNAME (§19.8): what may follow ``?`` in a query, so in a ``VALUES`` block
_PN_CHARS_U = ("A-Za-z_\u00c0-\u00d6\u00d8-\u00f6\u00f8-\u02ff\u0370-\u037d\u037f-\u1fff"
               "\u200c-\u200d\u2070-\u218f\u2c00-\u2fef\u3001-\ud7ff\uf900-\ufdcf"
               "\ufdf0-\ufffd\U00010000-\U000effff")
VARIABLE_NAME = re.compile(f"[{_PN_CHARS_U}0-9][{_PN_CHARS_U}0-9\u00b7\u0300-\u036f"
                           "\u203f-\u2040]*")


def is_variable_name(name: str) -> bool:
    """Whether ``name`` (without its ``?``) is a SPARQL variable name."""
    return VARIABLE_NAME.fullmatch(name) is not None


def check_bindings(
    prepared: _Prepared, bindings: Mapping[str, BindingValue]
) -> dict[str, Identifier]:
    """The bindings as RDF terms keyed by variable name: a UsageError for a variable the query
    does not have, MissingBindings for a declared parameter left unbound, an ArgumentError
    (naming ``bindings``) for a name or value no SPARQL ``VALUES`` block can hold."""
    if not isinstance(bindings, Mapping):
        raise ArgumentError("bindings", "expected a mapping of variable names to values, got "
                                        f"{type(bindings).__name__} {bindings!r:.60}")
    init: dict[str, Identifier] = {}
    for name, value in bindings.items():
        key = name[1:] if isinstance(name, str) and name[:1] in ("?", "$") else name
        if not isinstance(key, str) or not is_variable_name(key):
            raise ArgumentError("bindings", "each key must be a variable name such as "
                                            f"'objectId', got {name!r:.60}")
        if key not in prepared.variables:
            known = ", ".join(f"?{v}" for v in sorted(prepared.variables)) or "none"
            raise UsageError(prepared.source, f"no variable ?{key} to bind (variables: {known})")
        init[key] = _term(key, value)
    missing = [p for p in prepared.info.parameters if p.name not in init]
    if missing:
        needs = "; ".join(
            f"?{p.name}" + (f" ({p.description})" if p.description else "") for p in missing
        )
        raise MissingBindings(prepared.source, needs, " ".join(p.name for p in missing))
    return init


def _term(key: str, value: object) -> Identifier:
    """A binding's value as the IRI or literal a ``VALUES`` block holds: an rdflib ``URIRef``
    or ``Literal`` as given, a str, int, finite float or bool as a literal. Anything else
    (None, bytes, a list, a blank node, a variable) is refused: rdflib would have made a
    literal of it that matches nothing, an empty answer with no word of why."""
    if isinstance(value, (URIRef, Literal)):
        return value
    if isinstance(value, float) and not math.isfinite(value):
        raise ArgumentError("bindings", f"?{key}: {value!r} is not a finite number")
    if isinstance(value, (str, int, float, bool)) and not isinstance(value, Identifier):
        return Literal(value)
    raise ArgumentError("bindings", f"?{key}: expected a str, int, float, bool, rdflib URIRef "
                                    f"or Literal, got {type(value).__name__} {value!r:.60}")


def bound_query(prepared: _Prepared, bindings: Mapping[str, BindingValue]) -> Query:
    """The prepared query with ``bindings`` as its trailing ``VALUES`` block (set on the
    parse tree, so no value is ever spliced into the text)."""
    init = check_bindings(prepared, bindings)
    if not init:
        return prepared.query
    parsed = parseQuery(prepared.text)  # translateQuery rewrites the tree: parse afresh
    body = parsed[1]
    if "valuesClause" in body and body["valuesClause"] is not None:
        raise UsageError(prepared.source, "has its own VALUES clause; affordnav binds "
                         "parameters through that clause, so bind none here")
    names = sorted(init)
    body["valuesClause"] = CompValue(
        "ValuesClause", var=[Variable(n) for n in names], value=[[init[n] for n in names]]
    )
    return _harden(translateQuery(parsed))


def scene_graph(path: str | Path, kb: KnowledgeBase | None = None) -> Graph:
    """A scene file as one graph: the ABox as written (factors included) plus the TBox (of
    ``kb``, by default the bundled one).

    ``.owl``/``.rdf``/``.xml`` files are parsed as RDF/XML, ``.json`` scenes are converted.
    """
    from affordnav.scene.io import scene_format

    path = Path(path)
    if not path.exists():
        raise SceneError(path.name, "no such scene file")
    if scene_format(path) == "json":
        from affordnav.scene.io import read
        from affordnav.scene.owl_io import scene_to_graph

        abox = scene_to_graph(read(path, kb=kb), kb)
    else:
        # the defensive reader: size limit, no DTD tricks, no fetching, one-line errors
        from affordnav.scene.owl_io import read_scene_graph

        abox = read_scene_graph(path)
    return with_tbox(abox, kb)


def with_tbox(abox: Graph, kb: KnowledgeBase | None = None) -> Graph:
    """A new graph holding ``abox`` and, if it imports the affordnav TBox, the TBox too (that
    of ``kb``, by default the bundled one)."""
    merged = Graph()
    for prefix, ns in abox.namespaces():
        merged.bind(prefix, ns, override=False)
    merged.bind("an", vocab.AN, override=True)
    merged += abox
    if (None, OWL.imports, URIRef(vocab.ONTOLOGY_IRI)) in abox:
        from affordnav.knowledge.base import bundled

        merged += (kb or bundled()).tbox
    return merged
