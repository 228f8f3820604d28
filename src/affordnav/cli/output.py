"""How commands hand their result to the user: stdout, or a file written atomically.

``-o -`` is standard output. A file's suffix and the format must agree: ``--format`` defaults
to what the suffix names (``.json`` → json, ``.owl``/``.rdf``/``.xml`` → owl, else text), and
a format the suffix contradicts (``--format owl -o x.json``, or any format into ``x.png``) is
a usage error, so no file ever holds something other than its name says.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from affordnav.errors import UsageError
from affordnav.writing.atomic import atomic_write_text, check_target

STDOUT = "-"
#: what a suffix says a file holds, for the suffixes a user may plausibly give ``-o``
SUFFIX_FORMATS = {
    ".json": "json", ".owl": "owl", ".rdf": "owl", ".xml": "owl", ".txt": "text",
    ".text": "text", ".md": "text", ".log": "text",
}
#: suffixes of files no explanation format is: pictures, maps, queries, other RDF syntaxes
FOREIGN_SUFFIXES = {
    ".png": "a PNG image", ".svg": "an SVG picture", ".pdf": "a PDF document",
    ".jpg": "a JPEG image", ".jpeg": "a JPEG image", ".pgm": "a PGM image",
    ".yaml": "a YAML file", ".yml": "a YAML file", ".csv": "a CSV table",
    ".ttl": "a Turtle file", ".nt": "an N-Triples file", ".rq": "a SPARQL query",
}


def json_number(x: float) -> float | None:
    """A cost for JSON output: ``null`` stands for ∞ (no route)."""
    return None if math.isinf(x) else x


def cost_text(x: float) -> str:
    """A cost for text output, worded as everywhere in the CLI: ``no route`` stands for ∞."""
    return "no route" if math.isinf(x) else f"{x:g}"


def check_output(args: argparse.Namespace, formats: Sequence[str] = ("text", "json", "owl"),
                 default: str = "text") -> None:
    """Settle ``args.format`` against ``args.output``'s suffix and refuse a bad ``-o`` now,
    before the work (a UsageError for a format the suffix contradicts, exit 2; an
    OutputError for a target that cannot be written, exit 3)."""
    output = args.output
    chosen = args.format
    if output is None or output == STDOUT:
        args.format = chosen or default
        return
    suffix = Path(output).suffix.lower()
    if suffix in FOREIGN_SUFFIXES:
        raise UsageError("-o", f"{output!r} names {FOREIGN_SUFFIXES[suffix]}; this command "
                               f"writes {_choices(formats)}")
    implied = SUFFIX_FORMATS.get(suffix)
    if chosen is None:
        chosen = implied if implied is not None and implied in formats else default
    elif implied is not None and implied != chosen:
        raise UsageError("--format", f"{chosen} does not match -o {output!r}, which names "
                                     f"{implied} (name the file {_suffix_of(chosen)} or drop "
                                     "--format)")
    args.format = chosen
    inputs = [args.scene] if getattr(args, "scene", None) else []
    check_target(Path(output), inputs=inputs)


def _choices(formats: Iterable[str]) -> str:
    return " or ".join(f"{f} ({_suffix_of(f)})" for f in formats)


def _suffix_of(fmt: str) -> str:
    return {"json": ".json", "owl": ".owl", "text": ".txt"}.get(fmt, fmt)


def emit(text: str, output: str | None, inputs: Iterable[str | Path] = ()) -> None:
    """Print ``text``, or write it atomically to ``output`` (refused if it is an input)."""
    if output and output != STDOUT:
        atomic_write_text(Path(output), text, inputs=[str(p) for p in inputs])
    else:
        print(text, end="")


R = TypeVar("R")


def report(
    args: argparse.Namespace,
    result: R,
    to_json: Callable[[R, str], dict[str, Any]],
    to_text: Callable[[R], str],
    write_owl: Callable[[Path | None, Path], Path],
    owl_bytes: Callable[[], bytes],
) -> int:
    """Hand an explanation to the user in ``args.format``: the RDF/XML write-back beside the
    input (or ``-o``; ``-o -`` prints it), or JSON / text on stdout (or ``-o``)."""
    scene = Path(args.scene)
    if args.format == "owl":
        if args.output == STDOUT:
            sys.stdout.buffer.write(owl_bytes())
            sys.stdout.flush()
            return 0
        written = write_owl(Path(args.output) if args.output else None, scene)
        print(f"{args.scene} -> {written}")
        return 0
    if args.format == "json":
        text = json.dumps(to_json(result, scene.name), indent=2, ensure_ascii=False,
                          allow_nan=False)
    else:
        text = to_text(result)
    emit(text + "\n", args.output, inputs=[args.scene])
    return 0
