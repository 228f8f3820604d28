"""The knowledge base's data model: what the TBox says about types, affordances and costs.

Plain frozen dataclasses with no RDF in them, so that a compiled knowledge base read back
from the on-disk cache needs neither rdflib nor the TBox file (``knowledge/tbox.py`` builds
them from the TBox graph).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

from affordnav.errors import UnknownName

# -- names ---------------------------------------------------------------------------------


def snake_case(local_name: str) -> str:
    """``CanStepAside`` → ``can_step_aside``; ``GridMap`` → ``grid_map``."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", local_name)
    return spaced.lower()


def local_name(iri: str) -> str:
    """The part of an IRI after the last ``#`` or ``/``."""
    return re.split(r"[#/]", str(iri))[-1]


def name_of(iri: str) -> str:
    """The Python/JSON name of a type or affordance class IRI."""
    return snake_case(local_name(iri))


# -- data classes --------------------------------------------------------------------------


@dataclass(frozen=True)
class AffordanceInfo:
    """An affordance class with its state names, verb forms and default effort."""

    name: str
    iri: str
    label: str
    verb: str
    past_participle: str
    fulfilled_label: str
    unfulfilled_label: str
    effort: float
    #: the object acts itself (``an:performedByObject true``): it is asked to ("Could the
    #: person … please step aside?"), not acted upon
    performed_by_object: bool = False

    def state_label(self, fulfilled: bool) -> str:
        """The name of the state: ``"open"`` / ``"closed"`` for openable."""
        return self.fulfilled_label if fulfilled else self.unfulfilled_label


@dataclass(frozen=True)
class ObjectTypeInfo:
    """An object type (a subclass of an:SemanticObject) and the affordances it admits."""

    name: str
    iri: str
    label: str
    affordances: tuple[str, ...]
    #: no other object type specialises this one
    leaf: bool = True
    #: how ``render`` draws its objects (an:displayColour "#rrggbb", an:displayMarker), if
    #: the type or an ancestor says
    colour: str | None = None
    marker: str | None = None
    #: the names of the object types this one specialises (its ancestors that are object
    #: types): a scene object's type is the most specific object type it is typed with
    supertypes: tuple[str, ...] = ()


@dataclass(frozen=True)
class SpatialRelations:
    """The robot-centred relations as the TBox defines them (docs/relations.md): how the robot
    says each direction, and up to which distance each distance relation holds."""

    #: direction name (the local name of an an:DirectionRelation individual) → its an:phrase
    phrases: Mapping[str, str]
    #: (name, an:maxDistanceToRobot in cells, inclusive), nearest first; the last one, the
    #: relation without a bound, holds beyond them all (``math.inf``)
    distances: tuple[tuple[str, float], ...]

    def distance_of(self, cells: float) -> str:
        """The distance relation of an object whose nearest cell is ``cells`` away."""
        for name, bound in self.distances:
            if cells <= bound:
                return name
        return self.distances[-1][0]


@dataclass(frozen=True)
class CostRule:
    """The cell costs of one object type in one profile (``math.inf`` = impassable)."""

    type_name: str
    iri: str
    blocked_cost: float
    cleared_cost: float

    def cost(self, passable: bool) -> float:
        """What entering a cell of an object of this type costs, passable or not."""
        return self.cleared_cost if passable else self.blocked_cost


@dataclass(frozen=True)
class PassabilityCriterion:
    """How a profile decides that an object no longer blocks its cells.

    Exactly one of ``passable_class`` (a class the SWRL rules conclude, e.g. an:PassableObject)
    and ``query`` (the name of a bundled ``.rq`` whose ``?object`` rows are the passable
    objects) is set.
    """

    name: str
    iri: str
    label: str
    passable_class: str | None
    query: str | None


@dataclass(frozen=True)
class CostProfile:
    """A cost profile: a passability criterion, the free-cell cost, a cost rule per type."""

    name: str
    iri: str
    label: str
    criterion: PassabilityCriterion
    is_default: bool
    free_cell_cost: float
    rules: Mapping[str, CostRule]

    def rule(self, type_name: str) -> CostRule:
        try:
            return self.rules[type_name]
        except KeyError:
            raise UnknownName(
                "type_name", f"cost profile {self.name!r} has no cost rule for object type "
                f"{type_name!r} (types: {', '.join(sorted(self.rules))})") from None

    def cell_cost(self, type_name: str, passable: bool) -> float:
        """The cost of entering a cell an object of ``type_name`` occupies."""
        return self.rule(type_name).cost(passable)


@dataclass(frozen=True)
class Vocabulary:
    """Everything the code needs from the TBox data, keyed by snake_case names."""

    types: Mapping[str, ObjectTypeInfo]
    affordances: Mapping[str, AffordanceInfo]
    profiles: Mapping[str, CostProfile]
    default_profile: str
    landmarks: Mapping[str, str]
    efforts: Mapping[tuple[str, str], float]
    #: skos:definition of every term that has one, by IRI
    definitions: Mapping[str, str]
    relations: SpatialRelations

    def profile(self, name: str | None = None) -> CostProfile:
        """The named profile, or the default one."""
        key = self.default_profile if name is None else name
        try:
            return self.profiles[key]
        except (KeyError, TypeError):  # TypeError: a name that is no string nor hashable
            known = ", ".join(sorted(self.profiles))
            raise UnknownName("profile", f"unknown cost profile {key!r} (known: {known})") \
                from None

    def effort(self, type_name: str, affordance: str) -> float:
        """The intervention effort of fulfilling ``affordance`` on an object of ``type_name``."""
        if type_name not in self.types:
            raise UnknownName("type_name", f"unknown object type {type_name!r} (known: "
                                           f"{', '.join(sorted(self.types))})")
        admitted = self.types[type_name].affordances
        if affordance not in admitted:
            raise UnknownName("affordance", f"object type {type_name!r} does not admit "
                              f"affordance {affordance!r} (it admits: {', '.join(admitted)})")
        return self.efforts[(type_name, affordance)]

    def type_iri(self, name: str) -> str:
        return self.types[name].iri

    def affordance_iri(self, name: str) -> str:
        return self.affordances[name].iri

    def type_name(self, iri: str) -> str:
        """The name of an object type class IRI; ``KeyError`` if it is not a type."""
        for info in self.types.values():
            if info.iri == str(iri):
                return info.name
        raise KeyError(f"{iri} is not an object type of the TBox")

    def affordance_name(self, iri: str) -> str:
        """The name of an affordance class IRI; ``KeyError`` if it is not an affordance."""
        for info in self.affordances.values():
            if info.iri == str(iri):
                return info.name
        raise KeyError(f"{iri} is not an affordance class of the TBox")

    def definition(self, iri: str) -> str:
        """The skos:definition of a TBox term (empty if it has none)."""
        return self.definitions.get(str(iri), "")
