"""``affordnav explain SCENE --joint``: the smallest set of changes that gives the route back."""

from __future__ import annotations

import argparse
import contextlib
import shlex
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

from affordnav.cli.options import at_least
from affordnav.cli.output import cost_text, json_number, report
from affordnav.errors import UsageError
from affordnav.planning.joint import DEFAULT_MAX_CHANGES, Method, TooManySets

if TYPE_CHECKING:
    from affordnav.explanation.joint import JointExplanation
    from affordnav.explanation.result import Explanation

#: the default of ``--method``; it and ``--max-changes`` default to None, so that one given
#: without ``--joint`` is a usage error rather than silently ignored
DEFAULT_METHOD: Method = "auto"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The joint options of ``affordnav explain``."""
    p.add_argument("--joint", action="store_true",
                   help="report the smallest set of changes that together restore (or most "
                   "shorten) the route (docs/joint.md)")
    p.add_argument("--max-changes", type=at_least("--max-changes", 1), default=None, metavar="K",
                   help=f"--joint: at most K changes in the set ({DEFAULT_MAX_CHANGES})")
    p.add_argument("--method", choices=("auto", "layered", "exhaustive"), default=None,
                   help="--joint: solver (auto: the layered search whenever it is exact)")


def method(args: argparse.Namespace) -> Method:
    """``--method`` as given, else the default (argparse has checked the choice)."""
    chosen: Method = args.method or DEFAULT_METHOD
    return chosen


def check_options(args: argparse.Namespace) -> None:
    """``--max-changes`` or ``--method`` without ``--joint`` is a usage error (exit 2)."""
    if args.joint:
        return
    for option, value in (("--max-changes", args.max_changes), ("--method", args.method)):
        if value is not None:
            raise UsageError(option, "applies to a joint explanation only; add --joint")


@contextlib.contextmanager
def option_names() -> Iterator[None]:
    """The joint search's refusals worded with the command's options, not the API's
    parameters (``--max-changes``, ``--method layered``)."""
    try:
        yield
    except TooManySets as exc:
        raise UsageError("--max-changes",
                         exc.reason_naming("--max-changes", "--method layered")) from None


def hint(result: Explanation, scene: str) -> str:
    """The text report's last line when no single change restores the route: --joint may."""
    from affordnav.explanation.result import Status

    if result.status is not Status.BLOCKED_UNEXPLAINED:
        return ""
    return (f"\nhint: a set of changes may give the route back: affordnav explain "
            f"{shlex.quote(scene)} --joint (docs/joint.md)")


def run(args: argparse.Namespace) -> int:
    """Explain one scene jointly and print, write or save the result."""
    from affordnav.cli import knowledge
    from affordnav.explanation.joint import explain_joint
    from affordnav.validation import load

    for option, used in (("--series", args.series is not None), ("--uncertain", args.uncertain)):
        if used:
            raise UsageError("--joint", f"cannot be combined with {option}")
    kb = knowledge(args)
    loaded = load.load_input(args.scene, kb=kb, engine="native")  # one parse, validated once
    scene = loaded.scene
    with option_names():
        result = explain_joint(
            loaded,
            kb=kb,
            max_changes=args.max_changes or DEFAULT_MAX_CHANGES,
            profile=args.profile,
            connectivity=args.connectivity,
            reasoner=args.reasoner,
            method=method(args),
        )
    from affordnav.outputs.writeback import joint_rdfxml, write_explained_joint

    return report(
        args, result, to_json, to_text,
        lambda out, source: write_explained_joint(scene, result, out, source, kb),
        lambda: joint_rdfxml(scene, result, kb),
    )


def to_json(result: JointExplanation, scene_label: str) -> dict[str, Any]:
    """The JSON shape documented in docs/joint.md; ∞ is null."""
    return {
        "scene": scene_label,
        "timestep": result.timestep,
        "status": result.status.value,
        "sentence": result.sentence,
        "members": [
            {
                "object": m.object_id,
                "type": m.object_type,
                "affordance": m.affordance,
                "relation": m.relation.direction,
                "distance": m.relation.distance,
                "effort": m.effort,
            }
            for m in result.members
        ],
        "baseline_cost": json_number(result.baseline_cost),
        "resulting_cost": json_number(result.resulting_cost),
        "total_effort": result.total_effort,
        "restores_feasibility": result.restores_feasibility,
        "max_changes": result.max_changes,
        "method": result.method,
        "profile": result.profile,
        "connectivity": result.connectivity,
        "baseline_path": [list(c) for c in result.baseline_path],
        "resulting_path": [list(c) for c in result.resulting_path],
        "candidates": len(result.candidates),
    }


def to_text(result: JointExplanation) -> str:
    """The sentence, one line per member, then ``cost C0 -> C, effort E``."""
    lines = [result.sentence]
    for m in result.members:
        lines.append(
            f"  {m.affordance} {m.object_id} ({m.object_type}, {m.relation.direction}), "
            f"effort {m.effort:g}"
        )
    lines.append(
        f"cost {cost_text(result.baseline_cost)} -> {cost_text(result.resulting_cost)}, "
        f"effort {result.total_effort:g}  (profile {result.profile}, "
        f"{result.connectivity}-connected, at most {_changes(result.max_changes)}, "
        f"solver {result.method})"
    )
    return "\n".join(lines)


def _changes(k: int) -> str:
    return "1 change" if k == 1 else f"{k} changes"
