"""OASIS XML catalogs (``catalog-v001.xml``) as read: the ``uri`` entries that map an
ontology IRI to a file, as Protégé and the OWL API resolve them.

Two readers share this: the TBox's ``owl:imports`` (``knowledge/imports.py``, which resolve
an import to a local file through the catalog beside the importing file) and the catalog
affordnav writes beside its outputs (``writing/catalog.py``, which merges into one already
there). Only ``uri`` entries are read (also inside ``group``), with ``xml:base`` applied;
a catalog with a DOCTYPE or ENTITY declaration, not well-formed, or with another root element
is refused with the reason (:class:`CatalogUnreadable`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from urllib.parse import urljoin, urlsplit
from urllib.request import url2pathname

CATALOG_NAME = "catalog-v001.xml"
CATALOG_NS = "urn:oasis:names:tc:entity:xmlns:xml:catalog"
#: the largest catalog read (the bundled one is 1 KiB)
MAX_CATALOG_BYTES = 1024 * 1024
URI = f"{{{CATALOG_NS}}}uri"
_XML_BASE = "{http://www.w3.org/XML/1998/namespace}base"


class CatalogUnreadable(ValueError):
    """The bytes are not a plain OASIS catalog; the message says why and ``kind`` which way
    (``"declaration"``, ``"xml"``, ``"root"``): the caller names the file and what it will
    not do with it."""

    def __init__(self, kind: str, reason: str) -> None:
        super().__init__(reason)
        self.kind = kind


def parse_catalog(data: bytes) -> ET.Element:
    """The catalog's root element, comments and processing instructions kept."""
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise CatalogUnreadable("declaration", "holds a DOCTYPE or ENTITY declaration")
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True, insert_pis=True))
    try:
        parser.feed(data)
        root = parser.close()
    except ET.ParseError as exc:
        raise CatalogUnreadable("xml", f"is not well-formed XML ({exc})") from None
    if root.tag != f"{{{CATALOG_NS}}}catalog":
        raise CatalogUnreadable("root", f"is not an OASIS XML catalog (root element "
                                f"{root.tag!r})")
    return root


def catalog_entries(root: ET.Element, folder: Path) -> list[tuple[ET.Element, str]]:
    """Every ``uri`` entry with the absolute URI it maps to (``xml:base`` on the way applied,
    relative to the catalog's folder, as OASIS catalogs resolve them)."""
    return [(e, urljoin(base, e.get("uri", ""))) for e, base in entries_and_bases(root, folder)]


def entries_and_bases(root: ET.Element, folder: Path) -> list[tuple[ET.Element, str]]:
    """Every ``uri`` entry with the base URI its ``uri`` attribute is resolved against."""
    found: list[tuple[ET.Element, str]] = []

    def walk(element: ET.Element, base: str) -> None:
        base = urljoin(base, element.get(_XML_BASE, ""))
        if element.tag == URI:
            found.append((element, base))
        for child in element:
            walk(child, base)

    walk(root, folder.resolve().as_uri() + "/")
    return found


def local_file(uri: str) -> Path | None:
    """The local path of a ``file:`` URI, else None: also for a file on another host
    (``file://fileserver/x.owl``) and for a path no file can have (a NUL character)."""
    parts = urlsplit(uri)
    if parts.scheme != "file" or parts.netloc not in ("", "localhost"):
        return None
    path = url2pathname(parts.path)
    return Path(path) if "\x00" not in path else None


def mapped_file(root: ET.Element, folder: Path, name: str) -> Path | None:
    """The local file the catalog's first ``uri`` entry for ``name`` maps to, if any (the
    first, as the OWL API takes it); None if no entry names it or it maps to no local file."""
    for entry, uri in catalog_entries(root, folder):
        if entry.get("name") == name:
            return local_file(uri)
    return None
