"""The ``affordnav`` command line: a thin shell over the public API.

Each command lives in its own module exposing ``register(subparsers)``, which adds a parser
whose ``func(args) -> int`` runs the command. Exit codes (documented in the README and
docs/errors.md): 0 success, 1 invalid scene (SHACL violations), 2 unreadable input or usage
error, 3 output cannot be written, 4 reasoner failure, 5 a query exceeded its time limit,
6 a query exceeded its result-size or memory limit, 70 internal error (a bug; one line,
AFFORDNAV_DEBUG=1 shows the traceback), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import signal
import sys
import threading
import warnings
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

from affordnav.errors import AffordnavError, ArgumentError, UsageError
from affordnav.inputs.ledger import command_ledger

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase

#: every command: its module ``affordnav.cli.<name>`` and its one-line help. A command's
#: module (and what it imports) loads only when that command runs, so ``affordnav --help``
#: and ``--version`` start fast.
COMMANDS: dict[str, str] = {
    "validate": "check scene files (.owl or .json) against the SHACL shapes",
    "info": "print a table of a scene's objects, affordance states and relations",
    "convert": "convert a scene between .json and .owl",
    "explain": "explain a scene: the baseline route and the top affordance changes",
    "query": "run a read-only SPARQL query on a scene (bundled name or .rq file)",
    "store": "keep explained timesteps in an on-disk Oxigraph store; query or serve it",
    "render": "explain a scene and draw map, objects, robot, paths and sentence (PNG, SVG, PDF "
              "or JPEG)",
    "bench": "reproduce the paper's benchmark and report our extra metrics",
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; with ``command`` only that command's module is imported (the others are
    listed by name and help), with None every command's full parser is built."""
    parser = argparse.ArgumentParser(
        prog="affordnav",
        description="Explain why a robot cannot follow its route, and which change would help.",
    )
    parser.add_argument("--version", action=_Version)
    add_knowledge_options(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, text in COMMANDS.items():
        if command is None or name == command:
            importlib.import_module(f"affordnav.cli.{name}").register(sub)
        else:
            sub.add_parser(name, help=text)
    return parser


class _Version(argparse.Action):
    """``--version``: argparse's own action, but the version is read only when asked for
    (``affordnav.__version__`` loads the package metadata on first use)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS,
                 default: str = argparse.SUPPRESS,
                 help: str = "show program's version number and exit") -> None:
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        import affordnav

        print(f"affordnav {affordnav.__version__}")
        parser.exit()


def add_knowledge_options(parser: argparse.ArgumentParser) -> None:
    """``--tbox`` and ``--shapes``: the knowledge base every command takes its domain from."""
    parser.add_argument("--tbox", metavar="FILE", default=None,
                        help="the TBox (RDF/XML) to use instead of the bundled one, e.g. a copy "
                        "edited in Protégé")
    parser.add_argument("--shapes", metavar="FILE", default=None,
                        help="the SHACL shapes (Turtle) to use instead of the bundled ones")


def knowledge(args: argparse.Namespace) -> KnowledgeBase:
    """The knowledge base the command line asked for (the bundled one by default)."""
    from affordnav.knowledge.base import load

    return load(getattr(args, "tbox", None), getattr(args, "shapes", None))


def _command_of(argv: Sequence[str]) -> str | None:
    """The command named in ``argv`` (the first word that is one), skipping global options."""
    skip = False
    for word in argv:
        if skip:
            skip = False
            continue
        if word in ("--tbox", "--shapes"):
            skip = True
            continue
        if word.startswith("-"):
            continue
        return word if word in COMMANDS else None
    return None


#: libraries that log warnings (rdflib: "does not look like a valid URI", tracebacks of
#: literals it cannot convert); the CLI reports problems as one line, so their records are
#: dropped unless the caller configured logging itself
_QUIET_LOGGERS = ("rdflib", "pyshacl", "owlready2")


def _silence_library_logging() -> None:
    """Keep library log records, warnings and tracebacks off stderr: errors are one line each.

    Python prints records of a logger without handlers through ``logging.lastResort``; a
    ``NullHandler`` stops that without touching a logging set-up the caller made.
    """
    if not sys.warnoptions:  # rdflib warns of ill-typed literals; the shapes report them
        warnings.filterwarnings("ignore", category=UserWarning, module=r"rdflib(\.|$)")
    if logging.getLogger().handlers:
        return
    for name in _QUIET_LOGGERS:
        logger = logging.getLogger(name)
        if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
            logger.addHandler(logging.NullHandler())


INTERNAL_ERROR = 70
INTERRUPTED = 130
TERMINATED = 143


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is (so worker processes, query processes and
    temporary files are cleaned up as for Ctrl-C); the command exits 143."""


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While a command runs, SIGTERM raises :class:`Terminated` (if we own the handler)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGTERM)
    if previous not in (signal.SIG_DFL, None):
        yield  # the embedding program handles SIGTERM itself
        return

    def terminate(_signum: int, _frame: object) -> None:
        raise Terminated

    signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


#: the path options whose empty value would otherwise read as "not given" or as ``.``
_PATH_OPTIONS = {"output": ("-o", "a file"), "out": ("--out", "a directory"),
                 "tbox": ("--tbox", "an ontology file"), "shapes": ("--shapes", "a shapes file")}


def _refuse_empty_paths(args: object) -> None:
    """An empty path (``-o ''``) is a usage error naming the option: taken as given it named
    the current directory, and tested for truth it silently meant the default."""
    for attribute, (option, what) in _PATH_OPTIONS.items():
        if getattr(args, attribute, None) == "":
            if attribute == "output" and getattr(args, "command", None) == "convert":
                option = "OUTPUT"
            raise UsageError(option, f"is an empty path; name {what}")


#: API parameters the commands fill straight from an option without checking its value
#: themselves: the API's ArgumentError naming one is reported as a usage error of the option
#: (``--profile: unknown cost profile 'papr' ...``, not ``profile: ...``)
OPTION_OF = {"profile": "--profile", "port": "--port", "timeout_s": "--timeout",
             "bindings": "--bind-iri"}


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; return its exit code (every error is one line on stderr).

    Every file the command reads is entered in its input ledger, and no output of the
    command may replace one (``affordnav.inputs.ledger``).
    """
    _silence_library_logging()
    try:
        words = list(sys.argv[1:] if argv is None else argv)
        parser = build_parser(_command_of(words) or "")
        args = parser.parse_args(words)
        _refuse_empty_paths(args)
        with _sigterm_raises(), command_ledger():
            return int(args.func(args))
    except AffordnavError as exc:
        if isinstance(exc, ArgumentError) and exc.option in OPTION_OF:
            exc = UsageError(OPTION_OF[exc.option], exc.reason)  # the option that gave it
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"affordnav: {line}", file=sys.stderr)
        return exc.exit_code
    except Terminated:
        print("affordnav: terminated", file=sys.stderr)
        return TERMINATED
    except KeyboardInterrupt:
        print("affordnav: interrupted", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        return 0
    except Exception as exc:  # a bug, not bad input: one line unless debugging is asked for
        if os.environ.get("AFFORDNAV_DEBUG"):
            raise
        print(f"affordnav: internal error ({type(exc).__name__}: {exc}); please report it; "
              "set AFFORDNAV_DEBUG=1 to see the traceback", file=sys.stderr)
        return INTERNAL_ERROR
