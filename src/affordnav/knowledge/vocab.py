"""IRIs of the affordnav TBox terms that the code refers to by name.

The TBox (``ontology/affordnav.owl``) is the source of truth; this module only names the
terms so Python code does not spell IRIs by hand. A test checks every name here is declared
in the TBox.
"""

from __future__ import annotations

from rdflib import Namespace

ONTOLOGY_IRI = "https://w3id.org/affordnav/affordnav.owl"
AN = Namespace(ONTOLOGY_IRI + "#")
SCENE_BASE = "https://w3id.org/affordnav/scene/"

# classes
Scene = AN.Scene
GridMap = AN.GridMap
Cell = AN.Cell
Robot = AN.Robot
NavigationTask = AN.NavigationTask
SemanticObject = AN.SemanticObject
Landmark = AN.Landmark
Affordance = AN.Affordance
SpatialRelation = AN.SpatialRelation
DirectionRelation = AN.DirectionRelation
DistanceRelation = AN.DistanceRelation
ExplanationFactor = AN.ExplanationFactor
CostProfile = AN.CostProfile
CostRule = AN.CostRule
InterventionCandidate = AN.InterventionCandidate
PassableObject = AN.PassableObject
EffortRule = AN.EffortRule
AffordsMoving = AN.AffordsMoving
AffordsOpening = AN.AffordsOpening
AffordsSteppingAside = AN.AffordsSteppingAside

# object properties
hasMap = AN.hasMap
hasRobot = AN.hasRobot
hasTask = AN.hasTask
hasObject = AN.hasObject
atCell = AN.atCell
startCell = AN.startCell
goalCell = AN.goalCell
goalLandmark = AN.goalLandmark
occupiesCell = AN.occupiesCell
hasAffordance = AN.hasAffordance
affordanceOf = AN.affordanceOf
hasDirection = AN.hasDirection
hasDistance = AN.hasDistance
aboutObject = AN.aboutObject
aboutAffordance = AN.aboutAffordance
inProfile = AN.inProfile
combination = AN.combination

# data properties
timestep = AN.timestep
width = AN.width
height = AN.height
occupancyRows = AN.occupancyRows
rosMap = AN.rosMap
column = AN.column
row = AN.row
heading = AN.heading
goalLabel = AN.goalLabel
objectId = AN.objectId
fulfilled = AN.fulfilled
stateProbability = AN.stateProbability
distanceToRobot = AN.distanceToRobot
rank = AN.rank
utility = AN.utility
baselineCost = AN.baselineCost
hypotheticalCost = AN.hypotheticalCost
restoresFeasibility = AN.restoresFeasibility
sentence = AN.sentence
blockedCost = AN.blockedCost
impassableWhileBlocked = AN.impassableWhileBlocked
freeCellCost = AN.freeCellCost
clearedCost = AN.clearedCost
maxDistanceToRobot = AN.maxDistanceToRobot

# annotation properties (TBox data about classes)
admitsAffordance = AN.admitsAffordance
displayColour = AN.displayColour
displayMarker = AN.displayMarker
appliesToType = AN.appliesToType
appliesToAffordance = AN.appliesToAffordance
passableClass = AN.passableClass
passabilityQuery = AN.passabilityQuery
interventionEffort = AN.interventionEffort
verb = AN.verb
pastParticiple = AN.pastParticiple
fulfilledStateLabel = AN.fulfilledStateLabel
unfulfilledStateLabel = AN.unfulfilledStateLabel
performedByObject = AN.performedByObject
isDefaultProfile = AN.isDefaultProfile
phrase = AN.phrase

# named individuals
front, behind, left, right = AN.front, AN.behind, AN.left, AN.right
#: the four directions the relation engine tells apart (scene/relations.py)
DIRECTIONS = (front, behind, left, right)
near, far = AN.near, AN.far
allAffordancesFulfilled = AN.allAffordancesFulfilled
anyClearingAffordanceFulfilled = AN.anyClearingAffordanceFulfilled
paper = AN.paper
affordnav = AN.affordnav
