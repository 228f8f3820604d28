"""``affordnav explain --series DIR``: explain a folder of timesteps, say what changed and why."""

from __future__ import annotations

import argparse
import json
import re
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from affordnav.cli.output import emit
from affordnav.errors import SceneError, UsageError
from affordnav.scene.model import Scene

if TYPE_CHECKING:
    from affordnav.explanation.result import Explanation
    from affordnav.explanation.stream import SeriesStep
    from affordnav.knowledge.base import KnowledgeBase

_STEP = re.compile(r"scene_t(\d+)\.(owl|json)$")


def step_of(path: Path) -> int:
    """The timestep a series file's name gives (``scene_t007.owl`` → 7)."""
    m = _STEP.match(path.name)
    if m is None:
        raise ValueError(f"not a series file name: {path.name}")
    return int(m.group(1))


def series_files(directory: Path) -> list[Path]:
    """``scene_t*.owl`` / ``scene_t*.json`` in timestep order; ``.owl`` wins over ``.json``
    (the two forms of one step, as ``examples/library`` holds them). Two files of one format
    naming the same timestep (``scene_t1.owl`` and ``scene_t001.owl``) are an error: which
    one to take would depend on the order the directory lists them in."""
    if not directory.is_dir():
        raise SceneError(str(directory), "not a directory")
    chosen: dict[int, Path] = {}
    seen: dict[tuple[int, str], Path] = {}
    for path in sorted(directory.iterdir()):
        m = _STEP.match(path.name)
        if m is None:
            continue
        t = int(m.group(1))
        other = seen.setdefault((t, m.group(2)), path)
        if other != path:
            raise SceneError(str(directory), f"{other.name} and {path.name} are both timestep "
                             f"{t}; keep one of them")
        if t not in chosen or (m.group(2) == "owl" and chosen[t].suffix != ".owl"):
            chosen[t] = path
    if not chosen:
        raise SceneError(str(directory), "no scene_t*.owl or scene_t*.json files")
    return [chosen[t] for t in sorted(chosen)]


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge
    from affordnav.cli.formats import to_json
    from affordnav.explanation.stream import explain_series
    from affordnav.validation.load import load

    if args.uncertain:  # the stream explains the boolean states
        raise UsageError("--series", "cannot be combined with --uncertain")
    if args.reasoner != "native":
        raise UsageError("--reasoner", "--series explains with the native rules only")
    kb = knowledge(args)
    directory = Path(args.series)
    files = series_files(directory)
    read: dict[str, tuple[Path, Scene]] = {}

    def scenes() -> Iterator[tuple[str, Scene]]:
        # each file validated whole as it is read, as ``explain FILE`` validates it (exit 1
        # on a violation, the same message): the explainer's focused validation of the
        # changed individuals would be a second, weaker check of the same file
        for path in files:
            scene = load(path, kb=kb)
            named = step_of(path)
            if scene.timestep != named:  # the order is the names'; the reports, the files'
                raise SceneError(str(path), f"holds timestep {scene.timestep}, but its name "
                                 f"says {named}; a series file is named after its timestep")
            read[path.name] = (path, scene)
            yield path.name, scene

    steps = explain_series(
        scenes(), top_k=args.top, profile=args.profile, connectivity=args.connectivity,
        lam=args.lam, ranking=args.ranking, beta=args.beta, base_dir=directory, kb=kb,
        validate=False,
    )
    if args.format == "owl":
        return _write_owl(steps, files, read, args.output, kb)
    if args.format == "json":
        out: list[dict[str, Any]] = []
        for step in steps:
            entry = to_json(step.explanation, step.source, kb.vocabulary)
            entry.update(changed=step.changed, events=list(step.events), report=step.report)
            out.append(entry)
        text = json.dumps(out, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    elif args.format == "text":
        lines = [("* " if s.changed else "  ") + s.report for s in steps]
        text = "\n".join(lines) + "\n(* = the explanation changed)\n"
    emit(text, args.output, inputs=[args.series])
    return 0


def _write_owl(
    steps: Iterable[SeriesStep], files: list[Path], read: dict[str, tuple[Path, Scene]],
    output: str | None, kb: KnowledgeBase,
) -> int:
    """One ``<stem>.explained.owl`` per timestep, beside its scene or in the folder ``-o``,
    with a catalog there: all written together once every step is explained, so a step that
    fails (exit 1 or 2) leaves no explained file of the steps before it."""
    from affordnav.outputs.writeback import explained_path, explained_rdfxml
    from affordnav.writing.atomic import check_target, write_files
    from affordnav.writing.catalog import CATALOG_NAME, check_catalog_beside, merged_catalog

    folder = Path(output) if output else None
    if folder is not None and not folder.is_dir():
        raise UsageError("-o", f"{output!r} is not a directory (with --series --format owl, "
                         "-o names the folder for the explained timesteps)")

    def target_of(source: Path) -> Path:
        return explained_path(source) if folder is None else folder / explained_path(
            source).name

    for source in files:  # before any work: a bad target is refused at once
        check_target(target_of(source), inputs=files)
        check_catalog_beside(target_of(source), kb)
    planned: list[tuple[Path, Path, bytes | Callable[[], bytes]]] = []
    for step in steps:
        source, scene = read[step.source]
        planned.append((source, target_of(source), _content(scene, step.explanation, kb,
                                                            explained_rdfxml)))
    outputs: list[tuple[Path, bytes | Callable[[], bytes]]] = [(t, c) for _, t, c in planned]
    for where in dict.fromkeys(t.parent for _, t, _ in planned):
        catalog = merged_catalog(where, kb)
        if catalog is not None:
            outputs.append((where / CATALOG_NAME, catalog))
    write_files(outputs, inputs=files)
    for source, target, _ in planned:
        print(f"{source} -> {target}")
    return 0


def _content(scene: Scene, explanation: Explanation, kb: KnowledgeBase,
             rdfxml: Callable[[Scene, Explanation, KnowledgeBase], bytes]
             ) -> Callable[[], bytes]:
    """The explained ABox's bytes, built when the writer comes to them."""
    return lambda: rdfxml(scene, explanation, kb)
