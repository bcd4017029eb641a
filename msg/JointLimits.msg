# franka_core_msgs/JointLimits; md5sum c4c445eb2c9324525a704c84ca1e7598
string[] joint_names
float64[] position_lower
float64[] position_upper
float64[] velocity
float64[] accel
float64[] effort
