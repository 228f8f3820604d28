"""Typed errors. Library code raises these; only the CLI turns them into messages and exit codes."""

from __future__ import annotations

import re

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def one_line(text: str) -> str:
    """``text`` with line breaks and other control characters escaped, so that a message
    quoting input (a literal with a newline, say) stays one line."""
    return _CONTROL.sub(lambda m: {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(
        m.group(0), f"\\x{ord(m.group(0)):02x}"), text)


class AffordnavError(Exception):
    """Base of every error affordnav raises on purpose.

    ``exit_code`` is the CLI exit status documented in the README. Every subclass pickles
    (a worker process or a query process hands its error back to the command).
    """

    exit_code = 2


class SceneError(AffordnavError):
    """A file is unreadable, not a scene, or malformed beyond validation (exit code 2)."""

    exit_code = 2

    def __init__(self, source: str, reason: str) -> None:
        self.source = one_line(source)
        self.reason = one_line(reason)
        super().__init__(f"{self.source}: {self.reason}")

    def __reduce__(self) -> tuple[type[SceneError], tuple[str, str]]:
        return (type(self), (self.source, self.reason))


class InvalidScene(SceneError, ValueError):
    """An in-memory scene holds content no scene file may hold (an empty id, text XML cannot
    carry, ...): the same content read from a file is a SceneError, so this is one too (exit
    code 2). It is also a ``ValueError``, for callers that caught that before."""


class ValidationFailed(AffordnavError):
    """A scene parsed but violates the SHACL shapes (exit code 1).

    ``messages`` holds one line per violation, each naming file, individual, property and reason.
    """

    exit_code = 1

    def __init__(self, source: str, messages: list[str]) -> None:
        self.source = source
        self.messages = list(messages)
        super().__init__("\n".join(self.messages) if self.messages else f"{source}: invalid scene")

    def __reduce__(self) -> tuple[type[ValidationFailed], tuple[str, list[str]]]:
        return (type(self), (self.source, self.messages))


class OutputError(AffordnavError):
    """An output cannot be written where asked (exit code 3)."""

    exit_code = 3

    def __init__(self, target: str, reason: str) -> None:
        self.target = one_line(target)
        self.reason = one_line(reason)
        super().__init__(f"{self.target}: {self.reason}")

    def __reduce__(self) -> tuple[type[OutputError], tuple[str, str]]:
        return (type(self), (self.target, self.reason))


class ReasonerError(AffordnavError):
    """An OWL reasoner (HermiT, Pellet) could not run or found the ontology inconsistent (4)."""

    exit_code = 4


class KnowledgeError(AffordnavError):
    """The TBox or the shapes file lacks or contradicts data affordnav needs (exit code 2).

    The message names the file, the term and the reason, e.g. a bad edit made in Protégé.
    """

    exit_code = 2

    def __init__(self, source: str, term: str, reason: str) -> None:
        self.source = one_line(source)
        self.term = one_line(term)
        self.reason = one_line(reason)
        super().__init__(f"{self.source}: {self.term}: {self.reason}")

    def __reduce__(self) -> tuple[type[KnowledgeError], tuple[str, str, str]]:
        return (type(self), (self.source, self.term, self.reason))


class TBoxError(KnowledgeError):
    """A defect of the TBox (a missing cost rule, two default profiles, a bad SWRL rule...)."""


class ShapesError(KnowledgeError):
    """A defect of the SHACL shapes file (unreadable, or a constraint affordnav cannot run)."""


class UsageError(AffordnavError):
    """A command-line option has a value the command cannot use (exit code 2); ``option``
    names it."""

    exit_code = 2

    def __init__(self, option: str, reason: str) -> None:
        self.option = option
        self.reason = one_line(reason)
        super().__init__(f"{option}: {self.reason}")

    def __reduce__(self) -> tuple[type[UsageError], tuple[str, str]]:
        return (type(self), (self.option, self.reason))


class ArgumentError(UsageError, ValueError):
    """An argument of a Python API call has a value the call cannot use (exit code 2).

    ``option`` names the parameter as the caller wrote it (``max_changes: must be at least 1,
    got 0``), never a command-line option. It is also a ``ValueError``, which the API raised
    for such values before.
    """


class UnknownName(ArgumentError, KeyError):
    """An argument names something that is not there: an object id the scene lacks, a cost
    profile the TBox lacks (exit code 2). Also a ``KeyError``, which these lookups raised
    before, but printed without KeyError's quotes."""

    __str__ = Exception.__str__


class QueryError(SceneError):
    """A SPARQL query cannot be run on this data: refused, malformed, or failed while it was
    evaluated (an invalid regular expression in REGEX or REPLACE) (exit code 2).
    ``source`` names the query."""

    exit_code = 2


class QueryTimeout(QueryError):
    """A query ran longer than its time limit and was stopped (exit code 5)."""

    exit_code = 5


class QueryTooLarge(QueryError):
    """A query's answer exceeded its size limit (rows, characters) or its evaluation the
    memory a query may use, and it was stopped (exit code 6)."""

    exit_code = 6
