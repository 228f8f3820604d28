"""No infinite (or NaN) literal anywhere: the TBox, every example scene and every written
kind hold only finite numbers, and rdflib's Turtle, RDF/XML, SPARQL JSON and CSV output of
them — and ``affordnav query``'s CSV and JSON — carry only valid XSD lexical forms."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest
from rdflib import XSD, Graph, Literal

from affordnav.cli.query import to_csv, to_json
from affordnav.outputs import query
from affordnav.resources import tbox_path
from written import tracked_example_scenes

FLOATING = {XSD.double, XSD.float}
# XSD 1.1 doubles without the special values: affordnav writes none of INF, -INF, NaN
FINITE = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
NOT_FINITE = {"inf", "-inf", "+inf", "INF", "-INF", "+INF", "nan", "NaN", "Infinity"}


@pytest.fixture(scope="module")
def files(written: dict[str, list[Path]]) -> list[Path]:
    return [tbox_path(), *tracked_example_scenes(), *(p for ps in written.values() for p in ps)]


def _doubles(graph: Graph) -> list[Literal]:
    return [o for o in graph.objects() if isinstance(o, Literal) and o.datatype in FLOATING]


def test_every_file_holds_only_finite_numbers(files: list[Path]) -> None:
    seen = 0
    for path in files:
        for literal in _doubles(Graph().parse(path, format="xml")):
            seen += 1
            assert FINITE.fullmatch(str(literal)), (path.name, str(literal))
    assert seen > 100


def test_rdflib_serialisations_stay_valid(files: list[Path]) -> None:
    for path in files:
        graph = Graph().parse(path, format="xml")
        for fmt in ("turtle", "xml", "nt"):
            again = Graph().parse(data=graph.serialize(format=fmt), format=fmt)
            assert len(again) == len(graph), (path.name, fmt)
            for literal in _doubles(again):
                assert FINITE.fullmatch(str(literal)), (path.name, fmt, str(literal))
        result = graph.query("SELECT ?s ?p ?o WHERE { ?s ?p ?o }")
        data = json.loads(result.serialize(format="json"))
        for row in data["results"]["bindings"]:
            o = row["o"]
            if o.get("datatype") in (str(XSD.double), str(XSD.float)):
                assert FINITE.fullmatch(o["value"]), (path.name, o)
        cells = csv.reader(io.StringIO(result.serialize(format="csv").decode()))
        assert not any(cell in NOT_FINITE for row in cells for cell in row), path.name


def test_query_output_formats_stay_valid(files: list[Path]) -> None:
    explained = [p for p in files if ".explained." in p.name]
    explained = [p for p in explained if p.parent.name != "series" or "t00" in p.name[:9]][:8]
    assert len(explained) >= 4
    for path in explained:
        for name in query.bundled_queries():
            bindings = {"objectId": "cabinet_1"} if query.query_info(name).parameters else {}
            result = query.run_query(path, name, bindings)
            cells = [c for row in csv.reader(io.StringIO(to_csv(result))) for c in row]
            assert not set(cells) & NOT_FINITE, (path.name, name)
            text = to_json(result)
            json.loads(text)  # strict JSON: no NaN or Infinity tokens
            assert "Infinity" not in text and "NaN" not in text
