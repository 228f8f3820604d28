"""The structure of a SHACL ``sh:select`` query: what it reads and how ``$this`` may be bound.

SHACL evaluates a SPARQL-based constraint once per focus node with ``$this`` *pre-bound*
(substituted everywhere, subqueries included: SHACL 1.0 §5.6, SEP-0007). Running it once per
focus node costs one query each; this module decides, from the parsed query, when one query
for all focus nodes gives the same rows, and rewrites the query for that:

- **free**: run the query once with ``$this`` free and keep the rows whose ``?this`` is a
  focus node. Equivalent to pre-binding when every group pattern that mentions ``$this``
  binds it by its own mandatory patterns before any expression reads it (so no FILTER, BIND
  or aggregate ever sees ``$this`` unbound), every (sub)query that mentions it projects it and
  groups by it whenever it groups, and nothing is LIMITed (``closed`` below).
- **injected**: insert ``GRAPH <focus> { <focus> <focus> ?this }`` at the start of every group
  that mentions ``$this`` (the focus nodes are loaded into that named graph). Every such group
  then binds ``$this`` to a focus node before anything reads it, which is the free case; it
  needs only the conditions on (sub)queries. A named graph rather than ``VALUES`` because
  VALUES cannot name the data's blank nodes.
- **per focus**: otherwise, the injected query with one focus node at a time: with a single
  focus node the injected query *is* the pre-bound one.

The parser covers SPARQL 1.1 SELECT queries (prologue, projection, dataset clauses, group
graph patterns with triples and property paths, OPTIONAL, UNION, MINUS, GRAPH, SERVICE,
FILTER, BIND, VALUES, subqueries, solution modifiers); expressions are read only for the
variables they mention, their aggregates and their EXISTS patterns. It also collects the
predicates the query can read, so that only those triples need to be loaded.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache

THIS = "this"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
FOCUS_GRAPH = "urn:x-affordnav:focus"
#: the pattern injected into a group: binds ``?this`` to each focus node
FOCUS_PATTERN = f"GRAPH <{FOCUS_GRAPH}> {{ <{FOCUS_GRAPH}> <{FOCUS_GRAPH}> ?this }} "

_AGGREGATES = frozenset({"COUNT", "SUM", "MIN", "MAX", "AVG", "SAMPLE", "GROUP_CONCAT"})
_MODIFIERS = ("HAVING", "ORDER", "LIMIT", "OFFSET", "VALUES")
_PATTERN_KEYWORDS = frozenset(
    {"OPTIONAL", "MINUS", "GRAPH", "SERVICE", "FILTER", "BIND", "VALUES", "UNION"}
)


class SparqlSyntaxError(ValueError):
    """The query text is not a SPARQL SELECT query this module can read."""


# -- tokens --------------------------------------------------------------------------------

_START = "A-Za-z\u00c0-\ufffd"  # PN_CHARS_BASE, roughly
_INNER = _START + r"0-9_\-\u00b7"  # PN_CHARS
_ESCAPE = r"%[0-9A-Fa-f]{2}|\\[_~.\-!$&'()*+,;=/?#@%]"
_LOCAL_END = rf"(?:[{_INNER}:]|{_ESCAPE})"
_LOCAL = rf"(?:{_LOCAL_END}(?:(?:[{_INNER}.:]|{_ESCAPE})*{_LOCAL_END})?)"
_PREFIX = rf"(?:[{_START}](?:[{_INNER}.]*[{_INNER}])?)"
_STRINGS = (
    r'"""(?:[^"\\]|\\.|"(?!""))*"""',
    r"'''(?:[^'\\]|\\.|'(?!''))*'''",
    r'"(?:[^"\\\n\r]|\\.)*"',
    r"'(?:[^'\\\n\r]|\\.)*'",
)
_NUMBER = r"\d+\.\d*[eE][+-]?\d+|\.\d+(?:[eE][+-]?\d+)?|\d+(?:\.\d+)?(?:[eE][+-]?\d+)?"


@cache
def _token_pattern() -> re.Pattern[str]:
    """The tokenizer's regex, compiled on first use: its character classes span the Basic
    Multilingual Plane, which takes ``re`` ~40 ms to compile, and a command that validates
    with the cached shapes program never tokenizes."""
    return re.compile(
        "|".join(
            rf"(?P<{name}>{pattern})"
            for name, pattern in (
                ("ws", r"[ \t\r\n]+|#[^\n]*"),
                ("iri", r"<[^<>\"{}|^`\\\x00-\x20]*>"),
                ("string", "|".join(_STRINGS)),
                ("var", rf"[?$][{_INNER}]+"),
                ("bnode", rf"_:[{_INNER}](?:[{_INNER}.]*[{_INNER}])?"),
                ("pname", rf"{_PREFIX}?:{_LOCAL}?"),
                ("lang", r"@[A-Za-z]+(?:-[A-Za-z0-9]+)*"),
                ("number", _NUMBER),
                ("name", r"[A-Za-z_][A-Za-z0-9_]*"),
                ("punct", r"\^\^|&&|\|\||!=|<=|>=|[{}()\[\].;,*/|^+?!=<>\-]"),
            )
        )
    )


@dataclass(frozen=True)
class Token:
    kind: str  #: iri, string, var, bnode, pname, lang, number, name, punct
    text: str
    start: int
    end: int

    @property
    def word(self) -> str:
        """A keyword or function name, upper-cased (``""`` for other tokens)."""
        return self.text.upper() if self.kind == "name" else ""

    @property
    def var(self) -> str:
        """The variable's name without ``?``/``$`` (``""`` for other tokens)."""
        return self.text[1:] if self.kind == "var" else ""


def tokenize(text: str) -> list[Token]:
    tokens: list[Token] = []
    match = _token_pattern().match
    pos = 0
    while pos < len(text):
        m = match(text, pos)
        if m is None:
            raise SparqlSyntaxError(f"unexpected character {text[pos]!r} at offset {pos}")
        kind = m.lastgroup
        assert kind is not None
        if kind != "ws":
            tokens.append(Token(kind, m.group(), m.start(), m.end()))
        pos = m.end()
    return tokens


# -- the parsed structure ------------------------------------------------------------------


@dataclass
class Triple:
    """One triple pattern (a path counts as one): its variables and constant predicates."""

    vars: set[str]
    predicates: set[str]  #: full IRIs of the predicates its path can follow
    any_predicate: bool  #: a variable predicate or a negated property set
    #: its path may take zero steps from ``$this`` or a constant term: pyoxigraph then
    #: matches only if that term is a node of the graph it reads (``analyse``)
    zero_length: bool = False


@dataclass
class Expression:
    """A FILTER, BIND or projected/grouped/ordered/having expression."""

    vars: set[str]
    exists: list[Group]
    aggregate: bool = False


@dataclass
class Bind:
    expression: Expression
    target: str


@dataclass
class Union:
    branches: list[Group]


@dataclass
class Optional:
    group: Group


@dataclass
class Minus:
    group: Group


@dataclass
class GraphPattern:
    name_vars: set[str]
    group: Group


@dataclass
class Service:
    group: Group


@dataclass
class Values:
    vars: set[str]


@dataclass
class SubSelect:
    select: Select


Element = (
    Triple | Expression | Bind | Union | Optional | Minus | GraphPattern | Service | Values
    | SubSelect
)


@dataclass
class Group:
    """A group graph pattern ``{ ... }``; ``body_at`` is the offset just after its ``{``."""

    body_at: int
    elements: list[Element] = field(default_factory=list)
    filters: list[Expression] = field(default_factory=list)
    subselect: Select | None = None  #: ``{ SELECT ... }``: the group is only that subquery


@dataclass
class Select:
    projection_at: int  #: offset after ``SELECT [DISTINCT|REDUCED]``, where ``?this`` may go
    star: bool
    projected: list[str]  #: projected variable names (plain and ``AS``)
    assigned: list[str]  #: variables bound by ``(expr AS ?v)`` in the projection or GROUP BY
    expressions: list[Expression]  #: projected expressions, GROUP BY, HAVING, ORDER BY
    group_by_vars: list[str]  #: GROUP BY conditions that are plain variables
    group_by_other: bool  #: GROUP BY has an expression condition
    grouped: bool  #: has GROUP BY or an aggregate
    limited: bool  #: LIMIT or OFFSET
    where: Group


@dataclass
class Query:
    text: str
    prefixes: dict[str, str]
    select: Select
    values: bool  #: a trailing VALUES clause


# -- the parser ----------------------------------------------------------------------------


class _Parser:
    def __init__(self, text: str, prefixes: dict[str, str]) -> None:
        self.text = text
        self.tokens = tokenize(text)
        self.i = 0
        self.prefixes = dict(prefixes)

    # token helpers
    def peek(self, k: int = 0) -> Token | None:
        j = self.i + k
        return self.tokens[j] if j < len(self.tokens) else None

    def next(self) -> Token:
        tok = self.peek()
        if tok is None:
            raise SparqlSyntaxError("unexpected end of the query")
        self.i += 1
        return tok

    def at(self, *texts: str) -> bool:
        tok = self.peek()
        return tok is not None and (tok.text in texts or tok.word in texts)

    def expect(self, text: str) -> Token:
        tok = self.next()
        if tok.text != text and tok.word != text:
            raise SparqlSyntaxError(f"expected {text!r} at offset {tok.start}, found {tok.text!r}")
        return tok

    def iri(self, tok: Token) -> str:
        if tok.kind == "iri":
            return tok.text[1:-1]
        if tok.kind == "pname":
            prefix, _, local = tok.text.partition(":")
            if prefix not in self.prefixes:
                raise SparqlSyntaxError(f"undeclared prefix {prefix!r} in {tok.text}")
            return self.prefixes[prefix] + re.sub(r"\\(.)", r"\1", local)
        if tok.kind == "name" and tok.text == "a":
            return RDF_TYPE
        raise SparqlSyntaxError(f"expected an IRI at offset {tok.start}, found {tok.text!r}")

    # query
    def query(self) -> Query:
        while self.at("PREFIX", "BASE"):
            if self.next().word == "PREFIX":
                name = self.next()
                if name.kind != "pname" or not name.text.endswith(":"):
                    raise SparqlSyntaxError(f"bad PREFIX name {name.text!r}")
                target = self.next()
                if target.kind != "iri":
                    raise SparqlSyntaxError(f"bad PREFIX IRI {target.text!r}")
                self.prefixes[name.text[:-1]] = target.text[1:-1]
            else:
                self.next()
        if not self.at("SELECT"):
            tok = self.peek()
            found = tok.text if tok else "nothing"
            raise SparqlSyntaxError(f"a SPARQL-based constraint must be a SELECT query ({found})")
        select = self.select()
        values = False
        if self.at("VALUES"):
            self.next()
            self.data_block()
            values = True
        if self.peek() is not None:
            tok = self.next()
            raise SparqlSyntaxError(f"unexpected {tok.text!r} at offset {tok.start}")
        return Query(self.text, self.prefixes, select, values)

    def select(self) -> Select:
        self.expect("SELECT")
        if self.at("DISTINCT", "REDUCED"):
            self.next()
        projection_at = self.tokens[self.i - 1].end
        star = False
        projected: list[str] = []
        assigned: list[str] = []
        expressions: list[Expression] = []
        if self.at("*"):
            self.next()
            star = True
        else:
            while True:
                tok = self.peek()
                if tok is None:
                    raise SparqlSyntaxError("unexpected end of the SELECT clause")
                if tok.kind == "var":
                    projected.append(self.next().var)
                elif tok.text == "(":
                    self.next()
                    expression = self.expression_until(("AS",))
                    self.expect("AS")
                    target = self.next()
                    if target.kind != "var":
                        raise SparqlSyntaxError(
                            f"expected a variable after AS, found {target.text!r}")
                    self.expect(")")
                    projected.append(target.var)
                    assigned.append(target.var)
                    expressions.append(expression)
                else:
                    break
            if not projected:
                raise SparqlSyntaxError("a SELECT clause needs at least one variable")
        while self.at("FROM"):
            self.next()
            if self.at("NAMED"):
                self.next()
            self.iri(self.next())
        if self.at("WHERE"):
            self.next()
        where = self.group()
        group_by_vars: list[str] = []
        group_by_other = False
        grouped = any(e.aggregate for e in expressions)
        limited = False
        if self.at("GROUP"):
            self.next()
            self.expect("BY")
            grouped = True
            while True:
                tok = self.peek()
                if tok is None or tok.word in _MODIFIERS:
                    break
                if tok.kind == "var":
                    group_by_vars.append(self.next().var)
                elif tok.text == "(":
                    self.next()
                    expressions.append(self.expression_until(("AS", ")")))
                    if self.at("AS"):
                        self.next()
                        assigned.append(self.next().var)
                    self.expect(")")
                    group_by_other = True
                elif self._starts_call():
                    expressions.append(self.call())
                    group_by_other = True
                else:
                    break
        if self.at("HAVING"):
            self.next()
            grouped = True
            while not self.at(*_MODIFIERS) and (self.at("(") or self._starts_call()):
                expressions.append(self.constraint())
        if self.at("ORDER"):
            self.next()
            self.expect("BY")
            while True:
                tok = self.peek()
                if tok is None or tok.word in _MODIFIERS:
                    break
                if tok.word in ("ASC", "DESC"):
                    self.next()
                    expressions.append(self.bracketted())
                elif tok.kind == "var":
                    expressions.append(Expression({self.next().var}, []))
                elif tok.text == "(" or self._starts_call():
                    expressions.append(self.constraint())
                else:
                    break
        while self.at("LIMIT", "OFFSET"):
            self.next()
            self.next()
            limited = True
        grouped = grouped or any(e.aggregate for e in expressions)
        return Select(projection_at, star, projected, assigned, expressions, group_by_vars,
                      group_by_other, grouped, limited, where)

    # graph patterns
    def group(self) -> Group:
        brace = self.expect("{")
        group = Group(brace.end)
        if self.at("SELECT"):
            group.subselect = self.select()
            group.elements.append(SubSelect(group.subselect))
            self.expect("}")
            return group
        while not self.at("}"):
            tok = self.peek()
            if tok is None:
                raise SparqlSyntaxError("unclosed '{'")
            word = tok.word
            if tok.text == "{":
                first = self.group()
                if self.at("UNION"):
                    branches = [first]
                    while self.at("UNION"):
                        self.next()
                        branches.append(self.group())
                    group.elements.append(Union(branches))
                else:
                    group.elements.append(Union([first]))
            elif word == "OPTIONAL":
                self.next()
                group.elements.append(Optional(self.group()))
            elif word == "MINUS":
                self.next()
                group.elements.append(Minus(self.group()))
            elif word == "GRAPH":
                self.next()
                name = self.next()
                names = {name.var} if name.kind == "var" else set()
                group.elements.append(GraphPattern(names, self.group()))
            elif word == "SERVICE":
                self.next()
                if self.at("SILENT"):
                    self.next()
                self.next()
                group.elements.append(Service(self.group()))
            elif word == "FILTER":
                self.next()
                group.filters.append(self.constraint())
            elif word == "BIND":
                self.next()
                self.expect("(")
                expression = self.expression_until(("AS",))
                self.expect("AS")
                target = self.next()
                if target.kind != "var":
                    raise SparqlSyntaxError(f"expected a variable after AS, found {target.text!r}")
                self.expect(")")
                group.elements.append(Bind(expression, target.var))
            elif word == "VALUES":
                self.next()
                group.elements.append(Values(self.data_block()))
            elif tok.text == ".":
                self.next()
            else:
                self.triples(group)
        self.expect("}")
        return group

    def data_block(self) -> set[str]:
        names: set[str] = set()
        if self.at("("):
            self.next()
            while not self.at(")"):
                names.add(self.next().var)
            self.next()
        else:
            names.add(self.next().var)
        self.expect("{")
        depth = 1
        while depth:
            tok = self.next()
            depth += {"{": 1, "}": -1}.get(tok.text, 0)
        return names

    def triples(self, group: Group) -> None:
        """``TriplesSameSubjectPath ('.' TriplesSameSubjectPath?)*`` into ``group``."""
        while True:
            fixed = self._constant_ahead()
            subject_vars, subject_triples = self.graph_node()
            group.elements.extend(subject_triples)
            if not self.at("}", ".", "{") and not self._at_pattern_keyword():
                self.property_list(group, subject_vars, fixed)
            if self.at("."):
                self.next()
            if self.at("}", "{") or self._at_pattern_keyword() or self.peek() is None:
                return

    def _constant_ahead(self) -> bool:
        """Whether the next graph node is an IRI or a literal (a blank node, ``[...]`` and a
        collection stand for variables)."""
        tok, after = self.peek(), self.peek(1)
        if tok is None:
            return False
        return (tok.kind in ("iri", "pname", "string", "number")
                or tok.word in ("TRUE", "FALSE")
                or (tok.text == "(" and after is not None and after.text == ")")
                or (tok.text in ("+", "-") and after is not None and after.kind == "number"))

    def property_list(self, group: Group, subject_vars: set[str],
                      subject_fixed: bool = False) -> None:
        while True:
            triple = Triple(set(subject_vars), set(), False)
            tok = self.peek()
            zero_steps = False
            if tok is not None and tok.kind == "var":
                triple.vars.add(self.next().var)
                triple.any_predicate = True
            else:
                zero_steps = self.path(triple)
            while True:
                object_fixed = self._constant_ahead()
                object_vars, object_triples = self.graph_node()
                # an end that is $this (pre-bound) or a constant term, not a variable bound
                # by the graph's own statements
                fixed_end = (subject_fixed or object_fixed or THIS in subject_vars
                             or THIS in object_vars)
                group.elements.append(Triple(triple.vars | object_vars, set(triple.predicates),
                                             triple.any_predicate, zero_steps and fixed_end))
                group.elements.extend(object_triples)
                if not self.at(","):
                    break
                self.next()
            if not self.at(";"):
                return
            while self.at(";"):
                self.next()
            if self.at(".", "}", "]") or self._at_pattern_keyword():
                return

    def graph_node(self) -> tuple[set[str], list[Triple]]:
        """A subject or object: its variables, and the triples of ``[...]``/``(...)`` in it."""
        tok = self.next()
        if tok.kind == "var":
            return {tok.var}, []
        if tok.kind in ("iri", "pname"):
            self.iri(tok)
            return set(), []
        if tok.kind == "string":
            if self.at("^^"):
                self.next()
                self.iri(self.next())
            elif self.peek() is not None and self.peek().kind == "lang":  # type: ignore[union-attr]
                self.next()
            return set(), []
        if tok.kind in ("number", "bnode") or tok.word in ("TRUE", "FALSE"):
            return set(), []
        if tok.text in ("+", "-") and self.peek() is not None and self.peek().kind == "number":  # type: ignore[union-attr]
            self.next()
            return set(), []
        if tok.text == "[":
            inner = Group(tok.end)
            if not self.at("]"):
                self.property_list(inner, set())
            self.expect("]")
            return set(), [e for e in inner.elements if isinstance(e, Triple)]
        if tok.text == "(":
            found_vars: set[str] = set()
            found: list[Triple] = []
            while not self.at(")"):
                v, t = self.graph_node()
                found_vars |= v
                found.extend(t)
            self.next()
            # a non-empty collection stands for rdf:first/rdf:rest triples over its members
            if self.tokens[self.i - 2].text != "(":
                rdf = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
                found.append(Triple(found_vars, {rdf + "first", rdf + "rest"}, False))
            return set(), found
        raise SparqlSyntaxError(f"unexpected {tok.text!r} at offset {tok.start}")

    def path(self, triple: Triple) -> bool:
        """A property path (alternatives, sequences, inverse, modifiers, negated sets), and
        whether it may take zero steps."""
        zero = self.path_sequence(triple)
        while self.at("|"):
            self.next()
            zero = self.path_sequence(triple) or zero
        return zero

    def path_sequence(self, triple: Triple) -> bool:
        zero = self.path_element(triple)
        while self.at("/"):
            self.next()
            zero = self.path_element(triple) and zero
        return zero

    def path_element(self, triple: Triple) -> bool:
        zero = False
        if self.at("^"):
            self.next()
        tok = self.next()
        if tok.text == "(":
            zero = self.path(triple)
            self.expect(")")
        elif tok.text == "!":
            triple.any_predicate = True
            if self.at("("):
                self.next()
                while not self.at(")"):
                    self.next()
                self.next()
            else:
                if self.at("^"):
                    self.next()
                self.next()
        else:
            triple.predicates.add(self.iri(tok))
        tok2 = self.peek()
        if tok2 is not None and tok2.text in ("*", "+", "?") and tok2.kind == "punct":
            self.next()
            zero = zero or tok2.text != "+"
        return zero

    # expressions
    def _starts_call(self) -> bool:
        tok, after = self.peek(), self.peek(1)
        if tok is None:
            return False
        if tok.word in ("EXISTS", "NOT"):
            return True
        return tok.kind in ("name", "iri", "pname") and after is not None and after.text == "("

    def _at_pattern_keyword(self) -> bool:
        tok = self.peek()
        return tok is not None and tok.word in _PATTERN_KEYWORDS

    def constraint(self) -> Expression:
        """``FILTER``/``HAVING`` argument: ``( expr )``, a built-in call or a function call."""
        if self.at("("):
            return self.bracketted()
        if self._starts_call():
            return self.call()
        tok = self.next()
        raise SparqlSyntaxError(f"expected a constraint at offset {tok.start}, found {tok.text!r}")

    def bracketted(self) -> Expression:
        self.expect("(")
        expression = self.expression_until((")",))
        self.expect(")")
        return expression

    def call(self) -> Expression:
        """``NAME(...)``, ``iri(...)``, ``EXISTS {...}`` or ``NOT EXISTS {...}``."""
        expression = Expression(set(), [])
        tok = self.next()
        if tok.word == "NOT":
            tok = self.expect("EXISTS")
        if tok.word == "EXISTS":
            expression.exists.append(self.group())
            return expression
        if tok.word in _AGGREGATES:
            expression.aggregate = True
        self.expect("(")
        inner = self.expression_until((")",))
        self.expect(")")
        expression.vars |= inner.vars
        expression.exists.extend(inner.exists)
        expression.aggregate = expression.aggregate or inner.aggregate
        return expression

    def expression_until(self, stops: tuple[str, ...]) -> Expression:
        """Tokens up to (not including) one of ``stops`` at nesting depth 0."""
        expression = Expression(set(), [])
        depth = 0
        while True:
            tok = self.peek()
            if tok is None:
                raise SparqlSyntaxError("unexpected end inside an expression")
            if depth == 0 and (tok.text in stops or tok.word in stops):
                return expression
            if tok.word == "EXISTS":
                self.next()
                expression.exists.append(self.group())
                continue
            self.next()
            if tok.kind == "var":
                expression.vars.add(tok.var)
            elif tok.kind == "pname":
                self.iri(tok)  # an undeclared prefix is an error here too
            elif tok.word in _AGGREGATES and self.at("("):
                expression.aggregate = True
            elif tok.text == "(":
                depth += 1
            elif tok.text == ")":
                depth -= 1
                if depth < 0:
                    raise SparqlSyntaxError(f"unbalanced ')' at offset {tok.start}")
            elif tok.text in ("{", "}"):
                raise SparqlSyntaxError(
                    f"unexpected {tok.text!r} in an expression at offset {tok.start}")


def parse(text: str, prefixes: dict[str, str] | None = None) -> Query:
    """The structure of SELECT query ``text`` (``prefixes``: declared before the text)."""
    return _Parser(text, prefixes or {}).query()


# -- analysis ------------------------------------------------------------------------------


def _groups_of(element: Element) -> Iterator[Group]:
    if isinstance(element, Union):
        yield from element.branches
    elif isinstance(element, (Optional, Minus, GraphPattern, Service)):
        yield element.group
    elif isinstance(element, SubSelect):
        yield element.select.where
        for e in element.select.expressions:
            yield from e.exists
    elif isinstance(element, Expression):
        yield from element.exists
    elif isinstance(element, Bind):
        yield from element.expression.exists


def _element_vars(element: Element) -> set[str]:
    if isinstance(element, Triple):
        return element.vars
    if isinstance(element, Expression):
        return element.vars
    if isinstance(element, Bind):
        return element.expression.vars | {element.target}
    if isinstance(element, GraphPattern):
        return element.name_vars
    if isinstance(element, Values):
        return element.vars
    if isinstance(element, SubSelect):
        s = element.select
        return set(s.projected) | set(s.group_by_vars) | {v for e in s.expressions for v in e.vars}
    return set()


def mentions(group: Group, var: str = THIS) -> bool:
    """Whether ``var`` occurs anywhere in ``group`` (nested groups and subqueries included)."""
    for element in [*group.elements, *group.filters]:
        if var in _element_vars(element):
            return True
        if any(mentions(g, var) for g in _groups_of(element)):
            return True
    return False


def _select_ok(select: Select, var: str, *, top: bool) -> bool:
    """The (sub)query conditions: projects ``var`` and groups by it when it groups, no LIMIT."""
    if select.limited:
        return False
    if not top and not select.star and var not in select.projected:
        return False
    if select.star and select.grouped:
        return False
    if select.grouped and (var not in select.group_by_vars or select.group_by_other):
        return False
    return True


def _closed(group: Group, var: str) -> bool:
    """Whether ``group`` binds ``var`` before any expression of it reads ``var`` (recursively),
    so that evaluating it with ``var`` free and keeping the solutions with ``var = f`` is the
    same as evaluating it with ``var`` pre-bound to ``f``."""
    bound = False
    for element in group.elements:
        if isinstance(element, Triple):
            bound = bound or var in element.vars
        elif isinstance(element, Union):
            if any(mentions(b, var) for b in element.branches):
                # every branch must bind it: a branch without it joins with any $this
                if not all(mentions(b, var) and _closed(b, var) for b in element.branches):
                    return False
                bound = True
        elif isinstance(element, GraphPattern):
            if var in element.name_vars:
                bound = True
            if mentions(element.group, var):
                if not _closed(element.group, var):
                    return False
                bound = True
        elif isinstance(element, Optional):
            inner = Group(element.group.body_at, element.group.elements, [])
            own_filters_read = any(var in f.vars or f.exists for f in element.group.filters)
            if mentions(element.group, var) and not bound:
                return False
            if mentions(inner, var) and not _closed(inner, var):
                return False
            if own_filters_read and not bound:
                return False
            for f in element.group.filters:
                for g in f.exists:
                    if mentions(g, var) and not bound:
                        return False
        elif isinstance(element, Bind):
            if element.target == var:
                return False
            reads = var in element.expression.vars or any(
                mentions(g, var) for g in element.expression.exists)
            if reads and not bound:
                return False
        elif isinstance(element, SubSelect):
            if mentions(element.select.where, var) or var in _element_vars(element):
                if not _select_ok(element.select, var, top=False):
                    return False
                if not mentions(element.select.where, var):
                    return False  # projects var without binding it
                if not _closed(element.select.where, var):
                    return False
                bound = True
        elif isinstance(element, (Minus, Service, Values)):
            if isinstance(element, Values) and var in element.vars:
                return False
            if not isinstance(element, Values) and mentions(element.group, var):
                return False
    if group.filters and any(
        var in f.vars or any(mentions(g, var) for g in f.exists) for f in group.filters
    ) and not bound:
        return False
    return bound or not mentions(group, var)


def _selects(group: Group) -> Iterator[Select]:
    for element in [*group.elements, *group.filters]:
        if isinstance(element, SubSelect):
            yield element.select
        for g in _groups_of(element):
            yield from _selects(g)


@dataclass(frozen=True)
class Analysis:
    """What a constraint's query needs and how it may be run (see the module docstring)."""

    free: bool  #: once with ``$this`` free, rows filtered by focus node
    injectable: bool  #: once with the focus nodes injected
    projects_this: bool  #: the query's own projection contains ``?this``
    predicates: frozenset[str] | None  #: predicates it can read (None: any)
    forbidden: str | None  #: a construct SHACL forbids in SPARQL constraints, if any


def analyse(query: Query) -> Analysis:
    select = query.select
    where = select.where
    forbidden = _forbidden(query)
    subqueries_ok = all(_select_ok(s, THIS, top=False) for s in _selects(where))
    top_ok = _select_ok(select, THIS, top=True)
    projects_this = select.star or THIS in select.projected
    injectable = forbidden is None and subqueries_ok and top_ok
    free = injectable and projects_this and mentions(where) and _closed(where, THIS)
    predicates: set[str] = set()
    any_predicate = False
    for triple in _triples(where):
        predicates |= triple.predicates
        # a path that may take zero steps from $this or a constant matches only if that
        # term is a node of the graph pyoxigraph reads: every statement of the data is
        # loaded (a literal focus node may be only the object of ex:r)
        any_predicate = any_predicate or triple.any_predicate or triple.zero_length
    return Analysis(free, injectable, projects_this,
                    None if any_predicate else frozenset(predicates), forbidden)


def _triples(group: Group) -> Iterator[Triple]:
    for element in [*group.elements, *group.filters]:
        if isinstance(element, Triple):
            yield element
        for g in _groups_of(element):
            yield from _triples(g)


def _forbidden(query: Query) -> str | None:
    """SHACL 1.0 §5.6.2's syntax rules for pre-bound variables (pyshacl refuses these too)."""
    if query.values:
        return "a VALUES clause"
    if THIS in query.select.assigned:
        return "(... AS $this) in the projection"

    def walk(group: Group) -> str | None:
        for element in [*group.elements, *group.filters]:
            if isinstance(element, Minus):
                return "a MINUS clause"
            if isinstance(element, Service):
                return "a federated query (SERVICE)"
            if isinstance(element, Values):
                return "a VALUES clause"
            if isinstance(element, Bind) and element.target == THIS:
                return "BIND ... AS $this"
            if isinstance(element, SubSelect):
                s = element.select
                if THIS in s.assigned:
                    return "(... AS $this) in a subquery"
                if s.star:
                    return "SELECT * in a subquery (it must project $this)"
                if THIS not in s.projected:
                    return "a subquery that does not project $this"
            for g in _groups_of(element):
                found = walk(g)
                if found:
                    return found
        return None

    for e in query.select.expressions:
        for g in e.exists:
            found = walk(g)
            if found:
                return found
    return walk(query.select.where)


def inject_focus(query: Query) -> str:
    """The query text with the focus pattern at the start of every group mentioning ``$this``,
    and ``?this`` added to the projection if the query does not project it."""
    inserts: list[tuple[int, str]] = []

    def walk(group: Group, top: bool = False) -> None:
        if group.subselect is None and (top or mentions(group)):
            inserts.append((group.body_at, " " + FOCUS_PATTERN))
        for element in [*group.elements, *group.filters]:
            for g in _groups_of(element):
                walk(g)

    walk(query.select.where, top=True)
    for e in query.select.expressions:
        for g in e.exists:
            walk(g)
    select = query.select
    if not select.star and THIS not in select.projected:
        inserts.append((select.projection_at, " ?this"))
    text = query.text
    for at, piece in sorted(inserts, reverse=True):
        text = text[:at] + piece + text[at:]
    return text
