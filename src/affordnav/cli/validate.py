"""``affordnav validate SCENE...``: check scenes against the SHACL shapes."""

from __future__ import annotations

import argparse
import sys

from affordnav.errors import AffordnavError, ValidationFailed
from affordnav.validation import load


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="check scene files (.owl or .json) against the SHACL shapes",
        description="Exit 0 if every scene is valid, 1 if any violates the shapes "
        "(one line per violation), 2 if any is unreadable or not a scene.",
    )
    p.add_argument("scenes", nargs="+", metavar="SCENE")
    p.add_argument("-q", "--quiet", action="store_true", help="print only problems")
    p.add_argument("--engine", choices=("native", "pyshacl", "shacl"), default="native",
                   help="native: the generic engine, which evaluates every constraint of the "
                   "shapes file (default); pyshacl (or shacl): the reference, same lines, "
                   "slower and quadratic on some layouts (docs/shapes.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    status = 0
    for path in args.scenes:
        try:
            load.load(path, validate=True, engine=args.engine)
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
