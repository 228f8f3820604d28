"""Effort-aware ranking: the modes, their formulas, and scenes where they disagree."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from affordnav.explanation import ranking
from affordnav.explanation.explainer import explain
from affordnav.explanation.result import Candidate
from affordnav.knowledge.base import bundled
from affordnav.scene.relations import Relation

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "effort"
REL = Relation("front", "near", 1.0, "in front of me")


def _build_module():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("build_effort", EXAMPLES / "build_effort.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SCENES = {s.name: s for s in _build_module().scenes()}


def _order(name: str, mode: ranking.Mode, beta: float = 1.0) -> list[tuple[str, str]]:
    result = explain(SCENES[name], ranking=mode, beta=beta, validate=False)
    return [(c.object_id, c.affordance) for c in result.candidates]


def test_efforts_come_from_the_tbox() -> None:
    v = bundled().vocabulary
    # the ordering: stepping aside < opening < moving a chair < moving a cabinet
    assert (
        v.effort("person", "can_step_aside")
        < v.effort("door", "openable")
        < v.effort("chair", "movable")
        < v.effort("cabinet", "movable")
    )


def test_blocked_scene_utility_prefers_the_shorter_route_effort_the_easier_change() -> None:
    # both restore a route (U = Λ); utility breaks the tie by the shorter route (chair: 10
    # steps vs 14), the effort modes by the effort (cabinet open 2 < chair 3)
    assert _order("blocked", "utility")[0] == ("chair_1", "movable")
    assert _order("blocked", "effort")[0] == ("cabinet_1", "openable")
    assert _order("blocked", "lexicographic")[0] == ("cabinet_1", "openable")


def test_detour_scene_beta_decides() -> None:
    # chair: saves 11, effort 3; person: saves 7, effort 1
    assert _order("detour", "utility")[0] == ("chair_1", "movable")
    assert _order("detour", "effort", beta=1.0)[0] == ("chair_1", "movable")  # 8 > 6
    assert _order("detour", "effort", beta=3.0)[0] == ("person_1", "can_step_aside")  # 2 < 4
    assert _order("detour", "lexicographic")[0] == ("person_1", "can_step_aside")
    result = explain(SCENES["detour"], ranking="effort", beta=3.0, validate=False)
    assert result.sentence.startswith("Could the person in front of me please step aside")


def test_default_is_the_papers_utility_order() -> None:
    for scene in SCENES.values():
        default = explain(scene, validate=False)
        assert default == explain(scene, ranking="utility", validate=False)
        assert list(default.candidates) == ranking.rank(default.candidates)


def test_effort_mode_with_beta_zero_is_utility() -> None:
    for scene in SCENES.values():
        assert explain(scene, ranking="effort", beta=0.0, validate=False) == explain(
            scene, validate=False
        )


def test_bad_mode_and_beta_refused() -> None:
    with pytest.raises(ValueError, match="^ranking: must be "):
        explain(SCENES["blocked"], ranking="cheapest", validate=False)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="beta"):
        explain(SCENES["blocked"], ranking="effort", beta=-1.0, validate=False)
    with pytest.raises(ValueError, match="beta"):
        ranking.rank_by([], "effort", math.inf)


def test_factors_still_need_positive_utility() -> None:
    # a heavy β reorders, but a change that does not help never becomes a factor
    result = explain(SCENES["blocked"], ranking="effort", beta=500.0, validate=False)
    assert all(f.candidate.utility > 0 for f in result.factors)


def _cand(oid: str, c0: float, c: float, effort: float) -> Candidate:
    return Candidate(oid, "chair", "movable", REL, c0, c, ranking.utility(c0, c), effort)


costs = st.one_of(st.just(math.inf), st.floats(1, 100))
cands = st.lists(
    st.builds(_cand, st.sampled_from(["a", "b", "c", "d"]), costs, costs, st.floats(0, 10)),
    max_size=8,
)


@given(cands, st.floats(0, 50))
def test_modes_are_permutations_with_documented_keys(cs: list[Candidate], beta: float) -> None:
    for mode in ranking.MODES:
        out = ranking.rank_by(cs, mode, beta)
        assert sorted(map(id, out)) == sorted(map(id, cs))
    eff = ranking.rank_by(cs, "effort", beta)
    scores = [c.utility - beta * c.effort for c in eff]
    assert scores == sorted(scores, reverse=True)
    lex = ranking.rank_by(cs, "lexicographic", beta)
    keys = [(-ranking.effect_class(c), c.effort) for c in lex]
    assert keys == sorted(keys)
    # every restoring change comes before every merely shortening one in lexicographic order
    classes = [ranking.effect_class(c) for c in lex]
    assert classes == sorted(classes, reverse=True)


def test_example_files_are_what_the_script_builds() -> None:
    from affordnav.validation import load

    for scene in SCENES.values():
        for suffix in (".owl", ".json"):
            assert load.load(EXAMPLES / f"{scene.name}{suffix}") == scene
