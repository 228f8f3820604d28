"""``affordnav explain SCENE --uncertain``: rank by expected utility over uncertain states.

Two kinds of number appear and each is labelled: the expected utility E[U] of a change
(what ranks it), and the route costs of one certain world, the change's *representative
world* (the most probable world in which it helps), from which its sentence ("4 steps
shorter"), its hypothetical cost and its paths come. The explanation's own baseline is the
*modal world*'s (each uncertain state at its likelier value); docs/uncertainty.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from affordnav.cli import knowledge
from affordnav.cli.output import cost_text, emit, json_number
from affordnav.errors import UsageError
from affordnav.explanation.uncertainty import UncertainCandidate, UncertainExplanation
from affordnav.explanation.verbalize import Labels
from affordnav.validation import load


def run(args: argparse.Namespace) -> int:
    from affordnav.explanation.uncertainty import DEFAULT_EXACT_LIMIT, explain_uncertain

    if args.samples is not None and args.samples < 1:
        raise UsageError("--samples", "must be at least 1")
    if args.reasoner != "native":  # explain_uncertain reasons with the native engine only
        raise UsageError("--reasoner", "--uncertain explains with the native rules only")
    kb = knowledge(args)
    scene = load.load(args.scene, validate=True, engine="native", kb=kb)
    result = explain_uncertain(
        scene, top_k=args.top, profile=args.profile, connectivity=args.connectivity,
        lam=args.lam, ranking=args.ranking, beta=args.beta, validate=False,
        exact_limit=DEFAULT_EXACT_LIMIT if args.exact_limit is None else args.exact_limit,
        samples=args.samples, seed=0 if args.seed is None else args.seed, kb=kb,
    )
    if args.format == "owl":
        from affordnav.outputs.writeback import write_explained_uncertain

        out = Path(args.output) if args.output else None
        print(f"{args.scene} -> {write_explained_uncertain(scene, result, out, args.scene, kb)}")
        return 0
    if args.format == "json":
        text = json.dumps(to_json(result, Path(args.scene).name, kb.vocabulary), indent=2,
                          ensure_ascii=False, allow_nan=False) + "\n"
    else:
        text = to_text(result, kb.vocabulary) + "\n"
    emit(text, args.output, inputs=[args.scene])
    return 0


def _by_change(result: UncertainExplanation) -> dict[tuple[str, str], UncertainCandidate]:
    return {(u.candidate.object_id, u.candidate.affordance): u for u in result.candidates}


def to_json(result: UncertainExplanation, scene_label: str,
            vocab: Labels | None = None) -> dict[str, Any]:
    """The single-change JSON shape (``baseline_cost`` of the modal world, ``utility`` = E[U]),
    each factor with its ``representative_world``, and an ``uncertainty`` object."""
    from affordnav.cli import formats

    data = formats.to_json(result.explanation, scene_label, vocab)
    by_change = _by_change(result)
    for factor in data["factors"]:
        u = by_change[(factor["object"], factor["affordance"])]
        factor["representative_world"] = {
            "probability": u.world_probability,
            "baseline_cost": json_number(u.candidate.baseline_cost),
            "hypothetical_cost": json_number(u.candidate.hypothetical_cost),
        }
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
    return data


def to_text(result: UncertainExplanation, vocab: Labels | None = None) -> str:
    """The hedged sentence, each factor's E[U] and its representative world's costs, then the
    expected utility of every candidate."""
    from affordnav.explanation import verbalize

    ex = result.explanation
    lines = [ex.sentence, "",
             f"baseline cost in the most likely world: {cost_text(ex.baseline_cost)}  "
             f"(profile {ex.profile}, {ex.connectivity}-connected, "
             f"{len(ex.candidates)} candidates)"]
    by_change = _by_change(result)
    for f in ex.factors:
        c = f.candidate
        u = by_change[(c.object_id, c.affordance)]
        lines.append(f"  {f.rank}. {c.affordance} {c.object_id} ({c.object_type}, "
                     f"{c.relation.direction}): expected utility {u.expected_utility:.4g}")
        where = "it helps" if c.hypothetical_cost < c.baseline_cost else "it is undone"
        lines.append(f"     in the likeliest world where {where} (P = {u.world_probability:.2g}): "
                     f"cost {cost_text(c.baseline_cost)} -> {cost_text(c.hypothetical_cost)}"
                     + (", restores the route" if c.restores_feasibility else ""))
        if f.sentence != ex.sentence:
            lines.append(f"     {f.sentence}")
        lines.append(f"     {verbalize.descriptive(c, ex.goal_label, vocab=vocab)}")
        lines.append(f"     {verbalize.counterfactual(c, ex.goal_label, vocab=vocab)}")
    lines += ["", f"expected utility, {result.method} over {result.worlds} worlds "
              f"({len(result.uncertain_states)} uncertain states); P(no route) = "
              f"{result.p_blocked:.3g}"
              + (f"; error <= {result.error_bound:.3g} with confidence "
                 f"{result.confidence:.3g}" if result.method == "sampled" else "")]
    for u in result.candidates:
        lines.append(f"  {u.candidate.affordance} {u.candidate.object_id}: "
                     f"E[U] {u.expected_utility:.4g}, P(undone) {u.p_unfulfilled:.3g}, "
                     f"P(restores) {u.p_restores:.3g}")
    return "\n".join(lines)
