"""Shared fixtures: every kind of ``.owl`` affordnav writes, written once per test session."""

from __future__ import annotations

from pathlib import Path

import pytest

from written import write_all


@pytest.fixture(scope="session")
def written(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Path]]:
    """``{kind: [.owl files]}``, each kind in a fresh folder of its own (tests/written.py).
    Tests read these files and must not change them."""
    return write_all(tmp_path_factory.mktemp("written"))
