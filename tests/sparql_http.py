"""Test helpers: a free loopback port, a real server process started and stopped, and SPARQL
over HTTP with SPARQLWrapper (a real SPARQL 1.1 Protocol client), results as rdflib terms.

Imported by the tests beside it (pytest's default import mode puts this directory on the path).
"""

from __future__ import annotations

import contextlib
import socket
import subprocess
import time
from collections.abc import Iterator, Sequence

from rdflib import BNode, Literal, URIRef
from rdflib.term import Node


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_listening(process: subprocess.Popen[str], port: int, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise AssertionError(f"the server exited with {process.returncode}: "
                                 f"{process.stderr.read() if process.stderr else ''}")
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 0.5):
            return
        time.sleep(0.1)
    raise AssertionError(f"nothing listens on 127.0.0.1:{port} after {seconds} s")


@contextlib.contextmanager
def running(command: Sequence[str], port: int) -> Iterator[subprocess.Popen[str]]:
    """Start ``command`` (a server that will listen on ``port``), yield it, stop it."""
    process = subprocess.Popen(list(command), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        wait_listening(process, port)
        yield process
    finally:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def select(url: str, text: str, default_graph: str | None = None) -> tuple[
    tuple[str, ...], list[tuple[Node | None, ...]]
]:
    """Run a SELECT over HTTP; the columns and rows as rdflib terms (None = unbound)."""
    from SPARQLWrapper import JSON, SPARQLWrapper

    client = SPARQLWrapper(url)
    client.setQuery(text)
    client.setReturnFormat(JSON)
    if default_graph is not None:
        client.addDefaultGraph(default_graph)
    data = client.queryAndConvert()
    assert isinstance(data, dict)
    columns = tuple(data["head"]["vars"])
    rows = [tuple(_term(b.get(c)) for c in columns) for b in data["results"]["bindings"]]
    return columns, rows


def _term(binding: dict[str, str] | None) -> Node | None:
    if binding is None:
        return None
    kind, value = binding["type"], binding["value"]
    if kind == "uri":
        return URIRef(value)
    if kind == "bnode":
        return BNode(value)
    if "xml:lang" in binding:
        return Literal(value, lang=binding["xml:lang"])
    datatype = binding.get("datatype")
    return Literal(value, datatype=URIRef(datatype) if datatype else None)
