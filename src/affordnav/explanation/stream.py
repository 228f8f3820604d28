"""Explaining a robot's timesteps O_t → O_{t+1} incrementally, exactly as from scratch.

:class:`Explainer` keeps what one timestep built — the ABox as per-individual triple sets,
the rules' inferences and the SPARQL candidates per object, the cost map and the costed
changes per candidate — and :meth:`Explainer.update` patches only what a change touches:

- the changed objects' triples (built by ``scene_to_graph`` for that object alone, so they
  are the writer's own triples), the robot's and the timestep's; relations of every object
  are recomputed from the new pose;
- SHACL on a subgraph (context + changed individuals) with those individuals as focus nodes;
- the SWRL rules and the candidate query on each changed object's chunk (the TBox rules are
  object-local: every rule body joins one object, its affordances and the scene — checked
  once against full inference when the explainer is built);
- the cost-map cells the changed objects covered or cover, and the costed change of each
  candidate whose footprint touches such a cell.

The planning and the ranking then run through
:func:`affordnav.explanation.explainer.evaluate_candidates` and
:func:`affordnav.explanation.explainer.assemble`, so ``update`` returns an :class:`Explanation`
equal to ``explain(scene)`` of the same scene (tests check this step by step). See docs/stream.md.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from rdflib import Graph, Literal, URIRef
from rdflib.graph import ReadOnlyGraphAggregate
from rdflib.namespace import RDF, RDFS, XSD
from rdflib.term import Node

from affordnav import arguments
from affordnav.errors import ArgumentError, ValidationFailed
from affordnav.explanation import ranking as ranking_
from affordnav.explanation.explainer import (
    Clock,
    assemble,
    check_connectivity,
    evaluate_candidates,
    reason,
    resolve_profile,
)
from affordnav.explanation.result import Explanation
from affordnav.explanation.verbalize import goal_phrase
from affordnav.graph_index import graph_of
from affordnav.knowledge import vocab
from affordnav.knowledge.base import KnowledgeBase, bundled, or_bundled
from affordnav.planning.baseline import Baseline
from affordnav.planning.counterfactual import Change
from affordnav.reasoning.candidates import CandidatePair, admissible_candidates
from affordnav.reasoning.costs import CostMap, cells_after_change, free_costs, occupied_cell_cost
from affordnav.reasoning.semantics import object_facts, object_semantics, placed_facts
from affordnav.scene import io
from affordnav.scene.model import Cell, GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.owl_io import (
    object_local_name,
    relation_triples,
    scene_iri,
    scene_to_graph,
)
from affordnav.scene.relations import relation_in, relation_terms

Triple = tuple[Node, Node, Node]
RELATION_PROPS = frozenset({vocab.hasDirection, vocab.hasDistance, vocab.distanceToRobot})
ROBOT_PROPS = frozenset({vocab.atCell, vocab.heading})
TASK_PROPS = frozenset({vocab.hasTask, vocab.startCell, vocab.goalCell, vocab.goalLabel,
                        vocab.goalLandmark})


# -- changes -------------------------------------------------------------------------------


@dataclass(frozen=True)
class MoveRobot:
    """The robot is now on ``cell`` (facing ``heading``, or as before)."""

    cell: Cell
    heading: Heading | None = None


@dataclass(frozen=True)
class PutObject:
    """An object appeared, or an existing one (same id) changed in any way."""

    obj: SceneObject


@dataclass(frozen=True)
class MoveObject:
    """An object now covers ``cells``."""

    object_id: str
    cells: tuple[Cell, ...]


@dataclass(frozen=True)
class SetState:
    """Someone changed an affordance state (e.g. opened the cabinet)."""

    object_id: str
    affordance: str
    state: bool


@dataclass(frozen=True)
class RemoveObject:
    """An object is gone."""

    object_id: str


@dataclass(frozen=True)
class SetTask:
    """The robot has a new errand (a new goal, or a new start)."""

    task: Task


SceneChange = MoveRobot | PutObject | MoveObject | SetState | RemoveObject | SetTask


def apply_changes(scene: Scene, changes: Iterable[SceneChange]) -> Scene:
    """The scene after ``changes`` (in order); the timestep is left as it is."""
    if isinstance(changes, str | bytes) or not isinstance(changes, Iterable):
        raise ArgumentError("changes", f"expected a Scene or a list of scene changes, got "
                                       f"{arguments.shown(changes)}; put one change in a list")
    for i, ch in enumerate(changes):
        try:
            scene = _apply(scene, ch)
        except ArgumentError as exc:  # named by the change, not by the method it called
            raise type(exc)(f"changes[{i}]", exc.reason) from None
    return scene


def _apply(scene: Scene, ch: SceneChange) -> Scene:
    """The scene after one change."""
    if isinstance(ch, MoveRobot):
        return scene.with_robot(ch.cell, ch.heading)
    if isinstance(ch, PutObject):
        known = any(o.id == ch.obj.id for o in scene.objects)
        return scene.replace_object(ch.obj) if known else scene.with_object(ch.obj)
    if isinstance(ch, MoveObject):
        return scene.move_object(ch.object_id, ch.cells)
    if isinstance(ch, SetState):
        return scene.with_state(ch.object_id, ch.affordance, ch.state)
    if isinstance(ch, RemoveObject):
        return scene.without_object(ch.object_id)
    if isinstance(ch, SetTask):
        return replace(scene, task=ch.task)
    raise ArgumentError("change", f"not a scene change: {arguments.shown(ch)}")


def diff(old: Scene, new: Scene) -> list[SceneChange] | None:
    """The changes that turn ``old`` into ``new``; ``None`` if the map or the name differ."""
    if (old.map, old.name) != (new.map, new.name):
        return None
    out: list[SceneChange] = []
    if old.task != new.task:
        out.append(SetTask(new.task))
    if old.robot != new.robot:
        out.append(MoveRobot(new.robot.cell, new.robot.heading))
    before = {o.id: o for o in old.objects}
    after = {o.id: o for o in new.objects}
    out.extend(RemoveObject(i) for i in before if i not in after)
    for obj in new.objects:
        prev = before.get(obj.id)
        if prev is None or prev != obj:
            out.extend(_refine(prev, obj))
    return out


def _refine(prev: SceneObject | None, obj: SceneObject) -> list[SceneChange]:
    """The most specific change(s) from ``prev`` to ``obj`` (for saying what happened)."""
    if prev is None or prev.type != obj.type or prev.probabilities != obj.probabilities:
        return [PutObject(obj)]
    if set(prev.affordances) != set(obj.affordances):
        return [PutObject(obj)]
    out: list[SceneChange] = []
    if prev.cells != obj.cells:
        out.append(MoveObject(obj.id, obj.cells))
    out.extend(
        SetState(obj.id, a, s) for a, s in obj.affordances.items() if prev.affordances[a] != s
    )
    return out


# -- the explainer -------------------------------------------------------------------------


@dataclass(frozen=True)
class _Chunk:
    """One object's ABox triples (without relations and cells), relations, cells."""

    triples: frozenset[Triple]
    relations: frozenset[Triple]
    cells: tuple[Cell, ...]


#: what ``Explainer``'s ``scene`` must be, as its ArgumentError says
_A_SCENE = "a Scene (affordnav.load_scene reads one)"


class Explainer:
    """Explains one timestep after another, re-deriving only what changed.

    ``update`` returns an Explanation equal to :func:`affordnav.explanation.explainer.explain`
    of the new scene with the same options. A change of map or scene name rebuilds from
    scratch (so does a new task when a rule reads the task).
    """

    _scene: Scene
    _explanation: Explanation

    def __init__(
        self,
        scene: Scene,
        *,
        top_k: int = 2,
        profile: str | None = None,
        connectivity: int = 4,
        lam: float = ranking_.DEFAULT_LAMBDA,
        ranking: ranking_.Mode = "utility",
        beta: float = ranking_.DEFAULT_BETA,
        validate: bool = True,
        base_dir: str | Path | None = None,
        kb: KnowledgeBase | None = None,
    ) -> None:
        arguments.instance("scene", scene, Scene, _A_SCENE)
        top_k = arguments.integer("top_k", top_k, 1)
        connectivity = check_connectivity(connectivity)
        ranking_.check_mode(ranking, beta)
        ranking_.check_lambda(lam)
        self.top_k, self.connectivity, self.lam = top_k, connectivity, lam
        self.ranking, self.beta = ranking, beta
        self.validate, self.base_dir = validate, base_dir
        self.kb = or_bundled(kb)
        self.profile = resolve_profile(profile, self.kb)
        self.semantics = object_semantics(self.kb)
        self.rebuilds = 0
        self._setup(scene)

    # -- public ---------------------------------------------------------------------------
    @property
    def scene(self) -> Scene:
        return self._scene

    @property
    def explanation(self) -> Explanation:
        return self._explanation

    @property
    def pairs(self) -> tuple[CandidatePair, ...]:
        """The admissible candidates in the candidate query's order."""
        return self._ordered_pairs()

    @property
    def local_rules(self) -> bool:
        """Whether per-object inference reproduced full inference (else updates re-infer all)."""
        return self._local

    def update(
        self, changes: Sequence[SceneChange] | Scene, *, timestep: int | None = None
    ) -> Explanation:
        """Move to the next timestep: apply ``changes`` (or take the given scene) and explain.

        The timestep becomes ``timestep``, else the given scene's, else the current one + 1.
        An update that fails (SHACL, or with ``validate=False`` a scene the planner cannot
        use) leaves the explainer at the last good timestep.
        """
        if timestep is not None:  # an integer >= 0, as in every scene file
            timestep = arguments.integer("timestep", timestep, 0)
        if isinstance(changes, Scene):
            new = changes if timestep is None else replace(changes, timestep=timestep)
            delta = diff(self._scene, new)
            if delta is None:
                self._transaction(lambda: self._setup(new))
                self.rebuilds += 1
                return self._explanation
        else:
            t = self._scene.timestep + 1 if timestep is None else timestep
            new = replace(apply_changes(self._scene, changes), timestep=t)
        if _only_timestep_differs(self._scene, new):
            # the same world at a later time: the explanation is the same but for its timestep
            # (a recorded run republishes unchanged perception many times a second)
            if new.timestep != self._scene.timestep:
                self._patch_timestep(new)
            self._scene = new
            self._explanation = replace(self._explanation, timestep=new.timestep, timings={})
            return self._explanation
        self._transaction(lambda: self._patch(new))
        return self._explanation

    def _transaction(self, step: Callable[[], None]) -> None:
        """Run ``step``; if it fails, build the last good timestep again (its state may be
        half patched: ``scene`` the new one, ``explanation`` the old) and re-raise."""
        old, rebuilds = self._scene, self.rebuilds
        try:
            step()
        except ValidationFailed:
            self.rebuilds = rebuilds  # the state is the last good one: reason() raised before
            raise  # anything was set, or _patch built that timestep again
        except Exception:
            self._setup(old)
            self.rebuilds = rebuilds
            raise

    def abox(self) -> Graph:
        """The current ABox, triple for triple what ``scene_to_graph(scene)`` builds."""
        old, now = self._ns_base, scene_iri(self._scene)
        g = Graph()
        for prefix, ns in scene_to_graph_prefixes(self._base_graph):
            g.bind(prefix, ns)
        for s, p, o in self._all_triples():
            g.add((_rename(s, old, now), p, _rename(o, old, now)))
        return g

    def inferred(self) -> Graph:
        """The rules' inferences for the current scene (names as in :meth:`abox`)."""
        old, now = self._ns_base, scene_iri(self._scene)
        g = Graph()
        for triples in [self._inf_context, *self._inferred.values()]:
            for s, p, o in triples:
                g.add((_rename(s, old, now), p, _rename(o, old, now)))
        return g

    def save(self, path: str | Path) -> Path:
        """Write the current timestep as its own ABox (``.owl``) or JSON scene."""
        target = Path(path)
        io.save(self._scene, target, kb=self.kb)
        return target

    # -- building -------------------------------------------------------------------------
    def _setup(self, scene: Scene) -> None:
        """Everything from scratch (the first timestep, or after a map/task change)."""
        clock = Clock()
        reasoned = reason(scene, self.profile, kb=self.kb, validate=self.validate,
                          source=scene.name, clock=clock)
        self._scene = scene
        self._ns_base = scene_iri(scene)
        self._ns = self._ns_base + "#"
        self._t_ns = scene.timestep
        self._base_graph = reasoned.abox
        self._scene_node = URIRef(self._ns + "scene")
        self._robot_node = URIRef(self._ns + "robot")
        self._onto = URIRef(self._ns_base)
        chunks: dict[str, _Chunk] = {}
        in_chunks: set[Triple] = set()
        for obj in scene.objects:
            chunk = self._chunk_of(reasoned.abox, obj)
            chunks[obj.id] = chunk
            in_chunks |= chunk.triples | chunk.relations
        cell_nodes = {self._cell_node(c) for c in self._cells_used(scene)}
        self._cell_triples: dict[Cell, frozenset[Triple]] = {}
        for c in self._cells_used(scene):
            node = self._cell_node(c)
            self._cell_triples[c] = frozenset(reasoned.abox.triples((node, None, None)))
        # the context (scene, map, robot, task, landmark and their cells) as one graph,
        # patched in place; a changed object is reasoned over the context plus its chunk
        self._ctx = graph_of(
            [t for t in reasoned.abox if t not in in_chunks and t[0] not in cell_nodes]
            + [t for c in self._context_cells(scene) for t in self._cell_triples[c]])
        self._chunks = chunks
        self._cell_users = Counter(self._cells_used(scene))
        # rules: per object, checked against the full inference once
        self._templates = object_facts(self.kb)
        self._inf_context = frozenset(self._infer(self._ctx))
        self._inferred = {o.id: frozenset(self._infer_chunk(o.id, self._chunk_part(o.id)))
                          for o in scene.objects}
        full = set(reasoned.inferred)
        self._local = full == set(self._inf_context).union(*self._inferred.values())
        self._rules_read_pose = _rules_read(self.kb, RELATION_PROPS | ROBOT_PROPS)
        self._rules_read_task = _rules_read(self.kb, TASK_PROPS, vocab.NavigationTask)
        self._shapes_read_relations = _shapes_read(self.kb, RELATION_PROPS)
        self._shapes_per_object = _shapes_per_object(self.kb)
        self._pairs: dict[str, tuple[CandidatePair, ...]] = {o.id: () for o in scene.objects}
        for p in reasoned.pairs:
            self._pairs[p.object_id] = self._pairs[p.object_id] + (p,)
        # planning state
        self._object_costs = {o.id: self._object_cost(o) for o in scene.objects}
        self._occupants: dict[Cell, set[str]] = {}
        for o in scene.objects:
            for c in o.cells:
                self._occupants.setdefault(c, set()).add(o.id)
        self._free = free_costs(scene.map, self.profile)
        costs = self._free.copy()
        for cell in self._occupants:
            self._set_cell(costs, scene.map, cell)
        costs[scene.map.walls] = math.inf
        self._costs = costs
        self._changes: dict[tuple[str, str], Change] = {}
        self._plan: Baseline | None = None
        self._finish(scene, clock)

    def _patch(self, new: Scene) -> None:
        clock = Clock()
        old = self._scene
        before = {o.id: o for o in old.objects}
        after = {o.id: o for o in new.objects}
        # unchanged objects are usually the same instances: compare identity first
        touched = {i for i in before.keys() | after.keys()
                   if before.get(i) is not after.get(i) and before.get(i) != after.get(i)}
        robot_moved = old.robot != new.robot
        task_changed = old.task != new.task
        if task_changed and self._rules_read_task:
            self.rebuilds += 1  # a rule reads the task: nothing per object can be kept
            self._setup(new)
            return
        with clock.stage("abox"):
            previous = {i: self._chunks.pop(i) for i in touched if i in before}
            for i in touched:
                if i in before:
                    self._cell_users.subtract(before[i].cells)
            rebuilt: set[str] = set()  # chunks built afresh, relations included
            states_only = touched <= before.keys() & after.keys() and not (
                robot_moved or task_changed)  # (checked per object below)
            for i in touched & after.keys():
                if i in previous and _only_states_differ(before[i], after[i]):
                    # a state changed: patch the an:fulfilled literals, nothing else moves
                    self._chunks[i] = self._with_states(previous[i], after[i])
                else:
                    states_only = False
                    mini = Scene(GridMap.empty(1, 1), new.robot, new.task, (after[i],),
                                 self._t_ns, new.name)
                    self._chunks[i] = self._chunk_of(scene_to_graph(mini, self.kb), after[i])
                    rebuilt.add(i)
                self._cell_users.update(after[i].cells)
                for c in after[i].cells:
                    self._ensure_cell(c)
            if robot_moved:
                self._cell_users.subtract([old.robot.cell])
                self._cell_users.update([new.robot.cell])
                self._ensure_cell(new.robot.cell)
                self._patch_robot(new)
                for obj in new.objects:
                    if obj.id not in rebuilt:
                        chunk = self._chunks[obj.id]
                        first = next(iter(chunk.relations), None)  # (object, rel, value)
                        node = first[0] if first and isinstance(first[0], URIRef) else None
                        self._chunks[obj.id] = _Chunk(
                            chunk.triples, self._relations(obj, new.robot, node), chunk.cells)
            if task_changed:
                self._cell_users.subtract([old.task.start, old.task.goal])
                self._cell_users.update([new.task.start, new.task.goal])
                for c in (new.task.start, new.task.goal):
                    self._ensure_cell(c)
                self._patch_task(new)
            if robot_moved or task_changed:
                self._patch_context_cells(old, new)
            if new.timestep != old.timestep:
                self._patch_timestep(new)
            self._cell_users = +self._cell_users  # drop cells nobody uses any more
        present = sorted(touched & after.keys())
        self._scene = new
        with clock.stage("abox"):
            parts = {i: self._chunk_part(i) for i in present}
        if self.validate and (present or robot_moved or task_changed or (
                touched and not self._shapes_per_object)):
            with clock.stage("validation"):
                # after a state change only an:fulfilled statements (and the timestep's) differ
                # from a scene that conformed: the shapes that read neither keep their verdict
                changed = ({str(vocab.fulfilled), str(vocab.timestep), str(RDFS.label)}
                           if states_only else None)
                checked = parts
                if robot_moved and self._shapes_read_relations:
                    # every object's relations changed, and a shape reads relations: each
                    # object is a changed individual
                    checked = {i: parts[i] if i in parts else self._chunk_part(i)
                               for i in sorted(after)}
                try:
                    self._validate_changed(new, checked, robot_moved, task_changed, changed)
                except ValidationFailed:
                    self._setup(old)  # leave the explainer at the last good timestep
                    raise
        with clock.stage("rules"):
            for i in touched - after.keys():
                del self._inferred[i]
            if not self._local:
                self._reinfer_all()
            else:
                redo = set(present)
                if robot_moved and self._rules_read_pose:
                    redo = set(after)
                    self._inf_context = frozenset(self._infer(self._ctx))
                for i in redo:
                    part = parts[i] if i in parts else self._chunk_part(i)
                    self._inferred[i] = frozenset(self._infer_chunk(i, part))
        with clock.stage("candidates"):
            for i in touched - after.keys():
                del self._pairs[i]
            if present:
                # one query over the changed objects' chunks: the query's patterns start at
                # affordance and object individuals, so the context adds no answer (the
                # tests compare every step's candidates with a from-scratch query)
                inferred = Graph()
                for t in set().union(*(self._inferred[i] for i in present)):
                    inferred.add(t)
                found = admissible_candidates(
                    ReadOnlyGraphAggregate(list(parts.values())), inferred, self.kb,
                )
                for i in present:
                    self._pairs[i] = ()
                for p in found:
                    self._pairs[p.object_id] = self._pairs[p.object_id] + (p,)
        with clock.stage("cost_map"):
            dirty = self._patch_costs(new, before, after, touched)
            stale = set(touched)
            for cell in dirty:
                stale |= self._occupants.get(cell, set())
            self._changes = {k: v for k, v in self._changes.items() if k[0] not in stale}
        self._finish(new, clock)

    def _finish(self, scene: Scene, clock: Clock) -> None:
        """Plan, rank and verbalise with the explainer's shared stages."""
        pairs = self._ordered_pairs()
        base = CostMap(self._costs.copy(), dict(self._object_costs))
        with clock.stage("interventions"):
            changes = []
            for p in pairs:
                key = (p.object_id, p.affordance)
                if key not in self._changes:
                    self._changes[key] = Change(
                        *cells_after_change(scene, self.profile, base, p.object_id, p.affordance,
                                            self.semantics)
                    )
                changes.append(self._changes[key])
        evaluated = evaluate_candidates(
            scene, pairs, self.profile, kb=self.kb, semantics=self.semantics,
            connectivity=self.connectivity, lam=self.lam, clock=clock, base=base, changes=changes,
            previous=self._plan,
        )
        self._plan = evaluated.plan
        self._explanation = assemble(
            scene, evaluated, self.profile, top_k=self.top_k, connectivity=self.connectivity,
            clock=clock, ranking_mode=self.ranking, beta=self.beta, kb=self.kb,
        )

    def _object_cost(self, obj: SceneObject) -> float:
        """The object's cell cost, as the rules conclude for its type and states."""
        return self.semantics.cell_cost(self.profile, obj.type, obj.affordances)

    # -- ABox pieces ----------------------------------------------------------------------
    def _cell_node(self, cell: Cell) -> URIRef:
        return URIRef(f"{self._ns}cell_{cell[0]}_{cell[1]}")

    @staticmethod
    def _cells_used(scene: Scene) -> list[Cell]:
        cells = [scene.robot.cell, scene.task.start, scene.task.goal]
        for o in scene.objects:
            cells.extend(o.cells)
        return cells

    def _ensure_cell(self, cell: Cell) -> None:
        if cell not in self._cell_triples:
            node = self._cell_node(cell)
            self._cell_triples[cell] = frozenset({
                (node, RDF.type, _NAMED_INDIVIDUAL),
                (node, RDF.type, vocab.Cell),
                (node, RDFS.label, Literal(f"cell ({cell[0]}, {cell[1]})")),
                (node, vocab.column, Literal(cell[0], datatype=XSD.integer)),
                (node, vocab.row, Literal(cell[1], datatype=XSD.integer)),
            })

    def _chunk_of(self, graph: Graph, obj: SceneObject) -> _Chunk:
        node = URIRef(self._ns + object_local_name(obj.id))
        subjects = [node, *graph.objects(node, vocab.hasAffordance)]
        triples: set[Triple] = {(self._scene_node, vocab.hasObject, node)}
        relations: set[Triple] = set()
        for s in subjects:
            for t in graph.triples((s, None, None)):
                (relations if t[1] in RELATION_PROPS else triples).add(t)
        return _Chunk(frozenset(triples), frozenset(relations), obj.cells)

    def _with_states(self, chunk: _Chunk, obj: SceneObject) -> _Chunk:
        """``chunk`` with ``obj``'s affordance states (``Literal(bool)``, as owl_io writes)."""
        local = object_local_name(obj.id)
        nodes = {URIRef(f"{self._ns}{local}__{a}"): s for a, s in obj.affordances.items()}
        triples = {t for t in chunk.triples if not (t[1] == vocab.fulfilled and t[0] in nodes)}
        triples |= {(n, vocab.fulfilled, Literal(bool(s))) for n, s in nodes.items()}
        return replace(chunk, triples=frozenset(triples))

    def _relations(self, obj: SceneObject, robot: Robot,
                   node: URIRef | None = None) -> frozenset[Triple]:
        """The object's relation triples to ``robot`` (``node``: the object's IRI, if known)."""
        if node is None:
            node = URIRef(self._ns + object_local_name(obj.id))
        return frozenset(relation_triples(
            node, *relation_terms(obj, robot, self.kb.vocabulary.relations)))

    def _patch_robot(self, new: Scene) -> None:
        r, g = self._robot_node, self._ctx
        for p in ROBOT_PROPS:
            g.remove((r, p, None))
        g.add((r, vocab.atCell, self._cell_node(new.robot.cell)))
        g.add((r, vocab.heading, Literal(new.robot.heading.value, datatype=XSD.string)))

    def _patch_task(self, new: Scene) -> None:
        """The task and the goal landmark as the writer builds them for the new task."""
        g = self._ctx
        nodes = (URIRef(self._ns + "task"), URIRef(self._ns + "goal_landmark"))
        for node in nodes:
            g.remove((node, None, None))
        mini = Scene(GridMap.empty(1, 1), new.robot, new.task, (), self._t_ns, new.name)
        built = scene_to_graph(mini, self.kb)
        for node in nodes:
            for triple in built.triples((node, None, None)):
                g.add(triple)

    def _patch_context_cells(self, old: Scene, new: Scene) -> None:
        """The context holds the cells of the robot, the start and the goal, and no other."""
        g = self._ctx
        now = self._context_cells(new)
        for cell in self._context_cells(old) - now:
            for triple in self._cell_triples[cell]:
                g.remove(triple)
        for cell in now:
            for triple in self._cell_triples[cell]:
                g.add(triple)

    def _patch_timestep(self, new: Scene) -> None:
        s, o, g = self._scene_node, self._onto, self._ctx
        g.remove((s, vocab.timestep, None))
        g.remove((s, RDFS.label, None))
        g.remove((o, RDFS.label, None))
        g.add((s, vocab.timestep, Literal(new.timestep, datatype=XSD.integer)))
        g.add((s, RDFS.label, Literal(f"scene {new.name} t={new.timestep}")))
        g.add((o, RDFS.label, Literal(f"{new.name} at t={new.timestep}")))

    def _all_triples(self) -> Iterable[Triple]:
        yield from self._ctx
        for chunk in self._chunks.values():
            yield from chunk.triples
            yield from chunk.relations
        for cell in self._cell_users:
            yield from self._cell_triples[cell]

    @staticmethod
    def _context_cells(scene: Scene) -> set[Cell]:
        return {scene.robot.cell, scene.task.start, scene.task.goal}

    def _chunk_part(self, object_id: str) -> Graph:
        """One object's triples with its cells (without the context)."""
        chunk = self._chunks[object_id]
        cells = (t for c in chunk.cells for t in self._cell_triples[c])
        return graph_of(chunk.triples | chunk.relations | frozenset(cells))

    def _view(self, *parts: Graph) -> Graph:
        """The context and ``parts`` as one read-only graph (nothing copied)."""
        return ReadOnlyGraphAggregate([self._ctx, *parts])

    # -- stages ---------------------------------------------------------------------------
    def _infer(self, graph: Graph) -> set[Triple]:
        from affordnav.reasoning.rules import infer

        return set(infer(graph, self.kb))

    def _infer_chunk(self, object_id: str, part: Graph) -> set[Triple]:
        """What the rules conclude about one object beyond the context. From its pattern's
        compiled facts (``reasoning/semantics.placed_facts``), as a from-scratch explain
        infers them, when the rules are tabulated per pattern; else by the engine over the
        context and the object's chunk."""
        if self._templates is not None:
            facts = placed_facts(self._templates, self._scene.object(object_id), self._ns)
            if facts is not None:
                ctx = self._ctx
                return {t for t in facts
                        if t not in part and t not in ctx} - self._inf_context
        return self._infer(self._view(part)) - self._inf_context

    def _reinfer_all(self) -> None:
        full = Graph()
        for t in self._all_triples():
            full.add(t)
        inferred = self._infer(full)
        self._inf_context = frozenset(inferred)
        self._inferred = {o.id: frozenset() for o in self._scene.objects}

    def _validate_changed(
        self, new: Scene, parts: Mapping[str, Graph], robot_moved: bool,
        task_changed: bool = False, changed: set[str] | None = None,
    ) -> None:
        from affordnav.validation.shacl import validate as shacl_validate

        if not self._shapes_per_object:  # a shape may join objects: the whole scene, as
            whole = graph_of(self._all_triples())  # a from-scratch explain validates it
            result = shacl_validate(whole, source=new.name, base_dir=self.base_dir,
                                    engine="native", kb=self.kb)
            if not result.conforms:
                raise ValidationFailed(new.name, self._renamed(result.messages, new))
            return
        g = graph_of(itertools.chain(self._ctx, *parts.values()))
        focus: list[URIRef] = [self._robot_node] if robot_moved else []
        if task_changed:
            focus += [URIRef(self._ns + "task"), URIRef(self._ns + "goal_landmark")]
        for i, part in parts.items():
            node = URIRef(self._ns + object_local_name(i))
            focus.append(node)
            focus.extend(o for o in part.objects(node, vocab.hasAffordance)
                         if isinstance(o, URIRef))
        # the engine reason() uses for a from-scratch timestep
        result = shacl_validate(g, source=new.name, base_dir=self.base_dir, focus_nodes=focus,
                                changed_predicates=changed, engine="native", kb=self.kb)
        if not result.conforms:
            raise ValidationFailed(new.name, self._renamed(result.messages, new))

    def _renamed(self, messages: Iterable[str], new: Scene) -> list[str]:
        """Validation lines naming the individuals as :meth:`abox` does, in ``new``'s own
        namespace (``…/t008#robot``), not the first timestep's that the graphs keep."""
        old, now = self._ns_base, scene_iri(new)
        if old == now:
            return list(messages)
        # an IRI is in angle brackets, or bare where a SPARQL message shows {?this}
        return [m.replace(f"{old}#", f"{now}#").replace(f"<{old}>", f"<{now}>")
                for m in messages]

    def _set_cell(self, costs: object, grid: GridMap, cell: Cell) -> None:
        x, y = cell
        if not grid.contains(cell):
            return
        users = self._occupants.get(cell)
        free = float(self._free[y, x])
        if users:
            value = max(self._object_costs[i] for i in users)
            if grid.base_costs is not None:
                value = occupied_cell_cost(free, value)
        else:
            value = free
        costs[y, x] = math.inf if grid.walls[y, x] else value  # type: ignore[index]

    def _patch_costs(
        self,
        new: Scene,
        before: Mapping[str, SceneObject],
        after: Mapping[str, SceneObject],
        touched: set[str],
    ) -> set[Cell]:
        dirty: set[Cell] = set()
        for i in touched:
            if i in before:
                for c in before[i].cells:
                    self._occupants[c].discard(i)
                    if not self._occupants[c]:
                        del self._occupants[c]
                    dirty.add(c)
                del self._object_costs[i]
            if i in after:
                obj = after[i]
                self._object_costs[i] = self._object_cost(obj)
                for c in obj.cells:
                    self._occupants.setdefault(c, set()).add(i)
                    dirty.add(c)
        for c in dirty:
            self._set_cell(self._costs, new.map, c)
        return dirty

    def _ordered_pairs(self) -> tuple[CandidatePair, ...]:
        # the order admissible_candidates returns: object id, then affordance name
        return tuple(sorted((p for ps in self._pairs.values() for p in ps),
                            key=lambda p: (p.object_id, p.affordance)))


def _only_timestep_differs(a: Scene, b: Scene) -> bool:
    """Same map, robot, task, name and objects (the timestep may differ)."""
    return (a.robot, a.task, a.name, a.objects) == (b.robot, b.task, b.name, b.objects) and (
        a.map == b.map
    )


def _only_states_differ(a: SceneObject, b: SceneObject) -> bool:
    """Same type, cells, affordances and probabilities; only some states differ."""
    return (a.type, a.cells, a.probabilities, set(a.affordances)) == (
        b.type, b.cells, b.probabilities, set(b.affordances)
    )


_NAMED_INDIVIDUAL = URIRef("http://www.w3.org/2002/07/owl#NamedIndividual")


def _rename(node: Node, old: str, new: str) -> Node:
    if old == new or not isinstance(node, URIRef):
        return node
    text = str(node)
    if text == old or text.startswith(old + "#"):
        return URIRef(new + text[len(old):])
    return node


def scene_to_graph_prefixes(graph: Graph) -> list[tuple[str, str]]:
    """The namespace bindings of a scene graph (so :meth:`Explainer.abox` binds the same)."""
    return [(p, str(ns)) for p, ns in graph.namespace_manager.namespaces()]


def _rules_read(
    kb: KnowledgeBase, props: frozenset[URIRef], cls: URIRef | None = None
) -> bool:
    """Whether any TBox rule body mentions one of ``props`` (or the class ``cls``)."""
    for rule in kb.rules.rules:
        for atom in rule.body:
            if getattr(atom, "prop", None) in props:
                return True
            if cls is not None and getattr(atom, "cls", None) == cls:
                return True
    return False


def _shapes_per_object(kb: KnowledgeBase) -> bool:
    """Whether every shape of ``kb`` may be validated on the changed objects alone
    (``ans:validatedPerObject``; ``ShapesProgram.per_object``)."""
    from affordnav.validation.shacl import program_of

    return program_of(kb).per_object


def _shapes_read(kb: KnowledgeBase, props: frozenset[URIRef]) -> bool:
    """Whether a shape's evaluation may read one of ``props`` (``ShapesProgram.reads``; a
    shape whose reads cannot be bounded counts as reading them)."""
    from affordnav.validation.shacl import program_of

    names = {str(p) for p in props}
    return any(r is None or not names.isdisjoint(r) for r in program_of(kb).reads.values())


__all__ = [
    "Explainer",
    "MoveObject",
    "MoveRobot",
    "PutObject",
    "RemoveObject",
    "SceneChange",
    "SetState",
    "SetTask",
    "apply_changes",
    "diff",
]


# -- a series of timesteps -----------------------------------------------------------------


@dataclass(frozen=True)
class SeriesStep:
    """One timestep of a series: its explanation, what happened since, whether it changed."""

    timestep: int
    source: str
    explanation: Explanation
    changes: tuple[SceneChange, ...]
    events: tuple[str, ...]
    changed: bool
    rebuilt: bool

    @property
    def report(self) -> str:
        """``t=2: the cabinet was opened. My route to the bookshelf is clear.``"""
        if not self.events:
            first = self.rebuilt and not self.changes
            return f"t={self.timestep}: {'' if first else 'nothing changed. '}" + (
                self.explanation.sentence
            )
        return f"t={self.timestep}: {'; '.join(self.events)}. {self.explanation.sentence}"


def describe(
    change: SceneChange, before: Scene, after: Scene, kb: KnowledgeBase | None = None
) -> str:
    """What a change means, in words: "the cabinet was opened", "a person appeared …"."""
    v = (kb or bundled()).vocabulary

    def label(scene: Scene, object_id: str) -> str:
        t = scene.object(object_id).type
        return v.types[t].label if t in v.types else t.replace("_", " ")

    if isinstance(change, MoveRobot):
        heading = change.heading
        turned = heading is not None and heading != before.robot.heading
        if heading is not None and turned and tuple(change.cell) == tuple(before.robot.cell):
            return f"I turned to face {heading.value}"
        text = f"I moved to {tuple(change.cell)}"
        if heading is not None and turned:
            text += f", facing {heading.value}"
        return text
    if isinstance(change, SetState):
        aff = v.affordances[change.affordance]
        thing = f"the {label(after, change.object_id)}"
        if not change.state:
            return f"{thing} is {aff.unfulfilled_label} again"
        if aff.performed_by_object:  # "the person stepped aside", not "was stepped aside"
            return f"{thing} {aff.past_participle}"
        return f"{thing} was {aff.past_participle}"
    if isinstance(change, PutObject):
        known = any(o.id == change.obj.id for o in before.objects)
        name = label(after, change.obj.id)
        article = "an" if name[:1].lower() in "aeiou" else "a"
        if known:
            was = label(before, change.obj.id)
            if before.object(change.obj.id).type != change.obj.type:  # the id was reused
                return f"the {was} is now {article} {name}"
            return f"the {name} changed"
        return f"{article} {name} appeared {relation_in(after, change.obj.id, v.relations).phrase}"
    if isinstance(change, MoveObject):
        return f"the {label(after, change.object_id)} was moved"
    if isinstance(change, SetTask):
        return f"my errand changed: to {goal_phrase(change.task.goal_label)} at {change.task.goal}"
    return f"the {label(before, change.object_id)} is gone"


def _why_afresh(before: Scene, after: Scene) -> tuple[str, ...]:
    """What made ``diff`` give up (a new map, another scene name), in words."""
    events = ["the map changed"] if before.map != after.map else []
    if before.name != after.name:
        events.append(f"the scene is now {after.name!r}")
    return tuple(events)


def _gist(e: Explanation) -> tuple[object, ...]:
    return (e.status, e.sentence, tuple((f.object_id, f.affordance) for f in e.factors))


def explain_series(
    scenes: Iterable[Scene | tuple[str, Scene]], **options: object
) -> Iterable[SeriesStep]:
    """Explain timesteps in order with one :class:`Explainer`; ``options`` as its keywords.

    Each item is a scene or ``(source, scene)``. A step is ``changed`` when its status,
    sentence or factors differ from the previous step's.
    """
    if arguments.is_path(scenes) or not isinstance(scenes, Iterable):
        # a folder's path iterated character by character was "scenes[0]: ... got 'e'"
        raise ArgumentError("scenes", f"expected scenes or (source, Scene) pairs, got "
                                      f"{arguments.shown(scenes)}; load the files first "
                                      "(affordnav.load_scene)")
    explainer: Explainer | None = None
    for i, item in enumerate(scenes):
        if isinstance(item, tuple) and len(item) == 2:
            source, scene = item
        else:
            source, scene = "", item
        if not isinstance(scene, Scene):
            raise ArgumentError(f"scenes[{i}]", "expected a Scene or a (source, Scene) pair, "
                                                f"got {arguments.shown(item)}")
        if not isinstance(item, tuple):
            source = scene.name
        if explainer is None:
            explainer = Explainer(scene, **options)  # type: ignore[arg-type]
            yield SeriesStep(scene.timestep, source, explainer.explanation, (), (), True, True)
            continue
        before, previous = explainer.scene, explainer.explanation
        delta = diff(before, scene)
        rebuilds = explainer.rebuilds
        result = explainer.update(scene)
        changes = tuple(delta or ())
        events = (
            _why_afresh(before, scene)
            if delta is None
            else tuple(describe(c, before, explainer.scene, explainer.kb) for c in changes)
        )
        yield SeriesStep(
            explainer.scene.timestep, source, result, changes, events,
            _gist(result) != _gist(previous), explainer.rebuilds != rebuilds,
        )


__all__ += ["SeriesStep", "describe", "explain_series"]
