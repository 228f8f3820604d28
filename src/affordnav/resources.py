"""The one place that knows where affordnav's data files live.

Works from a wheel (files under ``affordnav/_data``), an editable install and a source
checkout (files at the repository root: ``ontology/``, ``shapes/``, ``ros/``).
"""

from __future__ import annotations

import os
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


def cache_dir() -> Path | None:
    """The per-user cache: ``$AFFORDNAV_CACHE_DIR``, else ``$XDG_CACHE_HOME/affordnav``, else
    ``~/.cache/affordnav``; None when ``AFFORDNAV_CACHE_DIR`` is ``off`` (or empty, 0, no,
    false). The compiled knowledge base and the planner's compiled kernel live there."""
    configured = os.environ.get("AFFORDNAV_CACHE_DIR")
    if configured is not None:
        if configured.strip().lower() in ("", "off", "0", "no", "false"):
            return None
        return Path(configured)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "affordnav"


def check_queries() -> list[Path]:
    """The ``*-violation.rq`` quality checks, which must return no rows."""
    return sorted((ontology_dir() / "checks").glob("*-violation.rq"))
