"""``--profile NAME``: a cost profile of the TBox, its names shown in ``--help``.

The names are the TBox's data, not the program's: ``--help`` reads them from the bundled
knowledge base when (and only when) the help is printed, so a command that runs pays nothing.
"""

from __future__ import annotations

import argparse


class _ProfileNames:
    """Formats as the bundled TBox's cost profiles, the default one marked."""

    def __str__(self) -> str:
        from affordnav.knowledge.base import bundled

        vocabulary = bundled().vocabulary
        return ", ".join(
            f"{name} (default)" if name == vocabulary.default_profile else name
            for name in sorted(vocabulary.profiles)
        )


def add_profile_option(parser: argparse.ArgumentParser) -> argparse.Action:
    """Add ``--profile NAME`` (default: the TBox's default profile) to ``parser``."""
    action = parser.add_argument(
        "--profile", default=None, metavar="NAME",
        help="cost profile of the TBox; the bundled TBox has %(profile_names)s "
        "(docs/cost-semantics.md; a --tbox may define others)",
    )
    action.profile_names = _ProfileNames()  # type: ignore[attr-defined]  # read by %-format
    return action
