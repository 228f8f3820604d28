"""affordnav: ontology-guided affordance explanations of robot navigation failures.

The public surface is deliberately small (see docs/api.md): build or load a scene, explain
it, read the factors. Everything but the errors loads on first use, so that
``import affordnav`` stays cheap (the command line starts in a fraction of a second).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from affordnav.errors import (
    AffordnavError,
    ArgumentError,
    OutputError,
    ReasonerError,
    SceneError,
    ShapesError,
    TBoxError,
    ValidationFailed,
)

if TYPE_CHECKING:
    __version__: str
    from affordnav.explanation.explainer import explain
    from affordnav.explanation.result import Candidate, Explanation, Factor, Status
    from affordnav.knowledge.base import KnowledgeBase
    from affordnav.knowledge.base import load as load_knowledge
    from affordnav.scene.io import save as save_scene
    from affordnav.scene.model import Cell, GridMap, Heading, Robot, Scene, SceneObject, Task
    from affordnav.validation.load import load as load_scene
    from affordnav.validation.shacl import ValidationResult, validate

_LAZY = {
    **{name: ("affordnav.scene.model", name)
       for name in ("Cell", "GridMap", "Heading", "Robot", "Scene", "SceneObject", "Task")},
    "KnowledgeBase": ("affordnav.knowledge.base", "KnowledgeBase"),
    "load_knowledge": ("affordnav.knowledge.base", "load"),
    "explain": ("affordnav.explanation.explainer", "explain"),
    "Explanation": ("affordnav.explanation.result", "Explanation"),
    "Factor": ("affordnav.explanation.result", "Factor"),
    "Candidate": ("affordnav.explanation.result", "Candidate"),
    "Status": ("affordnav.explanation.result", "Status"),
    "load_scene": ("affordnav.validation.load", "load"),
    "save_scene": ("affordnav.scene.io", "save"),
    "validate": ("affordnav.validation.shacl", "validate"),
    "ValidationResult": ("affordnav.validation.shacl", "ValidationResult"),
}


def _installed_version() -> str:
    """The version in the installed package's metadata (read on first use:
    ``importlib.metadata`` and the search of ``sys.path`` cost ~25 ms of every start)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("affordnav")
    except PackageNotFoundError:  # running from a source tree that was never installed
        return "0.0.0+unknown"


def __getattr__(name: str) -> Any:
    if name == "__version__":
        value = globals()["__version__"] = _installed_version()
        return value
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'affordnav' has no attribute {name!r}")


__all__ = [
    "__version__",
    "AffordnavError",
    "ArgumentError",
    "OutputError",
    "ReasonerError",
    "SceneError",
    "ShapesError",
    "TBoxError",
    "ValidationFailed",
    "Cell",
    "GridMap",
    "Heading",
    "Robot",
    "Scene",
    "SceneObject",
    "Task",
    "explain",
    "Explanation",
    "Factor",
    "Candidate",
    "Status",
    "load_scene",
    "save_scene",
    "validate",
    "ValidationResult",
    "KnowledgeBase",
    "load_knowledge",
]
