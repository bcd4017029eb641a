# One controller of the controller manager (controller_manager_msgs/ControllerState of
# ros_control 0.20.0): its name, "running" or "stopped", its type, the joints it claims.
string name
string state
string type
HardwareInterfaceResources[] claimed_resources
