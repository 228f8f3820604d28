"""Results of explaining one timestep: frozen dataclasses with a status enum.

An :class:`Explanation` holds the baseline (C0 and its path), every evaluated candidate in
report order, and the top factors (the candidates with positive utility that made the cut).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from affordnav.errors import ArgumentError
from affordnav.scene.model import Cell, Scene
from affordnav.scene.relations import Relation


class Status(enum.Enum):
    """What the robot can say about its route at this timestep.

    "A change" is one (object, affordance) change for :func:`affordnav.explain` and a set of
    up to k changes for :func:`affordnav.explanation.joint.explain_joint`.
    """

    ROUTE_CLEAR = "route_clear"
    """A route exists and no change makes it shorter."""
    ROUTE_IMPROVABLE = "route_improvable"
    """A route exists; some change would make it shorter."""
    BLOCKED_EXPLAINED = "blocked_explained"
    """No route; at least one change restores one."""
    BLOCKED_UNEXPLAINED = "blocked_unexplained"
    """No route, and no change known to the ontology restores one."""


@dataclass(frozen=True)
class Candidate:
    """One admissible hypothetical change h(x, a): x's unfulfilled affordance a, evaluated."""

    object_id: str
    object_type: str
    affordance: str
    relation: Relation
    baseline_cost: float
    hypothetical_cost: float
    utility: float
    effort: float

    @property
    def restores_feasibility(self) -> bool:
        return math.isinf(self.baseline_cost) and not math.isinf(self.hypothetical_cost)


@dataclass(frozen=True)
class Factor:
    """A reported explanation factor: a ranked candidate with its paths and its sentence."""

    rank: int
    candidate: Candidate
    baseline_path: tuple[Cell, ...]
    hypothetical_path: tuple[Cell, ...]
    sentence: str

    @property
    def object_id(self) -> str:
        return self.candidate.object_id

    @property
    def affordance(self) -> str:
        return self.candidate.affordance

    @property
    def utility(self) -> float:
        return self.candidate.utility

    @property
    def hypothetical_cost(self) -> float:
        return self.candidate.hypothetical_cost

    @property
    def restores_feasibility(self) -> bool:
        return self.candidate.restores_feasibility


@dataclass(frozen=True)
class Explanation:
    """Why the robot cannot (or can only slowly) follow its route, and what would help."""

    scene_name: str
    timestep: int
    goal_label: str
    status: Status
    baseline_cost: float
    baseline_path: tuple[Cell, ...]
    candidates: tuple[Candidate, ...]
    factors: tuple[Factor, ...]
    sentence: str
    profile: str
    connectivity: int
    timings: dict[str, float] = field(default_factory=dict, compare=False)

    @property
    def feasible(self) -> bool:
        return not math.isinf(self.baseline_cost)


def check_belongs(argument: str, scene_name: str, timestep: int, scene: Scene) -> None:
    """An ArgumentError naming ``argument`` if the explanation of ``scene_name`` at
    ``timestep`` is not that of ``scene`` (a picture or a write-back of one timestep's scene
    with another's explanation would mix the two)."""
    if (scene_name, timestep) != (scene.name, scene.timestep):
        raise ArgumentError(argument, f"the explanation of {scene_name!r} t={timestep} does not "
                                      f"belong to scene {scene.name!r} t={scene.timestep}")

