"""Test-session set-up: the compiled knowledge base is cached in a directory of the session's
own, so the tests never read or write a user's ``~/.cache/affordnav`` (subprocesses inherit
the setting)."""

from __future__ import annotations

import os
import tempfile

_CACHE = tempfile.mkdtemp(prefix="affordnav-test-cache-")
os.environ.setdefault("AFFORDNAV_CACHE_DIR", _CACHE)
