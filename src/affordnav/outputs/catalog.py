"""An OASIS ``catalog-v001.xml`` beside every ``.owl`` affordnav writes, so Protégé opens it
offline.

Every scene and explanation imports ``https://w3id.org/affordnav/affordnav.owl``, an IRI that
is not fetched (and does not resolve on the web). Protégé and the OWL API look for a catalog
named ``catalog-v001.xml`` in the folder of the file being opened and resolve ``uri``
attributes relative to that catalog. :func:`ensure_catalog` makes that catalog map the TBox's
ontology IRI and version IRI (the names the bundled ``ontology/catalog-v001.xml`` maps to the
TBox) to the TBox affordnav uses, by a relative path (an absolute ``file:`` URI where no
relative path exists, e.g. another drive).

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
from urllib.parse import quote, urljoin, urlsplit
from urllib.request import url2pathname

from affordnav.errors import OutputError

if TYPE_CHECKING:
    from affordnav.knowledge.base import KnowledgeBase

CATALOG_NAME = "catalog-v001.xml"
CATALOG_NS = "urn:oasis:names:tc:entity:xmlns:xml:catalog"
MAX_CATALOG_BYTES = 1024 * 1024
_OUR_ID = "affordnav"  # ids of the entries affordnav writes start with this word
_URI = f"{{{CATALOG_NS}}}uri"
_XML_BASE = "{http://www.w3.org/XML/1998/namespace}base"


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
    """The IRIs to map: the bundled catalog's for the bundled TBox; for another TBox (``--tbox``)
    the affordnav ontology IRI the scenes import and that TBox's own version IRI."""
    from affordnav.resources import tbox_path

    if kb is None or kb.tbox_path.resolve() == tbox_path().resolve():
        return tbox_names()
    from rdflib import OWL, URIRef

    from affordnav.knowledge import vocab

    version = kb.tbox.value(URIRef(vocab.ONTOLOGY_IRI), OWL.versionIRI)
    return (vocab.ONTOLOGY_IRI, *([str(version)] if version is not None else []))


def tbox_reference(folder: Path, kb: KnowledgeBase | None = None) -> str:
    """The ``uri`` attribute that reaches the TBox from a catalog in ``folder``."""
    tbox = _tbox_file(kb)
    try:
        relative = os.path.relpath(tbox, folder.resolve())
    except ValueError:  # no relative path (another drive on Windows)
        return tbox.as_uri()
    return quote(Path(relative).as_posix())


def catalog_entries(root: ET.Element, folder: Path) -> list[tuple[ET.Element, str]]:
    """Every ``uri`` entry with the absolute URI it maps to (``xml:base`` on the way applied,
    relative to the catalog's folder, as OASIS catalogs resolve them)."""
    return [(e, urljoin(base, e.get("uri", ""))) for e, base in _entries_and_bases(root, folder)]


def _entries_and_bases(root: ET.Element, folder: Path) -> list[tuple[ET.Element, str]]:
    """Every ``uri`` entry with the base URI its ``uri`` attribute is resolved against."""
    found: list[tuple[ET.Element, str]] = []

    def walk(element: ET.Element, base: str) -> None:
        base = urljoin(base, element.get(_XML_BASE, ""))
        if element.tag == _URI:
            found.append((element, base))
        for child in element:
            walk(child, base)

    walk(root, folder.resolve().as_uri() + "/")
    return found


def local_file(uri: str) -> Path | None:
    """The local path of a ``file:`` URI, else None."""
    parts = urlsplit(uri)
    return Path(url2pathname(parts.path)) if parts.scheme == "file" else None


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
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise OutputError(name, "holds a DOCTYPE or ENTITY declaration; affordnav merges only "
                          "plain OASIS catalogs (remove the declaration or the file)")
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True, insert_pis=True))
    try:
        parser.feed(data)
        root = parser.close()
    except ET.ParseError as exc:
        raise OutputError(name, f"is not well-formed XML ({exc}); affordnav will not merge "
                          "its TBox entry into it: fix or remove the file") from None
    if root.tag != f"{{{CATALOG_NS}}}catalog":
        raise OutputError(name, f"is not an OASIS XML catalog (root element {root.tag!r}); "
                          "affordnav will not merge its TBox entry into it")
    return root


def check_catalog(folder: str | Path) -> None:
    """Refuse (OutputError) now if the catalog in ``folder`` could not be merged later."""
    path = Path(folder) / CATALOG_NAME
    if path.is_file() or path.is_symlink():
        _read(path)
    elif path.exists():
        raise OutputError(str(path), "exists and is not a file")


def merged_catalog(folder: Path, kb: KnowledgeBase | None = None) -> bytes | None:
    """The catalog ``folder`` should hold, or None if the one there already does its job.

    ``kb``: the knowledge base the files were written with (default: the bundled TBox).
    """
    path = folder / CATALOG_NAME
    if not path.exists():
        return new_catalog(folder, kb)
    reference = tbox_reference(folder, kb)
    names = _names(kb)
    root = _read(path)
    prolog, epilog = _outside_root(path.read_bytes())
    changed = False
    bases = dict((id(e), base) for e, base in _entries_and_bases(root, path.parent))
    entries = catalog_entries(root, path.parent)
    taken = {e.get("id") for e in root.iter() if e.get("id") is not None}
    for index, name in enumerate(names):
        mine = [(e, uri) for e, uri in entries if e.get("name") == name]
        if not mine:
            # ids are XML IDs, unique in the catalog: another TBox's version (a --tbox copy
            # written into the same folder) takes the next free one
            candidates = itertools.chain([_entry_id(index)], (
                f"{_entry_id(index)} {k}" for k in itertools.count(2)))
            new_id = next(i for i in candidates if i not in taken)
            taken.add(new_id)
            _append(root, ET.Element(_URI, {"id": new_id, "name": name, "uri": reference}))
            changed = True
            continue
        for entry, uri in mine:
            target = local_file(uri)
            reachable = target is not None and target.is_file()
            if not reachable and entry.get("id", "").startswith(_OUR_ID):
                # relative to the folder, unless an xml:base around the entry says otherwise
                here = bases[id(entry)] == path.parent.resolve().as_uri() + "/"
                entry.set("uri", reference if here else _tbox_file(kb).as_uri())
                changed = True
    return _serialise(root, prolog, epilog) if changed else None


def new_catalog(folder: Path, kb: KnowledgeBase | None = None) -> bytes:
    """A catalog of affordnav's own entries only, for ``folder`` (which need not exist yet):
    what :func:`merged_catalog` writes where there is none."""
    reference = tbox_reference(folder, kb)
    root = ET.Element(f"{{{CATALOG_NS}}}catalog", {"prefer": "public"})
    for index, name in enumerate(_names(kb)):
        ET.SubElement(root, _URI, {"id": _entry_id(index), "name": name, "uri": reference})
    ET.indent(root, space="    ")
    return _serialise(root)


def ensure_catalog(folder: str | Path, kb: KnowledgeBase | None = None) -> Path | None:
    """Write or merge ``folder/catalog-v001.xml``; return its path if it was written."""
    from affordnav.outputs.atomic import atomic_write_bytes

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
