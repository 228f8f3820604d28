"""``affordnav render SCENE -o out.png``: explain a scene (or, with ``--joint``, find the set of
changes) and draw the explanation.

The picture's format follows the output's suffix: ``.png`` (default), ``.svg``, ``.pdf``,
``.jpg``/``.jpeg``; ``-o -`` writes PNG to standard output (and the messages to stderr).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from affordnav.cli import COMMANDS
from affordnav.cli.options import MAX_TOP, at_least
from affordnav.cli.profiles import add_profile_option


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "render",
        help=COMMANDS["render"],
        description="The format follows OUT's suffix: .png, .svg, .pdf, .jpg or .jpeg; "
        "'-o -' writes PNG to standard output.",
    )
    p.add_argument("scene", metavar="SCENE")
    p.add_argument("-o", "--output", default=None, metavar="OUT.png",
                   help="where to write the picture (default: <scene stem>.png beside SCENE)")
    p.add_argument("--connectivity", type=int, choices=(4, 8), default=4)
    add_profile_option(p)
    p.add_argument("--top", type=at_least("--top", 1, MAX_TOP), default=2, metavar="K",
                   help="number of factors to report (the top one is drawn)")
    from affordnav.cli import joint

    joint.add_arguments(p)  # --joint: draw the route after the smallest set of changes
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from affordnav.cli import joint, knowledge
    from affordnav.errors import ArgumentError, UsageError
    from affordnav.explanation.explainer import explain
    from affordnav.explanation.joint import JointExplanation, explain_joint
    from affordnav.explanation.result import Explanation
    from affordnav.outputs.render import format_for, render_bytes
    from affordnav.validation import load
    from affordnav.writing.atomic import atomic_write_bytes, check_target, refuse_inputs

    joint.check_options(args)  # --max-changes or --method without --joint: exit 2
    source = Path(args.scene)
    to_stdout = args.output == "-"
    target = None if to_stdout else (
        Path(args.output) if args.output else source.with_suffix(".png"))
    fmt = "png"
    if target is not None:  # refused now, not after the explanation
        refuse_inputs(target, [source])
        try:
            fmt = format_for(target)
        except ArgumentError as exc:
            raise UsageError("-o", exc.reason) from None
        check_target(target, inputs=[source])
    kb = knowledge(args)
    loaded = load.load_input(source, kb=kb, engine="native")  # one parse, validated once
    result: Explanation | JointExplanation
    if args.joint:
        with joint.option_names():
            result = explain_joint(loaded, kb=kb, profile=args.profile,
                                   connectivity=args.connectivity,
                                   max_changes=args.max_changes or joint.DEFAULT_MAX_CHANGES,
                                   method=joint.method(args))
    else:
        result = explain(loaded, kb=kb, top_k=args.top, profile=args.profile,
                         connectivity=args.connectivity)
    data = render_bytes(loaded.scene, result, fmt, kb=kb)
    report = sys.stderr if to_stdout else sys.stdout
    print(result.sentence, file=report)
    if target is None:
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
        return 0
    written = atomic_write_bytes(target, data, inputs=[source])
    print(f"{source} -> {written}", file=report)
    return 0
