# The fields of control_msgs/GripperCommand (control_msgs 1.5): the target opening of one
# finger (m; franka_gripper's gripper_action opens the hand to twice it) and the effort (N).
float64 position
float64 max_effort
