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

    ``exit_code`` is the CLI exit status documented in the README.
    """

    exit_code = 2


class SceneError(AffordnavError):
    """A file is unreadable, not a scene, or malformed beyond validation (exit code 2)."""

    exit_code = 2

    def __init__(self, source: str, reason: str) -> None:
        self.source = one_line(source)
        self.reason = one_line(reason)
        super().__init__(f"{self.source}: {self.reason}")


class ValidationFailed(AffordnavError):
    """A scene parsed but violates the SHACL shapes (exit code 1).

    ``messages`` holds one line per violation, each naming file, individual, property and reason.
    """

    exit_code = 1

    def __init__(self, source: str, messages: list[str]) -> None:
        self.source = source
        self.messages = list(messages)
        super().__init__("\n".join(self.messages) if self.messages else f"{source}: invalid scene")


class OutputError(AffordnavError):
    """An output cannot be written where asked (exit code 3)."""

    exit_code = 3

    def __init__(self, target: str, reason: str) -> None:
        self.target = target
        self.reason = reason
        super().__init__(f"{target}: {reason}")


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


class TBoxError(KnowledgeError):
    """A defect of the TBox (a missing cost rule, two default profiles, a bad SWRL rule...)."""


class ShapesError(KnowledgeError):
    """A defect of the SHACL shapes file (unreadable, or a constraint affordnav cannot run)."""


class UsageError(AffordnavError):
    """A command-line option has a value the command cannot use (exit code 2)."""

    exit_code = 2

    def __init__(self, option: str, reason: str) -> None:
        self.option = option
        self.reason = reason
        super().__init__(f"{option}: {reason}")
