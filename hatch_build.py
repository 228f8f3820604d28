"""Build hook: compile the planner's C kernel (src/affordnav/planning/_kernel.c).

- ``pip install .`` / ``pip wheel .``: the module goes into the wheel, which is then tagged
  for this interpreter and platform.
- ``pip install -e .``: the module is built in place, beside its source, where the editable
  install imports it from (it is git-ignored).

Without a working C compiler (or Python headers) the build goes on with a warning and yields
a pure-Python wheel; the planner then compiles the kernel at first use if a compiler has
appeared, else runs its pure-Python/scipy engine with the same results
(affordnav.planning.engine). The compile itself is ``_build.py``, shared with that runtime
path; it needs only the standard library.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

SKIP_ENV = "AFFORDNAV_NO_KERNEL"


def _load_builder(root: Path) -> ModuleType:
    path = root / "src" / "affordnav" / "planning" / "_build.py"
    spec = importlib.util.spec_from_file_location("_affordnav_kernel_build", path)
    if spec is None or spec.loader is None:
        raise RuntimeError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class KernelBuildHook(BuildHookInterface):  # type: ignore[type-arg]
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        self._tmp: str | None = None
        if self.target_name != "wheel":
            return
        if os.environ.get(SKIP_ENV):
            self.app.display_info(f"affordnav: {SKIP_ENV} is set, C planning kernel not built")
            return
        builder = _load_builder(Path(self.root))
        name = builder.module_filename()
        if version == "editable":
            target = Path(self.root) / "src" / "affordnav" / "planning" / name
            reason = builder.build(target)
        else:
            self._tmp = tempfile.mkdtemp(prefix="affordnav-kernel-")
            target = Path(self._tmp) / name
            reason = builder.build(target)
            if reason is None:
                build_data["force_include"][str(target)] = f"affordnav/planning/{name}"
                build_data["pure_python"] = False
                build_data["infer_tag"] = True
        if reason is None:
            self.app.display_info(f"affordnav: built the C planning kernel {name}")
        else:
            self.app.display_warning(
                f"affordnav: C planning kernel not built ({reason}); the planner will use "
                "its pure-Python/scipy engine (same results, slower)"
            )

    def finalize(self, version: str, build_data: dict[str, Any], artifact_path: str) -> None:
        if getattr(self, "_tmp", None):
            shutil.rmtree(str(self._tmp), ignore_errors=True)
