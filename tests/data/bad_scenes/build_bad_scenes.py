"""Build the invalid scene fixtures: ``<Shape>.owl`` breaks only the shape ``ans:<Shape>``.

Each fixture is the small valid scene ``base_scene()`` with one edit to its ABox graph, as a
knowledge engineer might make it in Protégé; ``several_violations.owl`` combines edits.
Run ``python tests/data/bad_scenes/build_bad_scenes.py`` to rewrite the files; a test
checks that the committed files are what this script produces.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from rdflib import Graph, Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD

from affordnav.knowledge import vocab
from affordnav.scene import owl_io
from affordnav.scene.model import GridMap, Heading, Robot, Scene, SceneObject, Task
from affordnav.scene.ros_map import write_ros_map

HERE = Path(__file__).resolve().parent
ROWS = ["######", "#....#", "#....#", "######"]
ROS_MAP = "bad_scenes_map.yaml"


def base_scene(ros_map: str | None = None) -> Scene:
    """A valid 6x4 scene: a closed door and a chair (with a state probability)."""
    return Scene(
        map=GridMap(GridMap.from_rows(ROWS).walls, ros_map=ros_map),
        robot=Robot((1, 1), Heading.EAST),
        task=Task(start=(1, 1), goal=(4, 2), goal_label="bookshelf"),
        objects=(
            SceneObject("door_1", "door", ((3, 1),), {"openable": False}),
            SceneObject("chair_1", "chair", ((2, 2),), {"movable": True}, {"movable": 0.8}),
        ),
        timestep=0,
        name="bad",
    )


NS = owl_io.scene_iri(base_scene()) + "#"


def n(local: str) -> URIRef:
    return URIRef(NS + local)


def integer(value: int) -> Literal:
    return Literal(value, datatype=XSD.integer)


def new_cell(g: Graph, x: int, y: int) -> URIRef:
    cell = n(f"cell_{x}_{y}")
    g.add((cell, RDF.type, OWL.NamedIndividual))
    g.add((cell, RDF.type, vocab.Cell))
    g.add((cell, RDFS.label, Literal(f"cell ({x}, {y})")))
    g.add((cell, vocab.column, integer(x)))
    g.add((cell, vocab.row, integer(y)))
    return cell


def second_robot(g: Graph, linked: bool) -> None:
    robot = n("robot_2")
    g.add((robot, RDF.type, OWL.NamedIndividual))
    g.add((robot, RDF.type, vocab.Robot))
    g.add((robot, RDFS.label, Literal("robot_2")))
    g.add((robot, vocab.atCell, n("cell_1_1")))
    g.add((robot, vocab.heading, Literal("west", datatype=XSD.string)))
    if linked:
        g.add((n("scene"), vocab.hasRobot, robot))


def chair_affords_openable(g: Graph) -> None:
    a = n("chair_1__openable")
    g.add((a, RDF.type, OWL.NamedIndividual))
    g.add((a, RDF.type, vocab.AN.Openable))
    g.add((a, RDFS.label, Literal("chair_1 openable")))
    g.add((a, vocab.affordanceOf, n("chair_1")))
    g.add((a, vocab.fulfilled, Literal(False)))
    g.add((n("chair_1"), vocab.hasAffordance, a))


def _set(g: Graph, s: URIRef, p: URIRef, o: object) -> None:
    g.set((s, p, o))  # type: ignore[arg-type]


EDITS: dict[str, Callable[[Graph], None]] = {
    "SceneTimestepShape": lambda g: _set(g, n("scene"), vocab.timestep, integer(-1)),
    "SceneMapShape": lambda g: g.remove((n("scene"), vocab.hasMap, None)),
    "SceneRobotShape": lambda g: second_robot(g, linked=True),
    "RobotLinkedShape": lambda g: second_robot(g, linked=False),
    "SceneTaskShape": lambda g: g.remove((n("scene"), vocab.hasTask, None)),
    "MapWidthShape": lambda g: _set(g, n("map"), vocab.width, integer(0)),
    "MapHeightShape": lambda g: _set(
        g, n("map"), vocab.height, Literal("4.0", datatype=XSD.decimal)
    ),
    "MapSourceShape": lambda g: g.add(
        (n("map"), vocab.rosMap, Literal("map.yaml", datatype=XSD.string))
    ),
    "MapGridShape": lambda g: _set(
        g, n("map"), vocab.occupancyRows, Literal("######\n#....#\n#...#\n######")
    ),
    "CellColumnShape": lambda g: _set(
        g, n("cell_2_2"), vocab.column, Literal("2.5", datatype=XSD.decimal)
    ),
    "CellRowShape": lambda g: g.remove((n("cell_3_1"), vocab.row, None)),
    "RobotCellShape": lambda g: g.remove((n("robot"), vocab.atCell, None)),
    "RobotHeadingShape": lambda g: _set(
        g, n("robot"), vocab.heading, Literal("up", datatype=XSD.string)
    ),
    "RobotPlacementShape": lambda g: _set(g, n("robot"), vocab.atCell, new_cell(g, 0, 0)),
    "TaskStartCellShape": lambda g: g.remove((n("task"), vocab.startCell, None)),
    "TaskGoalCellShape": lambda g: g.remove((n("task"), vocab.goalCell, None)),
    "TaskGoalLabelShape": lambda g: g.remove((n("task"), vocab.goalLabel, None)),
    "TaskStartPlacementShape": lambda g: _set(g, n("task"), vocab.startCell, new_cell(g, -1, 2)),
    "TaskGoalPlacementShape": lambda g: _set(g, n("task"), vocab.goalCell, new_cell(g, 5, 2)),
    "ObjectTypeShape": lambda g: g.add((n("chair_1"), RDF.type, vocab.AN.Cart)),
    "ObjectClassShape": lambda g: g.add((n("chair_1"), RDF.type, vocab.AN.Chiar)),
    "ObjectIdShape": lambda g: g.remove((n("door_1"), vocab.objectId, None)),
    "ObjectIdUniqueShape": lambda g: _set(
        g, n("chair_1"), vocab.objectId, Literal("door_1", datatype=XSD.string)
    ),
    "ObjectCellsShape": lambda g: g.remove((n("chair_1"), vocab.occupiesCell, None)),
    "ObjectCellInMapShape": lambda g: g.add((n("chair_1"), vocab.occupiesCell, new_cell(g, 9, 2))),
    "AdmittedAffordanceShape": chair_affords_openable,
    "AffordanceClassShape": lambda g: g.remove(
        (n("door_1__openable"), RDF.type, vocab.AN.Openable)
    ),
    "AffordanceOwnerShape": lambda g: g.remove((n("door_1__openable"), vocab.affordanceOf, None)),
    "AffordanceStateShape": lambda g: g.remove((n("door_1__openable"), vocab.fulfilled, None)),
    "StateProbabilityShape": lambda g: _set(
        g, n("chair_1__movable"), vocab.stateProbability, Literal("1.5", datatype=XSD.double)
    ),
}

#: edits combined in several_violations.owl, one per shape named
SEVERAL = (
    "SceneTimestepShape",
    "AdmittedAffordanceShape",
    "StateProbabilityShape",
    "RobotHeadingShape",
)


def fixtures() -> dict[str, bytes]:
    """File name → content of every fixture (what ``main`` writes)."""
    out: dict[str, bytes] = {}
    base = owl_io.scene_iri(base_scene())

    def build(edits: list[Callable[[Graph], None]], scene: Scene | None = None) -> bytes:
        graph, order = owl_io._build(scene or base_scene())
        for edit in edits:
            edit(graph)
        return owl_io.graph_to_rdfxml(graph, base=base, order=order)

    for shape, edit in EDITS.items():
        out[f"{shape}.owl"] = build([edit])
    out["several_violations.owl"] = build([EDITS[s] for s in SEVERAL])
    # the Python geometry check: the goal on a wall of a ROS map (not expressible in SHACL)
    out["TaskGoalPlacementShape-rosmap.owl"] = build(
        [lambda g: _set(g, n("task"), vocab.goalCell, new_cell(g, 5, 2))], base_scene(ROS_MAP)
    )
    out["valid.owl"] = build([])
    out["valid-rosmap.owl"] = build([], base_scene(ROS_MAP))
    return out


def main(out_dir: Path = HERE) -> None:
    write_ros_map(GridMap.from_rows(ROWS), out_dir / ROS_MAP)
    for name, data in fixtures().items():
        (out_dir / name).write_bytes(data)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE)
