# The state of one affordance of a semantic object: sigma(x)(a) in the affordnav model.

# The affordance: snake_case of its class in the affordnav TBox, e.g. "openable",
# "movable", "can_step_aside". The object's type must admit it.
string name

# true when the affordance is fulfilled: the door is open, the chair was moved aside,
# the person stepped aside.
bool fulfilled

# P(fulfilled) in [0, 1] from uncertain perception, or NaN when perception gives none
# (NaN marks a value that was not measured, as in sensor_msgs/BatteryState).
float64 probability
