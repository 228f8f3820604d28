"""A TBox that imports modules is read with them, from local files only (knowledge/imports.py).

The module here holds a new object type (a sofa with its cost rules); the TBox copy imports it
through a ``catalog-v001.xml`` beside it, as Protégé writes them. Before, affordnav ignored
every ``owl:imports`` of a ``--tbox``: the sofa was unknown, with no word of the import.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from affordnav.errors import TBoxError
from affordnav.explanation.explainer import explain
from affordnav.knowledge import imports
from affordnav.knowledge.base import load
from affordnav.resources import tbox_path
from affordnav.scene.model import SceneObject
from kb_edits import edited_tbox
from test_ontology_edits import FREE_STEPS, SOFA, corridor, save_json

MODULE_IRI = "https://example.org/affordnav-sofa.owl"
IMPORT = f'<owl:Ontology rdf:about="&an;"><owl:imports rdf:resource="{MODULE_IRI}"/></owl:Ontology>'


def module_text(body: str = SOFA, extra: str = "") -> str:
    """The sofa module: its own ontology, importing the TBox it extends (as Protégé would)."""
    head = tbox_path().read_text(encoding="utf-8")
    doctype = head[: head.index("<!--")]  # the XML declaration and the entity declarations
    return (doctype + '<rdf:RDF xmlns="&an;" xmlns:an="&an;" xmlns:owl="&owl;" '
            'xmlns:rdf="&rdf;" xmlns:rdfs="&rdfs;" xmlns:xsd="&xsd;" xmlns:skos="&skos;">\n'
            f'<owl:Ontology rdf:about="{MODULE_IRI}">'
            '<owl:imports rdf:resource="https://w3id.org/affordnav/affordnav.owl"/>'
            f"</owl:Ontology>\n{extra}{body}\n</rdf:RDF>\n")


def catalog(entries: dict[str, str]) -> str:
    uris = "".join(f'<uri name="{n}" uri="{u}"/>' for n, u in entries.items())
    return ('<?xml version="1.0"?><catalog prefer="public" '
            f'xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">{uris}</catalog>\n')


def tbox_with_module(folder: Path, module: str | None = None,
                     entries: dict[str, str] | None = None) -> Path:
    tbox = edited_tbox(folder, insert=IMPORT)
    (folder / "sofa.owl").write_text(module if module is not None else module_text(),
                                     encoding="utf-8")
    (folder / "catalog-v001.xml").write_text(
        catalog(entries if entries is not None else {MODULE_IRI: "sofa.owl"}), encoding="utf-8")
    return tbox


SOFA_1 = SceneObject("sofa_1", "sofa", ((4, 1),), {"movable": False})


def test_a_module_the_tbox_imports_is_read_with_it(tmp_path: Path) -> None:
    kb = load(tbox_with_module(tmp_path / "tbox"))
    assert "sofa" in kb.vocabulary.types
    explained = explain(corridor(SOFA_1), kb=kb)
    assert explained.baseline_cost == FREE_STEPS + 30.0  # the module's cost rule
    assert [d.path for d in kb.imports] == sorted(
        str((tmp_path / "tbox" / n).resolve()) for n in ("catalog-v001.xml", "sofa.owl"))
    # the merged TBox is what the rules and queries read: the module's class is in it
    assert any("Sofa" in str(s) for s in kb.tbox.subjects())


def test_the_command_line_follows_the_import(tmp_path: Path) -> None:
    tbox = tbox_with_module(tmp_path / "tbox")
    scene = save_json(corridor(SOFA_1, "sofa"), tmp_path / "scene")
    run = [sys.executable, "-m", "affordnav", "--tbox", str(tbox)]
    done = subprocess.run([*run, "explain", str(scene)], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert "sofa" in done.stdout


def test_an_edit_of_the_module_is_seen_and_no_stale_entry_is_used(tmp_path: Path) -> None:
    tbox = tbox_with_module(tmp_path / "tbox")
    assert explain(corridor(SOFA_1), kb=load(tbox)).baseline_cost == FREE_STEPS + 30.0
    module = tmp_path / "tbox" / "sofa.owl"
    text = module.read_text(encoding="utf-8")
    module.write_text(text.replace('"&xsd;double">30.0<', '"&xsd;double">40.0<'),
                      encoding="utf-8")
    stat = module.stat()  # the same size and, to the nanosecond, another time
    os.utime(module, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1))
    again = load(tbox)
    assert explain(corridor(SOFA_1), kb=again).baseline_cost == FREE_STEPS + 40.0
    assert again.tbox is not None


def test_a_catalog_that_changes_where_the_import_points_is_seen(tmp_path: Path) -> None:
    folder = tmp_path / "tbox"
    tbox = tbox_with_module(folder)
    assert load(tbox).vocabulary.profile("affordnav").cell_cost("sofa", False) == 30.0
    (folder / "other.owl").write_text(module_text().replace(
        '"&xsd;double">30.0<', '"&xsd;double">50.0<'), encoding="utf-8")
    time.sleep(0.01)
    (folder / "catalog-v001.xml").write_text(catalog({MODULE_IRI: "other.owl"}),
                                             encoding="utf-8")
    assert load(tbox).vocabulary.profile("affordnav").cell_cost("sofa", False) == 50.0


@pytest.mark.parametrize(("entries", "module", "reason"), [
    ({}, None, f"imports <{MODULE_IRI}>, which no catalog-v001.xml beside it maps to a local "
               "file; affordnav fetches nothing from the network"),
    ({MODULE_IRI: "missing.owl"}, None, f"imports <{MODULE_IRI}> from "),
    ({MODULE_IRI: "sofa.owl"}, "<rdf:RDF", "is not RDF/XML"),
    # a NUL no file name can hold (before: "internal error (ValueError: embedded null
    # byte)", exit 70), and a file: URI on another host (before: read as /sofa.owl here)
    ({MODULE_IRI: "sofa%00.owl"}, None, f"imports <{MODULE_IRI}>, which no catalog-v001.xml "
                                        "beside it maps to a local file"),
    ({MODULE_IRI: "file://fileserver/sofa.owl"}, None,
     f"imports <{MODULE_IRI}>, which no catalog-v001.xml beside it maps to a local file"),
], ids=["unmapped", "missing file", "not RDF/XML", "NUL", "another host"])
def test_an_import_that_cannot_be_read_locally_is_one_line(
    tmp_path: Path, entries: dict[str, str], module: str | None, reason: str
) -> None:
    tbox = tbox_with_module(tmp_path / "tbox", module, entries)
    with pytest.raises(TBoxError) as caught:
        load(tbox)
    message = str(caught.value)
    assert "\n" not in message and reason in message
    if module is None:
        assert message.startswith(f"{tbox}: owl:imports: ")
    else:
        assert message.startswith(f"{tmp_path / 'tbox' / 'sofa.owl'}: ")
    done = subprocess.run([sys.executable, "-m", "affordnav", "--tbox", str(tbox), "info",
                           "examples/library/scene_t000.owl"], capture_output=True, text=True,
                          timeout=600, cwd=Path(__file__).resolve().parent.parent)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "Traceback" not in done.stderr and reason in done.stderr


def test_a_catalog_that_is_not_one_is_named(tmp_path: Path) -> None:
    tbox = tbox_with_module(tmp_path / "tbox")
    (tmp_path / "tbox" / "catalog-v001.xml").write_text("<notacatalog/>", encoding="utf-8")
    with pytest.raises(TBoxError, match=r"catalog-v001.xml: catalog: is not an OASIS XML "
                                        r"catalog .*resolves the owl:imports of affordnav.owl"):
        load(tbox)


def test_modules_that_import_each_other_are_read_once(tmp_path: Path) -> None:
    other = "https://example.org/other.owl"
    cyclic = module_text(extra=f'<owl:Ontology rdf:about="{MODULE_IRI}">'
                               f'<owl:imports rdf:resource="{other}"/></owl:Ontology>\n')
    folder = tmp_path / "tbox"
    tbox = tbox_with_module(folder, cyclic, {MODULE_IRI: "sofa.owl", other: "other.owl"})
    (folder / "other.owl").write_text(module_text(body="", extra=(
        f'<owl:Ontology rdf:about="{other}"><owl:imports rdf:resource="{MODULE_IRI}"/>'
        "</owl:Ontology>\n")).replace(f'rdf:about="{MODULE_IRI}">', f'rdf:about="{other}">', 1),
        encoding="utf-8")
    kb = load(tbox)
    assert "sofa" in kb.vocabulary.types
    assert sorted(Path(d.path).name for d in kb.imports) == [
        "catalog-v001.xml", "other.owl", "sofa.owl"]


def test_too_many_modules_are_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(imports, "MAX_MODULES", 0)
    with pytest.raises(TBoxError, match="imports more than 0 modules in all"):
        load(tbox_with_module(tmp_path / "tbox"))


def test_an_extension_module_given_as_the_tbox_is_still_refused(tmp_path: Path) -> None:
    """A module that imports the TBox is no TBox: the written files would name it as one."""
    folder = tmp_path / "tbox"
    tbox_with_module(folder)
    with pytest.raises(TBoxError, match=r"sofa.owl: owl:imports: imports "
                                        r"<https://w3id.org/affordnav/affordnav.owl> without "
                                        r"being it"):
        load(folder / "sofa.owl")


def test_a_tbox_without_imports_reads_no_catalog(tmp_path: Path) -> None:
    folder = tmp_path / "tbox"
    tbox = edited_tbox(folder)
    (folder / "catalog-v001.xml").write_text("not even XML", encoding="utf-8")
    assert load(tbox).imports == ()


def catalog_written_with(tbox: Path, tmp_path: Path) -> str:
    """The text of the catalog affordnav writes into a new folder ``out`` for ``tbox``."""
    from affordnav.writing.catalog import ensure_catalog

    out = tmp_path / "out"
    out.mkdir()
    ensure_catalog(out, load(tbox))
    return (out / "catalog-v001.xml").read_text(encoding="utf-8")


def test_a_written_scene_maps_the_modules_too(tmp_path: Path) -> None:
    """The catalog beside a written file maps the module's IRI to it as well as the TBox's:
    Protégé resolves every import of the closure through that one catalog."""
    text = catalog_written_with(tbox_with_module(tmp_path / "tbox"), tmp_path)
    assert f'name="{MODULE_IRI}" uri="../tbox/sofa.owl"' in text
    assert 'name="https://w3id.org/affordnav/affordnav.owl" uri="../tbox/affordnav.owl"' in text


@pytest.mark.java
def test_a_scene_written_with_a_modular_tbox_opens_offline_as_protege_opens_it(
    tmp_path: Path,
) -> None:
    line = protege_line(explained_with(tbox_with_module(tmp_path / "tbox"), tmp_path))
    assert ": OK (" in line and "missing import" not in line, line


def explained_with(tbox: Path, tmp_path: Path) -> Path:
    """``out/sofa.explained.owl``, written by ``explain --format owl`` with ``tbox`` for a
    corridor with a sofa."""
    scene = save_json(corridor(SOFA_1, "sofa"), tmp_path / "scene")
    written = tmp_path / "out" / "sofa.explained.owl"
    written.parent.mkdir()
    done = subprocess.run([sys.executable, "-m", "affordnav", "--tbox", str(tbox), "explain",
                           str(scene), "--format", "owl", "-o", str(written)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return written


VERSION_IRI = "https://example.org/1.0/affordnav-sofa.owl"
FIRST_MODULE = "https://example.org/aa.owl"


def tbox_with_a_versioned_module(folder: Path) -> Path:
    """The TBox imports the module ``aa`` first and then the sofa module by its ontology IRI;
    ``aa`` imports the sofa module by its version IRI. affordnav reads the sofa module once
    (by its ontology IRI); the OWL API, loading ``aa`` first, asks for the version IRI."""
    sofa = module_text().replace(
        f'<owl:Ontology rdf:about="{MODULE_IRI}">',
        f'<owl:Ontology rdf:about="{MODULE_IRI}"><owl:versionIRI rdf:resource="{VERSION_IRI}"/>')
    first = module_text(body="").replace(
        f'<owl:Ontology rdf:about="{MODULE_IRI}"><owl:imports '
        'rdf:resource="https://w3id.org/affordnav/affordnav.owl"/>',
        f'<owl:Ontology rdf:about="{FIRST_MODULE}"><owl:imports rdf:resource="{VERSION_IRI}"/>')
    tbox = edited_tbox(folder, insert=f'<owl:Ontology rdf:about="&an;"><owl:imports '
                       f'rdf:resource="{FIRST_MODULE}"/><owl:imports '
                       f'rdf:resource="{MODULE_IRI}"/></owl:Ontology>')
    (folder / "sofa.owl").write_text(sofa, encoding="utf-8")
    (folder / "aa.owl").write_text(first, encoding="utf-8")
    (folder / "catalog-v001.xml").write_text(catalog(
        {FIRST_MODULE: "aa.owl", MODULE_IRI: "sofa.owl", VERSION_IRI: "sofa.owl"}),
        encoding="utf-8")
    return tbox


def test_a_written_catalog_maps_a_module_under_its_version_iri_too(tmp_path: Path) -> None:
    """Before, a module was mapped only under the IRIs affordnav happened to import it by:
    read first by its ontology IRI, the sofa module was not mapped under its version IRI,
    and Protégé, reaching it through ``aa`` by that IRI, reported a missing import."""
    text = catalog_written_with(tbox_with_a_versioned_module(tmp_path / "tbox"), tmp_path)
    assert f'name="{MODULE_IRI}" uri="../tbox/sofa.owl"' in text
    assert f'name="{VERSION_IRI}" uri="../tbox/sofa.owl"' in text
    assert f'name="{FIRST_MODULE}" uri="../tbox/aa.owl"' in text


@pytest.mark.java
def test_a_scene_written_with_a_versioned_module_opens_offline_as_protege_opens_it(
    tmp_path: Path,
) -> None:
    tbox = tbox_with_a_versioned_module(tmp_path / "tbox")
    line = protege_line(explained_with(tbox, tmp_path))
    assert ": OK (" in line and "missing import" not in line, line


def protege_line(written: Path) -> str:
    """What ``tools/OwlProfileChecker.java --protege`` says of ``written`` (skipped where no
    full JDK is installed)."""
    from affordnav.errors import ReasonerError
    from affordnav.reasoning.java import java_with_compiler, owlapi_jar

    try:
        java = java_with_compiler()
    except ReasonerError as error:
        pytest.skip(str(error))
    root = Path(__file__).resolve().parent.parent
    result = subprocess.run([java, "-cp", str(owlapi_jar()),
                             str(root / "tools" / "OwlProfileChecker.java"), "--protege",
                             str(written)], capture_output=True, text=True, timeout=600)
    assert result.returncode in (0, 1), result.stdout + result.stderr
    return " ".join(x for x in result.stdout.splitlines() if x.startswith(f"{written}: "))


def test_a_module_replaced_by_a_fifo_is_read_again_and_refused(tmp_path: Path) -> None:
    """A cached closure whose module became a FIFO is not waited on (a FIFO blocks a read
    forever): the check that the closure still holds reads regular files only, bounded, and
    the module read again is refused."""
    tbox = tbox_with_module(tmp_path / "tbox")
    load(tbox)
    module = tmp_path / "tbox" / "sofa.owl"
    module.unlink()
    os.mkfifo(module)
    with pytest.raises(TBoxError, match=r"sofa.owl: .*not a regular file"):
        load(tbox)
    module.unlink()
    with open(module, "wb") as f:  # sparse: past the TBox limit without writing it
        f.truncate(64 * 1024 * 1024)
    with pytest.raises(TBoxError, match=r"exceeds the limit of \d+ bytes for a TBox module"):
        load(tbox)


# -- shapes that import the bundled shapes -------------------------------------------------

MY_SHAPES = """\
@prefix sh:   <http://www.w3.org/ns/shacl#> .
@prefix owl:  <http://www.w3.org/2002/07/owl#> .
@prefix an:   <https://w3id.org/affordnav/affordnav.owl#> .
@prefix ex:   <https://example.org/my-shapes#> .

<https://example.org/my-shapes> a owl:Ontology ;
    owl:imports <https://w3id.org/affordnav/shapes> .

ex:NoCabinetShape a sh:NodeShape ;
    sh:targetClass an:Cabinet ;
    sh:property [ sh:path an:objectId ; sh:pattern "^never$" ;
                  sh:message "is a cabinet, which these shapes forbid" ] .
"""


@pytest.mark.parametrize("engine", ["native", "pyshacl"])
def test_shapes_that_import_the_bundled_shapes_check_both(tmp_path: Path, engine: str) -> None:
    """The file's own shape and every bundled shape apply, in both engines; before, the
    import was ignored and a scene the bundled shapes refuse passed."""
    from affordnav.validation.shacl import validate

    shapes = tmp_path / "my.shapes.ttl"
    shapes.write_text(MY_SHAPES, encoding="utf-8")
    kb = load(None, shapes)
    root = Path(__file__).resolve().parent.parent
    library = validate(root / "examples" / "library" / "scene_t000.owl", source="t0",
                       engine=engine, kb=kb)
    assert not library.conforms
    assert any("cabinet_1" in m and "which these shapes forbid" in m for m in library.messages)
    bad = validate(root / "tests" / "data" / "bad_scenes" / "MapWidthShape.owl", source="bad",
                   engine=engine, kb=kb)  # a bundled shape's violation
    assert not bad.conforms
    assert str(load().shapes_path.resolve()) in {d.path for d in kb.shapes_imports}


def test_a_shapes_import_that_cannot_be_read_is_a_shapes_error(tmp_path: Path) -> None:
    from affordnav.errors import ShapesError

    shapes = tmp_path / "my.shapes.ttl"
    shapes.write_text(MY_SHAPES.replace("https://w3id.org/affordnav/shapes",
                                        "https://example.org/elsewhere"), encoding="utf-8")
    with pytest.raises(ShapesError, match=r"my.shapes.ttl: owl:imports: imports "
                                          r"<https://example.org/elsewhere>, which no "
                                          r"catalog-v001.xml beside it maps"):
        load(None, shapes)


def test_a_module_saved_in_owl_xml_is_one_line_naming_it(tmp_path: Path) -> None:
    """Protégé saves a module in the format it was opened in; OWL/XML read as RDF/XML failed
    with "Repeat node-elements inside property elements: ...owl#Class" (or parsed into
    nonsense), not saying what the file holds."""
    from test_bad_inputs import OWL_XML_TBOX

    tbox = tbox_with_module(tmp_path, module=OWL_XML_TBOX.replace(
        "https://w3id.org/affordnav/affordnav.owl\"", f'{MODULE_IRI}"', 1))
    with pytest.raises(TBoxError) as caught:
        load(tbox)
    assert str(caught.value) == (
        f"{tmp_path / 'sofa.owl'}: file: holds OWL/XML, not RDF/XML; affordnav reads a TBox "
        "only in RDF/XML; save it as RDF/XML (Protégé: File > Save as > RDF/XML Syntax)")


@pytest.mark.parametrize("target", ["sofa.owl", "catalog-v001.xml"])
def test_no_output_replaces_a_module_or_catalog_when_the_closure_comes_from_the_cache(
    tmp_path: Path, target: str,
) -> None:
    """The modules and catalogs of a cached closure are read to check their digests, so they
    are inputs of the command as much as when it parses them. Before, only a cold cache
    entered them in the input ledger: with a warm one ``convert scene.json tbox/sofa.owl``
    replaced the user's module with a scene (exit 0), where a cold one refused (exit 3), and
    an explained file written beside the TBox merged into its catalog."""
    tbox = tbox_with_module(tmp_path / "tbox")
    scene = save_json(corridor(SOFA_1, "sofa"), tmp_path / "scene")
    path = tmp_path / "tbox" / target
    before = path.read_bytes()
    run = [sys.executable, "-m", "affordnav", "--tbox", str(tbox)]
    # the closure goes into the on-disk cache (conftest: the session's own)
    warm = subprocess.run([*run, "validate"], capture_output=True, text=True, timeout=600)
    assert warm.returncode == 0, warm.stderr
    command = (["convert", str(scene), str(path)] if target == "sofa.owl" else
               ["explain", str(scene), "--format", "owl", "-o",
                str(tmp_path / "tbox" / "sofa.explained.owl")])
    done = subprocess.run([*run, *command], capture_output=True, text=True, timeout=600)
    assert done.returncode == 3, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and "that this command read" in done.stderr, \
        done.stderr
    assert path.read_bytes() == before
    # refused before anything was written: not the explained file without its catalog
    assert not (tmp_path / "tbox" / "sofa.explained.owl").exists()


@pytest.mark.parametrize("target", ["affordnav.owl", "sofa.owl", "catalog-v001.xml"])
def test_a_knowledge_base_loaded_before_is_an_input_of_the_next_command(
    tmp_path: Path, target: str,
) -> None:
    """In one process (the Python API, a test driving the CLI) the second load of a TBox is
    answered from memory: its files were not read again and so, before, were not inputs of
    the command that loaded it, and a writer inside that command replaced them."""
    from affordnav.errors import OutputError
    from affordnav.inputs.ledger import command_ledger
    from affordnav.writing.atomic import atomic_write_bytes

    tbox = tbox_with_module(tmp_path)
    load(tbox)
    path = tmp_path / target
    before = path.read_bytes()
    with command_ledger():
        load(tbox)
        with pytest.raises(OutputError, match="that this command read"):
            atomic_write_bytes(path, b"replaced")
    assert path.read_bytes() == before
