"""How commands hand their result to the user: stdout, or a file written atomically."""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

from affordnav.outputs.atomic import atomic_write_text


def json_number(x: float) -> float | None:
    """A cost for JSON output: ``null`` stands for ∞ (no route)."""
    return None if math.isinf(x) else x


def cost_text(x: float) -> str:
    """A cost for text output, worded as everywhere in the CLI: ``no route`` stands for ∞."""
    return "no route" if math.isinf(x) else f"{x:g}"


def emit(text: str, output: str | None, inputs: Iterable[str | Path] = ()) -> None:
    """Print ``text``, or write it atomically to ``output`` (refused if it is an input)."""
    if output:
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
) -> int:
    """Hand an explanation to the user in ``args.format``: the RDF/XML write-back beside the
    input (or ``-o``), or JSON / text on stdout (or ``-o``)."""
    scene = Path(args.scene)
    if args.format == "owl":
        written = write_owl(Path(args.output) if args.output else None, scene)
        print(f"{args.scene} -> {written}")
        return 0
    if args.format == "json":
        text = json.dumps(to_json(result, scene.name), indent=2, ensure_ascii=False)
    else:
        text = to_text(result)
    emit(text + "\n", args.output, inputs=[args.scene])
    return 0
