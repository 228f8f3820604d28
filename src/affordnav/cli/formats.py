"""How a single-change explanation reads: the documented JSON shape and the text report."""

from __future__ import annotations

from typing import Any

from affordnav.cli.output import cost_text, json_number
from affordnav.explanation import verbalize
from affordnav.explanation.result import Explanation
from affordnav.explanation.verbalize import Labels


def to_json(result: Explanation, scene_label: str, vocab: Labels | None = None) -> dict[str, Any]:
    """The documented JSON shape (README, docs/api.md); ∞ is null. ``vocab``: the words of the
    TBox the explanation was made with (``kb.vocabulary``; default the bundled TBox's)."""
    return {
        "scene": scene_label,
        "timestep": result.timestep,
        "baseline_cost": json_number(result.baseline_cost),
        "factors": [
            {
                "rank": f.rank,
                "object": f.candidate.object_id,
                "type": f.candidate.object_type,
                "affordance": f.candidate.affordance,
                "relation": f.candidate.relation.direction,
                "hypothetical_cost": json_number(f.candidate.hypothetical_cost),
                "utility": f.candidate.utility,
                "restores_feasibility": f.candidate.restores_feasibility,
                "sentence": f.sentence,
                "descriptive": verbalize.descriptive(f.candidate, result.goal_label,
                                                     vocab=vocab),
                "counterfactual": verbalize.counterfactual(f.candidate, result.goal_label,
                                                           vocab=vocab),
                "distance": f.candidate.relation.distance,
                "effort": f.candidate.effort,
                "hypothetical_path": [list(c) for c in f.hypothetical_path],
            }
            for f in result.factors
        ],
        "status": result.status.value,
        "sentence": result.sentence,
        "profile": result.profile,
        "connectivity": result.connectivity,
        "baseline_path": [list(c) for c in result.baseline_path],
        "candidates": len(result.candidates),
    }


def to_text(result: Explanation, vocab: Labels | None = None) -> str:
    """The text report; ``vocab`` as in :func:`to_json`."""
    lines = [result.sentence, "", f"baseline cost: {cost_text(result.baseline_cost)}  "
             f"(profile {result.profile}, "
             f"{result.connectivity}-connected, {len(result.candidates)} candidates)"]
    for f in result.factors:
        c = f.candidate
        lines.append(
            f"  {f.rank}. {c.affordance} {c.object_id} ({c.object_type}, "
            f"{c.relation.direction}): cost {cost_text(c.hypothetical_cost)}, utility {c.utility:g}"
            + (", restores the route" if c.restores_feasibility else "")
        )
        if f.sentence != result.sentence:
            lines.append(f"     {f.sentence}")
        lines.append(f"     {verbalize.descriptive(c, result.goal_label, vocab=vocab)}")
        lines.append(f"     {verbalize.counterfactual(c, result.goal_label, vocab=vocab)}")
    return "\n".join(lines)
