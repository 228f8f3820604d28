"""YAML read with every expansion bounded: no aliases, bounded nesting, bounded integers.

``yaml.safe_load`` builds no Python objects beyond plain data, but it still follows aliases
(a "billion laughs" document of a few hundred bytes whose value prints as 10^9 items), nests
as deep as the input (a ``RecursionError``) and converts integers of any length (Python's
int-string limit raises ``ValueError`` at 4300 digits). The loader here refuses all three;
the caller bounds the size of the text (:func:`affordnav.inputs.files.read_input`).
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.nodes import Node, ScalarNode

from affordnav.errors import SceneError

#: a ROS map_server YAML is a flat mapping with one short list (``origin``)
MAX_DEPTH = 32
#: characters of an integer scalar (a 64-bit integer has at most 20 digits)
MAX_INTEGER_CHARS = 32


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses aliases, deep nesting and long integers."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: object) -> Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(
                None, None, f"uses the alias *{event.anchor}; aliases are not allowed here",
                event.start_mark,
            )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, f"nests more than {MAX_DEPTH} levels deep", event.start_mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node: ScalarNode) -> int:
        if len(node.value) > MAX_INTEGER_CHARS:
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of {len(node.value)} characters (at most "
                f"{MAX_INTEGER_CHARS})", node.start_mark,
            )
        return super().construct_yaml_int(node)


_BoundedLoader.add_constructor("tag:yaml.org,2002:int", _BoundedLoader.construct_yaml_int)


def load_yaml(text: str, source: str) -> Any:
    """The plain data of one YAML document; a one-line SceneError for anything refused."""
    loader = _BoundedLoader(text)
    try:
        return loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = " ".join(str(exc.problem or exc.context or "invalid").split())
        raise SceneError(source, f"not valid YAML here ({where}{problem})") from None
    except yaml.YAMLError as exc:
        raise SceneError(source, f"not valid YAML ({' '.join(str(exc).split())[:200]})") from None
    except (RecursionError, ValueError) as exc:  # belt and braces: both are bounded above
        raise SceneError(source, f"not valid YAML ({type(exc).__name__})") from None
    finally:
        loader.dispose()


def short_repr(value: object, limit: int = 60) -> str:
    """``repr(value)`` for a message, never longer than ``limit`` characters.

    Containers are named, not printed: a value read from a file may be large.
    """
    if isinstance(value, dict | list | tuple | set):
        return f"a {type(value).__name__} of {len(value)} items"
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
