"""The one place that knows where affordnav's data files live.

Works from a wheel (files under ``affordnav/_data``), an editable install and a source
checkout (files at the repository root: ``ontology/``, ``shapes/``, ``ros/``).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


@cache
def data_root() -> Path:
    """Directory holding ``ontology/`` and ``shapes/``."""
    bundled = _PACKAGE_DIR / "_data"
    if (bundled / "ontology").is_dir():
        return bundled
    checkout = _PACKAGE_DIR.parent.parent  # src/affordnav -> repository root
    if (checkout / "ontology").is_dir():
        return checkout
    raise FileNotFoundError(
        f"affordnav data files not found under {bundled} or {checkout}; the installation is broken"
    )


def ontology_dir() -> Path:
    return data_root() / "ontology"


def tbox_path() -> Path:
    """The TBox, ``affordnav.owl`` (RDF/XML)."""
    return ontology_dir() / "affordnav.owl"


def catalog_path() -> Path:
    return ontology_dir() / "catalog-v001.xml"


def shapes_path() -> Path:
    return data_root() / "shapes" / "scene.shapes.ttl"


def query_path(name: str) -> Path:
    """A bundled SPARQL query, ``ontology/queries/<name>.rq``."""
    path = ontology_dir() / "queries" / f"{name}.rq"
    if not path.is_file():
        raise FileNotFoundError(f"no bundled query named {name!r} ({path})")
    return path


def query_text(name: str) -> str:
    return query_path(name).read_text(encoding="utf-8")


def ros_msg_dir() -> Path:
    """The ``.msg`` files of the ROS 2 interface package ``affordnav_msgs`` (``ros/``)."""
    return data_root() / "ros" / "affordnav_msgs" / "msg"


def check_queries() -> list[Path]:
    """The ``*-violation.rq`` quality checks, which must return no rows."""
    return sorted((ontology_dir() / "checks").glob("*-violation.rq"))
