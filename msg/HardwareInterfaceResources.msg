# A hardware interface and the resources (joints) a controller claims on it
# (controller_manager_msgs/HardwareInterfaceResources of ros_control 0.20.0).
string hardware_interface
string[] resources
