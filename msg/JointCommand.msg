# franka_core_msgs/JointCommand; md5sum 766f72e801d6180a86db23dbf2c2a56f
# In TORQUE_MODE, effort is added on top of the simulator's own gravity compensation.
Header header
int32 mode
string[] names
float64[] position
float64[] velocity
float64[] acceleration
float64[] effort
int32 POSITION_MODE=1
int32 VELOCITY_MODE=2
int32 TORQUE_MODE=3
int32 IMPEDANCE_MODE=4
