"""Which topics and frames of a bag hold the map, the pose, the goal and the objects.

Defaults follow Nav2 (``/map``, ``/amcl_pose``, ``/goal_pose``, ``base_link``); a small YAML
file overrides them (docs/rosbag.md):

    map: /global_costmap/costmap
    pose: /tf              # or a geometry_msgs/PoseWithCovarianceStamped topic
    base_frame: base_footprint
    goal: /goal_pose
    objects: /semantic_objects
    goal_label: bookshelf

The YAML is read safely: at most :data:`MAX_BYTES`, no aliases or anchors, no tags, nesting at
most :data:`MAX_DEPTH`, one mapping of the keys above to strings.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

import yaml

from affordnav.errors import SceneError

MAX_BYTES = 64 * 1024
MAX_DEPTH = 4


@dataclass(frozen=True)
class Topics:
    """Topic names (and the robot's TF frame) to read from a bag."""

    map: str = "/map"
    pose: str = "/amcl_pose"
    goal: str = "/goal_pose"
    objects: str = "/semantic_objects"
    base_frame: str = "base_link"
    goal_label: str = "goal"

    def with_overrides(self, **values: str | None) -> Topics:
        """These topics with every value that is not None replaced."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})


KEYS = tuple(f.name for f in fields(Topics))


def read_topics(path: str | Path) -> Topics:
    """The topics of a YAML file; a one-line SceneError for anything else."""
    name = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise SceneError(name, "topics file not found") from None
    except IsADirectoryError:
        raise SceneError(name, "topics file is a directory") from None
    except OSError as exc:
        raise SceneError(name, f"cannot read topics file ({exc.strerror})") from None
    if len(data) > MAX_BYTES:
        raise SceneError(name, f"topics file exceeds {MAX_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError(name, "topics file is not UTF-8") from None
    return topics_from_yaml(text, name)


def topics_from_yaml(text: str, source: str = "topics") -> Topics:
    """Parse the YAML text of a topics file (see the module docstring)."""
    try:
        _check_events(text, source)
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise SceneError(source, f"not YAML{where}") from None
    if doc is None:
        return Topics()
    if not isinstance(doc, dict):
        raise SceneError(source, "a topics file is one mapping of names to topics")
    values: dict[str, str] = {}
    for key, value in doc.items():
        if key not in KEYS:
            raise SceneError(source, f"unknown key {key!r} (known: {', '.join(KEYS)})")
        if not isinstance(value, str) or not value.strip():
            raise SceneError(source, f"{key}: must be a non-empty string, got {value!r}")
        values[key] = value.strip()
    return Topics(**values)


def _check_events(text: str, source: str) -> None:
    """Refuse aliases, anchors, explicit tags and deep nesting before building anything."""
    depth = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
            raise SceneError(source, "YAML anchors and aliases are not allowed here")
        tag = getattr(event, "tag", None)
        if tag is not None:  # events of untagged nodes carry no tag
            raise SceneError(source, f"YAML tag {tag!r} is not allowed here")
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise SceneError(source, f"YAML nested deeper than {MAX_DEPTH}")
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1


__all__ = ["KEYS", "Topics", "read_topics", "topics_from_yaml"]
