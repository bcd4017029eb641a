# The states of one motion controller's joint controllers (franka_core_msgs/JointControllerStates,
# franka_ros_interface's type): which controller, the joints in order, one state per joint.
Header header
string controller_name
string[] names
JointControllerState[] joint_controller_states
