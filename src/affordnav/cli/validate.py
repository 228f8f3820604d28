"""``affordnav validate SCENE...``: check scenes against the SHACL shapes."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from affordnav.cli import COMMANDS
from affordnav.errors import AffordnavError, ValidationFailed
from affordnav.validation import load

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help=COMMANDS["validate"],
        description="Exit 0 if every scene is valid, 1 if any violates the shapes "
        "(one line per violation), 2 if any is unreadable or not a scene.",
    )
    p.add_argument("scenes", nargs="*", metavar="SCENE",
                   help="scene files; with none, the knowledge base itself is checked (the "
                   "TBox of --tbox, or the bundled one, against ontology/checks/*.rq)")
    p.add_argument("-q", "--quiet", action="store_true", help="print only problems")
    p.add_argument("--engine", choices=("native", "pyshacl", "shacl"), default="native",
                   help="native: the generic engine, which evaluates every constraint of the "
                   "shapes file (default); pyshacl (or shacl): the reference, same lines, "
                   "slower and quadratic on some layouts (docs/shapes.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge

    kb = knowledge(args)  # a defect of the TBox or the shapes is one line, exit 2
    if not args.scenes:
        return _check_knowledge(kb, args.quiet)
    status = 0
    for path in args.scenes:
        try:
            load.load(path, validate=True, engine=args.engine, kb=kb)
        except ValidationFailed as exc:
            for line in exc.messages:
                print(line, file=sys.stderr)
            status = max(status, exc.exit_code)
        except AffordnavError as exc:
            print(f"affordnav: {exc}", file=sys.stderr)
            status = max(status, exc.exit_code)
        else:
            if not args.quiet:
                print(f"{path}: valid")
    return status


def _check_knowledge(kb: KnowledgeBase, quiet: bool) -> int:
    """``validate`` without scenes: the knowledge base against its quality checks."""
    from affordnav.knowledge.checks import tbox_violations

    problems = tbox_violations(kb)
    for line in problems:
        print(line, file=sys.stderr)
    if problems:
        return ValidationFailed.exit_code
    if not quiet:
        v = kb.vocabulary
        print(f"{kb.source}: valid knowledge base ({len(v.types)} object types, "
              f"{len(v.affordances)} affordances, {len(v.profiles)} cost profiles, "
              f"{len(kb.rules.rules)} SWRL rules)")
    return 0
