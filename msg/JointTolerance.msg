# A per-joint tolerance of a trajectory goal (control_msgs/JointTolerance); 0 = not checked,
# negative = no limit.
string name
float64 position
float64 velocity
float64 acceleration
