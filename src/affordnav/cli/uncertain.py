"""``affordnav explain SCENE --uncertain``: rank by expected utility over uncertain states."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from affordnav.cli import knowledge
from affordnav.cli.output import emit
from affordnav.errors import UsageError
from affordnav.validation import load


def run(args: argparse.Namespace) -> int:
    from affordnav.cli.formats import to_json, to_text
    from affordnav.explanation.uncertainty import explain_uncertain

    if args.samples is not None and args.samples < 1:
        raise UsageError("--samples", "must be at least 1")
    kb = knowledge(args)
    scene = load.load(args.scene, validate=True, engine="native", kb=kb)
    result = explain_uncertain(
        scene, top_k=args.top, profile=args.profile, connectivity=args.connectivity,
        lam=args.lam, ranking=args.ranking, beta=args.beta, validate=False,
        exact_limit=args.exact_limit, samples=args.samples, seed=args.seed, kb=kb,
    )
    if args.format == "owl":
        from affordnav.outputs.writeback import write_explained_uncertain

        out = Path(args.output) if args.output else None
        print(f"{args.scene} -> {write_explained_uncertain(scene, result, out, args.scene, kb)}")
        return 0
    if args.format == "json":
        data: dict[str, Any] = to_json(result.explanation, Path(args.scene).name)
        data["uncertainty"] = {
            "method": result.method,
            "worlds": result.worlds,
            "uncertain_states": [list(s) for s in result.uncertain_states],
            "ignored_states": [list(s) for s in result.ignored_states],
            "p_blocked": result.p_blocked,
            "error_bound": result.error_bound,
            "confidence": result.confidence,
            "candidates": [
                {"object": u.candidate.object_id, "affordance": u.candidate.affordance,
                 "expected_utility": u.expected_utility, "p_unfulfilled": u.p_unfulfilled,
                 "p_restores": u.p_restores}
                for u in result.candidates
            ],
        }
        text = json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    else:
        lines = [to_text(result.explanation), "",
                 f"expected utility, {result.method} over {result.worlds} worlds "
                 f"({len(result.uncertain_states)} uncertain states); P(no route) = "
                 f"{result.p_blocked:.3g}"
                 + (f"; error <= {result.error_bound:.3g} with confidence "
                    f"{result.confidence:.3g}" if result.method == "sampled" else "")]
        for u in result.candidates:
            lines.append(f"  {u.candidate.affordance} {u.candidate.object_id}: "
                         f"E[U] {u.expected_utility:.4g}, P(undone) {u.p_unfulfilled:.3g}, "
                         f"P(restores) {u.p_restores:.3g}")
        text = "\n".join(lines) + "\n"
    emit(text, args.output, inputs=[args.scene])
    return 0
