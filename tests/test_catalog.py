"""The ``catalog-v001.xml`` written beside every ``.owl``: created, merged into a catalog the
user wrote (never overwritten, never corrupted), refused when it is not a catalog."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from affordnav.errors import OutputError
from affordnav.resources import tbox_path
from affordnav.scene import owl_io
from affordnav.validation import load
from affordnav.writing import catalog

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "library" / "scene_t000.owl"
NS = "{urn:oasis:names:tc:entity:xmlns:xml:catalog}"
TBOX_IRI = "https://w3id.org/affordnav/affordnav.owl"


def _entries(path: Path) -> list[tuple[str, str, Path | None]]:
    """(id, name, file it resolves to) of every uri entry."""
    root = ET.parse(path).getroot()
    return [(e.get("id", ""), e.get("name", ""), catalog.local_file(uri))
            for e, uri in catalog.catalog_entries(root, path.parent)]


def _resolved(path: Path) -> dict[str, Path | None]:
    out: dict[str, Path | None] = {}
    for _, name, target in _entries(path):
        out.setdefault(name, target.resolve() if target else None)
    return out


def _save(folder: Path) -> Path:
    target = folder / "scene.owl"
    owl_io.save_scene(load.load(EXAMPLE), target)
    return target


def test_a_new_folder_gets_a_catalog_that_reaches_the_tbox(tmp_path: Path) -> None:
    _save(tmp_path)
    resolved = _resolved(tmp_path / "catalog-v001.xml")
    assert set(resolved) == set(catalog.tbox_names()) and TBOX_IRI in resolved
    assert all(p == tbox_path().resolve() for p in resolved.values())
    text = (tmp_path / "catalog-v001.xml").read_text()
    assert 'uri="' + os.path.relpath(tbox_path(), tmp_path) + '"' in text  # relative


USER = """<?xml version="1.0" encoding="UTF-8"?>
<!-- my own catalog: keep this comment -->
<catalog xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog" prefer="public">
    <group id="Folder Repository, directory=, recursive=false" xml:base="">
        <uri id="mine" name="http://example.org/other.owl" uri="other.owl"/>
    </group>
</catalog>
"""


def test_a_second_tbox_version_gets_an_id_of_its_own(tmp_path: Path) -> None:
    """Written with the bundled TBox, then with an edited copy of another version IRI into the
    same folder: the new version's entry is added under an id no other entry has (ids are
    XML IDs; both were "affordnav TBox version")."""
    from affordnav.knowledge.base import load as load_kb
    from kb_edits import edited_tbox

    _save(tmp_path)
    copy = edited_tbox(tmp_path / "edited", [(
        "https://w3id.org/affordnav/0.1.0/affordnav.owl\"/>",
        "https://w3id.org/affordnav/0.2.0-mine/affordnav.owl\"/>")])
    catalog.ensure_catalog(tmp_path, load_kb(copy))
    entries = _entries(tmp_path / "catalog-v001.xml")
    ids = [i for i, _, _ in entries]
    assert len(ids) == 3 and len(set(ids)) == 3, ids
    version = next(t for _, n, t in entries if "0.2.0-mine" in n)
    assert version is not None and version.resolve() == copy.resolve()


def test_a_user_catalog_is_merged_not_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER)
    _save(tmp_path)
    assert "<!-- my own catalog: keep this comment -->" in path.read_text()  # before the root
    entries = _entries(path)
    assert ("mine", "http://example.org/other.owl", tmp_path / "other.owl") in entries
    assert _resolved(path)[TBOX_IRI] == tbox_path().resolve()
    before = path.read_bytes()
    _save(tmp_path)  # nothing to add: the file is left as it is
    assert path.read_bytes() == before


def test_comments_inside_the_catalog_survive(tmp_path: Path) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER.replace('    <group', '    <!-- inner note -->\n    <group'))
    _save(tmp_path)
    assert "<!-- inner note -->" in path.read_text()


def test_the_users_own_tbox_entry_is_kept(tmp_path: Path) -> None:
    mine = tmp_path / "my-tbox.owl"
    mine.write_bytes(tbox_path().read_bytes())
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER.replace(
        '<uri id="mine" name="http://example.org/other.owl" uri="other.owl"/>',
        f'<uri id="mine" name="{TBOX_IRI}" uri="my-tbox.owl"/>'))
    _save(tmp_path)
    assert _resolved(path)[TBOX_IRI] == mine.resolve()
    assert [e for e in _entries(path) if e[1] == TBOX_IRI] == [("mine", TBOX_IRI, mine)]


def test_xml_base_is_honoured(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "affordnav.owl").write_bytes(tbox_path().read_bytes())
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER.replace('xml:base=""', 'xml:base="sub/"').replace(
        'name="http://example.org/other.owl" uri="other.owl"',
        f'name="{TBOX_IRI}" uri="affordnav.owl"'))
    _save(tmp_path)
    assert _resolved(path)[TBOX_IRI] == (tmp_path / "sub" / "affordnav.owl").resolve()


def test_a_copied_folder_gets_its_stale_entry_repointed(tmp_path: Path) -> None:
    """examples/library copied elsewhere: its ../../ontology path no longer exists."""
    folder = tmp_path / "library"
    folder.mkdir()
    example_catalog = EXAMPLE.parent / "catalog-v001.xml"
    (folder / "catalog-v001.xml").write_bytes(example_catalog.read_bytes())
    assert _resolved(folder / "catalog-v001.xml")[TBOX_IRI] != tbox_path().resolve()
    _save(folder)
    assert set(_resolved(folder / "catalog-v001.xml").values()) == {tbox_path().resolve()}


def test_our_stale_entry_under_an_xml_base_is_repointed_correctly(tmp_path: Path) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER.replace('xml:base=""', 'xml:base="elsewhere/"').replace(
        'id="mine" name="http://example.org/other.owl" uri="other.owl"',
        f'id="affordnav TBox" name="{TBOX_IRI}" uri="gone.owl"'))
    _save(tmp_path)
    assert _resolved(path)[TBOX_IRI] == tbox_path().resolve()


def test_a_dangling_entry_someone_else_wrote_is_left_alone(tmp_path: Path) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER.replace(
        'name="http://example.org/other.owl" uri="other.owl"',
        f'name="{TBOX_IRI}" uri="gone.owl"'))
    _save(tmp_path)
    assert ("mine", TBOX_IRI, tmp_path / "gone.owl") in _entries(path)


@pytest.mark.parametrize("content", [
    "this is not XML <", "<?xml version='1.0'?><html><body/></html>",
    '<!DOCTYPE catalog [<!ENTITY x "y">]><catalog xmlns="urn:oasis:names:tc:entity:xmlns:'
    'xml:catalog">&x;</catalog>',
], ids=["not-xml", "not-a-catalog", "doctype"])
def test_a_catalog_that_cannot_be_merged_is_refused_before_anything_is_written(
    tmp_path: Path, content: str
) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(content)
    with pytest.raises(OutputError, match="catalog-v001.xml") as info:
        _save(tmp_path)
    assert "\n" not in str(info.value) and info.value.exit_code == 3
    assert path.read_text() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["catalog-v001.xml"]


def test_an_owl_output_named_as_the_catalog_is_refused_before_anything_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``explain --format owl -o folder/catalog-v001.xml`` wrote the explanation over the
    folder's catalog, then failed merging its TBox entry into that RDF/XML (exit 3, the
    catalog gone); the catalog a .owl is written beside cannot be that .owl."""
    from affordnav.cli import main
    from affordnav.outputs.writeback import write_explained

    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER)
    scene = load.load(EXAMPLE)
    for write in (lambda: owl_io.save_scene(scene, path),
                  lambda: write_explained(scene, __import__("affordnav").explain(scene), path)):
        with pytest.raises(OutputError, match="is the catalog affordnav writes beside"):
            write()
        assert path.read_text() == USER
    assert main(["explain", str(EXAMPLE), "--format", "owl", "-o", str(path)]) == 3
    assert capsys.readouterr().err == (
        f"affordnav: {path}: is the catalog affordnav writes beside every .owl it writes there; "
        "name the .owl file otherwise\n")
    assert path.read_text() == USER and sorted(p.name for p in tmp_path.iterdir()) == [
        "catalog-v001.xml"]


def test_a_failed_catalog_write_leaves_the_old_catalog(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "catalog-v001.xml"
    path.write_text(USER)
    real = os.replace

    def fail_for_the_catalog(src: str, dst: str) -> None:
        if str(dst).endswith("catalog-v001.xml"):
            raise OSError(28, "No space left on device")
        real(src, dst)

    monkeypatch.setattr(os, "replace", fail_for_the_catalog)
    with pytest.raises(OutputError, match="No space left"):
        _save(tmp_path)
    assert path.read_text() == USER
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


_names = st.from_regex(r"https?://example\.org/[a-z]{1,8}(\.owl)?", fullmatch=True)
_uris = st.from_regex(r"[a-z]{1,8}/?[a-z]{0,8}\.owl", fullmatch=True)
_ids = st.one_of(st.just(""), st.from_regex(r"[A-Za-z][A-Za-z ]{0,12}", fullmatch=True))
_text = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), max_size=20) \
    .filter(lambda s: "--" not in s and not s.endswith("-"))


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(entries=st.lists(st.tuples(_ids, _names, _uris), max_size=6),
       comment=_text, grouped=st.booleans())
def test_merging_keeps_every_entry_and_is_a_fixpoint(
    tmp_path_factory: pytest.TempPathFactory, entries: list[tuple[str, str, str]],
    comment: str, grouped: bool,
) -> None:
    folder = tmp_path_factory.mktemp("merge")
    lines = [f'<uri id="{i}" name="{n}" uri="{u}"/>' for i, n, u in entries]
    body = "\n".join(lines)
    if grouped:
        body = f'<group xml:base="">\n{body}\n</group>'
    path = folder / "catalog-v001.xml"
    from xml.sax.saxutils import escape

    path.write_text(f'<?xml version="1.0"?>\n<catalog xmlns="urn:oasis:names:tc:entity:'
                    f'xmlns:xml:catalog">\n<!-- {escape(comment)} -->\n{body}\n</catalog>\n',
                    encoding="utf-8")
    before = _entries(path)
    catalog.ensure_catalog(folder)
    after = _entries(path)
    assert [e for e in after if e in before] == before  # every entry, in order
    assert _resolved(path)[TBOX_IRI] == tbox_path().resolve()
    assert sum(1 for e in after if e[1] == TBOX_IRI) == 1
    assert catalog.merged_catalog(folder) is None  # merging again changes nothing
