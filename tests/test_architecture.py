"""docs/architecture.md's data flow holds in the code: a package imports only the packages
listed above it (or its own row), and every package and top-level module is listed.

Every ``import affordnav…`` / ``from affordnav… import`` statement counts, also those inside
functions (imported late for start-up time, they still make the dependency) and relative ones;
only imports under ``if TYPE_CHECKING:`` are left out, since they never run."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "src" / "affordnav"
DOC = ROOT / "docs" / "architecture.md"
FACADE = {"__init__", "__main__"}  # the root package: the public API on top of every layer


def layers(doc: str) -> dict[str, int]:
    """Each package or top-level module named in the first column of the data-flow table, to
    its row number (cells like "`cli/`, `bench/`" share a row)."""
    section = doc.split("## Data flow", 1)[1].split("\n## ", 1)[0]
    rows: dict[str, int] = {}
    for number, line in enumerate(re.findall(r"^\| (.+?) \|", section, re.M)):
        for name in re.findall(r"`([A-Za-z_]\w*)(?:/|\.py)`", line):
            rows[name] = number
    return rows


def unit_of(module: str) -> str:
    """The first component below ``affordnav`` of a dotted module name ("" for the root)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _type_checking_only(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imported(source: str, module: str, is_package: bool = False) -> set[str]:
    """The affordnav modules that ``source`` (the text of ``module``) imports, as absolute
    names, outside TYPE_CHECKING blocks."""
    tree = ast.parse(source)
    package = module.split(".") if is_package else module.split(".")[:-1]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _type_checking_only(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "affordnav")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            if target.split(".")[0] == "affordnav":
                if target == "affordnav":  # "from affordnav import scene" names a package
                    found.update(f"affordnav.{a.name}" for a in node.names)
                else:
                    found.add(target)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def test_the_table_names_every_package_and_top_level_module() -> None:
    rows = layers(DOC.read_text(encoding="utf-8"))
    units = {unit_of(module_name(p)) for p in sources()} - {""} - FACADE
    assert units - rows.keys() == set(), "packages or modules docs/architecture.md omits"
    assert rows.keys() - units == set(), "docs/architecture.md names what does not exist"


def test_each_package_imports_only_those_above_it() -> None:
    rows = layers(DOC.read_text(encoding="utf-8"))
    upward = []
    for path in sources():
        unit = unit_of(module_name(path))
        if unit in ("", *FACADE):
            continue
        source = path.read_text(encoding="utf-8")
        for target in imported(source, module_name(path), path.name == "__init__.py"):
            other = unit_of(target)
            if other in rows and rows[other] > rows[unit]:
                upward.append(f"{path.relative_to(PACKAGE)} imports {target}")
    assert upward == []


@pytest.mark.parametrize(("source", "expected"), [
    ("from affordnav.writing.atomic import atomic_write_bytes\n", {"affordnav.writing.atomic"}),
    ("import affordnav.outputs.render as r\n", {"affordnav.outputs.render"}),
    ("def f():\n    from affordnav.outputs import render\n", {"affordnav.outputs"}),
    ("from . import model\n", {"affordnav.scene"}),
    ("from ..outputs.render import x\n", {"affordnav.outputs.render"}),
    ("from affordnav import explanation\n", {"affordnav.explanation"}),
    ("import numpy\nfrom rdflib import Graph\n", set()),
    ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
     "    from affordnav.outputs import render\nelse:\n    from affordnav import cli\n",
     {"affordnav.cli"}),
])
def test_the_import_reader_sees_late_and_relative_imports(source: str, expected: set[str]) -> None:
    """The checker itself: a late import inside a function counts, a TYPE_CHECKING one not."""
    assert imported(source, "affordnav.scene.probe") == expected
