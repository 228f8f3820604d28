"""An OASIS ``catalog-v001.xml`` beside every ``.owl`` affordnav writes, so Protégé opens it
offline.

Every scene and explanation imports ``https://w3id.org/affordnav/affordnav.owl``, an IRI that
is not fetched (and does not resolve on the web). Protégé and the OWL API look for a catalog
named ``catalog-v001.xml`` in the folder of the file being opened and resolve ``uri``
attributes relative to that catalog. :func:`ensure_catalog` makes that catalog map the TBox's
ontology IRI and version IRI (the names the bundled ``ontology/catalog-v001.xml`` maps to the
TBox) to the TBox affordnav uses, by a relative path (an absolute ``file:`` URI where no
relative path exists, e.g. another drive), and each module that TBox imports
(``knowledge/imports.py``) under every IRI it goes by (imported as, its ontology IRI, its
version IRI), so that the whole closure opens whichever IRI an import names.

A catalog already there is merged, never replaced: entries for other ontologies and every
comment stay; an entry for the TBox IRI that resolves to an existing file stays as it is
(whoever wrote it); only an entry affordnav wrote itself (``id="affordnav …"``) that no longer
resolves is repointed; missing names are added. A catalog that cannot be read as an OASIS
catalog is never touched: :func:`check_catalog` refuses it (OutputError) before anything is
written. The file is written atomically.
"""

from __future__ import annotations

import itertools
import os
import re
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import quote

from affordnav.errors import OutputError
from affordnav.inputs.catalog import (
    CATALOG_NAME,
    CATALOG_NS,
    MAX_CATALOG_BYTES,
    URI,
    CatalogUnreadable,
    catalog_entries,
    entries_and_bases,
    local_file,
    parse_catalog,
)

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase

_OUR_ID = "affordnav"  # ids of the entries affordnav writes start with this word
_URI = URI


@cache
def tbox_names() -> tuple[str, ...]:
    """The IRIs the bundled catalog maps to the TBox file (ontology IRI, version IRI)."""
    from affordnav.resources import catalog_path, tbox_path

    bundled = catalog_path()
    root = ET.parse(bundled).getroot()  # our own data file, not user input
    tbox = tbox_path().resolve()
    names = [
        e.get("name", "")
        for e, uri in catalog_entries(root, bundled.parent)
        if (local_file(uri) or Path("/nonexistent")).resolve() == tbox
    ]
    return tuple(n for n in dict.fromkeys(names) if n)


def _tbox_file(kb: KnowledgeBase | None) -> Path:
    """The TBox file the written files are read with: the knowledge base's, else the bundled."""
    from affordnav.resources import tbox_path

    return (kb.tbox_path if kb is not None else tbox_path()).resolve()


def _names(kb: KnowledgeBase | None) -> tuple[str, ...]:
    """The IRIs to map to the TBox: the bundled catalog's for the bundled TBox; for another TBox
    (``--tbox``) the affordnav ontology IRI the scenes import and that TBox's own version IRI."""
    from affordnav.resources import tbox_path

    if kb is None or kb.tbox_path.resolve() == tbox_path().resolve():
        return tbox_names()
    from rdflib import OWL, URIRef

    from affordnav.knowledge import vocab

    version = kb.tbox.value(URIRef(vocab.ONTOLOGY_IRI), OWL.versionIRI)
    return (vocab.ONTOLOGY_IRI, *([str(version)] if version is not None else []))


def _targets(kb: KnowledgeBase | None) -> list[tuple[str, str, Path]]:
    """(entry id, IRI, file) of every entry affordnav writes: the TBox's names, then the
    modules the TBox imports (``knowledge/imports.py``) under the IRIs it imports them by, so
    that Protégé, opening a written scene, finds them too."""
    tbox = _tbox_file(kb)
    out = [(_entry_id(i), name, tbox) for i, name in enumerate(_names(kb))]
    mapped = {name for _, name, _ in out}
    modules = [d for d in (kb.imports if kb is not None else ()) if d.names]
    for number, dep in enumerate(modules, start=1):
        # a name is mapped once: the first file that goes by it (the TBox before a module)
        names = [n for n in dep.names if n not in mapped]
        mapped.update(names)
        for k, name in enumerate(names):
            out.append((f"{_OUR_ID} TBox module {number}" + (f".{k + 1}" if k else ""), name,
                        Path(dep.path)))
    return out


def reference(target: Path, folder: Path) -> str:
    """The ``uri`` attribute that reaches ``target`` from a catalog in ``folder``."""
    target = target.resolve()
    try:
        relative = os.path.relpath(target, folder.resolve())
    except ValueError:  # no relative path (another drive on Windows)
        return target.as_uri()
    return quote(Path(relative).as_posix())


def tbox_reference(folder: Path, kb: KnowledgeBase | None = None) -> str:
    """The ``uri`` attribute that reaches the TBox from a catalog in ``folder``."""
    return reference(_tbox_file(kb), folder)


def _read(path: Path) -> ET.Element:
    """The existing catalog's root element (comments kept), or OutputError if it is not one."""
    name = str(path)
    try:
        size = path.stat().st_size
        if size > MAX_CATALOG_BYTES:
            raise OutputError(name, f"is {size} bytes, more than an XML catalog should be; "
                              "affordnav leaves it alone (remove or shorten it)")
        data = path.read_bytes()
    except OSError as exc:
        raise OutputError(name, f"cannot read the catalog ({exc.strerror or exc})") from None
    try:
        return parse_catalog(data)
    except CatalogUnreadable as exc:
        remedy = {"declaration": "; affordnav merges only plain OASIS catalogs (remove the "
                                 "declaration or the file)",
                  "xml": "; affordnav will not merge its TBox entry into it: fix or remove "
                         "the file"}.get(exc.kind, "; affordnav will not merge its TBox entry "
                                                   "into it")
        raise OutputError(name, f"{exc}{remedy}") from None


def check_catalog(folder: str | Path, kb: KnowledgeBase | None = None) -> None:
    """Refuse (OutputError) now if the catalog in ``folder`` could not be merged later: not
    an OASIS catalog, or one the writer may not replace (an input of the command, such as
    the catalog a ``--tbox`` resolved its imports through) while it lacks an entry."""
    from affordnav.writing.atomic import check_target

    path = Path(folder) / CATALOG_NAME
    if path.is_file() or path.is_symlink():
        _read(path)
    elif path.exists():
        raise OutputError(str(path), "exists and is not a file")
    if Path(folder).is_dir() and merged_catalog(Path(folder), kb) is not None:
        check_target(path)


def check_catalog_beside(target: str | Path, kb: KnowledgeBase | None = None) -> None:
    """Refuse (OutputError) now a ``.owl`` output ``target`` whose catalog could not be merged
    later: the catalog in its folder (:func:`check_catalog`), or the catalog itself as the
    target (the output would replace the catalog it is written beside)."""
    path = Path(target)
    if path.name == CATALOG_NAME:
        raise OutputError(str(path), "is the catalog affordnav writes beside every .owl it "
                                     "writes there; name the .owl file otherwise")
    if path.parent.is_dir():
        check_catalog(path.parent, kb)


def merged_catalog(folder: Path, kb: KnowledgeBase | None = None) -> bytes | None:
    """The catalog ``folder`` should hold, or None if the one there already does its job.

    ``kb``: the knowledge base the files were written with (default: the bundled TBox).
    """
    path = folder / CATALOG_NAME
    if not path.exists():
        return new_catalog(folder, kb)
    root = _read(path)
    prolog, epilog = _outside_root(path.read_bytes())
    changed = False
    bases = dict((id(e), base) for e, base in entries_and_bases(root, path.parent))
    entries = catalog_entries(root, path.parent)
    taken = {e.get("id") for e in root.iter() if e.get("id") is not None}
    for entry_id, name, target in _targets(kb):
        mine = [(e, uri) for e, uri in entries if e.get("name") == name]
        if not mine:
            # ids are XML IDs, unique in the catalog: another TBox's version (a --tbox copy
            # written into the same folder) takes the next free one
            candidates = itertools.chain([entry_id], (
                f"{entry_id} {k}" for k in itertools.count(2)))
            new_id = next(i for i in candidates if i not in taken)
            taken.add(new_id)
            _append(root, ET.Element(_URI, {"id": new_id, "name": name,
                                            "uri": reference(target, folder)}))
            changed = True
            continue
        for entry, uri in mine:
            found = local_file(uri)
            reachable = found is not None and found.is_file()
            if not reachable and entry.get("id", "").startswith(_OUR_ID):
                # relative to the folder, unless an xml:base around the entry says otherwise
                here = bases[id(entry)] == path.parent.resolve().as_uri() + "/"
                entry.set("uri", reference(target, folder) if here else
                          target.resolve().as_uri())
                changed = True
    return _serialise(root, prolog, epilog) if changed else None


def new_catalog(folder: Path, kb: KnowledgeBase | None = None) -> bytes:
    """A catalog of affordnav's own entries only, for ``folder`` (which need not exist yet):
    what :func:`merged_catalog` writes where there is none."""
    root = ET.Element(f"{{{CATALOG_NS}}}catalog", {"prefer": "public"})
    for entry_id, name, target in _targets(kb):
        ET.SubElement(root, _URI, {"id": entry_id, "name": name,
                                   "uri": reference(target, folder)})
    ET.indent(root, space="    ")
    return _serialise(root)


def ensure_catalog(folder: str | Path, kb: KnowledgeBase | None = None) -> Path | None:
    """Write or merge ``folder/catalog-v001.xml``; return its path if it was written."""
    from affordnav.writing.atomic import atomic_write_bytes

    directory = Path(folder)
    data = merged_catalog(directory, kb)
    if data is None:
        return None
    return atomic_write_bytes(directory / CATALOG_NAME, data)


def ensure_catalog_beside(path: str | Path, kb: KnowledgeBase | None = None) -> Path | None:
    """:func:`ensure_catalog` for the folder of the file ``path``."""
    return ensure_catalog(Path(path).parent, kb)


def _entry_id(index: int) -> str:
    """``affordnav TBox`` for the ontology IRI, ``affordnav TBox version`` for the next."""
    return f"{_OUR_ID} TBox" + ("" if index == 0 else " version" + ("" if index == 1 else
                                                                    f" {index}"))


def _append(root: ET.Element, element: ET.Element) -> None:
    """Append ``element`` to ``root``, indented like the elements already there."""
    children = list(root)
    if children:
        last = children[-1]
        element.tail = last.tail if last.tail is not None else "\n"
        last.tail = root.text if root.text is not None and not root.text.strip() else "\n    "
    else:
        root.text, element.tail = "\n    ", "\n"
    root.append(element)


def _serialise(root: ET.Element, prolog: str = "", epilog: str = "\n") -> bytes:
    """UTF-8 with our XML declaration; comments and processing instructions the user had
    before and after the root element are written back as they were."""
    ET.register_namespace("", CATALOG_NS)
    body = ET.tostring(root, encoding="unicode", short_empty_elements=True)
    head = '<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n'
    return (head + prolog + body + (epilog or "\n")).encode("utf-8")


_DECLARED = re.compile(rb"""^\s*<\?xml[^>]*encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""")
_MISC = re.compile(r"\s*(<\?(?!xml[\s?]).*?\?>|<!--.*?-->)", re.S)
_DECL = re.compile(r"\s*<\?xml[\s?].*?\?>", re.S)
_END = re.compile(r"</(?:[\w.-]+:)?catalog\s*>")


def _outside_root(data: bytes) -> tuple[str, str]:
    """The comments/PIs before the root element (XML declaration dropped) and after it."""
    m = _DECLARED.match(data)
    try:
        text = data.decode(m.group(1).decode() if m else "utf-8")
    except (LookupError, UnicodeDecodeError):
        return "", "\n"
    position = 0
    d = _DECL.match(text)
    if d:
        position = d.end()
    start = position
    while (misc := _MISC.match(text, position)) is not None:
        position = misc.end()
    prolog = text[start:position].lstrip("\r\n")
    ends = list(_END.finditer(text))
    epilog = text[ends[-1].end():] if ends else "\n"
    return (prolog + "\n" if prolog else ""), epilog
