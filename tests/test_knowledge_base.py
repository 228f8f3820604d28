"""The compiled knowledge base: read once, cached by content, never stale, never fatal."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from affordnav.errors import ShapesError, TBoxError
from affordnav.knowledge import cache
from affordnav.knowledge.base import bundled, load
from affordnav.reasoning.semantics import object_semantics
from kb_edits import edited_tbox

DOOR_5 = ('<appliesToType rdf:resource="&an;Door"/>\n'
          '        <blockedCost rdf:datatype="&xsd;double">5.0</blockedCost>')


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("AFFORDNAV_CACHE_DIR", str(folder))
    return folder


def test_the_bundled_knowledge_base_is_loaded_once_per_process() -> None:
    assert bundled() is bundled() is load()
    kb = bundled()
    assert kb.tbox is kb.tbox and kb.rules is kb.rules
    assert set(kb.vocabulary.types) == {"cabinet", "cart", "chair", "door", "person"}


def test_an_edit_is_a_new_key_and_a_stale_entry_is_never_used(
    tmp_path: Path, cache_dir: Path
) -> None:
    path = edited_tbox(tmp_path / "tbox")
    first = load(path)
    assert first.profile("paper").cell_cost("door", False) == 5.0
    assert any(cache_dir.iterdir())
    # the knowledge engineer edits the file in place: the next load sees the edit
    text = path.read_text(encoding="utf-8").replace(DOOR_5, DOOR_5.replace(">5.0<", ">7.0<"))
    path.write_text(text, encoding="utf-8")
    os.utime(path, ns=(1, 1))  # even with an old modification time
    second = load(path)
    assert second.digest != first.digest
    assert second.profile("paper").cell_cost("door", False) == 7.0


def test_a_corrupt_or_foreign_entry_is_rebuilt(tmp_path: Path, cache_dir: Path) -> None:
    path = edited_tbox(tmp_path / "tbox")
    kb = load(path)
    object_semantics(kb)  # writes the derived table too
    entries = sorted(cache_dir.iterdir())
    assert len(entries) >= 2
    for entry in entries:
        entry.write_bytes(b"\x80\x04not a pickle")
    # a new process (the in-process memo would answer otherwise) compiles again
    code = ("from affordnav.knowledge.base import load; from affordnav.reasoning.semantics "
            "import object_semantics; import sys; kb = load(sys.argv[1]); "
            "print(kb.profile('paper').cell_cost('door', False), "
            "object_semantics(kb).candidates('door', {'openable': False}))")
    done = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                          text=True, env={**os.environ, "AFFORDNAV_CACHE_DIR": str(cache_dir)},
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["5.0", "('openable',)"]
    for entry in cache_dir.iterdir():  # and the entries are sound again
        if entry.name.startswith("kb-"):
            assert pickle.loads(entry.read_bytes())["format"] == cache.FORMAT


def test_an_entry_written_by_someone_else_is_not_unpickled(tmp_path: Path,
                                                           cache_dir: Path) -> None:
    assert cache.write("probe", {"x": 1})
    assert cache.read("probe") == {"x": 1}
    (cache_dir / "probe").chmod(0o666)  # writable by others: refused
    assert cache.read("probe") is None


def test_caching_can_be_switched_off(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("AFFORDNAV_CACHE_DIR", "off")
    assert cache.cache_dir() is None
    assert not cache.write("probe", 1)
    assert cache.read("probe") is None


def test_an_unwritable_cache_costs_only_speed(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("AFFORDNAV_CACHE_DIR", str(blocker / "cache"))
    kb = load(edited_tbox(tmp_path / "tbox"))
    assert kb.profile().free_cell_cost == 1.0


@pytest.mark.parametrize(("name", "content", "error", "reason"), [
    ("tbox", b"<rdf:RDF", TBoxError, "is not RDF/XML"),
    ("shapes", b"@prefix : <", ShapesError, "is not Turtle"),
])
def test_unreadable_knowledge_files_are_one_line_errors(
    tmp_path: Path, name: str, content: bytes, error: type[Exception], reason: str
) -> None:
    bad = tmp_path / f"bad.{name}"
    bad.write_bytes(content)
    kwargs = {name: bad}
    with pytest.raises(error) as info:
        kb = load(**kwargs)  # type: ignore[arg-type]
        kb.shapes  # noqa: B018 - the shapes parse on first use
    assert str(info.value).startswith(f"{bad}: file: {reason}")
    assert "\n" not in str(info.value)
    with pytest.raises(TBoxError, match="no such file"):
        load(tmp_path / "missing.owl")


def test_the_knowledge_base_pickles_as_its_files(tmp_path: Path) -> None:
    kb = load(edited_tbox(tmp_path / "tbox"))
    assert pickle.loads(pickle.dumps(kb)) is kb  # same files, same process: the same object


def test_the_compiled_schema_does_not_depend_on_the_hash_seed() -> None:
    """Two class definitions of one class were ordered by frozenset inclusion, a partial
    order: the compiled schema (and so the cached knowledge base's bytes) changed with
    PYTHONHASHSEED."""
    import os
    import subprocess
    import sys

    code = (
        "from rdflib import Graph\n"
        "from affordnav.knowledge.schema import build_schema\n"
        "ttl = '''@prefix owl: <http://www.w3.org/2002/07/owl#> . @prefix ex: <urn:ex#> .\n"
        "ex:C owl:equivalentClass [ owl:intersectionOf (ex:A ex:B) ],\n"
        "    [ owl:intersectionOf (ex:D ex:E) ], [ owl:intersectionOf (ex:F ex:G) ] ,\n"
        "    [ owl:oneOf (ex:a ex:b) ], [ owl:oneOf (ex:c ex:d) ], [ owl:oneOf (ex:e) ] .'''\n"
        "schema = build_schema([Graph().parse(data=ttl, format='turtle')])\n"
        "print([sorted(map(str, c)) for _, c in schema.intersections])\n"
        "print([sorted(map(str, c)) for _, c in schema.enumerations])\n"
    )
    seen = set()
    for seed in range(6):
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              timeout=120, env={**os.environ, "PYTHONHASHSEED": str(seed)})
        assert done.returncode == 0, done.stderr
        seen.add(done.stdout)
    assert len(seen) == 1, seen
