"""Edited copies of the bundled TBox and shapes, for tests that change the knowledge base.

A knowledge engineer edits ``ontology/affordnav.owl`` (in Protégé or by hand); these helpers
do the same to a copy in a temporary directory, by exact text replacement (every ``old`` must
occur, so a test cannot silently edit nothing) or by inserting RDF/XML before the closing
``</rdf:RDF>``, and load the result as a knowledge base.
"""

from __future__ import annotations

from pathlib import Path

from affordnav.knowledge.base import KnowledgeBase, load
from affordnav.resources import shapes_path, tbox_path


def edited_text(text: str, replacements: list[tuple[str, str]], insert: str = "") -> str:
    for old, new in replacements:
        assert old in text, f"the edit does not apply: {old[:80]!r}"
        text = text.replace(old, new)
    if insert:
        closing = text.rindex("</rdf:RDF>")
        text = text[:closing] + insert + "\n" + text[closing:]
    return text


def edited_tbox(
    folder: Path, replacements: list[tuple[str, str]] = (), insert: str = ""  # type: ignore[assignment]
) -> Path:
    """A copy of the bundled TBox in ``folder`` with the edits applied; its path."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "affordnav.owl"
    path.write_text(edited_text(tbox_path().read_text(encoding="utf-8"), list(replacements),
                                insert), encoding="utf-8")
    return path


def edited_shapes(folder: Path, append: str) -> Path:
    """A copy of the bundled shapes with Turtle ``append``-ed; its path."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "scene.shapes.ttl"
    path.write_text(shapes_path().read_text(encoding="utf-8") + "\n" + append, encoding="utf-8")
    return path


def edited_kb(folder: Path, replacements: list[tuple[str, str]] = (),  # type: ignore[assignment]
              insert: str = "", shapes: Path | None = None) -> KnowledgeBase:
    """The knowledge base of an edited TBox copy (and optionally other shapes)."""
    return load(edited_tbox(folder, replacements, insert), shapes)
