"""Child processes that do not outlive the command that started them.

A query process or a benchmark worker whose parent dies (SIGKILL, a crash) would run on
with nobody to read its answer. On Linux the kernel can signal a child when its parent goes
(``prctl(PR_SET_PDEATHSIG)``); callers add their own fallback elsewhere (an alarm, a watchdog).
"""

from __future__ import annotations

import signal


def die_with_parent() -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies; False where unsupported."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        return bool(libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0) == 0)
    except (OSError, AttributeError):
        return False
