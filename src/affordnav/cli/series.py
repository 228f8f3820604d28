"""``affordnav explain --series DIR``: explain a folder of timesteps, say what changed and why."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

from affordnav.cli.output import emit
from affordnav.errors import SceneError, UsageError

_STEP = re.compile(r"scene_t(\d+)\.(owl|json)$")


def series_files(directory: Path) -> list[Path]:
    """``scene_t*.owl`` / ``scene_t*.json`` in timestep order; ``.owl`` wins over ``.json``."""
    if not directory.is_dir():
        raise SceneError(str(directory), "not a directory")
    chosen: dict[int, Path] = {}
    for path in directory.iterdir():
        m = _STEP.match(path.name)
        if m is None:
            continue
        t = int(m.group(1))
        if t not in chosen or (m.group(2) == "owl" and chosen[t].suffix != ".owl"):
            chosen[t] = path
    if not chosen:
        raise SceneError(str(directory), "no scene_t*.owl or scene_t*.json files")
    return [chosen[t] for t in sorted(chosen)]


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge
    from affordnav.cli.formats import to_json
    from affordnav.explanation.stream import explain_series
    from affordnav.scene import io

    kb = knowledge(args)
    directory = Path(args.series)
    files = series_files(directory)
    scenes = ((p.name, io.read(p, kb)) for p in files)
    steps = explain_series(
        scenes, top_k=args.top, profile=args.profile, connectivity=args.connectivity,
        lam=args.lam, ranking=args.ranking, beta=args.beta, base_dir=directory, kb=kb,
    )
    if args.format == "json":
        out: list[dict[str, Any]] = []
        for step in steps:
            entry = to_json(step.explanation, step.source)
            entry.update(changed=step.changed, events=list(step.events), report=step.report)
            out.append(entry)
        text = json.dumps(out, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    elif args.format == "text":
        lines = [("* " if s.changed else "  ") + s.report for s in steps]
        text = "\n".join(lines) + "\n(* = the explanation changed)\n"
    else:
        raise UsageError("--format", "--series writes text or json")
    emit(text, args.output, inputs=[args.series])
    return 0
