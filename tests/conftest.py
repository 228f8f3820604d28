"""Test-session set-up: the compiled knowledge base is cached in a directory of the session's
(or of the pytest-xdist worker's) own, so the tests never read or write a user's
``~/.cache/affordnav`` (subprocesses inherit the setting); and every kind of ``.owl``
affordnav writes, written once per session."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

_CACHE = tempfile.mkdtemp(prefix="affordnav-test-cache-")
if os.environ.get("PYTEST_XDIST_WORKER"):
    # each pytest-xdist worker a cache of its own (the controller's setting is inherited)
    os.environ["AFFORDNAV_CACHE_DIR"] = _CACHE
else:
    os.environ.setdefault("AFFORDNAV_CACHE_DIR", _CACHE)

from written import write_all  # noqa: E402  (after the cache setting: it imports affordnav)


@pytest.fixture(scope="session")
def written(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Path]]:
    """``{kind: [.owl files]}``, each kind in a fresh folder of its own (tests/written.py).
    Tests read these files and must not change them."""
    return write_all(tmp_path_factory.mktemp("written"))
