# One object the robot's perception recognised, with its affordance states.

# Unique among the objects of one SemanticObjectArray and stable over time, so that
# a door seen in two messages is the same door ("door_3").
string id

# The object's type: snake_case of its class in the affordnav TBox, e.g. "door",
# "person", "chair", "cart", "cabinet".
string type

# The object's outline on the floor, in metres, in the frame of the enclosing
# SemanticObjectArray's header (the map frame); z is ignored. The object covers the
# map cells whose centres lie inside the polygon (docs/rosbag.md, "Footprints").
geometry_msgs/Polygon footprint

# One entry per affordance of the object; each name at most once.
AffordanceState[] affordances
